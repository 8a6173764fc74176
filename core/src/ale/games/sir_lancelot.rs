//! Sir Lancelot (Xonox, 1983; PAL).
//! Score: BCD 0xA0 (low), 0x9F, 0x9E. Lives in 0xA9; over with none and 0xA7 reading
//! 0xA0. Starting actions: RESET, LEFT.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "sir_lancelot",
    md5_hex: "dd0cbe5351551a538414fb9e37fc56e8",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    initial: State::lives(3),
    starting_actions: &[(Input::ResetSwitch, 1), (Input::Player(Action::Left), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xA0, 0x9F, 0x9E));
    s.lives = m.int(0xA9);
    s.terminal = s.lives == 0 && m.byte(0xA7) == 0xA0;
}
