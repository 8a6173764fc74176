//! Journey Escape (Data Age, 1983).
//! Score: BCD 0x92 (low), 0x91, 0x90; a jump of exactly 50,000 (the starting cash) is no
//! reward. Over when the clock (0x95 minutes, 0x96 seconds) reads 0:00. No lives.
//! Starting action FIRE. Stella shows 230 lines.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "journey_escape",
    md5_hex: "718ae62c70af4e5fd8e932fee216948a",
    minimal_actions: &actions([0, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1],
    height: 230,
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x92, 0x91, 0x90));
    if s.reward == 50_000 {
        s.reward = 0;
    }
    s.terminal = m.byte(0x95) == 0 && m.byte(0x96) == 0;
}
