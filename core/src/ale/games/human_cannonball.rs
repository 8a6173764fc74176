//! Human Cannonball (Atari, 1979).
//! Hits: BCD 0xB6, misses: BCD 0xB7; over at 7 of either. Modes 0..7: 0xB6 shows the mode
//! plus one and 0xB7 the players (1).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "human_cannonball",
    md5_hex: "7972e5101fa548b952d852db24ad6060",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7],
    difficulties: &[0, 1],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let hits = m.bcd(0xB6);
    s.score_to(hits);
    s.terminal = hits == 7 || m.bcd(0xB7) == 7;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 2, |m| {
        u32::from(m.byte(0xB6).wrapping_sub(1)) == mode && m.byte(0xB7) == 1
    })?;
    env.soft_reset();
    Ok(())
}
