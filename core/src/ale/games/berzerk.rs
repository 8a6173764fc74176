//! Berzerk (Atari, 1982).
//! Score: BCD 0xDF (low), 0xDE, 0xDD. 0xDA holds the spare lives and reads 0xFF once the
//! game is over. Modes 1..9, 16..18 in 0x80, selected after 20 NOOP `act`s.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "berzerk",
    md5_hex: "136f75c4dd02c29283752b7e5799f978",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 17, 18],
    initial: State::lives(3),
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(95, 94, 93));
    let b = m.int(0xDA);
    s.terminal = b == 0xFF;
    s.lives = b + 1;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    for _ in 0..20 {
        env.act(Action::Noop)?;
    }
    press_until(env, 2, |m| u32::from(m.byte(0x80)) == mode)?;
    env.soft_reset();
    Ok(())
}
