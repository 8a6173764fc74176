//! Pitfall! (Activision, 1982).
//! Score: BCD 0xD7 (low), 0xD6, 0xD5, starting at 2,000. Lives in the high nibble of 0x80
//! (0xA: 3, 0x8: 2, else 1); over with none while the logo timer 0x9E runs. Starting
//! action UP.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "pitfall",
    md5_hex: "3e90cf23106f2e08b2781e41299de556",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    initial: State { score: 2000, ..State::lives(3) },
    starting_actions: &[(Input::Player(Action::Up), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xD7, 0xD6, 0xD5));
    let lives = m.byte(0x80) >> 4;
    s.terminal = lives == 0 && m.byte(0x9E) != 0;
    s.lives = match lives {
        0x0A => 3,
        0x08 => 2,
        _ => 1,
    };
}
