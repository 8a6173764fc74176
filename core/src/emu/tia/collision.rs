//! Collision detection: for each of the 15 pairs of its six objects (players, missiles,
//! ball, playfield) the TIA latches whether both drew the same pixel, until CXCLR clears
//! every latch. The eight read registers CXM0P..CXPPMM report two latches each, in data
//! bits 7 and 6 (CXBLPF only bit 7).
//!
//! A latch is set only where a pixel is drawn: not in horizontal blank, not under VBLANK.

use super::regs::*;
use super::tables::{BL_BIT, M0_BIT, M1_BIT, P0_BIT, P1_BIT, PF_BIT};

/// The collision latches: bit 7 of read register `r` is latch bit `2 r + 1`, bit 6 is
/// latch bit `2 r`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Collision {
    latches: u16,
}

impl Collision {
    /// No collisions (power-on and CXCLR).
    pub const fn new() -> Self {
        Collision { latches: 0 }
    }

    /// Latches `bits` (from [`LATCHES`]).
    #[inline(always)]
    pub fn latch(&mut self, bits: u16) {
        self.latches |= bits;
    }

    /// Which of latches `bits` are clear.
    #[inline(always)]
    pub fn clear(&self, bits: u16) -> u16 {
        bits & !self.latches
    }

    /// CXCLR: clears every latch.
    #[inline]
    pub fn cxclr(&mut self) {
        self.latches = 0;
    }

    /// Bits 7 and 6 of collision register `reg` (`CXM0P..=CXPPMM`).
    #[inline]
    pub fn read(&self, reg: usize) -> u8 {
        ((self.latches >> (2 * (reg & 7))) as u8 & 3) << 6
    }
}

/// The latch bit that reports a pair in data bit `bit` (7 or 6) of register `reg`.
const fn latch_bit(reg: usize, bit: usize) -> u16 {
    1 << (2 * reg + bit - 6)
}

/// Every pair of objects, with the latch that reports it.
const PAIRS: [(u8, u8, u16); 15] = [
    (M0_BIT, P1_BIT, latch_bit(CXM0P, 7)),
    (M0_BIT, P0_BIT, latch_bit(CXM0P, 6)),
    (M1_BIT, P0_BIT, latch_bit(CXM1P, 7)),
    (M1_BIT, P1_BIT, latch_bit(CXM1P, 6)),
    (P0_BIT, PF_BIT, latch_bit(CXP0FB, 7)),
    (P0_BIT, BL_BIT, latch_bit(CXP0FB, 6)),
    (P1_BIT, PF_BIT, latch_bit(CXP1FB, 7)),
    (P1_BIT, BL_BIT, latch_bit(CXP1FB, 6)),
    (M0_BIT, PF_BIT, latch_bit(CXM0FB, 7)),
    (M0_BIT, BL_BIT, latch_bit(CXM0FB, 6)),
    (M1_BIT, PF_BIT, latch_bit(CXM1FB, 7)),
    (M1_BIT, BL_BIT, latch_bit(CXM1FB, 6)),
    (BL_BIT, PF_BIT, latch_bit(CXBLPF, 7)),
    (P0_BIT, P1_BIT, latch_bit(CXPPMM, 7)),
    (M0_BIT, M1_BIT, latch_bit(CXPPMM, 6)),
];

/// The two objects of each latch bit's pair, by the number of their bit
/// (`tables::P0_BIT` is 0, ..., `PF_BIT` 5); 6 and 7 (no object) for bit 12, which
/// reports nothing.
pub static PAIR_OF_LATCH: [[usize; 2]; 16] = {
    let mut t = [[6, 7]; 16];
    let mut p = 0;
    while p < PAIRS.len() {
        let (a, b, bit) = PAIRS[p];
        t[bit.trailing_zeros() as usize] =
            [a.trailing_zeros() as usize, b.trailing_zeros() as usize];
        p += 1;
    }
    t
};

/// The latches a pixel sets, by the set of object bits (`tables::P0_BIT`...) drawn there.
pub static LATCHES: [u16; 64] = {
    let mut t = [0u16; 64];
    let mut objects = 0;
    while objects < 64 {
        let mut p = 0;
        while p < PAIRS.len() {
            let (a, b, bit) = PAIRS[p];
            if objects as u8 & a != 0 && objects as u8 & b != 0 {
                t[objects] |= bit;
            }
            p += 1;
        }
        objects += 1;
    }
    t
};

#[cfg(test)]
mod tests {
    use super::*;

    /// Every register's bits 7 and 6.
    fn registers(c: &Collision) -> [u8; 8] {
        core::array::from_fn(|reg| c.read(reg))
    }

    fn after(objects: &[u8]) -> [u8; 8] {
        let mut c = Collision::new();
        for &o in objects {
            c.latch(LATCHES[usize::from(o)]);
        }
        registers(&c)
    }

    #[test]
    fn one_object_alone_collides_with_nothing() {
        for bit in [P0_BIT, P1_BIT, M0_BIT, M1_BIT, BL_BIT, PF_BIT] {
            assert_eq!(LATCHES[usize::from(bit)], 0);
        }
    }

    #[test]
    fn each_pair_reports_in_its_register_bit() {
        let cases: [(u8, usize, u8); 15] = [
            (M0_BIT | P1_BIT, CXM0P, 0x80),
            (M0_BIT | P0_BIT, CXM0P, 0x40),
            (M1_BIT | P0_BIT, CXM1P, 0x80),
            (M1_BIT | P1_BIT, CXM1P, 0x40),
            (P0_BIT | PF_BIT, CXP0FB, 0x80),
            (P0_BIT | BL_BIT, CXP0FB, 0x40),
            (P1_BIT | PF_BIT, CXP1FB, 0x80),
            (P1_BIT | BL_BIT, CXP1FB, 0x40),
            (M0_BIT | PF_BIT, CXM0FB, 0x80),
            (M0_BIT | BL_BIT, CXM0FB, 0x40),
            (M1_BIT | PF_BIT, CXM1FB, 0x80),
            (M1_BIT | BL_BIT, CXM1FB, 0x40),
            (BL_BIT | PF_BIT, CXBLPF, 0x80),
            (P0_BIT | P1_BIT, CXPPMM, 0x80),
            (M0_BIT | M1_BIT, CXPPMM, 0x40),
        ];
        for (objects, reg, bit) in cases {
            let mut want = [0u8; 8];
            want[reg] = bit;
            assert_eq!(after(&[objects]), want, "objects {objects:#04x}");
        }
    }

    #[test]
    fn every_object_at_once_sets_all_fifteen_latches() {
        assert_eq!(
            after(&[0x3f]),
            [0xc0, 0xc0, 0xc0, 0xc0, 0xc0, 0xc0, 0x80, 0xc0]
        );
    }

    #[test]
    fn latches_hold_until_cxclr() {
        let mut c = Collision::new();
        c.latch(LATCHES[usize::from(P0_BIT | P1_BIT)]);
        // Later pixels without the pair do not clear it.
        c.latch(LATCHES[usize::from(P0_BIT)]);
        c.latch(LATCHES[usize::from(M1_BIT | BL_BIT)]);
        assert_eq!(registers(&c), [0, 0, 0, 0, 0, 0x40, 0, 0x80]);
        c.cxclr();
        assert_eq!(registers(&c), [0; 8]);
    }
}
