//! Donkey Kong (Coleco, 1982).
//! Score: BCD 0x88 (low), 0x87, times 100. Lives in 0xA3; over with none left and 0x8F
//! reading 3 and 0x8B 0x1F.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "donkey_kong",
    md5_hex: "36b20c427975760cb9cf4a47e41369e4",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State::lives(2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x88, 0x87) * 100);
    s.lives = m.int(0xA3);
    s.terminal = s.lives == 0 && m.byte(0x8F) == 0x03 && m.byte(0x8B) == 0x1F;
}
