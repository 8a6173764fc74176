//! Bank Heist (20th Century Fox, 1983).
//! Score: BCD 0xDA (low), 0xD9, 0xD8. Lives in 0xD5; over when the death timer 0xCE
//! reaches 1 with no life left. Modes 0, 4, ..., 28 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "bank_heist",
    md5_hex: "00ce0bdd43aed84a983bef38fe7f5ee3",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 4, 8, 12, 16, 20, 24, 28],
    difficulties: &[0, 1, 2, 3],
    initial: State::lives(5),
    mode_select: ModeSelect::ram(0x80, 1),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xDA, 0xD9, 0xD8));
    s.lives = m.int(0xD5);
    s.terminal = m.byte(0xCE) == 0x01 && s.lives == 0;
}
