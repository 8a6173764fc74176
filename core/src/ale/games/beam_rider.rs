//! Beam Rider (Activision, 1984).
//! Score: BCD 0x89 (low), 0x8A, 0x8B. Spare lives in 0x85: a drop of one counts only on
//! a frame where 0x8C reads 1, any other change at once. Over when 0x85 reads 0xFF.
//! Starting action RIGHT.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "beam_rider",
    md5_hex: "79ab4123a83dc11d468fb2108ea09e2e",
    minimal_actions: &actions([0, 1, 2, 3, 4, 6, 7, 11, 12]),
    difficulties: &[0, 1],
    initial: State::lives(3),
    starting_actions: &[(Input::Player(Action::Right), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(9, 10, 11));
    let lives = m.int(0x85) + 1;
    if lives != s.lives - 1 || m.byte(0x8C) == 0x01 {
        s.lives = lives;
    }
    s.terminal = m.byte(5) == 255;
}
