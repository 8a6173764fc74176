//! Enduro (Activision, 1983). Joystick; no lives (ALE reports 0); FIRE is pressed once
//! after every reset to start the race.
//!
//! RAM (ALE `Enduro.cpp`; CPU addresses): the day (level) in 0xAD, 0 before the race;
//! the cars still to pass that day in 0xAB (low) and 0xAC (high) as decimal. Day 1 asks
//! for 200 cars, every later day for 300, and the score counts cars passed over all days.
//! The episode ends when 0xAF reads 0xFF.

use super::{
    DEFAULT_HEIGHT, DEFAULT_Y_START, GameRules, GameSpec, Outcome, Ram, decimal_2, md5_from_hex,
    read_ram,
};
use crate::ale::action::Action;
use crate::emu::controllers::ControllerKind;

const MD5: &str = "94b92a882f6dbaa6993a46e2dcc58402";

/// Static facts.
pub const SPEC: GameSpec = GameSpec {
    name: "enduro",
    md5_hex: MD5,
    md5: md5_from_hex(MD5),
    minimal_actions: &[
        Action::Noop,
        Action::Fire,
        Action::Right,
        Action::Left,
        Action::Down,
        Action::DownRight,
        Action::DownLeft,
        Action::RightFire,
        Action::LeftFire,
    ],
    starting_actions: &[Action::Fire],
    modes: &[0],
    difficulties: &[0],
    mode_select: None,
    left_controller: ControllerKind::Joystick,
    right_controller: ControllerKind::Joystick,
    swap_paddles: false,
    y_start: DEFAULT_Y_START,
    height: DEFAULT_HEIGHT,
};

/// Score and terminal flag of an Enduro race.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Enduro {
    score: i32,
    reward: i32,
    terminal: bool,
}

impl Enduro {
    pub const fn new() -> Self {
        Enduro {
            score: 0,
            reward: 0,
            terminal: false,
        }
    }
}

impl Default for Enduro {
    fn default() -> Self {
        Self::new()
    }
}

impl GameRules for Enduro {
    fn reset(&mut self) {
        *self = Enduro::new();
    }

    fn step(&mut self, ram: &Ram) {
        let day = i32::from(read_ram(ram, 0xAD));
        let score = if day == 0 {
            0
        } else {
            let to_pass = decimal_2(ram, 0xAB, 0xAC);
            if day == 1 {
                200 - to_pass
            } else {
                // Days before this one: 200 for the first, 300 for each later one.
                200 + (day - 2) * 300 + (300 - to_pass)
            }
        };
        self.reward = score - self.score;
        self.score = score;
        self.terminal = read_ram(ram, 0xAF) == 0xFF;
    }

    fn outcome(&self) -> Outcome {
        Outcome {
            reward: self.reward,
            terminal: self.terminal,
            lives: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cars_passed_over_days() {
        let mut g = Enduro::new();
        let mut ram = [0u8; 128];
        ram[0x2B] = 0x00; // 0xAB
        ram[0x2C] = 0x02; // 0xAC: 200 to pass
        g.step(&ram);
        assert_eq!(g.reward(), 0); // day 0: no score yet
        ram[0x2D] = 1; // 0xAD: day 1
        g.step(&ram);
        assert_eq!(g.reward(), 0);
        ram[0x2B] = 0x97;
        ram[0x2C] = 0x01; // 197 to pass
        g.step(&ram);
        assert_eq!(g.reward(), 3);
        // Day 3 with 250 to pass: 200 + 300 + 50.
        ram[0x2D] = 3;
        ram[0x2B] = 0x50;
        ram[0x2C] = 0x02;
        g.step(&ram);
        assert_eq!(g.reward(), 550 - 3);
        ram[0x2F] = 0xFF; // 0xAF
        g.step(&ram);
        assert!(g.is_terminal());
        assert_eq!(g.lives(), 0);
    }
}
