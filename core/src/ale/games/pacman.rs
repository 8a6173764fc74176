//! Pac-Man (Atari, 1982; PAL).
//! Score: BCD 0xCC (low), 0xCE, 0xD0. Lives: 0x98 plus one; over on the last life when the
//! animation counter 0xE4 reads 0x3F. Modes 0..7: 0xCC shows the mode plus one, with one
//! player (0xE6 == 0).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "pacman",
    md5_hex: "fc2233fc116faef0d3c31541717ca2db",
    minimal_actions: &actions([0, 2, 3, 4, 5]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7],
    difficulties: &[0, 1],
    initial: State::lives(4),
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xCC, 0xCE, 0xD0));
    s.lives = m.int(0x98) + 1;
    s.terminal = s.lives == 1 && m.byte(0xE4) == 0x3F;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 2, |m| {
        u32::from(m.byte(0xCC).wrapping_sub(1)) == mode && m.byte(0xE6) == 0
    })?;
    env.soft_reset();
    Ok(())
}
