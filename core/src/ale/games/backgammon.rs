//! Backgammon (Atari, 1979).
//! Paddles. The board: 0x80 (player's borne-off pieces, negative), 0x8E (computer's),
//! points 0x81..0x8D and 0x8F..0x9B (signed: positive the computer's, negative the
//! player's). When the counts are consistent (15 each) and one side has borne off all
//! 15, the game ends with +1 (player) or -1. ALE widens the paddle range
//! (`paddle_max` 1,000,000) and offers only difficulty 3; mode 0 is selected by pressing
//! SELECT until 0xDC reads 3.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "backgammon",
    md5_hex: "8556b42aa05f94bc29ff39c39b11bff4",
    minimal_actions: &actions([1, 3, 4]),
    difficulties: &[3],
    left_controller: ControllerKind::Paddles,
    paddle_max: 1_000_000,
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let signed = |a: u8| i32::from(m.byte(a) as i8);
    let player_out = -signed(0x80);
    let computer_out = signed(0x8E);
    let (mut player_in, mut computer_in) = (0, 0);
    for a in (0x81..=0x8D).chain(0x8F..=0x9B) {
        let p = signed(a);
        if p > 0 {
            computer_in += p;
        } else {
            player_in -= p;
        }
    }
    // ALE sums in signed chars; 15 pieces a side never overflow one.
    if computer_in + computer_out == 15 && player_in + player_out == 15 {
        if player_out == 15 {
            s.terminal = true;
            s.reward = 1;
        } else if computer_out == 15 {
            s.terminal = true;
            s.reward = -1;
        }
    }
}

fn select_mode(env: &mut dyn ModeSwitch, _mode: u32) -> Result<(), Stuck> {
    press_until(env, 1, |m| m.byte(0xDC) == 3)?;
    env.soft_reset();
    Ok(())
}
