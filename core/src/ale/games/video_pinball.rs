//! Video Pinball (Atari, 1980).
//! Score: BCD 0xB0 (low), 0xB2, 0xB4. Over when bit 0 of 0xAF is set; lives: 4 plus the
//! extra ball (bit 0 of 0xA8) minus the balls played (bits 0-2 of 0x99). Modes 0, 2 in
//! 0xC1.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "video_pinball",
    md5_hex: "107cc025334211e6d29da0b6be46aec7",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 10, 11, 12]),
    modes: &[0, 2],
    difficulties: &[0, 1],
    initial: State::lives(3),
    mode_select: ModeSelect::ram(0xC1, 2),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd3(0xB0, 0xB2, 0xB4));
    s.terminal = m.byte(0xAF) & 0x01 != 0;
    s.lives = 4 + i32::from(m.byte(0xA8) & 0x01) - i32::from(m.byte(0x99) & 0x07);
}
