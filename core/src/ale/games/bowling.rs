//! Bowling (Atari, 1979).
//! Score: BCD 0xA1 (low), 0xA6. Over after the tenth frame (0xA4 > 0x10). No lives.
//! Modes 0, 2, 4 in 0x82.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "bowling",
    md5_hex: "c9b7afad3bfd922e006a6bfc1d4f3fe7",
    minimal_actions: &actions([0, 1, 2, 5, 10, 13]),
    modes: &[0, 2, 4],
    difficulties: &[0, 1],
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::ram(2, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0xA1, 0xA6));
    s.terminal = m.byte(0xA4) > 0x10;
}
