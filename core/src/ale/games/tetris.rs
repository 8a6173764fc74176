//! Tetris 2600 (Colin Hughes, 2006).
//! Score: BCD 0x71 (low), 0x72; only increases are rewards. Over once bit 7 of 0x73 is
//! set after the first frame; the score then restarts at 0. No lives.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "tetris",
    md5_hex: "b0e1ee07fbc73493eac5651a52f90f00",
    minimal_actions: &actions([0, 1, 3, 4, 5]),
    initial: State::ZERO,
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd2(0x71, 0x72);
    s.reward = if score > s.score { score - s.score } else { 0 };
    s.score = score;
    s.started = true;
    s.terminal = m.byte(0x73) & 0x80 != 0;
    if s.terminal {
        s.score = 0;
        s.started = false;
    }
}
