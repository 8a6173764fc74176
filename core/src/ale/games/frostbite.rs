//! Frostbite (Activision, 1983).
//! Score: BCD 0xCA (low), 0xC9, 0xC8. Spare lives in the low nibble of 0xCC; over with
//! none and bit 7 of 0xF1 set. Modes 0, 2 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "frostbite",
    md5_hex: "4ca73eb959299471788f0b685c3ba0b5",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 2],
    initial: State::lives(4),
    mode_select: ModeSelect::ram(0x80, 1),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xCA, 0xC9, 0xC8));
    let spare = i32::from(m.byte(0xCC) & 0x0F);
    s.terminal = spare == 0 && m.byte(0xF1) & 0x80 != 0;
    s.lives = spare + 1;
}
