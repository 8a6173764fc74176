//! TRON: Deadly Discs (Mattel, 1982).
//! Score: BCD 0xBF (low), 0xBE, 0xBD. Hits taken in 0xC8: five end the game; lives are
//! 5 minus the hits.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "trondead",
    md5_hex: "fb27afe896e7c928089307b32e5642ee",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1],
    initial: State::lives(5),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xBF, 0xBE, 0xBD));
    let hits = m.int(0xC8);
    s.terminal = hits == 5;
    s.lives = 5 - hits;
}
