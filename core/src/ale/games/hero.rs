//! H.E.R.O. (Activision, 1984).
//! Score: BCD 0xB9 (low), 0xB8, 0xB7. Lives in 0xB3, over at 0. Modes 0..4 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "hero",
    md5_hex: "fca4a5be1251927027f2c24774a02160",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3, 4],
    initial: State::lives(4),
    mode_select: ModeSelect::ram(0x80, 1),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xB9, 0xB8, 0xB7));
    s.lives = m.int(0xB3);
    s.terminal = s.lives == 0;
}
