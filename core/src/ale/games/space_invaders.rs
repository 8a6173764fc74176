//! Space Invaders (Atari, 1978). Joystick; three lives; 16 modes chosen with SELECT.
//!
//! RAM (ALE `SpaceInvaders.cpp`; CPU addresses): score in two decimal bytes 0xE8 (low)
//! and 0xE6 (high); lives in 0xC9; the current mode in 0xDC. The game is over when bit 7
//! of 0x98 is set or no lives are left. The four-digit score wraps at 10000; a decrease is
//! read as such a wrap, so rewards are never negative.

use super::{
    DEFAULT_HEIGHT, DEFAULT_Y_START, GameRules, GameSpec, ModeSelect, Outcome, Ram, decimal_2,
    md5_from_hex, read_ram,
};
use crate::ale::action::Action;
use crate::emu::controllers::ControllerKind;

const MD5: &str = "72ffbef6504b75e69ee1045af9075f66";

/// Static facts.
pub const SPEC: GameSpec = GameSpec {
    name: "space_invaders",
    md5_hex: MD5,
    md5: md5_from_hex(MD5),
    minimal_actions: &[
        Action::Noop,
        Action::Fire,
        Action::Right,
        Action::Left,
        Action::RightFire,
        Action::LeftFire,
    ],
    starting_actions: &[],
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
    difficulties: &[0, 1],
    mode_select: Some(ModeSelect {
        ram_addr: 0xDC,
        frames_per_press: 2,
    }),
    left_controller: ControllerKind::Joystick,
    right_controller: ControllerKind::Joystick,
    swap_paddles: false,
    y_start: DEFAULT_Y_START,
    height: DEFAULT_HEIGHT,
};

const INITIAL_LIVES: i32 = 3;
/// The score counter wraps here.
const SCORE_WRAP: i32 = 10_000;

/// Score, lives and terminal flag of a Space Invaders episode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpaceInvaders {
    score: i32,
    reward: i32,
    terminal: bool,
    lives: i32,
}

impl SpaceInvaders {
    pub const fn new() -> Self {
        SpaceInvaders {
            score: 0,
            reward: 0,
            terminal: false,
            lives: INITIAL_LIVES,
        }
    }
}

impl Default for SpaceInvaders {
    fn default() -> Self {
        Self::new()
    }
}

impl GameRules for SpaceInvaders {
    fn reset(&mut self) {
        *self = SpaceInvaders::new();
    }

    fn step(&mut self, ram: &Ram) {
        let score = decimal_2(ram, 0xE8, 0xE6);
        let delta = score - self.score;
        self.reward = if delta < 0 {
            SCORE_WRAP - self.score + score
        } else {
            delta
        };
        self.score = score;
        self.lives = i32::from(read_ram(ram, 0xC9));
        self.terminal = read_ram(ram, 0x98) & 0x80 != 0 || self.lives == 0;
    }

    fn outcome(&self) -> Outcome {
        Outcome {
            reward: self.reward,
            terminal: self.terminal,
            lives: self.lives,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_end() {
        let mut g = SpaceInvaders::new();
        let mut ram = [0u8; 128];
        ram[0x49] = 3; // 0xC9
        ram[0x68] = 0x90; // 0xE8
        ram[0x66] = 0x99; // 0xE6: 9990
        g.step(&ram);
        assert_eq!((g.reward(), g.lives()), (9990, 3));
        ram[0x68] = 0x15;
        ram[0x66] = 0x00; // wrapped to 15
        g.step(&ram);
        assert_eq!(g.reward(), 25);
        ram[0x18] = 0x80; // 0x98 bit 7
        g.step(&ram);
        assert!(g.is_terminal());
        ram[0x18] = 0;
        ram[0x49] = 0;
        g.step(&ram);
        assert!(g.is_terminal());
        assert_eq!(g.lives(), 0);
    }
}
