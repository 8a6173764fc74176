//! Word Zapper (US Games, 1982).
//! While the BCD clock 0xCF runs: score 2 minus 0xDC (signed), reward its change; over at
//! 3 or when the BCD time 0xDE is up. Starting actions: 486 NOOPs, FIRE, 2 NOOPs. Modes
//! 0..23 in 0xDB.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "word_zapper",
    md5_hex: "ec3beb6d8b5689e867bafb5d5f507491",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23],
    difficulties: &[0, 1, 2, 3],
    starting_actions: &[
        (Input::Player(Action::Noop), 486),
        (Input::Player(Action::Fire), 1),
        (Input::Player(Action::Noop), 2),
    ],
    mode_select: ModeSelect::ram(0xDB, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    if m.bcd(0xCF) > 0 {
        let score = 2 - i32::from(m.byte(0xDC) as i8);
        s.score_to(score);
        s.terminal = score == 3 || m.bcd(0xDE) == 0;
    }
}
