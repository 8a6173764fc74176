//! Gopher (US Games, 1982).
//! Score: BCD 0xB2 (low), 0xB1, 0xB0. Carrots left in bits 0-2 of 0xB4 (one bit each);
//! over with none. Starting action FIRE. Modes 0, 2 in 0xD3: RESET first, then presses
//! of 5 frames.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "gopher",
    md5_hex: "c16c79aad6272baffb8aae9a7fff0864",
    minimal_actions: &actions([0, 1, 2, 3, 4, 10, 11, 12]),
    modes: &[0, 2],
    difficulties: &[0, 1],
    initial: State::lives(3),
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xB2, 0xB1, 0xB0));
    let carrots = m.byte(0xB4) & 0x07;
    s.terminal = carrots == 0;
    s.lives = carrots.count_ones() as i32;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    env.soft_reset();
    press_until(env, 5, |m| u32::from(m.byte(0xD3)) == mode)?;
    env.soft_reset();
    Ok(())
}
