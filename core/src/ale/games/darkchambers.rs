//! Dark Chambers (Atari, 1988).
//! Level in 0xD5, score BCD 0xCC (low), 0xCF times 10, health in the low five bits of
//! 0xCA. The game is over (for good) when the level or the score goes down or the health
//! reaches 0. Starting actions: 486 NOOPs.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "darkchambers",
    md5_hex: "106855474c69d08c8ffa308d47337269",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    hmove_blanks: false,
    starting_actions: &[(Input::Player(Action::Noop), 486)],
    step,
    ..GameSpec::BASE
};

const LEVEL: usize = 0;

fn step(s: &mut State, m: &Memory) {
    s.reward = 0;
    let level = m.int(0xD5);
    if level < s.memo[LEVEL] {
        s.terminal = true;
        return;
    }
    s.memo[LEVEL] = level;
    let score = m.bcd2(0xCC, 0xCF) * 10;
    if score < s.score {
        s.terminal = true;
    } else {
        s.score_to(score);
    }
    if m.byte(0xCA) & 0x1F == 0 {
        s.terminal = true;
    }
}
