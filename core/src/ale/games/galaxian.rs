//! Galaxian (Atari, 1983).
//! Score: BCD 0xAE (low), 0xAD, 0xAC; it wraps at 1,000,000, which the reward undoes.
//! Over when bit 7 of 0xBF is set; lives 0xB9 plus one. Modes 1..9 in 0xB3.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "galaxian",
    md5_hex: "211774f4c5739042618be8ff67351177",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    modes: &[1, 2, 3, 4, 5, 6, 7, 8, 9],
    difficulties: &[0, 1],
    initial: State::lives(3),
    mode_select: ModeSelect::ram(0xB3, 1),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd3(0xAE, 0xAD, 0xAC);
    s.reward = score - s.score;
    if s.reward < 0 {
        s.reward = (1_000_000 - s.score) + score;
    }
    s.score = score;
    s.terminal = m.byte(0xBF) & 0x80 != 0;
    s.lives = if s.terminal { 0 } else { m.int(0xB9) + 1 };
}
