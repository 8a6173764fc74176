//! Casino (Atari, 1979).
//! Paddles. Chips: BCD 0x95 (low), 0x8C; the game kind in 0xD4 (also the mode: 0, 2, 3).
//! Poker (3): reward every change, over once chips are won and 0x9E reads 0xAA. Others:
//! the reward only changes while input is enabled (bit 7 of 0xD3 clear); over when broke
//! or when a bet (BCD 0x9E) is placed with input disabled. Starting actions: 60 NOOPs,
//! FIRE twice.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "casino",
    md5_hex: "b816296311019ab69a21cb9e9e235d12",
    minimal_actions: &actions([0, 1, 2, 5]),
    modes: &[0, 2, 3],
    difficulties: &[0, 1, 2, 3],
    left_controller: ControllerKind::Paddles,
    starting_actions: &[(Input::Player(Action::Noop), 60), (Input::Player(Action::Fire), 2)],
    mode_select: ModeSelect::ram(0xD4, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let score = m.bcd2(0x95, 0x8C);
    if m.byte(0xD4) == 3 {
        s.reward = score - s.score;
        s.terminal = score > 0 && m.byte(0x9E) == 0xAA;
    } else {
        let input_disabled = m.byte(0xD3) & 0x80 != 0;
        if !input_disabled {
            s.reward = score - s.score;
        }
        s.terminal = score == 0 || (m.bcd(0x9E) > 0 && input_disabled);
    }
    s.score = score;
}
