//! Boxing (Activision, 1980).
//! Points: BCD 0x92 (player), 0x93 (computer), 0xC0 meaning a knock-out (100). Reward:
//! change in the difference. Over on a knock-out or when the clock (minutes in the high
//! nibble of 0x90, BCD seconds in 0x91) reads 0:00. No lives.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "boxing",
    md5_hex: "c3ef5c4653212088eda54dc91d787870",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1, 2, 3],
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let points = |a: u8| if m.byte(a) == 0xC0 { 100 } else { m.bcd(a) };
    let (me, them) = (points(0x92), points(0x93));
    s.score_to(me - them);
    s.terminal = if me == 100 || them == 100 {
        true
    } else {
        m.byte(0x90) >> 4 == 0 && m.bcd(0x91) == 0
    };
}
