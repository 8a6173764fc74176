//! Pong (Atari's "Video Olympics", 1978). Paddles on both ports, swapped
//! (`Controller.SwapPaddles` = YES); no lives (ALE reports 0); modes 0 and 1 chosen with
//! SELECT; four difficulties (left switch: the computer's bat width, right switch: the
//! player's).
//!
//! RAM (ALE `Pong.cpp`; CPU addresses): the computer's points in 0x8D, the player's in
//! 0x8E (plain binary); the reward is the change in the difference; the game ends when
//! either side reaches 21. The current mode is in 0x96.

use super::{
    DEFAULT_HEIGHT, DEFAULT_Y_START, GameRules, GameSpec, ModeSelect, Outcome, Ram, md5_from_hex,
    read_ram,
};
use crate::ale::action::Action;
use crate::emu::controllers::ControllerKind;

const MD5: &str = "60e0ea3cbe0913d39803477945e9e5ec";

/// Static facts.
pub const SPEC: GameSpec = GameSpec {
    name: "pong",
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
    modes: &[0, 1],
    difficulties: &[0, 1, 2, 3],
    mode_select: Some(ModeSelect {
        ram_addr: 0x96,
        frames_per_press: 2,
    }),
    left_controller: ControllerKind::Paddles,
    right_controller: ControllerKind::Paddles,
    swap_paddles: true,
    y_start: DEFAULT_Y_START,
    height: DEFAULT_HEIGHT,
};

const WINNING_POINTS: u8 = 21;

/// Score difference and terminal flag of a Pong match.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pong {
    score: i32,
    reward: i32,
    terminal: bool,
}

impl Pong {
    pub const fn new() -> Self {
        Pong {
            score: 0,
            reward: 0,
            terminal: false,
        }
    }
}

impl Default for Pong {
    fn default() -> Self {
        Self::new()
    }
}

impl GameRules for Pong {
    fn reset(&mut self) {
        *self = Pong::new();
    }

    fn step(&mut self, ram: &Ram) {
        let computer = read_ram(ram, 0x8D);
        let player = read_ram(ram, 0x8E);
        let score = i32::from(player) - i32::from(computer);
        self.reward = score - self.score;
        self.score = score;
        self.terminal = computer == WINNING_POINTS || player == WINNING_POINTS;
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
    fn points_and_end() {
        let mut g = Pong::new();
        let mut ram = [0u8; 128];
        ram[0x0D] = 1; // computer scores
        g.step(&ram);
        assert_eq!(g.reward(), -1);
        ram[0x0E] = 1; // player scores
        g.step(&ram);
        assert_eq!(g.reward(), 1);
        ram[0x0D] = 21;
        g.step(&ram);
        assert!(g.is_terminal());
        assert_eq!(g.reward(), -20);
    }
}
