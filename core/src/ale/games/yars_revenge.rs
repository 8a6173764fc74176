//! Yars' Revenge (Atari, 1982).
//! Score: BCD 0xE2 (low), 0xE1, 0xE0. Lives in the high nibble of 0x9E, over at 0.
//! Starting action FIRE. Modes 0, 0x20, 0x40, 0x60 in 0xE3, after one first press.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "yars_revenge",
    md5_hex: "c5930d0e8cdae3e037349bfa08e871be",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 32, 64, 96],
    difficulties: &[0, 1],
    initial: State::lives(4),
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xE2, 0xE1, 0xE0));
    s.lives = i32::from(m.byte(0x9E) >> 4);
    s.terminal = s.lives == 0;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    env.press_select(2)?;
    press_until(env, 1, |m| u32::from(m.byte(0xE3)) == mode)?;
    env.soft_reset();
    Ok(())
}
