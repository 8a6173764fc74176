//! Miniature Golf (Atari, 1979).
//! Strokes on the current hole: BCD 0x87; the hole's par: BCD 0x88 while it is shown;
//! the hole: BCD 0xAF. When the hole changes the reward is par minus the strokes it
//! took; back to hole 0 ends the game.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "miniature_golf",
    md5_hex: "df62a658496ac98a3aa4a6ee5719c251",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    difficulties: &[0, 1],
    step,
    ..GameSpec::BASE
};

const HOLE: usize = 0;
const PAR: usize = 1;
const HITS: usize = 2;
const STROKES: usize = 3;
const HITS_AT_START: usize = 4;

fn step(s: &mut State, m: &Memory) {
    s.reward = 0;
    let strokes = m.bcd(0x87);
    let par = m.bcd(0x88);
    let hole = m.bcd(0xAF);
    if hole != s.memo[HOLE] {
        let total = s.memo[STROKES] + s.memo[HITS];
        let this_hole = total - s.memo[HITS_AT_START];
        if this_hole > 0 {
            s.reward = s.memo[PAR] - this_hole;
        }
        if hole == 0 {
            s.terminal = true;
        }
        s.memo[HOLE] = hole;
        s.memo[HITS] = 0;
        s.memo[HITS_AT_START] = s.memo[STROKES];
    }
    if par != 0 {
        s.memo[PAR] = par;
    } else {
        if strokes < s.memo[STROKES] {
            s.memo[HITS] += s.memo[STROKES];
        }
        s.memo[STROKES] = strokes;
    }
}
