//! Kaboom! (Activision, 1981).
//! Paddles. Score: BCD 0xA5 (low), 0xA4, 0xA3; over when the buckets (0xA1) are gone or
//! the score reads 999,999. Starting action FIRE.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "kaboom",
    md5_hex: "5428cdfada281c569c74c7308c7f2c26",
    minimal_actions: &actions([0, 1, 3, 4]),
    left_controller: ControllerKind::Paddles,
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xA5, 0xA4, 0xA3));
    s.terminal = m.byte(0xA1) == 0 || s.score == 999_999;
}
