//! Asteroids (Atari, 1981).
//! Score: BCD 0xBE (low), 0xBD, times 10; it wraps at 100,000, which the reward undoes.
//! Lives in the high nibble of 0xBC, over at 0. Modes 0..31 and 0x80 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "asteroids",
    md5_hex: "ccbd36746ed4525821a8083b0d6d2c2c",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 10, 11, 12, 13, 14, 15]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 128],
    difficulties: &[0, 3],
    hmove_blanks: false,
    initial: State::lives(4),
    mode_select: ModeSelect::ram(0x80, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd2(0xBE, 0xBD) * 10;
    s.score_to(score);
    if s.reward < 0 {
        s.reward += 100_000;
    }
    s.lives = i32::from(m.byte(0xBC) >> 4);
    s.terminal = s.lives == 0;
}
