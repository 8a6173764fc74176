//! Solaris (Atari, 1986).
//! Score: BCD 0xDC (low), 0xDD, 0xDE, times 10. 0xD9: lives in the low nibble, the game
//! over at 0.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "solaris",
    md5_hex: "e72eb8d4410152bdcb69e7fba327b420",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(3),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xDC, 0xDD, 0xDE) * 10);
    let b = m.byte(0xD9);
    s.terminal = b == 0;
    s.lives = i32::from(b & 0x0F);
}
