//! Alien (20th Century Fox, 1982).
//! Score: five digits at 0x8B, 0x89, 0x87, 0x85, 0x83 (units first), each byte holding
//! digit * 8, 0x80 for a blank; times 10. Lives in the low nibble of 0xC0, over at 0;
//! `lives()` keeps the count after the end. Modes 0..3 in 0x81; the mode switch re-reads
//! the lives.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "alien",
    md5_hex: "f1a0a23e6464d954e3a9579c4ccd01c8",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3],
    difficulties: &[0, 1, 2, 3],
    initial: State::lives(3),
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::Custom(select_mode),
    step,
    ..GameSpec::BASE
};

fn digit(m: &Memory, addr: u8) -> i32 {
    match m.byte(addr) {
        0x80 => 0,
        b => i32::from(b >> 3),
    }
}

fn step(s: &mut State, m: &Memory) {
    let score = [0x8B, 0x89, 0x87, 0x85, 0x83]
        .iter()
        .rev()
        .fold(0, |acc, &a| acc * 10 + digit(m, a));
    s.score_to(score * 10);
    let lives = i32::from(m.byte(0xC0) & 0x0F);
    s.terminal = lives <= 0;
    s.lives = lives;
}

fn select_mode(env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
    press_until(env, 1, |m| u32::from(m.byte(0x81)) == mode)?;
    let lives = i32::from(env.memory().byte(0xC0) & 0x0F);
    env.state().lives = lives;
    env.soft_reset();
    Ok(())
}
