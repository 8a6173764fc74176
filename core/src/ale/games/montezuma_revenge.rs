//! Montezuma's Revenge (Parker Brothers, 1984).
//! Score: BCD 0x95 (low), 0x94, 0x93. Spare lives in 0xBA (bits 0-2); over with none and
//! 0xFE reading 0x60.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "montezuma_revenge",
    md5_hex: "3347a6dd59049b15a38394aa2dafa585",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(6),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x95, 0x94, 0x93));
    let spare = m.byte(0xBA);
    s.terminal = spare == 0 && m.byte(0xFE) == 0x60;
    s.lives = i32::from(spare & 0x07) + 1;
}
