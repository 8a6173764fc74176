//! Checkers (Activision, 1980).
//! The board's 32 squares are 0x80..0x87, 0x89..0x90, 0x92..0x99, 0x9B..0xA2 (0x10, 0x20:
//! black; 0x90, 0xA0: white). When a side has no pieces left the game is over: +1 for a
//! white (the player's) win, -1 for black's, reversed in the give-away modes. Modes
//! 1..9 in 0xF6; modes 11..19 are the give-away game, which 0xF6 shows as mode + 6.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "video_checkers",
    md5_hex: "539d26b6e9df0da8e7465f0f5ad863b7",
    minimal_actions: &actions([1, 6, 7, 8, 9]),
    modes: &[1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14, 15, 16, 17, 18, 19],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

// `started` holds ALE's "reverse checkers" flag, set by the mode switch.

fn step(s: &mut State, m: &Memory) {
    let squares = (0x80..=0x87).chain(0x89..=0x90).chain(0x92..=0x99).chain(0x9B..=0xA2);
    let (mut black, mut white) = (0, 0);
    for a in squares {
        match m.byte(a) {
            0x10 | 0x20 => black += 1,
            0x90 | 0xA0 => white += 1,
            _ => {}
        }
    }
    let sign = if s.started { -1 } else { 1 };
    if black == 0 {
        s.reward = -sign;
        s.terminal = true;
    } else if white == 0 {
        s.reward = sign;
        s.terminal = true;
    }
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    let reverse = mode >= 11;
    env.state().started = reverse;
    let shown = if reverse { mode + 6 } else { mode };
    press_until(env, 1, |m| u32::from(m.byte(0xF6)) == shown)?;
    env.soft_reset();
    Ok(())
}
