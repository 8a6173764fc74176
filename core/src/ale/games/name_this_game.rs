//! Name This Game (US Games, 1983).
//! Score: BCD 0xC6 (low), 0xC5, 0xC4. Lives in bits 0-2 of 0xC7, over at 0. Modes 0x08,
//! 0x18, 0x28 in 0xDE.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "name_this_game",
    md5_hex: "36306070f0c90a72461551a7a4f3a209",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    modes: &[8, 24, 40],
    difficulties: &[0, 1],
    initial: State::lives(3),
    mode_select: ModeSelect::ram(0xDE, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xC6, 0xC5, 0xC4));
    s.lives = i32::from(m.byte(0xC7) & 0x07);
    s.terminal = s.lives == 0;
}
