//! Turmoil (20th Century Fox, 1982).
//! Score: BCD 0x89 (low), 0x8A plus 0xD3, times 10. Lives in 0xB9; over with none and 0xC5
//! reading 1. Starting action FIRE. Modes 0..8 in 0xEA.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "turmoil",
    md5_hex: "7a5463545dfb2dcfdafa6074b2f2c15e",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8],
    initial: State::lives(4),
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    mode_select: ModeSelect::ram(0xEA, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to((m.bcd2(0x89, 0x8A) + m.int(0xD3)) * 10);
    s.lives = m.int(0xB9);
    s.terminal = s.lives == 0 && m.byte(0xC5) == 0x01;
}
