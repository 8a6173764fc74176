//! Pitfall II: Lost Caverns (Activision, 1984; DPC).
//! Score: BCD 0xC9 (low), 0xC8, 0xC7, starting at 4,000; over at the maximum, 199,000.
//! One life. Starting action UP.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "pitfall2",
    md5_hex: "6d842c96d5a01967be9680080dd5be54",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State { score: 4000, ..State::lives(1) },
    starting_actions: &[(Input::Player(Action::Up), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xC9, 0xC8, 0xC7));
    s.lives = 1;
    s.terminal = s.score == 199_000;
}
