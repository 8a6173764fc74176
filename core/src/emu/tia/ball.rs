//! The ball: one line of 1, 2, 4 or 8 pixels (CTRLPF bits 4-5) in the playfield colour.
//!
//! It shows while ENABL bit 1 is set, or with VDELBL bit 0 the copy of ENABL that the last
//! GRP1 write latched (so a two-line kernel can update it on either line). RESBL puts it
//! 4 pixels past the beam, or at column 2 when written during horizontal blank (ALE moves
//! it elsewhere for a few exact timings after HMOVE, see `Tia::resbl`); HMOVE moves it by
//! HMBL.

use super::tables::{BALL_MASK, Mask};
use super::{moved, reset_column};

/// Pixels past the beam at which RESBL starts the ball.
const RESET_DELAY: i32 = 4;

/// The ball's registers, its position, and the mask it draws from.
#[derive(Clone, Copy, Debug)]
pub struct Ball {
    /// The column (0..160) of its left edge.
    pub(super) pos: i16,
    /// log2 of the width (CTRLPF bits 4-5).
    size: u8,
    /// HMBL's motion nibble.
    motion: u8,
    /// ENABL bit 1.
    enabled: bool,
    /// ENABL as the last GRP1 write found it.
    delayed: bool,
    /// VDELBL bit 0.
    vdel: bool,
    pub(super) mask: Mask,
}

impl Default for Ball {
    fn default() -> Self {
        Self::new()
    }
}

impl Ball {
    /// Power-on: at column 0, one pixel wide, disabled.
    pub fn new() -> Self {
        Ball {
            pos: 0,
            size: 0,
            motion: 0,
            enabled: false,
            delayed: false,
            vdel: false,
            mask: ball_mask(0, 0),
        }
    }

    /// Whether the ball shows (ENABL, or its delayed copy under VDELBL).
    #[inline]
    pub fn on(&self) -> bool {
        if self.vdel {
            self.delayed
        } else {
            self.enabled
        }
    }

    /// CTRLPF: the size bits.
    #[inline]
    pub fn ctrlpf(&mut self, value: u8) {
        self.size = (value & 0x30) >> 4;
        self.mask = ball_mask(self.pos, self.size);
    }

    /// RESBL written at colour clock `hpos` of the line.
    #[inline]
    pub fn resbl(&mut self, hpos: i32) {
        self.move_to(reset_column(hpos, RESET_DELAY));
    }

    /// Puts the ball at column `pos`.
    #[inline]
    pub fn move_to(&mut self, pos: i16) {
        self.pos = pos;
        self.mask = ball_mask(pos, self.size);
    }

    #[inline]
    pub fn enabl(&mut self, value: u8) {
        self.enabled = value & 0x02 != 0;
    }

    /// Whether writing `value` to ENABL changes whether the ball shows.
    #[inline]
    pub fn enabl_changes(&self, value: u8) -> bool {
        !self.vdel && (value & 0x02 != 0) != self.enabled
    }

    #[inline]
    pub fn vdelbl(&mut self, value: u8) {
        self.vdel = value & 0x01 != 0;
    }

    /// GRP1 was written: ENABL is copied into the delayed enable.
    #[inline]
    pub fn latch_delayed(&mut self) {
        self.delayed = self.enabled;
    }

    /// Whether the delayed enable holds ENABL already (so that latching it again changes
    /// nothing).
    #[inline]
    pub fn delayed_is_current(&self) -> bool {
        self.delayed == self.enabled
    }

    /// Whether [`Ball::latch_delayed`] would change whether the ball shows.
    #[inline]
    pub fn latch_changes(&self) -> bool {
        self.vdel && self.delayed != self.enabled
    }

    #[inline]
    pub fn hmbl(&mut self, value: u8) {
        self.motion = value >> 4;
    }

    /// HMCLR: no motion.
    #[inline]
    pub fn hmclr(&mut self) {
        self.motion = 0;
    }

    /// HMOVE, with `motion` the pixels each motion nibble moves by at this time.
    #[inline]
    pub fn hmove(&mut self, motion: &[i8; 16]) {
        let by = i16::from(motion[usize::from(self.motion & 15)]);
        if by != 0 {
            self.move_to(moved(self.pos, by));
        }
    }
}

#[inline]
fn ball_mask(pos: i16, size: u8) -> Mask {
    Mask::new(&BALL_MASK[(pos & 3) as usize][usize::from(size & 3)], pos)
}

#[cfg(test)]
mod tests {
    use super::super::HBLANK;
    use super::super::tables::MOTION;
    use super::*;

    /// The columns the ball covers.
    fn columns(b: &Ball) -> [bool; 160] {
        core::array::from_fn(|x| b.mask.at(x) != 0)
    }

    fn only(range: core::ops::Range<usize>) -> [bool; 160] {
        core::array::from_fn(|x| range.contains(&x) || range.contains(&(x + 160)))
    }

    #[test]
    fn resbl_starts_four_pixels_past_the_beam() {
        let mut b = Ball::new();
        b.resbl(HBLANK + 50);
        assert_eq!(b.pos, 54);
        assert_eq!(columns(&b), only(54..55));
        b.resbl(HBLANK + 157);
        assert_eq!(b.pos, 1);
        // During horizontal blank: column 2.
        b.resbl(10);
        assert_eq!(b.pos, 2);
    }

    #[test]
    fn ctrlpf_sizes_1_2_4_8() {
        let mut b = Ball::new();
        b.resbl(HBLANK + 26);
        for (ctrlpf, width) in [(0x00, 1), (0x10, 2), (0x20, 4), (0x31, 8)] {
            b.ctrlpf(ctrlpf);
            assert_eq!(columns(&b), only(30..30 + width), "CTRLPF {ctrlpf:#04x}");
        }
        // Wrapping past the right edge.
        b.resbl(HBLANK + 154);
        assert_eq!(columns(&b), only(158..166));
    }

    #[test]
    fn hmove_moves_by_hmbl() {
        let mut b = Ball::new();
        b.resbl(HBLANK + 40);
        // Upper nibble 1..7 moves left, 8..15 right (8 = 8 pixels, 15 = 1).
        b.hmbl(0x30);
        b.hmove(&MOTION[0]);
        assert_eq!(b.pos, 41);
        b.hmbl(0x80);
        b.hmove(&MOTION[0]);
        assert_eq!(b.pos, 49);
        assert_eq!(columns(&b), only(49..50));
        b.hmbl(0xf0);
        b.hmove(&MOTION[0]);
        assert_eq!(b.pos, 50);
        b.hmclr();
        b.hmove(&MOTION[0]);
        assert_eq!(b.pos, 50);
        // Across the left edge.
        b.move_to(2);
        b.hmbl(0x70);
        b.hmove(&MOTION[0]);
        assert_eq!(b.pos, 155);
    }

    #[test]
    fn vdelbl_shows_the_enable_grp1_latched() {
        let mut b = Ball::new();
        b.enabl(0x02);
        assert!(b.on());
        b.vdelbl(0x01);
        assert!(!b.on());
        assert!(b.latch_changes());
        b.latch_delayed();
        assert!(b.on());
        // With VDELBL, ENABL alone changes nothing shown until the next GRP1.
        assert!(!b.enabl_changes(0x00));
        b.enabl(0x00);
        assert!(b.on());
        b.latch_delayed();
        assert!(!b.on());
        b.vdelbl(0x00);
        assert!(b.enabl_changes(0x02));
        assert!(!b.enabl_changes(0xfd));
    }
}
