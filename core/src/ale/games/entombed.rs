//! Entombed (US Games, 1982).
//! Score: plain binary 0xE3. Lives in the low two bits of 0xC7, over at 0. Starting
//! actions: FIRE, then 5 NOOPs.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "entombed",
    md5_hex: "6b683be69f92958abe0e2a9945157ad5",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 2],
    starting_actions: &[(Input::Player(Action::Fire), 1), (Input::Player(Action::Noop), 5)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.int(0xE3));
    s.terminal = m.byte(0xC7) & 0x03 == 0;
}
