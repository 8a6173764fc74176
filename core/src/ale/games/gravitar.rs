//! Gravitar (Atari, 1983).
//! Score: BCD 0x89 (low), 0x88, 0x87. Over when 0x81 reads 1; lives 0x84 plus one (6 while
//! 0x81 is 0). Starting actions: FIRE for 16 frames. Modes 0..4 in 0x80 (held 10 frames
//! per press), each with its own number of lives.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "gravitar",
    md5_hex: "8ac18076d01a6b63acf6e2cab4968940",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3, 4],
    initial: State::lives(6),
    starting_actions: &[(Input::Player(Action::Fire), 16)],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(9, 8, 7));
    let screen = m.byte(0x81);
    s.terminal = screen == 0x01;
    s.lives = if screen == 0 { 6 } else { m.int(0x84) + 1 };
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 10, |m| u32::from(m.byte(0x80)) == mode)?;
    let lives = match mode {
        1 => 15,
        3 => 100,
        4 => 25,
        _ => 6,
    };
    env.state().lives = lives;
    env.soft_reset();
    Ok(())
}
