//! Road Runner (Atari, 1989).
//! Score: four digits in the low nibbles of 0xC9 (units) .. 0xCC, 0xA a blank, times 100.
//! Spare lives in bits 0-2 of 0xC4; over with none while 0xB9 or 0xBD is non-zero.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "road_runner",
    md5_hex: "ce5cc62608be2cd3ed8abd844efb8919",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(3),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.blank_digits(0xC9, 4, 1) * 100);
    let spare = i32::from(m.byte(0xC4) & 0x07);
    s.terminal = spare == 0 && (m.byte(0xB9) != 0 || m.byte(0xBD) != 0);
    s.lives = spare + 1;
}
