//! Superman (Atari, 1979).
//! The game ends when Clark Kent (bit 6 of 0x9F) is back in the room at 0xF2AC (0x80 low,
//! 0x81 high); the reward is then 99:59 minus the clock (BCD minutes 0xE3, seconds 0xE2),
//! in seconds.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "superman",
    md5_hex: "a9531c763077464307086ec9a1fd057d",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1, 2, 3],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let time = m.bcd(0xE3) * 60 + m.bcd(0xE2);
    let room = m.int(0x80) + (m.int(0x81) << 8);
    s.terminal = m.byte(0x9F) & 0x40 != 0 && room == 0xF2AC;
    s.reward = if s.terminal { 99 * 60 + 59 - time } else { 0 };
}
