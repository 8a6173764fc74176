//! Time Pilot (Coleco, 1983).
//! Score: BCD 0x8D (low), 0x8F, times 100. Over while 0xA0 is non-zero. Lives: bits 0-2
//! of 0x8B plus one, read only while 0x80's low nibble is 2 (playing).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "time_pilot",
    md5_hex: "fc2104dd2dadf9a6176c1c1c8f87ced9",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 10, 11, 12, 13]),
    difficulties: &[0, 1, 2],
    initial: State::lives(5),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x8D, 0x8F) * 100);
    s.terminal = m.byte(0xA0) != 0;
    if m.byte(0x80) & 0x0F == 2 {
        s.lives = i32::from(m.byte(0x8B) & 0x07) + 1;
    }
}
