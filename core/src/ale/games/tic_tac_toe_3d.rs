//! 3-D Tic-Tac-Toe (Atari, 1980).
//! When the game's program sits at $F310 (0xFE low, 0xFF high) the game is decided: +1 if
//! 0xE1 reads 8 (the player), else -1. Also over when the 64 cells 0x9A..0xD9 are all
//! taken. Modes 0..8 in 0x88.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "tic_tac_toe_3d",
    md5_hex: "0db4f4150fecf77e4ce72ca4d04c052f",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8],
    difficulties: &[0, 2],
    mode_select: ModeSelect::ram(0x88, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.reward = 0;
    if m.byte(0xFF) == 0xF3 && m.byte(0xFE) == 0x10 {
        s.reward = if m.byte(0xE1) == 0x08 { 1 } else { -1 };
        s.terminal = true;
    }
    if (0x9A..=0xD9).all(|a| m.byte(a) != 0) {
        s.terminal = true;
    }
}
