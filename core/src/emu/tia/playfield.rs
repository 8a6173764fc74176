//! The playfield: a 20-bit picture, four pixels a bit, drawn over each 80-pixel half of
//! the line.
//!
//! PF0 supplies bits 4-7 (shown first, bit 4 leftmost), PF1 the next eight (bit 7
//! leftmost), PF2 the last eight (bit 0 leftmost). The right half repeats the left, or
//! with CTRLPF bit 0 mirrors it. The other CTRLPF bits ALE's games rely on: bit 1, score
//! mode (each half of the playfield in its player's colour), bit 2, priority (playfield
//! and ball above the players); bits 4-5 size the ball.
//!
//! As ALE's Stella 2.4.2 draws it, a PF0-PF2 write shows after a delay that depends on
//! the colour clock within the CPU cycle ([`super::tables::PF_DELAY`]), and a change of
//! reflection shows at once only when CTRLPF is written before the middle of the line
//! (colour clock 68 + 79); otherwise from the next line.

use super::HBLANK;
use super::tables::{PLAYFIELD, PlayfieldMask};

/// The playfield registers and what the drawing reads of them.
#[derive(Clone, Debug)]
pub struct Playfield {
    /// The picture: PF2 in bits 19..12, PF1 in 11..4, PF0 (its upper nibble) in 3..0.
    pub(super) bits: u32,
    /// The last CTRLPF written.
    ctrlpf: u8,
    /// CTRLPF's score and priority bits, in the layout `tables::PRIORITY` is indexed by.
    pub(super) priority: u8,
    /// The picture bit each column shows (reflected or not), by picture byte.
    pub(super) mask: &'static PlayfieldMask,
}

impl Default for Playfield {
    fn default() -> Self {
        Self::new()
    }
}

impl Playfield {
    /// The power-on state: empty, not reflected, no score mode or priority.
    pub const fn new() -> Self {
        Playfield {
            bits: 0,
            ctrlpf: 0,
            priority: 0,
            mask: &PLAYFIELD[0],
        }
    }

    /// Whether any bit of the picture is set.
    #[inline]
    pub fn on(&self) -> bool {
        self.bits != 0
    }

    /// Whether the playfield covers visible column `x` (0..160).
    pub fn covers(&self, x: usize) -> bool {
        let [m0, m1, m2] = self.mask;
        shows(self.picture_bytes(), [m0[x], m1[x], m2[x]])
    }

    /// The picture's three bytes (bits 0..8, 8..16, 16..20), which the playfield's mask
    /// (one of [`PLAYFIELD`]) selects from.
    #[inline(always)]
    pub fn picture_bytes(&self) -> [u8; 3] {
        let [b0, b1, b2, _] = self.bits.to_le_bytes();
        [b0, b1, b2]
    }

    #[inline]
    pub fn pf0(&mut self, value: u8) {
        self.bits = (self.bits & 0x000f_fff0) | u32::from(value >> 4);
    }

    #[inline]
    pub fn pf1(&mut self, value: u8) {
        self.bits = (self.bits & 0x000f_f00f) | (u32::from(value) << 4);
    }

    #[inline]
    pub fn pf2(&mut self, value: u8) {
        self.bits = (self.bits & 0x0000_0fff) | (u32::from(value) << 12);
    }

    /// Whether writing `value` to PF0 changes the picture.
    #[inline]
    pub fn pf0_changes(&self, value: u8) -> bool {
        self.bits & 0x0f != u32::from(value >> 4)
    }

    #[inline]
    pub fn pf1_changes(&self, value: u8) -> bool {
        (self.bits >> 4) & 0xff != u32::from(value)
    }

    #[inline]
    pub fn pf2_changes(&self, value: u8) -> bool {
        self.bits >> 12 != u32::from(value)
    }

    /// CTRLPF written at colour clock `hpos` of the line (the ball takes its size from it
    /// separately).
    #[inline]
    pub fn ctrlpf(&mut self, value: u8, hpos: i32) {
        self.ctrlpf = value;
        self.priority = (value & 0x06) << 5;
        if hpos < HBLANK + 79 {
            self.mask = &PLAYFIELD[usize::from(value & 1)];
        }
    }

    /// Whether the line is reflected as CTRLPF says (not so after a write late in a line
    /// changed the reflection, until the line is over).
    #[inline]
    pub fn reflection_follows_ctrlpf(&self) -> bool {
        core::ptr::eq(self.mask, &PLAYFIELD[usize::from(self.ctrlpf & 1)])
    }

    /// The line is over: the next one is reflected as CTRLPF says.
    #[inline]
    pub fn end_of_line(&mut self) {
        self.mask = &PLAYFIELD[usize::from(self.ctrlpf & 1)];
    }

    /// Fills `px` (starting at visible column `hpos`) with `colors[half]` where the
    /// playfield shows in that half of the line and `bk` elsewhere.
    #[inline]
    pub fn paint(&self, px: &mut [u8], hpos: usize, colors: [u8; 2], bk: u8) {
        let picture = self.picture_bytes();
        let [m0, m1, m2] = self.mask;
        let split = 80usize.saturating_sub(hpos).min(px.len());
        let (left, right) = px.split_at_mut(split);
        for (half, (px, from)) in [(left, hpos), (right, hpos + split)]
            .into_iter()
            .enumerate()
        {
            let fg = colors[half];
            let masks = m0[from..].iter().zip(&m1[from..]).zip(&m2[from..]);
            for (p, ((m0, m1), m2)) in px.iter_mut().zip(masks) {
                *p = if shows(picture, [*m0, *m1, *m2]) {
                    fg
                } else {
                    bk
                };
            }
        }
    }
}

/// Whether a column shows the playfield: one of `masks` (the column's entries of a
/// [`PlayfieldMask`]) selects a set bit of `picture` ([`Playfield::picture_bytes`]).
#[inline(always)]
pub fn shows(picture: [u8; 3], masks: [u8; 3]) -> bool {
    (picture[0] & masks[0]) | (picture[1] & masks[1]) | (picture[2] & masks[2]) != 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emu::tia::tables::{PRIORITY_BIT, SCORE_BIT};

    /// The columns the playfield covers.
    fn columns(pf: &Playfield) -> [bool; 160] {
        core::array::from_fn(|x| pf.covers(x))
    }

    /// Exactly the columns `start..end` of each span.
    fn only(spans: &[(usize, usize)]) -> [bool; 160] {
        core::array::from_fn(|x| spans.iter().any(|&(start, end)| (start..end).contains(&x)))
    }

    fn reflected() -> Playfield {
        let mut pf = Playfield::new();
        pf.ctrlpf(0x01, 0);
        pf
    }

    #[test]
    fn pf0_shows_its_upper_nibble_low_bit_first() {
        let mut pf = Playfield::new();
        pf.pf0(0x10);
        assert_eq!(columns(&pf), only(&[(0, 4), (80, 84)]));
        pf.pf0(0x80);
        assert_eq!(columns(&pf), only(&[(12, 16), (92, 96)]));
        // The lower nibble is not part of the picture.
        pf.pf0(0x0f);
        assert!(!pf.on());
        assert_eq!(columns(&pf), [false; 160]);
    }

    #[test]
    fn pf1_shows_high_bit_first_and_pf2_low_bit_first() {
        let mut pf = Playfield::new();
        pf.pf1(0x80);
        assert_eq!(columns(&pf), only(&[(16, 20), (96, 100)]));
        pf.pf1(0x01);
        assert_eq!(columns(&pf), only(&[(44, 48), (124, 128)]));
        pf.pf1(0);
        pf.pf2(0x01);
        assert_eq!(columns(&pf), only(&[(48, 52), (128, 132)]));
        pf.pf2(0x80);
        assert_eq!(columns(&pf), only(&[(76, 80), (156, 160)]));
    }

    #[test]
    fn registers_fill_the_half_in_order() {
        let mut pf = Playfield::new();
        pf.pf0(0xf0);
        pf.pf1(0xff);
        pf.pf2(0xff);
        assert_eq!(columns(&pf), [true; 160]);
        pf.pf1(0);
        assert_eq!(columns(&pf), only(&[(0, 16), (48, 96), (128, 160)]));
    }

    #[test]
    fn reflection_mirrors_the_right_half() {
        let mut pf = reflected();
        pf.pf0(0x10);
        assert_eq!(columns(&pf), only(&[(0, 4), (156, 160)]));
        pf.pf0(0);
        pf.pf2(0x80);
        assert_eq!(columns(&pf), only(&[(76, 84)]));
        pf.pf2(0);
        pf.pf1(0x80);
        assert_eq!(columns(&pf), only(&[(16, 20), (140, 144)]));
        for value in [0x5a, 0x01, 0xc3] {
            pf.pf1(value);
            pf.pf2(!value);
            let c = columns(&pf);
            assert!((0..80).all(|x| c[x] == c[159 - x]));
        }
    }

    #[test]
    fn reflection_changes_mid_line_only_on_the_left_half() {
        let mut pf = Playfield::new();
        pf.pf0(0x10);
        pf.ctrlpf(0x01, HBLANK + 78);
        assert_eq!(columns(&pf), only(&[(0, 4), (156, 160)]));
        pf.ctrlpf(0x00, HBLANK + 79);
        assert_eq!(columns(&pf), only(&[(0, 4), (156, 160)]));
        pf.end_of_line();
        assert_eq!(columns(&pf), only(&[(0, 4), (80, 84)]));
    }

    #[test]
    fn ctrlpf_sets_score_and_priority() {
        let mut pf = Playfield::new();
        pf.ctrlpf(0x02, 0);
        assert_eq!(pf.priority, SCORE_BIT);
        pf.ctrlpf(0x04, 0);
        assert_eq!(pf.priority, PRIORITY_BIT);
        pf.ctrlpf(0x31, 0);
        assert_eq!(pf.priority, 0);
    }

    #[test]
    fn changes_tell_whether_a_write_alters_the_picture() {
        let mut pf = Playfield::new();
        pf.pf0(0xa5);
        pf.pf1(0x3c);
        pf.pf2(0x81);
        assert!(!pf.pf0_changes(0xa0));
        assert!(pf.pf0_changes(0xb5));
        assert!(!pf.pf1_changes(0x3c));
        assert!(pf.pf1_changes(0x3d));
        assert!(!pf.pf2_changes(0x81));
        assert!(pf.pf2_changes(0x80));
    }

    #[test]
    fn paint_colours_each_half() {
        let mut pf = Playfield::new();
        pf.pf0(0x10);
        let mut px = [0u8; 160];
        pf.paint(&mut px, 0, [2, 4], 6);
        assert_eq!(px[0..4], [2; 4]);
        assert_eq!(px[4..80], [6; 76]);
        assert_eq!(px[80..84], [4; 4]);
        // A span starting mid-line.
        let mut px = [0u8; 10];
        pf.paint(&mut px, 78, [2, 4], 6);
        assert_eq!(px, [6, 6, 4, 4, 4, 4, 6, 6, 6, 6]);
    }
}
