//! Venture (Coleco, 1982).
//! Score: BCD 0xC8 (low), 0xC7, times 100. Spare lives in 0xC6 (bits 0-2); over with none,
//! 0xCD reading 0xFF and bit 7 of 0xBF set.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "venture",
    md5_hex: "3e899eba0ca8cd2972da1ae5479b4f0d",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1, 2, 3],
    initial: State::lives(4),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0xC8, 0xC7) * 100);
    let spare = m.byte(0xC6);
    s.terminal = spare == 0 && m.byte(0xCD) == 0xFF && m.byte(0xBF) & 0x80 != 0;
    s.lives = i32::from(spare & 0x07) + 1;
}
