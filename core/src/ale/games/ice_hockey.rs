//! Ice Hockey (Activision, 1981).
//! Goals: BCD 0x8A (player), 0x8B; the reward (change in the difference) is at most 1.
//! Over when the clock (0x87 minutes, 0x86 seconds) reads 0:00. No lives. Modes 0, 2 in
//! 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "ice_hockey",
    md5_hex: "a4c08c4994eb9d24fb78be1793e82e26",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 2],
    difficulties: &[0, 1, 2, 3],
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::ram(0x80, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd(0x8A).max(0) - m.bcd(0x8B).max(0));
    s.reward = s.reward.min(1);
    s.terminal = m.byte(0x87) == 0 && m.byte(0x86) == 0;
}
