//! Elevator Action (Atari, 1983 prototype).
//! Score: BCD 0x89 (low), 0x88, 0x87. Lives in 0x83; over at 0 unless the start screen
//! (0x81 == 0) shows. Starting actions: FIRE for 16 frames.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "elevator_action",
    md5_hex: "71f8bacfbdca019113f3f0801849057e",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(4),
    starting_actions: &[(Input::Player(Action::Fire), 16)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x89, 0x88, 0x87));
    s.lives = m.int(0x83);
    s.terminal = s.lives == 0 && m.byte(0x81) != 0;
}
