//! Krull (Atari, 1983).
//! Score: BCD 0x9E (low), 0x9D, 0x9C. Spare lives in 0x9F (bits 0-2); over with none,
//! 0xA2 reading 3 and 0x80 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "krull",
    md5_hex: "4baada22435320d185c95b7dd2bcdb24",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(3),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x9E, 0x9D, 0x9C));
    let spare = m.byte(0x9F);
    s.terminal = spare == 0 && m.byte(0xA2) == 0x03 && m.byte(0x80) == 0x80;
    s.lives = i32::from(spare & 0x07) + 1;
}
