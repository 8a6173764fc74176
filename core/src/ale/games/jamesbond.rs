//! James Bond 007 (Parker Brothers, 1983).
//! Score: BCD 0xDC (low), 0xDD, 0xDE. Spare lives in the low nibble of 0x86; over with
//! none and 0x8C reading 0x68. Modes 0, 1: 0x8C shows the mode or the mode + 0x48,
//! SELECT held 20 frames per press.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "jamesbond",
    md5_hex: "e51030251e440cffaab1ac63438b44ae",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1],
    initial: State::lives(6),
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xDC, 0xDD, 0xDE));
    let spare = i32::from(m.byte(0x86) & 0x0F);
    s.terminal = spare == 0 && m.byte(0x8C) == 0x68;
    s.lives = spare + 1;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 20, |m| {
        let b = u32::from(m.byte(0x8C));
        b == mode || b == mode + 0x48
    })?;
    env.soft_reset();
    Ok(())
}
