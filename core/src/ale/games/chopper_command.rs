//! Chopper Command (Activision, 1982).
//! Score: BCD 0xEE (low), 0xEC, times 100. Lives in the low nibble of 0xE4; over at 0,
//! but only once bit 0 of 0xC2 has shown the game started. `lives()` keeps the count
//! after the end. Modes 0, 2 in 0xE0.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "chopper_command",
    md5_hex: "c1cb228470a87beb5f36e90ac745da26",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 2],
    difficulties: &[0, 1],
    initial: State::lives(3),
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::ram(0xE0, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd2(0xEE, 0xEC) * 100);
    s.lives = i32::from(m.byte(0xE4) & 0x0F);
    s.started |= m.byte(0xC2) & 0x01 != 0;
    s.terminal = s.started && s.lives == 0;
}
