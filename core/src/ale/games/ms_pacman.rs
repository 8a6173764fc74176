//! Ms. Pac-Man (Atari, 1982).
//! Score: BCD 0xF8 (low), 0xF9, 0xFA. Spare lives in the low nibble of 0xFB; over with
//! none and the death timer 0xA7 at 0x53. Modes 0..3: 0x99 shows the maze and 0xA1 a
//! variant (mode 0 is maze 1, variant 1; mode m maze m, variant 0), 10 frames per press.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "ms_pacman",
    md5_hex: "87e79cd41ce136fd4f72cc6e2c161bee",
    minimal_actions: &actions([0, 2, 3, 4, 5, 6, 7, 8, 9]),
    modes: &[0, 1, 2, 3],
    hmove_blanks: false,
    initial: State::lives(3),
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xF8, 0xF9, 0xFA));
    let spare = m.byte(0xFB) & 0x0F;
    s.terminal = spare == 0 && m.byte(0xA7) == 0x53;
    s.lives = i32::from(spare & 0x07) + 1;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    let (maze, variant) = if mode == 0 { (1, 1) } else { (mode, 0) };
    press_until(env, 10, |m| {
        u32::from(m.byte(0x99)) == maze && u32::from(m.byte(0xA1)) == variant
    })?;
    env.soft_reset();
    Ok(())
}
