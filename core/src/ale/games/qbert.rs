//! Q*bert (Atari/Parker Brothers, 1988 release). Joystick; four lives; its picture
//! starts lower than most games (`Display.YStart` = 40 in Stella's property table).
//!
//! RAM (ALE `QBert.cpp`; CPU addresses): score in three decimal bytes 0xDB (low), 0xDA,
//! 0xD9 (high). Byte 0x88 counts the spare lives: 2 at the start (three shown) and it goes
//! 1, 0, 0xFF, and 0xFE when the game ends. A drop of exactly one (reading the byte as a
//! signed char) costs a life. The game is also over when the byte jumps from 0xFF
//! straight back to 2, a death and a restart in one frame. Score changes seen on a
//! terminal frame are ignored, so the agent is not charged for the score reset.

use super::{DEFAULT_HEIGHT, GameRules, GameSpec, Outcome, Ram, decimal_3, md5_from_hex, read_ram};
use crate::ale::action::Action;
use crate::emu::controllers::ControllerKind;

const MD5: &str = "484b0076816a104875e00467d431c2d2";

/// Static facts.
pub const SPEC: GameSpec = GameSpec {
    name: "qbert",
    md5_hex: MD5,
    md5: md5_from_hex(MD5),
    minimal_actions: &[
        Action::Noop,
        Action::Fire,
        Action::Up,
        Action::Right,
        Action::Left,
        Action::Down,
    ],
    starting_actions: &[],
    modes: &[0],
    difficulties: &[0, 1],
    mode_select: None,
    left_controller: ControllerKind::Joystick,
    right_controller: ControllerKind::Joystick,
    swap_paddles: false,
    y_start: 40,
    height: DEFAULT_HEIGHT,
};

const INITIAL_LIVES: i32 = 4;
/// Anything but -1 will do before the first frame; ALE starts from the counter's
/// initial reading.
const INITIAL_COUNTER: i32 = 2;

/// Score, lives and terminal flag of a Q*bert episode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Qbert {
    score: i32,
    reward: i32,
    terminal: bool,
    last_counter: i32,
    lives: i32,
}

impl Qbert {
    pub const fn new() -> Self {
        Qbert {
            score: 0,
            reward: 0,
            terminal: false,
            last_counter: INITIAL_COUNTER,
            lives: INITIAL_LIVES,
        }
    }
}

impl Default for Qbert {
    fn default() -> Self {
        Self::new()
    }
}

impl GameRules for Qbert {
    fn reset(&mut self) {
        *self = Qbert::new();
    }

    fn step(&mut self, ram: &Ram) {
        let raw = read_ram(ram, 0x88);
        self.terminal = raw == 0xFE || (raw == 0x02 && self.last_counter == -1);

        // ALE reads the byte through a (signed, on x86) char.
        let counter = i32::from(raw as i8);
        if self.last_counter - 1 == counter {
            self.lives -= 1;
        }
        self.last_counter = counter;

        if self.terminal {
            self.reward = 0;
        } else {
            let score = decimal_3(ram, 0xDB, 0xDA, 0xD9);
            self.reward = score - self.score;
            self.score = score;
        }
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
    fn lives_count_down_and_end() {
        let mut g = Qbert::new();
        let mut ram = [0u8; 128];
        ram[0x08] = 2; // 0x88
        ram[0x5B] = 0x25; // 0xDB
        g.step(&ram);
        assert_eq!((g.reward(), g.lives()), (25, 4));
        ram[0x08] = 1;
        g.step(&ram);
        assert_eq!(g.lives(), 3);
        ram[0x08] = 0;
        g.step(&ram);
        ram[0x08] = 0xFF;
        g.step(&ram);
        assert_eq!(g.lives(), 1);
        assert!(!g.is_terminal());
        // Score reset on the terminal frame is not a reward.
        ram[0x5B] = 0;
        ram[0x08] = 0xFE;
        g.step(&ram);
        assert!(g.is_terminal());
        assert_eq!((g.reward(), g.lives()), (0, 0));
    }

    #[test]
    fn death_and_restart_in_one_frame_ends_the_game() {
        let mut g = Qbert::new();
        let mut ram = [0u8; 128];
        ram[0x08] = 0xFF;
        g.step(&ram);
        ram[0x08] = 2;
        g.step(&ram);
        assert!(g.is_terminal());
    }
}
