//! Freeway (Activision, 1981).
//! Score: BCD 0xE7 (crossings); the reward is clamped to 0..1. Over when 0x96 reads 1.
//! No lives. Modes 0..7 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "freeway",
    md5_hex: "8e0ab801b1705a740b476b7f588c6d16",
    minimal_actions: &actions([0, 2, 5]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7],
    difficulties: &[0, 1],
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::ram(0x80, 1),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd(103));
    s.reward = s.reward.clamp(0, 1);
    s.terminal = m.byte(22) == 1;
}
