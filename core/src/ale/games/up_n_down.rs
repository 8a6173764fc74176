//! Up'n Down (Sega, 1984).
//! Score: BCD 0x82 (low), 0x81, 0x80. Spare lives in the low nibble of 0x86; over with
//! none once the death timer 0x94 is past 0x40. Starting action FIRE.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "up_n_down",
    md5_hex: "a499d720e7ee35c62424de882a3351b6",
    minimal_actions: &actions([0, 1, 2, 5, 10, 13]),
    difficulties: &[0, 1, 2, 3],
    y_start: 30,
    initial: State::lives(5),
    starting_actions: &[(Input::Player(Action::Fire), 1)],
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0x82, 0x81, 0x80));
    let spare = i32::from(m.byte(0x86) & 0x0F);
    s.terminal = m.byte(0x94) > 0x40 && spare == 0;
    s.lives = spare + 1;
}
