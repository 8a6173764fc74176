//! Seaquest (Activision, 1983).
//! Score: BCD 0xBA (low), 0xB9, 0xB8. Over while 0xA3 is non-zero; spare lives in 0xBB.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "seaquest",
    md5_hex: "240bfbac5163af4df5ae713985386f92",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1],
    initial: State::lives(4),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xBA, 0xB9, 0xB8));
    s.terminal = m.byte(0xA3) != 0;
    s.lives = m.int(0xBB) + 1;
}
