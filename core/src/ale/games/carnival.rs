//! Carnival (Coleco, 1982).
//! Score: BCD 0xAE (low), 0xAD, times 10; over when the ammunition (0x83) runs out. No
//! lives. Stella shows 214 lines from line 26.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "carnival",
    md5_hex: "028024fb8e5e5f18ea586652f9799c96",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    y_start: 26,
    height: 214,
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0xAE, 0xAD) * 10);
    s.terminal = m.byte(0x83) < 1;
}
