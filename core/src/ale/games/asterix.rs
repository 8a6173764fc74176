//! Asterix (Atari, 1983).
//! Score: BCD 0xE0 (low), 0xDF, 0xDE. Lives in the low nibble of 0xD3; over when the
//! death counter 0xC7 reaches 1 on the last life.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "asterix",
    md5_hex: "89a68746eff7f266bbf08de2483abe55",
    minimal_actions: &actions([0, 2, 3, 4, 5, 6, 7, 8, 9]),
    initial: State::lives(3),
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xE0, 0xDF, 0xDE));
    s.lives = i32::from(m.byte(0xD3) & 0x0F);
    s.terminal = m.byte(0xC7) == 0x01 && s.lives == 1;
}
