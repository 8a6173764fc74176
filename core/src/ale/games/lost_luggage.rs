//! Lost Luggage (Apollo, 1981).
//! Score: BCD 0x96 (low), 0x95, 0x94. Lives in 0xCA; over with none, 0xC8 reading 0x0A and
//! 0xA5, 0xA9 both 0. ALE refuses the fire actions (played as NOOP). Starting action
//! FIRE. Modes 0, 1: 0x94 shows 3 * mode + 1.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "lost_luggage",
    md5_hex: "2d76c5d1aad506442b9e9fb67765e051",
    minimal_actions: &actions([0, 2, 3, 4, 5, 6, 7, 8, 9]),
    modes: &[0, 1],
    difficulties: &[0, 1],
    initial: State::lives(3),
    illegal_actions: &actions([1, 10, 11, 12, 13, 14, 15, 16, 17]),
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    mode_select: ModeSelect::Ram { addr: 0x94, frames: 2, scale: 3, offset: 1 },
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x96, 0x95, 0x94));
    s.lives = m.int(0xCA);
    s.terminal = s.lives == 0
        && m.byte(0xC8) == 0x0A
        && m.byte(0xA5) == 0x00
        && m.byte(0xA9) == 0x00;
}
