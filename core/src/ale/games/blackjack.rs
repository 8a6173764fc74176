//! Blackjack (Atari, 1977).
//! Paddles (`paddle_max` 795,000, as ALE sets it). Chips: BCD 0x89 (low), 0x86; bust when
//! 0x86 reads 0x0B and 0x89 0xBB (score 0). Over on a bust or at 1,000 chips.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "blackjack",
    md5_hex: "0a981c03204ac2b278ba392674682560",
    minimal_actions: &actions([0, 1, 2, 5]),
    difficulties: &[0, 1, 2, 3],
    left_controller: ControllerKind::Paddles,
    paddle_max: 795_000,
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let bust = m.byte(0x86) == 0x0B && m.byte(0x89) == 0xBB;
    let score = if bust { 0 } else { m.bcd2(0x89, 0x86) };
    s.score_to(score);
    s.terminal = bust || score >= 1000;
}
