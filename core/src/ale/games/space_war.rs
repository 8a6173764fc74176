//! Space War (Atari, 1978; PAL).
//! Score: BCD 0xA7; over at 10 or when the timer 0x80 reaches 0. Modes 6..17: the BCD byte
//! 0xA7 shows the mode while selecting.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "space_war",
    md5_hex: "b702641d698c60bcdc922dbd8c9dd49c",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd(0xA7);
    s.score_to(score);
    s.terminal = score == 10 || m.byte(0x80) == 0;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 2, |m| m.bcd(0xA7) == mode as i32)?;
    env.soft_reset();
    Ok(())
}
