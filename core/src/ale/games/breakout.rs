//! Breakout (Atari, 1978).
//! Paddle on the left port. Score: 0xCD (tens and units) and the low nibble of 0xCC
//! (hundreds). Balls in 0xB9; the game can only end once the counter has read 5 (it has
//! really started), and then ends at 0. Modes 0, 4, ..., 44 in 0xB2.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "breakout",
    md5_hex: "f34f08e5eb96e500e851a80be3277a56",
    minimal_actions: &actions([0, 1, 3, 4]),
    modes: &[0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44],
    difficulties: &[0, 1],
    left_controller: ControllerKind::Paddles,
    initial: State::lives(5),
    mode_select: ModeSelect::ram(0xB2, 1),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let (low, high) = (m.byte(77), m.byte(76));
    let score = i32::from(low & 0x0F) + 10 * i32::from(low >> 4) + 100 * i32::from(high & 0x0F);
    s.score_to(score);
    let balls = m.byte(57);
    if balls == 5 {
        s.started = true;
    }
    s.terminal = s.started && balls == 0;
    s.lives = i32::from(balls);
}
