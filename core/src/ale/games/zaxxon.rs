//! Zaxxon (Coleco, 1983).
//! Score: BCD 0xE9 (low), 0xE8, times 100. Lives in bits 0-2 of 0xEA, over at 0. Modes 0,
//! 8, 16, 24 in 0x82 (10 frames per press).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "zaxxon",
    md5_hex: "eea0da9b987d661264cce69a7c13c3bd",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 8, 16, 24],
    initial: State::lives(5),
    mode_select: ModeSelect::ram(0x82, 10),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0xE9, 0xE8) * 100);
    s.lives = i32::from(m.byte(0xEA) & 0x07);
    s.terminal = s.lives == 0;
}
