//! Flag Capture (Atari, 1978).
//! Score: BCD 0xEA; over when the BCD timer 0xEB reaches 0. Modes 8..10 in 0xD6.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "flag_capture",
    md5_hex: "30512e0e83903fc05541d2f6a6a62654",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[8, 9, 10],
    mode_select: ModeSelect::ram(0xD6, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd(0xEA));
    s.terminal = m.bcd(0xEB) == 0;
}
