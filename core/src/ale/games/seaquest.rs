//! Seaquest (Activision, 1983). Joystick; four lives; every action is in the minimal set.
//!
//! RAM (ALE `Seaquest.cpp`; CPU addresses): score in three decimal bytes 0xBA (low),
//! 0xB9, 0xB8 (high); spare submarines in 0xBB (lives = value + 1); the game is over as
//! soon as 0xA3 is non-zero.

use super::{
    DEFAULT_HEIGHT, DEFAULT_Y_START, GameRules, GameSpec, Outcome, Ram, decimal_3, md5_from_hex,
    read_ram,
};
use crate::ale::action::Action;
use crate::emu::controllers::ControllerKind;

const MD5: &str = "240bfbac5163af4df5ae713985386f92";

/// Static facts.
pub const SPEC: GameSpec = GameSpec {
    name: "seaquest",
    md5_hex: MD5,
    md5: md5_from_hex(MD5),
    minimal_actions: &Action::ALL,
    starting_actions: &[],
    modes: &[0],
    difficulties: &[0, 1],
    mode_select: None,
    left_controller: ControllerKind::Joystick,
    right_controller: ControllerKind::Joystick,
    swap_paddles: false,
    y_start: DEFAULT_Y_START,
    height: DEFAULT_HEIGHT,
};

const INITIAL_LIVES: i32 = 4;

/// Score, lives and terminal flag of a Seaquest episode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Seaquest {
    score: i32,
    reward: i32,
    terminal: bool,
    lives: i32,
}

impl Seaquest {
    pub const fn new() -> Self {
        Seaquest {
            score: 0,
            reward: 0,
            terminal: false,
            lives: INITIAL_LIVES,
        }
    }
}

impl Default for Seaquest {
    fn default() -> Self {
        Self::new()
    }
}

impl GameRules for Seaquest {
    fn reset(&mut self) {
        *self = Seaquest::new();
    }

    fn step(&mut self, ram: &Ram) {
        let score = decimal_3(ram, 0xBA, 0xB9, 0xB8);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = read_ram(ram, 0xA3) != 0;
        self.lives = i32::from(read_ram(ram, 0xBB)) + 1;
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
    fn score_and_lives() {
        let mut g = Seaquest::new();
        let mut ram = [0u8; 128];
        ram[0x3A] = 0x20; // 0xBA
        ram[0x39] = 0x01; // 0xB9
        ram[0x3B] = 3; // 0xBB
        g.step(&ram);
        assert_eq!((g.reward(), g.lives()), (120, 4));
        ram[0x23] = 1; // 0xA3
        g.step(&ram);
        assert!(g.is_terminal());
        assert_eq!(g.lives(), 0);
    }
}
