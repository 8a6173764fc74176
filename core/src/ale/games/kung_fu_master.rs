//! Kung-Fu Master (Activision, 1987).
//! Score: BCD 0x9A (low), 0x99, 0x98. 0x9D: spare lives in bits 0-2, 0xFF when over.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "kung_fu_master",
    md5_hex: "5b92a93b23523ff16e2789b820e2a4c5",
    minimal_actions: &actions([0, 2, 3, 4, 5, 8, 9, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(4),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x9A, 0x99, 0x98));
    let b = m.byte(0x9D);
    s.terminal = b == 0xFF;
    s.lives = i32::from(b & 0x07) + 1;
}
