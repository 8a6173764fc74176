//! Swordquest: Earthworld (Atari, 1982).
//! Score: BCD 0xA7; over at 10.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "earthworld",
    md5_hex: "5aea9974b975a6a844e6df10d2b861c4",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd(0xA7);
    s.score_to(score);
    s.terminal = score == 10;
}
