//! Tutankham (Parker Brothers, 1983).
//! Score: BCD 0x9C (low), 0x9A. Lives in bits 0-1 of 0x9E; over with none unless 0x81
//! reads 0x84. Modes 0, 4, 8, 12 in 0xAB.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "tutankham",
    md5_hex: "085322bae40d904f53bdcc56df0593fc",
    minimal_actions: &actions([0, 2, 3, 4, 5, 10, 11, 12]),
    modes: &[0, 4, 8, 12],
    initial: State::lives(3),
    mode_select: ModeSelect::ram(0xAB, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x9C, 0x9A));
    let b = m.byte(0x9E);
    s.terminal = b == 0 && m.byte(0x81) != 0x84;
    s.lives = i32::from(b & 0x03);
}
