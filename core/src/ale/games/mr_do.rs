//! Mr. Do! (CBS Electronics, 1983; PAL).
//! Score: BCD 0x82 (low), 0x83, times 10. Lives in 0xDB; over when 0xDA reads 0x40.
//! Starting action FIRE. Modes 0..3 in 0x80 (5 frames per press).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "mr_do",
    md5_hex: "aa7bb54d2c189a31bb1fa20099e42859",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 10, 11, 12, 13]),
    modes: &[0, 1, 2, 3],
    initial: State::lives(4),
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    mode_select: ModeSelect::ram(0x80, 5),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x82, 0x83) * 10);
    s.lives = m.int(0xDB);
    s.terminal = m.byte(0xDA) == 0x40;
}
