//! Haunted House (Atari, 1982).
//! Each change of the BCD match count 0x82 costs 1; escaping with the urn (0x99 == 0x44)
//! gives 100 and ends the game. Lives in 0x96, over at 0. Modes 0..8 in 0xCC.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "haunted_house",
    md5_hex: "f0a6e99f5875891246c3dbecbf2d2cea",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3, 4, 5, 6, 7, 8],
    difficulties: &[0, 1],
    initial: State::lives(9),
    mode_select: ModeSelect::ram(0xCC, 2),
    step,
    ..GameSpec::BASE
};

const MATCHES: usize = 0;

fn step(s: &mut State, m: &Memory) {
    s.reward = 0;
    let matches = m.bcd(0x82);
    if matches != s.memo[MATCHES] {
        s.reward -= 1;
        s.memo[MATCHES] = matches;
    }
    s.lives = m.int(0x96);
    let escaped = m.byte(0x99) == 0x44;
    if escaped {
        s.reward += 100;
    }
    s.terminal = s.lives == 0 || escaped;
}
