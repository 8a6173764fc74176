//! Keystone Kapers (Activision, 1983; PAL).
//! Score: BCD 0x9C (low), 0x9B. Lives in 0x96; over with none and 0x88 reading 0.
//! Starting action: RESET.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "keystone_kapers",
    md5_hex: "6c1f3f2e359dbf55df462ccbcdd2f6bf",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]),
    initial: State::lives(3),
    starting_actions: &[(Input::ResetSwitch, 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x9C, 0x9B));
    s.lives = m.int(0x96);
    s.terminal = s.lives == 0 && m.byte(0x88) == 0;
}
