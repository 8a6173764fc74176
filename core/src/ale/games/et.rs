//! E.T. The Extra-Terrestrial (Atari, 1982).
//! Score: BCD 0xE1 (low), 0xE0, 0xDF. Lives: 0xE5 plus one, kept in a signed char (so
//! 0xFF + 1 is 0); over with none and 0x80 reading 8. Modes 0..2: 0xEA shows the mode
//! plus one, SELECT held 25 frames per press.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "et",
    md5_hex: "615a3bf251a38eb6638cdc7ffbde5480",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2],
    difficulties: &[0, 1, 2, 3],
    initial: State::ZERO,
    mode_select: ModeSelect::Ram { addr: 0xEA, frames: 25, scale: 1, offset: 1 },
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xE1, 0xE0, 0xDF));
    s.lives = i32::from(m.byte(0xE5).wrapping_add(1) as i8);
    s.terminal = s.lives == 0 && m.byte(0x80) == 8;
}
