//! Q*bert (Parker Brothers, 1983).
//! Score: BCD 0xDB (low), 0xDA, 0xD9. 0x88 counts the spare lives: 2 at the start, then
//! 1, 0, 0xFF, and 0xFE when the game ends. A drop of exactly one (reading the byte as a
//! signed char) costs a life; a jump from 0xFF straight back to 2 (death and restart in
//! one frame) also ends the game. Score changes on a terminal frame are ignored. The
//! picture starts at line 40.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "qbert",
    md5_hex: "484b0076816a104875e00467d431c2d2",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5]),
    difficulties: &[0, 1],
    y_start: 40,
    initial: State { memo: [2, 0, 0, 0, 0, 0], ..State::lives(4) },
    step,
    ..GameSpec::BASE
};

const LAST_COUNTER: usize = 0;

fn step(s: &mut State, m: &Memory) {
    let raw = m.byte(0x88);
    s.terminal = raw == 0xFE || (raw == 0x02 && s.memo[LAST_COUNTER] == -1);
    let counter = i32::from(raw as i8);
    if s.memo[LAST_COUNTER] - 1 == counter {
        s.lives -= 1;
    }
    s.memo[LAST_COUNTER] = counter;
    if s.terminal {
        s.reward = 0;
    } else {
        s.score_to(m.bcd3(0xDB, 0xDA, 0xD9));
    }
}
