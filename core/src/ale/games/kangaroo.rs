//! Kangaroo (Atari, 1983).
//! Score: BCD 0xA8 (low), 0xA7, times 100. 0xAD: spare lives in bits 0-2, 0xFF once the
//! game is over. Modes 0, 1: 0xBA shows the mode or the mode + 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "kangaroo",
    md5_hex: "4326edb70ff20d0ee5ba58fa5cb09d60",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1],
    initial: State::lives(3),
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0xA8, 0xA7) * 100);
    let b = m.byte(0xAD);
    s.terminal = b == 0xFF;
    s.lives = i32::from(b & 0x07) + 1;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 2, |m| {
        let b = u32::from(m.byte(0xBA));
        b == mode || b == mode + 0x80
    })?;
    env.soft_reset();
    Ok(())
}
