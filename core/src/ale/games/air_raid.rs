//! Air Raid (Men-A-Vision, 1982; PAL).
//! Score: BCD 0xAA (low), 0xA9, 0xA8; over when 0xA7 reads 0xFF. Modes 1..8 in 0xAA:
//! one long SELECT press (20 frames), then presses of 10 until the byte shows the mode.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "air_raid",
    md5_hex: "35be55426c1fec32dfb503b4f0651572",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    modes: &[1, 2, 3, 4, 5, 6, 7, 8],
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xAA, 0xA9, 0xA8));
    s.terminal = m.byte(0xA7) == 0xFF;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    env.press_select(20)?;
    press_until(env, 10, |m| u32::from(m.byte(0xAA)) == mode)?;
    env.soft_reset();
    Ok(())
}
