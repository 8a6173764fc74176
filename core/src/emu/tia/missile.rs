//! The missiles: a line of 1, 2, 4 or 8 pixels (NUSIZx bits 4-5) in its player's colour,
//! repeated in the copies its player's NUSIZx number asks for (one, two or three, 16, 32
//! or 64 pixels apart; the wide-player numbers 5 and 7 have one copy).
//!
//! A missile shows while ENAMx bit 1 is set and RESMPx bit 1 is clear. RESMPx locks it to
//! its player: hidden while set, and on clearing it moves to the player's centre. RESMx
//! puts it 4 pixels past the beam, or at column 2 when written during horizontal blank
//! (ALE moves it elsewhere for two exact timings after HMOVE, see `Tia::resm0`); HMOVE
//! moves it by HMMx.
//!
//! ALE also models a TIA bug Cosmic Ark's starfield uses: after HMM0 is changed from 7 to
//! 6 exactly 21 CPU cycles after an HMOVE, missile 0 keeps moving at the end of every
//! line until the next HMOVE, left by 33, 0, 17 and 18 pixels in turn; on the line after
//! the 33-pixel step its size has bit 0 set, after the 0 step it is hidden.

use super::player::Player;
use super::tables::{MISSILE_MASK, Mask};
use super::{moved, reset_column};

/// Pixels past the beam at which RESMx starts the missile.
const RESET_DELAY: i32 = 4;

/// A missile's registers, its position, and the mask it draws from.
#[derive(Clone, Copy, Debug)]
pub struct Missile {
    /// The column (0..160) of the left edge of its first copy.
    pub(super) pos: i16,
    /// NUSIZx bits 0-2: the copies.
    number: u8,
    /// NUSIZx bits 4-5: log2 of the width.
    size: u8,
    /// HMMx's motion nibble.
    motion: u8,
    /// ENAMx bit 1.
    enabled: bool,
    /// RESMPx bit 1.
    locked: bool,
    pub(super) mask: Mask,
    /// ALE's Cosmic Ark motion is on, and on which line of its four-line cycle.
    cosmic_ark: bool,
    cosmic_line: u32,
}

impl Default for Missile {
    fn default() -> Self {
        Self::new()
    }
}

impl Missile {
    /// Power-on: at column 0, one copy, one pixel wide, disabled.
    pub fn new() -> Self {
        Missile {
            pos: 0,
            number: 0,
            size: 0,
            motion: 0,
            enabled: false,
            locked: false,
            mask: missile_mask(0, 0, 0),
            cosmic_ark: false,
            cosmic_line: 0,
        }
    }

    /// Whether the missile shows (ENAMx and not locked to its player).
    #[inline]
    pub fn on(&self) -> bool {
        self.enabled && !self.locked
    }

    #[inline]
    pub fn nusiz(&mut self, value: u8) {
        self.number = value & 7;
        self.size = (value & 0x30) >> 4;
        self.refresh_mask();
    }

    /// RESMx written at colour clock `hpos` of the line.
    #[inline]
    pub fn resm(&mut self, hpos: i32) {
        self.move_to(reset_column(hpos, RESET_DELAY));
    }

    /// Puts the missile at column `pos`.
    #[inline]
    pub fn move_to(&mut self, pos: i16) {
        self.pos = pos;
        self.refresh_mask();
    }

    #[inline]
    pub fn enam(&mut self, value: u8) {
        self.enabled = value & 0x02 != 0;
    }

    /// Whether writing `value` to ENAMx changes whether the missile shows.
    #[inline]
    pub fn enam_changes(&self, value: u8) -> bool {
        !self.locked && (value & 0x02 != 0) != self.enabled
    }

    /// RESMPx: bit 1 locks the missile to `player`; unlocking moves it to the centre of
    /// the player's first copy.
    #[inline]
    pub fn resmp(&mut self, value: u8, player: &Player) {
        let lock = value & 0x02 != 0;
        if self.locked && !lock {
            self.move_to(player.middle());
        }
        self.locked = lock;
    }

    #[inline]
    pub fn hmm(&mut self, value: u8) {
        self.motion = value >> 4;
    }

    /// HMMx's motion nibble.
    pub fn motion(&self) -> u8 {
        self.motion
    }

    /// HMCLR: no motion.
    #[inline]
    pub fn hmclr(&mut self) {
        self.motion = 0;
    }

    /// HMOVE, with `motion` the pixels each motion nibble moves by at this time. It also
    /// ends the Cosmic Ark motion.
    #[inline]
    pub fn hmove(&mut self, motion: &[i8; 16]) {
        // (The mask is a function of the position but for Cosmic Ark's motion.)
        let by = i16::from(motion[usize::from(self.motion & 15)]);
        if by != 0 || self.cosmic_ark {
            self.move_to(moved(self.pos, by));
            self.cosmic_ark = false;
        }
    }

    /// Starts ALE's Cosmic Ark motion (see the module docs).
    pub fn start_cosmic_ark(&mut self) {
        self.cosmic_ark = true;
        self.cosmic_line = 0;
    }

    /// The line is over: the Cosmic Ark motion, if on, takes its step.
    #[inline]
    pub fn end_of_line(&mut self) {
        if self.cosmic_ark {
            const STEP: [i16; 4] = [18, 33, 0, 17];
            self.cosmic_line = (self.cosmic_line + 1) & 3;
            let pos = moved(self.pos, -STEP[self.cosmic_line as usize]);
            self.pos = pos;
            self.mask = match self.cosmic_line {
                1 => missile_mask(pos, self.number, self.size | 1),
                2 => Mask::EMPTY,
                _ => missile_mask(pos, self.number, self.size),
            };
        }
    }

    #[inline]
    fn refresh_mask(&mut self) {
        self.mask = missile_mask(self.pos, self.number, self.size);
    }
}

#[inline]
fn missile_mask(pos: i16, number: u8, size: u8) -> Mask {
    let row = &MISSILE_MASK[(pos & 3) as usize][usize::from(number & 7)][usize::from(size & 3)];
    Mask::new(row, pos)
}

#[cfg(test)]
mod tests {
    use super::super::HBLANK;
    use super::super::tables::MOTION;
    use super::*;

    /// The columns the missile covers.
    fn columns(m: &Missile) -> [bool; 160] {
        core::array::from_fn(|x| m.mask.at(x) != 0)
    }

    /// `width` pixels from each of `starts`, wrapping at 160.
    fn copies(starts: &[usize], width: usize) -> [bool; 160] {
        let mut c = [false; 160];
        for &s in starts {
            for k in 0..width {
                c[(s + k) % 160] = true;
            }
        }
        c
    }

    #[test]
    fn resm_starts_four_pixels_past_the_beam() {
        let mut m = Missile::new();
        m.resm(HBLANK + 10);
        assert_eq!(m.pos, 14);
        assert_eq!(columns(&m), copies(&[14], 1));
        m.resm(HBLANK + 159);
        assert_eq!(m.pos, 3);
        m.resm(HBLANK - 1);
        assert_eq!(m.pos, 2);
    }

    #[test]
    fn nusiz_sets_width_and_copies() {
        let mut m = Missile::new();
        m.resm(HBLANK + 6);
        for (size, width) in [(0x00, 1), (0x10, 2), (0x20, 4), (0x30, 8)] {
            let cases: [(u8, &[usize]); 8] = [
                (0, &[10]),
                (1, &[10, 26]),
                (2, &[10, 42]),
                (3, &[10, 26, 42]),
                (4, &[10, 74]),
                (5, &[10]),
                (6, &[10, 42, 74]),
                (7, &[10]),
            ];
            for (number, starts) in cases {
                m.nusiz(size | number);
                assert_eq!(
                    columns(&m),
                    copies(starts, width),
                    "NUSIZ {:#04x}",
                    size | number
                );
            }
        }
        // Copies wrap around the right edge.
        m.nusiz(0x16);
        m.move_to(150);
        assert_eq!(columns(&m), copies(&[150, 182, 214], 2));
    }

    #[test]
    fn shows_when_enabled_and_not_locked() {
        let mut m = Missile::new();
        assert!(!m.on());
        assert!(m.enam_changes(0x02));
        m.enam(0x02);
        assert!(m.on());
        let p = Player::new();
        m.resmp(0x02, &p);
        assert!(!m.on());
        // Locked, ENAMx changes nothing shown.
        assert!(!m.enam_changes(0x00));
        m.resmp(0x00, &p);
        assert!(m.on());
    }

    #[test]
    fn unlocking_resmp_centres_the_missile_on_its_player() {
        let mut p = Player::new();
        p.resp(p.reset_at(HBLANK + 15));
        assert_eq!(p.pos, 20);
        for (nusiz, centre) in [(0x00, 24), (0x03, 24), (0x05, 28), (0x07, 36)] {
            p.nusiz(nusiz);
            let mut m = Missile::new();
            m.resmp(0x02, &p);
            assert_eq!(m.pos, 0, "locking does not move it");
            m.resmp(0x00, &p);
            assert_eq!(m.pos, centre, "NUSIZ {nusiz:#04x}");
        }
    }

    #[test]
    fn hmove_moves_by_hmm() {
        let mut m = Missile::new();
        m.resm(HBLANK + 96);
        m.hmm(0x70);
        m.hmove(&MOTION[0]);
        assert_eq!(m.pos, 93);
        m.hmm(0x90);
        m.hmove(&MOTION[0]);
        assert_eq!(m.pos, 100);
        m.move_to(158);
        m.hmove(&MOTION[0]);
        assert_eq!(m.pos, 5);
        // HMOVE late in the line moves less (here: not at all).
        m.hmove(&MOTION[30]);
        assert_eq!(m.pos, 5);
    }

    #[test]
    fn cosmic_ark_motion_steps_each_line_until_hmove() {
        let mut m = Missile::new();
        m.move_to(100);
        m.start_cosmic_ark();
        let mut seen = [(0i16, 0usize); 5];
        for s in seen.iter_mut() {
            m.end_of_line();
            *s = (m.pos, columns(&m).iter().filter(|&&c| c).count());
        }
        assert_eq!(seen, [(67, 2), (67, 0), (50, 1), (32, 1), (159, 2)]);
        m.hmove(&MOTION[0]);
        m.end_of_line();
        assert_eq!(m.pos, 159);
        assert_eq!(columns(&m), copies(&[159], 1));
    }
}
