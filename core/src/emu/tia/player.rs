//! The players: an 8-pixel graphic (GRPx, bit 7 leftmost) in the player's colour,
//! repeated or stretched as NUSIZx bits 0-2 say.
//!
//! | NUSIZ | copies, pixels from the first | NUSIZ | copies            |
//! |-------|-------------------------------|-------|-------------------|
//! | 0     | one                           | 4     | 0, 64             |
//! | 1     | 0, 16                         | 5     | one, double width |
//! | 2     | 0, 32                         | 6     | 0, 32, 64         |
//! | 3     | 0, 16, 32                     | 7     | one, quad width   |
//!
//! The wide players start one pixel late. REFPx bit 3 mirrors the graphic. VDELPx bit 0
//! shows the delayed graphic instead: each GRPx write copies the *other* player's GRP
//! into its delayed register (GRP0 latches GRP1, GRP1 latches GRP0), which lets a
//! two-line kernel update both players on alternate lines.
//!
//! RESPx puts the first copy 5 pixels past the beam, or at column 3 when written during
//! horizontal blank. As ALE's Stella 2.4.2 draws it, the first copy is then not drawn on
//! the rest of the line unless the reset fell in the four clocks before a copy would
//! start; a reset that falls inside a copy lets that copy finish at the old position
//! first. HMOVE moves the player by HMPx. Any other change of position or size takes
//! effect at once, and every line starts again from the plain mask.

use super::moved;
use super::reset_column;
use super::tables::{Mask, PLAYER_MASK, REVERSED, reset_when};

/// Pixels past the beam at which RESPx starts the player.
const RESET_DELAY: i32 = 5;

/// A player's registers, its position, and what the drawing reads.
#[derive(Clone, Copy, Debug)]
pub struct Player {
    /// The column (0..160) of the left edge of its first copy.
    pub(super) pos: i16,
    /// NUSIZx bits 0-2.
    number: u8,
    /// HMPx's motion nibble.
    motion: u8,
    /// REFPx bit 3.
    reflect: bool,
    /// GRPx as last written.
    grp: u8,
    /// GRPx as the other player's last GRP write found it.
    delayed: u8,
    /// VDELPx bit 0.
    vdel: bool,
    /// The graphic drawn: `grp` or `delayed`, mirrored if reflected.
    pub(super) shown: u8,
    pub(super) mask: Mask,
    /// The first copy is hidden for the rest of the line (after a RESPx): `mask` is not
    /// the plain one of `pos` and `number`.
    first_hidden: bool,
}

/// A RESPx about to happen: where it puts the player, and where that falls among the
/// copies drawn at the old position ([`reset_when`]: -1 just before a copy, 1 inside one).
#[derive(Clone, Copy, Debug)]
pub struct Reset {
    pos: i16,
    lands: i8,
}

impl Reset {
    /// The reset falls inside a copy being drawn, which finishes at the old position
    /// (the caller draws up to 11 colour clocks on before applying it).
    #[inline]
    pub fn in_copy(self) -> bool {
        self.lands == 1
    }
}

impl Default for Player {
    fn default() -> Self {
        Self::new()
    }
}

impl Player {
    /// Power-on: at column 0, one copy, no graphic.
    pub fn new() -> Self {
        Player {
            pos: 0,
            number: 0,
            motion: 0,
            reflect: false,
            grp: 0,
            delayed: 0,
            vdel: false,
            shown: 0,
            mask: player_mask(0, false, 0),
            first_hidden: false,
        }
    }

    /// Whether any pixel of the shown graphic is set.
    #[inline]
    pub fn on(&self) -> bool {
        self.shown != 0
    }

    #[inline]
    pub fn nusiz(&mut self, value: u8) {
        self.number = value & 7;
        self.plain_mask();
    }

    /// Where RESPx written at colour clock `hpos` of the line puts the player.
    #[inline]
    pub fn reset_at(&self, hpos: i32) -> Reset {
        let pos = reset_column(hpos, RESET_DELAY);
        Reset {
            pos,
            lands: reset_when(self.number, self.pos, pos),
        }
    }

    /// RESPx, from [`Player::reset_at`].
    #[inline]
    pub fn resp(&mut self, reset: Reset) {
        self.pos = reset.pos;
        self.first_hidden = reset.lands != -1;
        self.mask = player_mask(reset.pos, self.first_hidden, self.number);
    }

    #[inline]
    pub fn refp(&mut self, value: u8) {
        let reflect = value & 0x08 != 0;
        if reflect != self.reflect {
            self.reflect = reflect;
            self.shown = REVERSED[usize::from(self.shown)];
        }
    }

    #[inline]
    pub fn grp(&mut self, value: u8) {
        self.grp = value;
        self.refresh_shown();
    }

    /// Whether writing `value` to GRPx changes the shown graphic.
    #[inline]
    pub fn grp_changes(&self, value: u8) -> bool {
        !self.vdel && value != self.grp
    }

    /// The other player's GRP was written: GRPx is copied into the delayed graphic.
    #[inline]
    pub fn latch_delayed(&mut self) {
        self.delayed = self.grp;
        self.refresh_shown();
    }

    /// GRPx, and whether the delayed graphic holds it already (so that latching it again
    /// changes nothing).
    #[inline]
    pub fn graphics(&self) -> (u8, bool) {
        (self.grp, self.delayed == self.grp)
    }

    /// Whether [`Player::latch_delayed`] would change the shown graphic.
    #[inline]
    pub fn latch_changes(&self) -> bool {
        self.vdel && self.delayed != self.grp
    }

    #[inline]
    pub fn vdelp(&mut self, value: u8) {
        self.vdel = value & 0x01 != 0;
        self.refresh_shown();
    }

    #[inline]
    pub fn hmp(&mut self, value: u8) {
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
        // (Most HMOVEs leave most objects where they are.)
        let by = i16::from(motion[usize::from(self.motion & 15)]);
        if by != 0 || self.first_hidden {
            self.pos = moved(self.pos, by);
            self.plain_mask();
        }
    }

    /// The line is over: the next one draws every copy again.
    #[inline]
    pub fn end_of_line(&mut self) {
        if self.first_hidden {
            self.plain_mask();
        }
    }

    /// Every copy drawn at `pos`.
    #[inline]
    fn plain_mask(&mut self) {
        self.first_hidden = false;
        self.mask = player_mask(self.pos, false, self.number);
    }

    /// The column of the centre of the first copy, where RESMPx leaves the missile.
    #[inline]
    pub fn middle(&self) -> i16 {
        let offset = match self.number {
            5 => 8,
            7 => 16,
            _ => 4,
        };
        (self.pos + offset) % 160
    }

    #[inline]
    fn refresh_shown(&mut self) {
        let g = if self.vdel { self.delayed } else { self.grp };
        self.shown = if self.reflect {
            REVERSED[usize::from(g)]
        } else {
            g
        };
    }
}

#[inline]
fn player_mask(pos: i16, suppress_first: bool, number: u8) -> Mask {
    // Masking the number (already 0..8) spares a bounds check.
    let row =
        &PLAYER_MASK[(pos & 3) as usize][usize::from(suppress_first)][usize::from(number & 7)];
    Mask::new(row, pos)
}

#[cfg(test)]
mod tests {
    use super::super::HBLANK;
    use super::super::tables::MOTION;
    use super::*;

    /// The columns the player draws a pixel at.
    fn columns(p: &Player) -> [bool; 160] {
        core::array::from_fn(|x| p.shown & p.mask.at(x) != 0)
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

    fn at(hpos: i32) -> Player {
        let mut p = Player::new();
        p.resp(p.reset_at(hpos));
        p.end_of_line();
        p.grp(0xff);
        p
    }

    #[test]
    fn resp_starts_five_pixels_past_the_beam() {
        let p = at(HBLANK + 20);
        assert_eq!(p.pos, 25);
        assert_eq!(columns(&p), copies(&[25], 8));
        assert_eq!(at(HBLANK + 156).pos, 1);
        // During horizontal blank: column 3.
        assert_eq!(at(0).pos, 3);
        assert_eq!(at(HBLANK - 1).pos, 3);
    }

    #[test]
    fn nusiz_copies_and_widths() {
        let cases: [(u8, &[usize], usize); 8] = [
            (0, &[40], 8),
            (1, &[40, 56], 8),
            (2, &[40, 72], 8),
            (3, &[40, 56, 72], 8),
            (4, &[40, 104], 8),
            (5, &[41], 16),
            (6, &[40, 72, 104], 8),
            (7, &[41], 32),
        ];
        let mut p = at(HBLANK + 35);
        for (nusiz, starts, width) in cases {
            // The missile bits of NUSIZ do not matter.
            p.nusiz(nusiz | 0x30);
            assert_eq!(columns(&p), copies(starts, width), "NUSIZ {nusiz}");
        }
        // Copies wrap around the right edge.
        p.nusiz(6);
        p.resp(p.reset_at(HBLANK + 115));
        p.end_of_line();
        assert_eq!(columns(&p), copies(&[120, 152, 184], 8));
    }

    #[test]
    fn graphic_bits_msb_first_and_reflected() {
        let mut p = at(HBLANK + 5);
        p.grp(0x81 | 0x40);
        let drawn: [bool; 8] = core::array::from_fn(|k| columns(&p)[10 + k]);
        assert_eq!(drawn, [true, true, false, false, false, false, false, true]);
        p.refp(0x08);
        let drawn: [bool; 8] = core::array::from_fn(|k| columns(&p)[10 + k]);
        assert_eq!(drawn, [true, false, false, false, false, false, true, true]);
        // Writing GRP while reflected shows the new graphic reflected.
        p.grp(0x80);
        assert_eq!(columns(&p), copies(&[17], 1));
        p.refp(0x00);
        assert_eq!(columns(&p), copies(&[10], 1));
        // A double-width player shows each bit twice.
        p.nusiz(5);
        assert_eq!(columns(&p), copies(&[11], 2));
    }

    #[test]
    fn vdelp_shows_what_the_other_grp_write_latched() {
        let mut p = Player::new();
        p.grp(0x0f);
        p.vdelp(0x01);
        assert_eq!(p.shown, 0);
        assert!(!p.grp_changes(0x33));
        assert!(p.latch_changes());
        p.latch_delayed();
        assert_eq!(p.shown, 0x0f);
        p.grp(0xf0);
        assert_eq!(p.shown, 0x0f);
        p.vdelp(0x00);
        assert_eq!(p.shown, 0xf0);
        assert!(!p.latch_changes());
        assert!(p.grp_changes(0x33));
        assert!(!p.grp_changes(0xf0));
    }

    #[test]
    fn hmove_moves_by_hmp() {
        let mut p = at(HBLANK + 45);
        assert_eq!(p.pos, 50);
        p.hmp(0x10);
        p.hmove(&MOTION[0]);
        assert_eq!(p.pos, 49);
        p.hmp(0x80);
        p.hmove(&MOTION[0]);
        assert_eq!(p.pos, 57);
        assert_eq!(columns(&p), copies(&[57], 8));
        p.hmclr();
        p.hmove(&MOTION[0]);
        assert_eq!(p.pos, 57);
        // Past the right edge.
        p.resp(p.reset_at(HBLANK + 150));
        p.hmp(0x80);
        p.hmove(&MOTION[0]);
        assert_eq!(p.pos, 3);
    }

    #[test]
    fn reset_hides_the_first_copy_for_the_rest_of_the_line() {
        let mut p = at(HBLANK + 35);
        p.nusiz(1);
        // Anywhere but just before a copy: the new first copy waits for the next line.
        let r = p.reset_at(HBLANK + 95);
        assert!(!r.in_copy());
        p.resp(r);
        assert_eq!(p.pos, 100);
        assert_eq!(columns(&p), copies(&[116], 8));
        p.end_of_line();
        assert_eq!(columns(&p), copies(&[100, 116], 8));
        // Just before a copy (old copies at 100 and 116): drawn at once.
        let r = p.reset_at(HBLANK + 112);
        assert!(!r.in_copy());
        p.resp(r);
        assert_eq!(columns(&p), copies(&[117, 133], 8));
        // Inside a copy: the caller lets it finish first.
        assert!(p.reset_at(HBLANK + 118).in_copy());
    }

    #[test]
    fn hmove_without_motion_draws_every_copy_again() {
        let mut p = at(HBLANK + 35);
        p.nusiz(1);
        p.resp(p.reset_at(HBLANK + 95));
        assert_eq!(columns(&p), copies(&[116], 8));
        p.hmclr();
        p.hmove(&MOTION[0]);
        assert_eq!(p.pos, 100);
        assert_eq!(columns(&p), copies(&[100, 116], 8));
        // And the plain mask stays so through the next line and HMOVE.
        p.end_of_line();
        p.hmove(&MOTION[0]);
        assert_eq!(columns(&p), copies(&[100, 116], 8));
    }
}
