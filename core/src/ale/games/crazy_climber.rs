//! Crazy Climber (Atari, 1982).
//! Score: one digit per byte at 0x82 (units) .. 0x85, times 100; a negative reward counts
//! as 0. Lives in 0xAA, over at 0. Modes 0..3 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "crazy_climber",
    md5_hex: "55ef7b65066428367844342ed59f956c",
    minimal_actions: &actions([0, 2, 3, 4, 5, 6, 7, 8, 9]),
    modes: &[0, 1, 2, 3],
    difficulties: &[0, 1],
    initial: State::lives(5),
    mode_select: ModeSelect::ram(0x80, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.int(0x82) + 10 * m.int(0x83) + 100 * m.int(0x84) + 1000 * m.int(0x85);
    s.score_to(score * 100);
    s.reward = s.reward.max(0);
    s.lives = m.int(0xAA);
    s.terminal = s.lives == 0;
}
