//! Wizard of Wor (CBS Electronics, 1982).
//! Score: BCD 0x86 (low), 0x88 (8,000 and up drop 8,000), times 100. Lives in the low
//! nibble of 0x8D, read only while bit 0 of 0xD7 is clear; over with none and 0xF4 reading
//! 0xF8. Stella swaps the ports.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "wizard_of_wor",
    md5_hex: "7e8aa18bc9502eb57daaf5e7c1e94da7",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 10, 11, 12, 13]),
    difficulties: &[0, 1],
    swap_ports: true,
    initial: State::lives(3),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    let mut score = m.bcd2(0x86, 0x88);
    if score >= 8000 {
        score -= 8000;
    }
    s.score_to(score * 100);
    let lives = i32::from(m.byte(0x8D) & 0x0F);
    s.terminal = lives == 0 && m.byte(0xF4) == 0xF8;
    if m.byte(0xD7) & 0x01 == 0 {
        s.lives = lives;
    }
}
