//! Phoenix (Atari, 1982).
//! Score: BCD 0xC8 (low), 0xC9, then the high nibble of 0xC7 below them, all times 10.
//! Over when 0xCC reads 0x80; lives in bits 0-2 of 0xCB.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "phoenix",
    md5_hex: "7e52a95074a66640fcfde124fffd491a",
    minimal_actions: &actions([0, 1, 3, 4, 5, 11, 12, 13]),
    initial: State::lives(5),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd2(0xC8, 0xC9) * 10 + i32::from(m.byte(0xC7) >> 4);
    s.score_to(score * 10);
    s.terminal = m.byte(0xCC) == 0x80;
    s.lives = i32::from(m.byte(0xCB) & 0x07);
}
