//! Adventure (Atari, 1980).
//! Reward 1 and the end when the chalice (0xB9) reaches the yellow castle (0x12); also
//! over when the dragon has eaten the player (0xE0 == 2). `lives()` is always 1. Modes
//! 0..2 (bits 1-2 of 0xDD): each SELECT press is held 2 + (random % 256) frames, drawn
//! from the environment's generator, and followed by one NOOP `act`.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "adventure",
    md5_hex: "4b27f5397c442d25f0c418ccdacf1926",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2],
    difficulties: &[0, 1, 2, 3],
    initial: State::lives(1),
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let chalice_home = m.byte(0xB9) == 0x12;
    if chalice_home {
        s.reward = 1;
    }
    s.terminal = m.byte(0xE0) == 2 || chalice_home;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    let shown = |env: &dyn ModeSwitch| u32::from((env.memory().byte(0xDD) >> 1) & 0x03);
    while shown(env) != mode {
        let frames = 2 + env.next_random() % 256;
        env.press_select(frames)?;
        env.act(Action::Noop)?;
    }
    env.soft_reset();
    Ok(())
}
