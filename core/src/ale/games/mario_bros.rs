//! Mario Bros. (Atari, 1983).
//! Score: BCD 0x8A (low), 0x89, times 100. Lives in 0x87, over at 0. Starting actions: 10
//! NOOPs, 7 FIREs. Modes 0, 2, 4, 6 in 0x80 (5 frames per press).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "mario_bros",
    md5_hex: "e908611d99890733be31733a979c62d8",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 2, 4, 6],
    initial: State::ZERO,
    starting_actions: &[(Input::Player(Action::Noop), 10), (Input::Player(Action::Fire), 7)],
    mode_select: ModeSelect::ram(0x80, 5),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x8A, 0x89) * 100);
    s.lives = m.int(0x87);
    s.terminal = s.lives == 0;
}
