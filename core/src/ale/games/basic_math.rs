//! Basic Math (Atari, 1977).
//! Score: BCD 0x84; over once the BCD byte 0x86 is non-zero. Modes 5..8 in 0xC5.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "basic_math",
    md5_hex: "819aeeb9a2e11deb54e6de334f843894",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5]),
    modes: &[5, 6, 7, 8],
    difficulties: &[0, 2, 3],
    mode_select: ModeSelect::ram(0xC5, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd(0x84));
    s.terminal = m.bcd(0x86) != 0;
}
