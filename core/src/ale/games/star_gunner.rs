//! Star Gunner (Telesys, 1982).
//! Score: four digits in the low nibbles of 0x83 (units) .. 0x86, 0xA a blank, times 100.
//! Lives in 0x87, over at 0; reported as 5 until the counter has once read 5. Modes 0..3
//! in 0xF4 (15 frames per press).

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "star_gunner",
    md5_hex: "a3c1c70024d7aabb41381adbfb6d3b25",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 1, 2, 3],
    initial: State::lives(5),
    mode_select: ModeSelect::ram(0xF4, 15),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.blank_digits(0x83, 4, 1) * 100);
    let lives = m.byte(0x87);
    s.terminal = lives == 0;
    s.started |= lives == 0x05;
    s.lives = if s.started { i32::from(lives & 0x0F) } else { 5 };
}
