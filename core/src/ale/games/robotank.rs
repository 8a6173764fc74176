//! Robot Tank (Activision, 1983).
//! Score: enemy squadrons (0xB6) times 12 plus tanks (0xB5). Spare lives in 0xA8; over with
//! none and 0xB4 reading 0xFF.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "robotank",
    md5_hex: "4f618c2429138e0280969193ed6c107e",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(4),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.int(0xB6) * 12 + m.int(0xB5));
    let spare = m.byte(0xA8);
    s.terminal = spare == 0 && m.byte(0xB4) == 0xFF;
    s.lives = i32::from(spare & 0x0F) + 1;
}
