//! Amidar (Parker Brothers, 1982).
//! Score: BCD 0xD9 (low), 0xDA, 0xDB. 0xD6 holds the lives in its low nibble and reads
//! 0x80 once the game is over.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "amidar",
    md5_hex: "acb7750b4d0c4bd34969802a7deb2990",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 10, 11, 12, 13]),
    difficulties: &[0, 3],
    left_difficulty_a: true,
    right_difficulty_a: true,
    initial: State::lives(3),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xD9, 0xDA, 0xDB));
    let b = m.byte(0xD6);
    s.terminal = b == 0x80;
    s.lives = i32::from(b & 0x0F);
}
