//! Double Dunk (Atari, 1989).
//! Points: BCD 0xF6 (player), 0xF7; reward the change in the difference. Over when a side
//! reaches 24 and 0xFE reads 0xE7. No lives. Starting action UP+FIRE. Modes 0..15: four
//! option bits chosen in the game's menu with the joystick (0x80 holds the options, 0xB0
//! the menu line), then RESET, UP+FIRE, NOOP.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "double_dunk",
    md5_hex: "368d88a6c071caba60b4f778615aae94",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    starting_actions: &[(Input::Player(Action::UpFire), 1)],
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let (me, them) = (m.bcd(0xF6), m.bcd(0xF7));
    s.score_to(me - them);
    s.terminal = (me >= 24 || them >= 24) && m.byte(0xFE) == 0xE7;
}

fn tap(env: &mut dyn ModeSwitch, action: Action) -> Result<(), Stuck> {
    env.act(action)?;
    env.act(Action::Noop)
}

fn next_line(env: &mut dyn ModeSwitch) -> Result<(), Stuck> {
    let line = env.memory().byte(0xB0);
    while env.memory().byte(0xB0) == line {
        tap(env, Action::Down)?;
    }
    Ok(())
}

fn set_option(env: &mut dyn ModeSwitch, bit: u8, on: bool) -> Result<(), Stuck> {
    let (action, wanted) = if on { (Action::Right, bit) } else { (Action::Left, 0) };
    while env.memory().byte(0x80) & bit != wanted {
        tap(env, action)?;
    }
    Ok(())
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    env.press_select(1)?;
    next_line(env)?;
    for (mode_bit, option_bit) in [(1, 0x08), (2, 0x10), (4, 0x04), (8, 0x20)] {
        next_line(env)?;
        set_option(env, option_bit, mode & mode_bit != 0)?;
    }
    env.soft_reset();
    tap(env, Action::UpFire)
}
