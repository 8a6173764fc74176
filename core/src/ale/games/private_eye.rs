//! Private Eye (Activision, 1983).
//! Score: BCD 0xCA (low), 0xC9, 0xC8, starting at 1,000. Over when the copyright timer
//! 0xC2 is past 1. No lives. Starting action UP. Modes 0..4 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "private_eye",
    md5_hex: "ef3a4f64b6494ba770862768caf04b86",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3, 4],
    difficulties: &[0, 1, 2, 3],
    initial: State { score: 1000, ..State::ZERO },
    lives_at_end: LivesAtEnd::Kept,
    starting_actions: &[(Input::Player(Action::Up), 1)],
    mode_select: ModeSelect::ram(0x80, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xCA, 0xC9, 0xC8));
    s.terminal = m.byte(0xC2) > 0x01;
}
