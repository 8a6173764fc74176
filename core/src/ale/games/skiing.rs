//! Skiing (Activision, 1980).
//! Time: minutes in 0xE8, BCD centiseconds in 0xEA (low), 0xE9; the reward is minus the
//! time elapsed. Over when 0x91 reads 0xFF. No lives. ALE refuses the fire actions.
//! Starting actions: DOWN for 16 frames.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "skiing",
    md5_hex: "b76fbadc8ffb1f83e2ca08b6fb4d6c9f",
    minimal_actions: &actions([0, 3, 4]),
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    illegal_actions: &actions([1, 10, 11, 12, 13, 14, 15, 16, 17]),
    starting_actions: &[(Input::Player(Action::Down), 16)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let time = m.int(0xE8) * 6000 + m.bcd2(0xEA, 0xE9);
    s.reward = s.score - time;
    s.score = time;
    s.terminal = m.byte(0x91) == 0xFF;
}
