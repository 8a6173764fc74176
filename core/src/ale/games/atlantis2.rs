//! Atlantis II (Imagic, 1982).
//! Lives in 0xF1, over when it reads 0xFF (no reward on that frame); otherwise the score
//! is BCD 0xA1 (low), 0xA2, 0xA3.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "atlantis2",
    md5_hex: "826481f6fc53ea47c9f272f7050eedf7",
    minimal_actions: &actions([0, 1, 11, 12]),
    initial: State::lives(6),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.lives = m.int(0xF1);
    s.terminal = s.lives == 0xFF;
    if s.terminal {
        s.reward = 0;
    } else {
        s.score_to(m.bcd3(0xA1, 0xA2, 0xA3));
    }
}
