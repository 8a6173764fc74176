//! River Raid (Activision, 1982).
//! Score: six digits at 0xD7 (units), 0xD5, ..., 0xCD, each byte holding digit * 8 (other
//! values count as 0). 0xC0 shows the lives (0x58: 4, 0x59: 1, else value / 8 + 1); the
//! game is over when it goes from 0x59 to 0x58.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "riverraid",
    md5_hex: "393948436d1f4cc3192410bb918f9724",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1],
    initial: State { memo: [0x58, 0, 0, 0, 0, 0], ..State::lives(4) },
    step,
    ..GameSpec::BASE
};

const LIVES_BYTE: usize = 0;

fn digit(v: u8) -> i32 {
    if v.is_multiple_of(8) && v <= 72 { i32::from(v / 8) } else { 0 }
}

fn step(s: &mut State, m: &Memory) {
    let score = [77, 79, 81, 83, 85, 87]
        .iter()
        .fold(0, |acc, &a| acc * 10 + digit(m.byte(a)));
    s.score_to(score);
    let b = m.int(0xC0);
    s.terminal = b == 0x58 && s.memo[LIVES_BYTE] == 0x59;
    s.memo[LIVES_BYTE] = b;
    s.lives = match b {
        0x58 => 4,
        0x59 => 1,
        _ => b / 8 + 1,
    };
}
