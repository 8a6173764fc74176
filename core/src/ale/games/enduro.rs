//! Enduro (Activision, 1983).
//! The day in 0xAD (0 before the race), cars still to pass on it in BCD 0xAB (low),
//! 0xAC: 200 on day 1, 300 after. The score is the cars passed over all days. Over when
//! 0xAF reads 0xFF. No lives. Starting action FIRE.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "enduro",
    md5_hex: "94b92a882f6dbaa6993a46e2dcc58402",
    minimal_actions: &actions([0, 1, 3, 4, 5, 8, 9, 11, 12]),
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let day = m.int(0xAD);
    let mut score = 0;
    if day != 0 {
        let to_pass = m.bcd2(0xAB, 0xAC);
        let passed = if day == 1 { 200 - to_pass } else { 300 - to_pass };
        if day >= 2 {
            score = 200 + (day - 2) * 300;
        }
        score += passed;
    }
    s.score_to(score);
    s.terminal = m.byte(0xAF) == 0xFF;
}
