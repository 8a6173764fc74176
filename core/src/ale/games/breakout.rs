//! Breakout (Atari, 1978). Paddle on the left port; five balls; 12 modes (0, 4, ..., 44),
//! chosen with SELECT.
//!
//! RAM (ALE `Breakout.cpp`; CPU addresses): score in 0xCD (tens and units) and the low
//! nibble of 0xCC (hundreds); balls left in 0xB9; the current mode in 0xB2. The episode
//! can only end after the ball counter has once read 5 (the game has really started); it
//! then ends when the counter reaches 0.

use super::{
    DEFAULT_HEIGHT, DEFAULT_Y_START, GameRules, GameSpec, ModeSelect, Outcome, Ram, md5_from_hex,
    read_ram,
};
use crate::ale::action::Action;
use crate::emu::controllers::ControllerKind;

const MD5: &str = "f34f08e5eb96e500e851a80be3277a56";

/// Static facts.
pub const SPEC: GameSpec = GameSpec {
    name: "breakout",
    md5_hex: MD5,
    md5: md5_from_hex(MD5),
    minimal_actions: &[Action::Noop, Action::Fire, Action::Right, Action::Left],
    starting_actions: &[],
    modes: &[0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44],
    difficulties: &[0, 1],
    mode_select: Some(ModeSelect {
        ram_addr: 0xB2,
        frames_per_press: 1,
    }),
    left_controller: ControllerKind::Paddles,
    right_controller: ControllerKind::Joystick,
    swap_paddles: false,
    y_start: DEFAULT_Y_START,
    height: DEFAULT_HEIGHT,
};

const INITIAL_LIVES: i32 = 5;

/// Score, balls and terminal flag of a Breakout episode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Breakout {
    score: i32,
    reward: i32,
    terminal: bool,
    started: bool,
    lives: i32,
}

impl Breakout {
    pub const fn new() -> Self {
        Breakout {
            score: 0,
            reward: 0,
            terminal: false,
            started: false,
            lives: INITIAL_LIVES,
        }
    }
}

impl Default for Breakout {
    fn default() -> Self {
        Self::new()
    }
}

impl GameRules for Breakout {
    fn reset(&mut self) {
        *self = Breakout::new();
    }

    fn step(&mut self, ram: &Ram) {
        let low = read_ram(ram, 0xCD);
        let high = read_ram(ram, 0xCC);
        let score = i32::from(low & 0x0F) + 10 * i32::from(low >> 4) + 100 * i32::from(high & 0x0F);
        self.reward = score - self.score;
        self.score = score;

        let balls = read_ram(ram, 0xB9);
        if balls == 5 {
            self.started = true;
        }
        self.terminal = self.started && balls == 0;
        self.lives = i32::from(balls);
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
    fn zero_balls_only_ends_a_started_game() {
        let mut g = Breakout::new();
        let mut ram = [0u8; 128];
        g.step(&ram);
        assert!(!g.is_terminal());
        assert_eq!(g.lives(), 0);
        ram[0x39] = 5; // 0xB9
        ram[0x4D] = 0x27; // 0xCD
        ram[0x4C] = 0xF3; // 0xCC: only the low nibble counts
        g.step(&ram);
        assert_eq!((g.reward(), g.lives()), (327, 5));
        ram[0x39] = 0;
        g.step(&ram);
        assert!(g.is_terminal());
        assert_eq!(g.lives(), 0);
    }
}
