//! Kool-Aid Man (Mattel, 1983).
//! Score: BCD 0x81 (low), 0x80, times 100; over when 0xD1 reads 0x80. No lives.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "koolaid",
    md5_hex: "534e23210dd1993c828d944c6ac4d9fb",
    minimal_actions: &actions([0, 2, 3, 4, 5, 6, 7, 8, 9]),
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x81, 0x80) * 100);
    s.terminal = m.byte(0xD1) == 0x80;
}
