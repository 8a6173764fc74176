//! Frogger (Parker Brothers, 1982).
//! Score: BCD 0xCE (low), 0xCC. Lives in 0xD0, over when it reads 0xFF. Modes 0..2: 0xDD
//! shows 2 * mode + 1.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "frogger",
    md5_hex: "081e2c114c9c20b61acf25fc95c71bf4",
    minimal_actions: &actions([0, 2, 3, 4, 5]),
    modes: &[0, 1, 2],
    difficulties: &[0, 1],
    initial: State::lives(4),
    mode_select: ModeSelect::Ram { addr: 0xDD, frames: 2, scale: 2, offset: 1 },
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0xCE, 0xCC));
    s.lives = m.int(0xD0);
    s.terminal = s.lives == 0xFF;
}
