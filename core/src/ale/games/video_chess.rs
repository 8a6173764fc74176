//! Video Chess (Atari, 1979).
//! On white's (the player's) turn (0xE1 == 0x82), 0xEE tells a checkmate: 0 black is mated
//! (+1), 1 white is (-1); either ends the game. Modes 0..4 in 0xEA.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "video_chess",
    md5_hex: "f0b7db930ca0e548c41a97160b9f6275",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9]),
    modes: &[0, 1, 2, 3, 4],
    mode_select: ModeSelect::ram(0xEA, 1),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.reward = 0;
    if m.byte(0xE1) == 0x82 {
        match m.byte(0xEE) {
            0x00 => {
                s.reward = 1;
                s.terminal = true;
            }
            0x01 => {
                s.reward = -1;
                s.terminal = true;
            }
            _ => {}
        }
    }
}
