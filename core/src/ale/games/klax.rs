//! Klax (Atari, 1990; PAL).
//! The score, misses and level live in the cartridge's RAM (read port $F080): score BCD
//! $F0B4 (low), $F0B5, $F0B6; misses $F0EE of at most $F0E9; level $F09D. Over when the
//! misses reach the maximum, when the 25 bins (0xB3..0xCB) are full while the game runs
//! (0xA8 == 4), or at level 0x99. Starting actions FIRE, NOOP. Modes 0..2 in $F0EA.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "klax",
    md5_hex: "eed9eaf1a0b6a2b9bc4c8032cb43e3fb",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2],
    starting_actions: &[(Input::Player(Action::Fire), 1), (Input::Player(Action::Noop), 1)],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn cart_bcd(m: &Memory, addr: u16) -> i32 {
    let v = m.cart(addr);
    (v >> 4) * 10 + (v & 0x0F)
}

fn step(s: &mut State, m: &Memory) {
    let score = cart_bcd(m, 0xF0B4) + 100 * cart_bcd(m, 0xF0B5) + 10_000 * cart_bcd(m, 0xF0B6);
    s.score_to(score);
    let (misses, max_misses) = (m.cart(0xF0EE), m.cart(0xF0E9));
    let active = m.byte(0xA8) == 4;
    let blocks = (0..25u8)
        .filter(|&i| !matches!(m.byte(0xB3 + i), 0 | 2 | 6 | 10 | 14))
        .count();
    s.terminal = (max_misses > 0 && misses == max_misses)
        || (active && blocks == 25)
        || m.cart(0xF09D) == 0x99;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 2, |m| m.cart(0xF0EA) == mode as i32)?;
    env.soft_reset();
    Ok(())
}
