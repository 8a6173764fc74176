//! Demon Attack (Imagic, 1982).
//! Score: BCD 0x85 (low), 0x83, 0x81 (0xEA, 0xCD, 0xAB there is the title, score 0).
//! Lives shown in 0xF2 (plus one); over with none shown and 0xF1 reading 0xBD, except on
//! the first frame after a mode change. Modes 1, 3, 5, 7 in 0xEA.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "demon_attack",
    md5_hex: "f0e0addc07971561ab80d9abe1b8d333",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    modes: &[1, 3, 5, 7],
    difficulties: &[0, 1],
    initial: State::lives(4),
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

// `started` holds ALE's "level change" flag: set by the mode switch, cleared by a step.

fn step(s: &mut State, m: &Memory) {
    let title = m.byte(0x81) == 0xAB && m.byte(0x83) == 0xCD && m.byte(0x85) == 0xEA;
    let score = if title { 0 } else { m.bcd3(0x85, 0x83, 0x81) };
    s.score_to(score);
    let shown = m.int(0xF2);
    s.terminal = shown == 0 && m.byte(0xF1) == 0xBD && !s.started;
    s.lives = shown + 1;
    s.started = false;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 1, |m| u32::from(m.byte(0xEA)) == mode)?;
    env.state().started = true;
    env.soft_reset();
    Ok(())
}
