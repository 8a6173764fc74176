//! Beam Rider (Activision, 1983). Joystick; three lives; RIGHT is pressed once after
//! every reset to start the game.
//!
//! RAM (ALE `BeamRider.cpp`; CPU addresses): score in three decimal bytes 0x89 (low),
//! 0x8A, 0x8B (high); byte 0x85 is the lives counter minus one, and the game is over when
//! it wraps to 0xFF; 0x8C reads 1 once a death animation is over.

use super::{
    DEFAULT_HEIGHT, DEFAULT_Y_START, GameRules, GameSpec, Outcome, Ram, decimal_3, md5_from_hex,
    read_ram,
};
use crate::ale::action::Action;
use crate::emu::controllers::ControllerKind;

const MD5: &str = "79ab4123a83dc11d468fb2108ea09e2e";

/// Static facts.
pub const SPEC: GameSpec = GameSpec {
    name: "beam_rider",
    md5_hex: MD5,
    md5: md5_from_hex(MD5),
    minimal_actions: &[
        Action::Noop,
        Action::Fire,
        Action::Up,
        Action::Right,
        Action::Left,
        Action::UpRight,
        Action::UpLeft,
        Action::RightFire,
        Action::LeftFire,
    ],
    starting_actions: &[Action::Right],
    modes: &[0],
    difficulties: &[0, 1],
    mode_select: None,
    left_controller: ControllerKind::Joystick,
    right_controller: ControllerKind::Joystick,
    swap_paddles: false,
    y_start: DEFAULT_Y_START,
    height: DEFAULT_HEIGHT,
};

const INITIAL_LIVES: i32 = 3;

/// Score, lives and terminal flag of a Beam Rider episode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BeamRider {
    score: i32,
    reward: i32,
    terminal: bool,
    lives: i32,
}

impl BeamRider {
    pub const fn new() -> Self {
        BeamRider {
            score: 0,
            reward: 0,
            terminal: false,
            lives: INITIAL_LIVES,
        }
    }
}

impl Default for BeamRider {
    fn default() -> Self {
        Self::new()
    }
}

impl GameRules for BeamRider {
    fn reset(&mut self) {
        *self = BeamRider::new();
    }

    fn step(&mut self, ram: &Ram) {
        let score = decimal_3(ram, 0x89, 0x8A, 0x8B);
        self.reward = score - self.score;
        self.score = score;

        // The counter blinks while the ship explodes: a loss of one life only counts
        // once the animation has finished; any other change is taken at once.
        let shown = i32::from(read_ram(ram, 0x85)) + 1;
        if shown != self.lives - 1 || read_ram(ram, 0x8C) == 0x01 {
            self.lives = shown;
        }

        self.terminal = read_ram(ram, 0x85) == 0xFF;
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
    fn score_lives_and_end() {
        let mut g = BeamRider::new();
        let mut ram = [0u8; 128];
        ram[0x09] = 0x44; // 0x89
        ram[0x0A] = 0x01; // 0x8A
        ram[0x05] = 2; // 0x85: three lives
        g.step(&ram);
        assert_eq!((g.reward(), g.lives()), (144, 3));
        // The counter drops by one while the explosion runs: not yet counted.
        ram[0x05] = 1;
        g.step(&ram);
        assert_eq!((g.reward(), g.lives()), (0, 3));
        ram[0x0C] = 1; // 0x8C: animation over
        g.step(&ram);
        assert_eq!(g.lives(), 2);
        // A gain is taken at once.
        ram[0x0C] = 0;
        ram[0x05] = 3;
        g.step(&ram);
        assert_eq!(g.lives(), 4);
        ram[0x05] = 0xFF;
        g.step(&ram);
        assert!(g.is_terminal());
        assert_eq!(g.lives(), 0);
    }
}
