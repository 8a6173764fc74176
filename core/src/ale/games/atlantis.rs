//! Atlantis (Imagic, 1982).
//! Score: BCD 0xA2 (low), 0xA3, 0xA1, times 100. Lives in 0xF1; over when it reads
//! 0xFF, and that frame's score change is dropped. Modes 0..3 in 0x8D.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "atlantis",
    md5_hex: "9ad36e699ef6f45d9eb6c4cf90475c9f",
    minimal_actions: &actions([0, 1, 11, 12]),
    modes: &[0, 1, 2, 3],
    initial: State::lives(6),
    mode_select: ModeSelect::ram(0x8D, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let before = s.score;
    s.score_to(m.bcd3(0xA2, 0xA3, 0xA1) * 100);
    s.lives = m.int(0xF1);
    s.terminal = s.lives == 0xFF;
    if s.terminal {
        s.reward = 0;
        s.score = before;
    }
}
