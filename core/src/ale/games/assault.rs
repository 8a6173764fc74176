//! Assault (Bomb, 1983).
//! Score: BCD 0x82 (low), 0x81, 0x80. Lives in 0xE5, over at 0.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "assault",
    md5_hex: "de78b3a064d374390ac0710f95edde92",
    minimal_actions: &actions([0, 1, 2, 3, 4, 11, 12]),
    initial: State::lives(4),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x82, 0x81, 0x80));
    s.lives = m.int(0xE5);
    s.terminal = s.lives == 0;
}
