//! Defender (Atari, 1982).
//! Score: six digits in the low nibbles of 0x9C (units) .. 0xA1, 0xA a blank. Lives in
//! 0xC2, over at 0. Modes 1..9, 16 in 0x9B.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "defender",
    md5_hex: "0f643c34e40e3f1daafd9c524d3ffe64",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[1, 2, 3, 4, 5, 6, 7, 8, 9, 16],
    difficulties: &[0, 1],
    initial: State::lives(3),
    mode_select: ModeSelect::ram(0x9B, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.blank_digits(0x9C, 6, 1));
    s.lives = m.int(0xC2);
    s.terminal = s.lives == 0;
}
