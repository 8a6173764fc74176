//! Hangman (Atari, 1978).
//! Points: BCD 0xEB (player), 0xEC (computer); reward the change of the player's minus
//! the computer's; the round (episode) ends with any reward, or when the timer 0xF1 goes
//! from 255 to 0. Modes 0..3 in 0xEE.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "hangman",
    md5_hex: "f16c709df0a6c52f47ff52b9d95b7d8d",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3],
    difficulties: &[0, 1],
    initial: State { memo: [0, 0, -1, -1, 0, 0], ..State::lives(1) },
    mode_select: ModeSelect::ram(0xEE, 2),
    step,
    ..GameSpec::BASE
};

const COMPUTER: usize = 0;
const PLAYER: usize = 1;
const TIMER: usize = 2;
const TIMER_BEFORE: usize = 3;

fn step(s: &mut State, m: &Memory) {
    let (computer, player) = (m.bcd(0xEC), m.bcd(0xEB));
    s.reward = (player - s.memo[PLAYER]) - (computer - s.memo[COMPUTER]);
    s.memo[COMPUTER] = computer;
    s.memo[PLAYER] = player;
    s.memo[TIMER_BEFORE] = s.memo[TIMER];
    s.memo[TIMER] = m.int(0xF1);
    let timed_out = s.memo[TIMER] == 0 && s.memo[TIMER_BEFORE] == 255;
    s.terminal = s.reward != 0 || timed_out;
}
