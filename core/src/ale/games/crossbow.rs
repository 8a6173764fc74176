//! Crossbow (Atari, 1987).
//! Score: BCD 0x8D (low), 0x8C, 0x8B; over when 0xE7 reads 0x82. Modes 0, 2, 4, 6:
//! 0x8D shows the mode plus one.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "crossbow",
    md5_hex: "8cd26dcf249456fe4aeb8db42d49df74",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 2, 4, 6],
    difficulties: &[0, 1],
    mode_select: ModeSelect::Ram { addr: 0x8D, frames: 2, scale: 1, offset: 1 },
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x8D, 0x8C, 0x8B));
    s.terminal = m.byte(0xE7) == 0x82;
}
