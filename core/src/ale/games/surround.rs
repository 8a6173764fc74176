//! Surround (Atari, 1977).
//! Points: BCD 0xF7 (player), 0xF6; reward the change in the difference; over at 10.
//! Stella swaps the ports. Modes 0, 2: 0xF9 shows the mode plus one.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "surround",
    md5_hex: "4d7517ae69f95cfbc053be01312b7dba",
    minimal_actions: &actions([0, 2, 3, 4, 5]),
    modes: &[0, 2],
    difficulties: &[0, 1, 2, 3],
    swap_ports: true,
    mode_select: ModeSelect::Ram { addr: 0xF9, frames: 2, scale: 1, offset: 1 },
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let (them, me) = (m.bcd(0xF6), m.bcd(0xF7));
    s.score_to(me - them);
    s.terminal = them == 10 || me == 10;
}
