//! Fishing Derby (Activision, 1980).
//! Points: BCD 0xBD (player), 0xBE; reward the change in the difference; over when
//! either byte reads 0x99. No lives.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "fishing_derby",
    md5_hex: "b8865f05676e64f3bec72b9defdacfa7",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1, 2, 3],
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd(0xBD).max(0) - m.bcd(0xBE).max(0));
    s.terminal = m.byte(0xBD) == 0x99 || m.byte(0xBE) == 0x99;
}
