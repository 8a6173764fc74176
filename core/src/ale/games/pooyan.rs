//! Pooyan (Konami, 1983).
//! Score: BCD 0x8A (low), 0x89, 0x88. Spare lives in 0x96 (bits 0-2); over with none and
//! 0x98 reading 5. Modes 0x0A, 0x1E, 0x32, 0x46 in 0xBD, after one first press. Stella
//! shows 220 lines from line 26.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "pooyan",
    md5_hex: "4799a40b6e889370b7ee55c17ba65141",
    minimal_actions: &actions([0, 1, 2, 5, 10, 13]),
    modes: &[10, 30, 50, 70],
    y_start: 26,
    height: 220,
    initial: State::lives(3),
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x8A, 0x89, 0x88));
    let spare = m.byte(0x96);
    s.terminal = spare == 0 && m.byte(0x98) == 0x05;
    s.lives = i32::from(spare & 0x07) + 1;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    env.press_select(2)?;
    press_until(env, 2, |m| u32::from(m.byte(0xBD)) == mode)?;
    env.soft_reset();
    Ok(())
}
