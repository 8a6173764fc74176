//! King Kong (Tigervision, 1982; PAL).
//! Score: BCD 0x83 (low), 0x82. Lives in 0xEE, over at 0. Modes 0..3: 0xEC shows twice
//! the mode.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "king_kong",
    md5_hex: "0dd4c69b5f9a7ae96a7a08329496779a",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5]),
    modes: &[0, 1, 2, 3],
    initial: State::lives(3),
    mode_select: ModeSelect::Ram { addr: 0xEC, frames: 2, scale: 2, offset: 0 },
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0x83, 0x82));
    s.lives = m.int(0xEE);
    s.terminal = s.lives == 0;
}
