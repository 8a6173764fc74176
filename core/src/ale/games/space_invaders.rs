//! Space Invaders (Atari, 1980).
//! Score: BCD 0xE8 (low), 0xE6; it wraps at 10,000, which the reward undoes. Lives in
//! 0xC9; over at 0 or when bit 7 of 0x98 is set. Modes 0..15 in 0xDC.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "space_invaders",
    md5_hex: "72ffbef6504b75e69ee1045af9075f66",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
    difficulties: &[0, 1],
    initial: State::lives(3),
    mode_select: ModeSelect::ram(0xDC, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd2(0xE8, 0xE6);
    s.reward = score - s.score;
    if s.reward < 0 {
        s.reward = (10_000 - s.score) + score;
    }
    s.score = score;
    s.lives = m.int(0xC9);
    s.terminal = m.byte(0x98) & 0x80 != 0 || s.lives == 0;
}
