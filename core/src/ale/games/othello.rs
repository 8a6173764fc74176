//! Othello (Atari, 1981).
//! Discs: BCD 0xCE (white, the player), 0xD0 (black); reward the change in the
//! difference. Over after more than 50 frames in a row with 0xC0 at 0 (no move possible).
//! Modes 0..2: 0xDE shows the mode plus one.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "othello",
    md5_hex: "113cd09c9771ac278544b7e90efe7df2",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9]),
    modes: &[0, 1, 2],
    difficulties: &[0, 2],
    mode_select: ModeSelect::Ram { addr: 0xDE, frames: 2, scale: 1, offset: 1 },
    step,
    ..GameSpec::BASE
};

const IDLE_FRAMES: usize = 0;

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd(0xCE) - m.bcd(0xD0));
    if m.byte(0xC0) == 0 {
        s.memo[IDLE_FRAMES] += 1;
    } else {
        s.memo[IDLE_FRAMES] = 0;
    }
    s.terminal = s.memo[IDLE_FRAMES] > 50;
}
