//! Battle Zone (Atari, 1983).
//! Score in thousands: the high nibble of 0x9D, then both nibbles of 0x9E, a nibble of
//! 10 being a blank. Lives in the low nibble of 0xBA, over at 0. Modes 1..3 in 0xA1.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "battle_zone",
    md5_hex: "41f252a66c6301f1e8ab3612c19bc5d4",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[1, 2, 3],
    hmove_blanks: false,
    initial: State::lives(5),
    mode_select: ModeSelect::ram(0xA1, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let digit = |d: u8| if d == 10 { 0 } else { i32::from(d) };
    let (first, second) = (m.byte(0x9D), m.byte(0x9E));
    let score = digit(first >> 4) + 10 * digit(second & 0x0F) + 100 * digit(second >> 4);
    s.score_to(score * 1000);
    s.lives = i32::from(m.byte(0xBA) & 0x0F);
    s.terminal = s.lives == 0;
}
