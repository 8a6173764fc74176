//! Centipede (Atari, 1982).
//! Score: BCD 0xF6 (low), 0xF5, 0xF4; a negative reward (the score reset) counts as 0.
//! Lives: bits 4-6 of 0xED plus one; over when bit 6 of 0xA6 is set. Modes 0x16, 0x56
//! in 0xA7.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "centipede",
    md5_hex: "91c2098e88a6b13f977af8c003e0bca5",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[22, 86],
    initial: State::lives(3),
    mode_select: ModeSelect::ram(0xA7, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(118, 117, 116));
    s.reward = s.reward.max(0);
    s.lives = i32::from((m.byte(0xED) >> 4) & 0x07) + 1;
    s.terminal = m.byte(0xA6) & 0x40 != 0;
}
