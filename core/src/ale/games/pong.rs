//! Pong (Atari's "Video Olympics", 1978).
//! Paddles on both ports, swapped. The computer's points in 0x8D, the player's in 0x8E
//! (binary); the reward is the change in the difference; over at 21. No lives. Modes 0, 1
//! in 0x96.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "pong",
    md5_hex: "60e0ea3cbe0913d39803477945e9e5ec",
    minimal_actions: &actions([0, 1, 3, 4, 11, 12]),
    modes: &[0, 1],
    difficulties: &[0, 1, 2, 3],
    left_controller: ControllerKind::Paddles,
    right_controller: ControllerKind::Paddles,
    swap_paddles: true,
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::ram(0x96, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let (computer, player) = (m.int(13), m.int(14));
    s.score_to(player - computer);
    s.terminal = computer == 21 || player == 21;
}
