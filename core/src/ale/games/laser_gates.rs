//! Laser Gates (Imagic, 1983; PAL).
//! Score: BCD 0x82 (low), 0x81, 0x80; over when 0x83 reads 0. No lives. Starting action:
//! RESET.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "laser_gates",
    md5_hex: "8e4cd60d93fcde8065c1a2b972a26377",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    starting_actions: &[(Input::ResetSwitch, 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x82, 0x81, 0x80));
    s.terminal = m.byte(0x83) == 0;
}
