//! Lookup tables of the TIA as ALE's Stella 2.4.2 draws it, built at compile time.
//!
//! Object masks are 320 entries wide: an object at position `pos` is drawn at screen
//! column `hpos` from `mask[(160 - (pos & !3)) + hpos]` of the table for `pos & 3`,
//! so one table per two-bit alignment covers every position and the wrap at 160. Every
//! mask ends in [`GROUP`] zero entries, so that the drawing can read a group of columns
//! from any visible column on.

use super::regs::*;

/// Columns the drawing evaluates at a time (see `Tia::covered_pixels`); the masks carry
/// that many zero entries past their end, so a group starting at any column can be read
/// whole.
pub const GROUP: usize = 16;

/// Entries of a playfield mask: 160 columns and a group's padding.
pub const PF_MASK_LEN: usize = 160 + GROUP;

/// Entries of an object mask row: 320 columns and a group's padding.
pub const MASK_ROW_LEN: usize = 320 + GROUP;

/// The playfield bit each visible column shows, for the non-reflected `[0]` and reflected
/// `[1]` right half. The bit is one of the 20-bit `PF` image (PF2 in 19..12, PF1 in 11..4,
/// PF0 in 3..0), split by the image's three bytes: `[reflect][byte][x]` is the bit of
/// image byte `byte` that column `x` shows, 0 in the other two bytes (and in the padding
/// past column 160). A column's test is three byte operations, which vectorise where a
/// test of the 20-bit word does not.
pub static PLAYFIELD: [PlayfieldMask; 2] = playfield_table();

/// One of [`PLAYFIELD`]'s masks.
pub type PlayfieldMask = [[u8; PF_MASK_LEN]; 3];

/// `[align][size][x]`: 1 where the ball covers.
pub static BALL_MASK: [[MaskRow; 4]; 4] = ball_table();

/// `[align][nusiz number][size][x]`: 1 where a missile copy covers.
pub static MISSILE_MASK: [[[MaskRow; 4]; 8]; 4] = missile_table();

/// `[align][suppress first copy][nusiz number][x]`: the GRP bit each column shows.
pub static PLAYER_MASK: [[[MaskRow; 8]; 2]; 4] = player_table();

/// The nonzero entries of a 320-entry mask as a bitmap (bit `x % 64` of word `x / 64`),
/// so the pixels an object may cover in a span can be found a word at a time.
pub type CoverBits = [u64; 5];

/// One object mask: what each entry shows, and the same as a cover bitmap.
#[derive(Debug)]
pub struct MaskRow {
    pub px: [u8; MASK_ROW_LEN],
    pub cover: CoverBits,
    /// The row's number in [`PLAYER_PLANES`], or [`NO_PLANES`] (a missile's or the
    /// ball's row, whose entries are 0 or 1).
    planes: u8,
}

const NO_PLANES: u8 = u8::MAX;

impl MaskRow {
    pub const EMPTY: MaskRow = MaskRow {
        px: [0; MASK_ROW_LEN],
        cover: [0; 5],
        planes: NO_PLANES,
    };

    const fn new(row: [u8; 320]) -> MaskRow {
        let cover = cover_bits(&row);
        let mut px = [0; MASK_ROW_LEN];
        let mut x = 0;
        while x < 320 {
            px[x] = row[x];
            x += 1;
        }
        MaskRow {
            px,
            cover,
            planes: NO_PLANES,
        }
    }

    /// The entries that show some bit of `graphic`, as a bitmap: from the row's planes
    /// for a player's row, else entry by entry.
    #[inline]
    fn shows(&self, graphic: u8) -> CoverBits {
        let mut bits = [0u64; 5];
        if let Some(planes) = PLAYER_PLANES.get(usize::from(self.planes)) {
            let mut rest = graphic;
            while rest != 0 {
                let plane = &planes[rest.trailing_zeros() as usize];
                for (b, p) in bits.iter_mut().zip(plane) {
                    *b |= p;
                }
                rest &= rest - 1;
            }
        } else {
            for (x, &entry) in self.px[..320].iter().enumerate() {
                if entry & graphic != 0 {
                    bits[x / 64] |= 1 << (x % 64);
                }
            }
        }
        bits
    }
}

const fn cover_bits(row: &[u8; 320]) -> CoverBits {
    let mut bits = [0u64; 5];
    let mut x = 0;
    while x < 320 {
        if row[x] != 0 {
            bits[x / 64] |= 1 << (x % 64);
        }
        x += 1;
    }
    bits
}

/// For each of [`PLAYER_MASK`]'s 64 rows (`MaskRow::planes`), one bitmap per GRP bit of
/// the entries that show it, so that the pixels one graphic draws can be put together a
/// word at a time.
static PLAYER_PLANES: [[CoverBits; 8]; 64] = {
    let t = player_table();
    let mut planes = [[[0u64; 5]; 8]; 64];
    let mut row = 0;
    while row < 64 {
        let mask = &t[row / 16][row / 8 % 2][row % 8];
        let n = mask.planes as usize;
        let mut x = 0;
        while x < 320 {
            let mut bit = 0;
            while bit < 8 {
                if mask.px[x] & (1 << bit) != 0 {
                    planes[n][bit][x / 64] |= 1 << (x % 64);
                }
                bit += 1;
            }
            x += 1;
        }
        row += 1;
    }
    planes
};

/// Which part of a mask table an object draws from: the row for its position's alignment,
/// and the offset that puts the position at visible column 0.
#[derive(Clone, Copy)]
pub struct Mask {
    row: &'static MaskRow,
    base: usize,
}

/// The row by its address (the tables' rows are told apart so, not by their 320
/// entries).
impl core::fmt::Debug for Mask {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Mask")
            .field("row", &(self.row as *const MaskRow))
            .field("base", &self.base)
            .finish()
    }
}

static NO_PIXELS: MaskRow = MaskRow::EMPTY;

impl Mask {
    /// Draws nothing.
    pub const EMPTY: Mask = Mask {
        row: &NO_PIXELS,
        base: 0,
    };

    /// `row` (from the table for alignment `pos & 3`) placed at column `pos` (0..160).
    #[inline(always)]
    pub fn new(row: &'static MaskRow, pos: i16) -> Mask {
        Mask {
            row,
            base: 160 - (pos & 0xfc) as usize,
        }
    }

    /// The entry for visible column `hpos` (0..160).
    #[inline(always)]
    pub fn at(&self, hpos: usize) -> u8 {
        self.row.px[self.base + hpos]
    }

    /// The entries for visible columns `hpos..hpos + GROUP` (`hpos` < 160).
    #[inline(always)]
    pub fn group(&self, hpos: usize) -> &[u8; GROUP] {
        let at = self.base + hpos;
        self.row.px[at..at + GROUP].try_into().unwrap()
    }

    /// The entries from visible column `hpos` (0..160) to the row's end: at least the
    /// rest of the line.
    #[inline(always)]
    pub fn entries_from(&self, hpos: usize) -> &'static [u8] {
        &self.row.px[self.base + hpos..]
    }

    /// The columns `hpos..hpos + len` that may draw, as a bitmap from bit 0.
    #[inline(always)]
    pub fn cover(&self, hpos: usize, len: usize) -> [u64; 3] {
        cover_window(&self.row.cover, self.base + hpos, len)
    }
}

/// The pixels a player's mask draws for one graphic, over the mask's whole row: kept
/// with the row and graphic they came from, and put together again only when either
/// changes (a kernel changes the graphic about once a line, and draws several spans of
/// each line).
#[derive(Clone, Copy, Debug)]
pub struct GraphicBits {
    row: &'static MaskRow,
    graphic: u8,
    bits: CoverBits,
}

impl GraphicBits {
    pub const EMPTY: GraphicBits = GraphicBits {
        row: &NO_PIXELS,
        graphic: 0,
        bits: [0; 5],
    };

    /// The columns `hpos..hpos + len` where `mask` shows a bit of `graphic`, as a bitmap
    /// from bit 0.
    #[inline(always)]
    pub fn window(&mut self, mask: &Mask, graphic: u8, hpos: usize, len: usize) -> [u64; 3] {
        if !core::ptr::eq(self.row, mask.row) || self.graphic != graphic {
            *self = GraphicBits {
                row: mask.row,
                graphic,
                bits: mask.row.shows(graphic),
            };
        }
        cover_window(&self.bits, mask.base + hpos, len)
    }
}

/// The columns (0..160) showing each bit of the 20-bit playfield picture, not reflected
/// `[0]` and reflected `[1]`, as [`PLAYFIELD`] selects them.
static PLAYFIELD_PLANES: [[[u64; 3]; 20]; 2] = {
    let words = playfield_words();
    let mut t = [[[0u64; 3]; 20]; 2];
    let mut reflect = 0;
    while reflect < 2 {
        let mut x = 0;
        while x < 160 {
            let bit = words[reflect][x].trailing_zeros() as usize;
            t[reflect][bit][x / 64] |= 1 << (x % 64);
            x += 1;
        }
        reflect += 1;
    }
    t
};

/// The columns the playfield covers, kept with the picture and mask they came from.
#[derive(Clone, Copy, Debug)]
pub struct PlayfieldBits {
    reflect: bool,
    picture: u32,
    bits: [u64; 3],
}

impl PlayfieldBits {
    pub const EMPTY: PlayfieldBits = PlayfieldBits {
        reflect: false,
        picture: 0,
        bits: [0; 3],
    };

    /// The columns `hpos..hpos + len` where `picture` (20 bits) shows through `mask`
    /// (one of [`PLAYFIELD`]), as a bitmap from bit 0.
    #[inline(always)]
    pub fn window(
        &mut self,
        mask: &'static PlayfieldMask,
        picture: u32,
        hpos: usize,
        len: usize,
    ) -> [u64; 3] {
        let reflect = !core::ptr::eq(mask, &PLAYFIELD[0]);
        if self.reflect != reflect || self.picture != picture {
            let mut bits = [0u64; 3];
            let mut rest = picture;
            while rest != 0 {
                let plane = &PLAYFIELD_PLANES[usize::from(reflect)][rest.trailing_zeros() as usize];
                for (b, p) in bits.iter_mut().zip(plane) {
                    *b |= p;
                }
                rest &= rest - 1;
            }
            *self = PlayfieldBits {
                reflect,
                picture,
                bits,
            };
        }
        cover_window(&self.bits, hpos, len)
    }
}

/// Bits `start..start + len` (`len` <= 160) of a cover bitmap, from bit 0 of the result.
#[inline]
pub fn cover_window(bits: &[u64], start: usize, len: usize) -> [u64; 3] {
    let (word, shift) = (start / 64, start % 64);
    let at = |i: usize| bits.get(i).copied().unwrap_or(0);
    let mut out = [0u64; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let lo = at(word + k);
        *o = if shift == 0 {
            lo
        } else {
            (lo >> shift) | (at(word + k + 1) << (64 - shift))
        };
        let keep = len.saturating_sub(64 * k).min(64);
        if keep < 64 {
            *o &= (1u64 << keep) - 1;
        }
    }
    out
}

/// `[right half][objects | score | priority]`: which colour register a pixel shows
/// (0 = COLUBK, 1 = COLUPF, 2 = COLUP0, 3 = COLUP1).
pub static PRIORITY: [[u8; 256]; 2] = priority_table();

pub const P0_BIT: u8 = 0x01;
pub const M0_BIT: u8 = 0x02;
pub const P1_BIT: u8 = 0x04;
pub const M1_BIT: u8 = 0x08;
pub const BL_BIT: u8 = 0x10;
pub const PF_BIT: u8 = 0x20;
pub const SCORE_BIT: u8 = 0x40;
pub const PRIORITY_BIT: u8 = 0x80;

/// Colour clocks a write waits before it takes effect on the picture, per register.
/// `-1` marks PF0-PF2, whose delay depends on the position within the CPU cycle.
pub const WRITE_DELAY: [i8; 64] = {
    let mut d = [0i8; 64];
    d[VBLANK] = 1;
    d[NUSIZ0] = 8;
    d[NUSIZ1] = 8;
    d[REFP0] = 1;
    d[REFP1] = 1;
    d[PF0] = -1;
    d[PF1] = -1;
    d[PF2] = -1;
    d[RESM0] = 8;
    d[RESM1] = 8;
    d[GRP0] = 1;
    d[GRP1] = 1;
    d
};

/// Playfield write delay by `(colour clock within the line / 3) & 3`.
pub const PF_DELAY: [i32; 4] = [4, 5, 2, 3];

/// CPU cycles within a line (0..76) at which HMOVE starts the 8-pixel blank.
pub const fn hmove_blanks_at(cycle: usize) -> bool {
    cycle <= 20 || cycle == 75
}

/// How far HMOVE moves an object, by the CPU cycle within the line (0..76) at which it is
/// written and the object's HMxx nibble (0..15, the register's upper four bits). During
/// horizontal blank the full motion applies; written late in a line, only part of it.
pub static MOTION: [[i8; 16]; 76] = motion_table();

const fn motion_table() -> [[i8; 16]; 76] {
    // Full motion for nibble n: n = 0..7 moves left by n, n = 8..15 moves right by 16 - n.
    const FULL: [i8; 16] = [0, -1, -2, -3, -4, -5, -6, -7, 8, 7, 6, 5, 4, 3, 2, 1];
    let mut t = [[0i8; 16]; 76];
    // Rows that are not the plain full motion or zero, as ALE tabulates them.
    const EARLY: [[i8; 16]; 17] = [
        [0, -1, -2, -3, -4, -5, -6, -6, 8, 7, 6, 5, 4, 3, 2, 1], // cycle 4
        [0, -1, -2, -3, -4, -5, -5, -5, 8, 7, 6, 5, 4, 3, 2, 1], // 5
        [0, -1, -2, -3, -4, -5, -5, -5, 8, 7, 6, 5, 4, 3, 2, 1], // 6
        [0, -1, -2, -3, -4, -4, -4, -4, 8, 7, 6, 5, 4, 3, 2, 1], // 7
        [0, -1, -2, -3, -3, -3, -3, -3, 8, 7, 6, 5, 4, 3, 2, 1], // 8
        [0, -1, -2, -2, -2, -2, -2, -2, 8, 7, 6, 5, 4, 3, 2, 1], // 9
        [0, -1, -2, -2, -2, -2, -2, -2, 8, 7, 6, 5, 4, 3, 2, 1], // 10
        [0, -1, -1, -1, -1, -1, -1, -1, 8, 7, 6, 5, 4, 3, 2, 1], // 11
        [0, 0, 0, 0, 0, 0, 0, 0, 8, 7, 6, 5, 4, 3, 2, 1],        // 12
        [1, 1, 1, 1, 1, 1, 1, 1, 8, 7, 6, 5, 4, 3, 2, 1],        // 13
        [1, 1, 1, 1, 1, 1, 1, 1, 8, 7, 6, 5, 4, 3, 2, 1],        // 14
        [2, 2, 2, 2, 2, 2, 2, 2, 8, 7, 6, 5, 4, 3, 2, 2],        // 15
        [3, 3, 3, 3, 3, 3, 3, 3, 8, 7, 6, 5, 4, 3, 3, 3],        // 16
        [4, 4, 4, 4, 4, 4, 4, 4, 8, 7, 6, 5, 4, 4, 4, 4],        // 17
        [4, 4, 4, 4, 4, 4, 4, 4, 8, 7, 6, 5, 4, 4, 4, 4],        // 18
        [5, 5, 5, 5, 5, 5, 5, 5, 8, 7, 6, 5, 5, 5, 5, 5],        // 19
        [6, 6, 6, 6, 6, 6, 6, 6, 8, 7, 6, 6, 6, 6, 6, 6],        // 20
    ];
    const LATE: [[i8; 16]; 20] = [
        [0, 0, 0, 0, 0, 0, 0, -1, 0, 0, 0, 0, 0, 0, 0, 0], // cycle 55
        [0, 0, 0, 0, 0, 0, -1, -2, 0, 0, 0, 0, 0, 0, 0, 0], // 56
        [0, 0, 0, 0, 0, -1, -2, -3, 0, 0, 0, 0, 0, 0, 0, 0], // 57
        [0, 0, 0, 0, 0, -1, -2, -3, 0, 0, 0, 0, 0, 0, 0, 0], // 58
        [0, 0, 0, 0, -1, -2, -3, -4, 0, 0, 0, 0, 0, 0, 0, 0], // 59
        [0, 0, 0, -1, -2, -3, -4, -5, 0, 0, 0, 0, 0, 0, 0, 0], // 60
        [0, 0, -1, -2, -3, -4, -5, -6, 0, 0, 0, 0, 0, 0, 0, 0], // 61
        [0, 0, -1, -2, -3, -4, -5, -6, 0, 0, 0, 0, 0, 0, 0, 0], // 62
        [0, -1, -2, -3, -4, -5, -6, -7, 0, 0, 0, 0, 0, 0, 0, 0], // 63
        [-1, -2, -3, -4, -5, -6, -7, -8, 0, 0, 0, 0, 0, 0, 0, 0], // 64
        [-2, -3, -4, -5, -6, -7, -8, -9, 0, 0, 0, 0, 0, 0, 0, -1], // 65
        [-2, -3, -4, -5, -6, -7, -8, -9, 0, 0, 0, 0, 0, 0, 0, -1], // 66
        [-3, -4, -5, -6, -7, -8, -9, -10, 0, 0, 0, 0, 0, 0, -1, -2], // 67
        [-4, -5, -6, -7, -8, -9, -10, -11, 0, 0, 0, 0, 0, -1, -2, -3], // 68
        [
            -5, -6, -7, -8, -9, -10, -11, -12, 0, 0, 0, 0, -1, -2, -3, -4,
        ], // 69
        [
            -5, -6, -7, -8, -9, -10, -11, -12, 0, 0, 0, 0, -1, -2, -3, -4,
        ], // 70
        [
            -6, -7, -8, -9, -10, -11, -12, -13, 0, 0, 0, -1, -2, -3, -4, -5,
        ], // 71
        [
            -7, -8, -9, -10, -11, -12, -13, -14, 0, 0, -1, -2, -3, -4, -5, -6,
        ], // 72
        [
            -8, -9, -10, -11, -12, -13, -14, -15, 0, -1, -2, -3, -4, -5, -6, -7,
        ], // 73
        [
            -8, -9, -10, -11, -12, -13, -14, -15, 0, -1, -2, -3, -4, -5, -6, -7,
        ], // 74
    ];
    let mut c = 0;
    while c < 76 {
        t[c] = if c < 4 || c == 75 {
            FULL
        } else if c <= 20 {
            EARLY[c - 4]
        } else if c >= 55 && c <= 74 {
            LATE[c - 55]
        } else {
            [0; 16]
        };
        c += 1;
    }
    t
}

/// Left half: PF0 (register bits 4..7 = image bits 0..3), PF1 MSB first, PF2 LSB first.
const fn pf_left(x: usize) -> u32 {
    if x < 16 {
        1 << (x / 4)
    } else if x < 48 {
        0x800 >> ((x - 16) / 4)
    } else {
        0x1000 << ((x - 48) / 4)
    }
}

/// [`PLAYFIELD`] as 20-bit words.
const fn playfield_words() -> [[u32; 160]; 2] {
    let mut t = [[0u32; 160]; 2];
    let mut x = 0;
    while x < 160 {
        t[0][x] = if x < 80 { pf_left(x) } else { pf_left(x - 80) };
        // Reflected right half: PF2 MSB first, then PF1 LSB first, then PF0 high to low.
        t[1][x] = if x < 80 {
            pf_left(x)
        } else if x < 112 {
            0x80000 >> ((x - 80) / 4)
        } else if x < 144 {
            0x10 << ((x - 112) / 4)
        } else {
            0x8 >> ((x - 144) / 4)
        };
        x += 1;
    }
    t
}

const fn playfield_table() -> [PlayfieldMask; 2] {
    let words = playfield_words();
    let mut t = [[[0u8; PF_MASK_LEN]; 3]; 2];
    let mut reflect = 0;
    while reflect < 2 {
        let mut x = 0;
        while x < 160 {
            let w = words[reflect][x];
            let mut byte = 0;
            while byte < 3 {
                t[reflect][byte][x] = (w >> (8 * byte)) as u8;
                byte += 1;
            }
            x += 1;
        }
        reflect += 1;
    }
    t
}

/// Rotates an alignment-0 mask right by `align` into the table for that alignment.
const fn align_row(row0: &[u8; 320], align: usize) -> MaskRow {
    let mut out = [0u8; 320];
    let mut x = 0;
    while x < 320 {
        out[x] = row0[(x + 320 - align) % 320];
        x += 1;
    }
    MaskRow::new(out)
}

/// Fills 160 columns of a mask from copies at `offsets` of `width` pixels (value 1), and
/// mirrors them into the wrap-around half.
const fn copies_row(offsets: &[usize], width: usize) -> [u8; 320] {
    let mut row = [0u8; 320];
    let mut i = 0;
    while i < offsets.len() {
        let mut k = 0;
        while k < width {
            row[(offsets[i] + k) % 160] = 1;
            k += 1;
        }
        i += 1;
    }
    let mut x = 0;
    while x < 160 {
        row[x + 160] = row[x];
        x += 1;
    }
    row
}

/// Copy offsets of each NUSIZ number for missiles (players use the same spacing;
/// numbers 5 and 7 are one wide copy).
const fn copy_offsets(number: usize) -> &'static [usize] {
    match number {
        1 => &[0, 16],
        2 => &[0, 32],
        3 => &[0, 16, 32],
        4 => &[0, 64],
        6 => &[0, 32, 64],
        _ => &[0],
    }
}

const fn ball_table() -> [[MaskRow; 4]; 4] {
    let mut t = [const { [MaskRow::EMPTY; 4] }; 4];
    let mut size = 0;
    while size < 4 {
        let row0 = copies_row(&[0], 1 << size);
        let mut align = 0;
        while align < 4 {
            t[align][size] = align_row(&row0, align);
            align += 1;
        }
        size += 1;
    }
    t
}

const fn missile_table() -> [[[MaskRow; 4]; 8]; 4] {
    let mut t = [const { [const { [MaskRow::EMPTY; 4] }; 8] }; 4];
    let mut number = 0;
    while number < 8 {
        let mut size = 0;
        while size < 4 {
            let row0 = copies_row(copy_offsets(number), 1 << size);
            let mut align = 0;
            while align < 4 {
                t[align][number][size] = align_row(&row0, align);
                align += 1;
            }
            size += 1;
        }
        number += 1;
    }
    t
}

const fn player_table() -> [[[MaskRow; 8]; 2]; 4] {
    let mut t = [const { [const { [MaskRow::EMPTY; 8] }; 2] }; 4];
    let mut suppress = 0;
    while suppress < 2 {
        let mut number = 0;
        while number < 8 {
            let mut row = [0u8; 320];
            match number {
                // One double- or quad-width copy, one pixel late; GRP bits from MSB.
                5 | 7 => {
                    let scale = if number == 5 { 2 } else { 4 };
                    if suppress == 0 {
                        let mut x = 1;
                        while x <= 8 * scale {
                            row[x] = 0x80 >> ((x - 1) / scale);
                            x += 1;
                        }
                    }
                }
                _ => {
                    let offsets = copy_offsets(number);
                    let mut i = if suppress == 1 { 1 } else { 0 };
                    while i < offsets.len() {
                        let mut k = 0;
                        while k < 8 {
                            row[offsets[i] + k] = 0x80 >> k;
                            k += 1;
                        }
                        i += 1;
                    }
                }
            }
            let mut x = 0;
            while x < 160 {
                row[x + 160] = row[x];
                x += 1;
            }
            let mut align = 0;
            while align < 4 {
                t[align][suppress][number] = align_row(&row, align);
                t[align][suppress][number].planes = (16 * align + 8 * suppress + number) as u8;
                align += 1;
            }
            number += 1;
        }
        suppress += 1;
    }
    t
}

/// Where a player reset lands relative to the copies of a player at `old`: 1 inside a
/// copy's pixels, -1 in the four clocks before a copy starts, 0 elsewhere.
pub fn reset_when(number: u8, old: i16, new: i16) -> i8 {
    let d = (new - old).rem_euclid(160) as usize;
    let (offsets, width): (&[usize], usize) = match number & 7 {
        5 => (&[0], 16),
        7 => (&[0], 32),
        n => (copy_offsets(n as usize), 8),
    };
    for &off in offsets {
        if d >= off && d < off + 4 {
            return -1;
        }
        if d >= off + 4 && d < off + 4 + width {
            return 1;
        }
    }
    0
}

const fn priority_table() -> [[u8; 256]; 2] {
    let mut t = [[0u8; 256]; 2];
    let mut half = 0;
    while half < 2 {
        let mut e = 0;
        while e < 256 {
            let bits = e as u8;
            let p0 = bits & (P0_BIT | M0_BIT) != 0;
            let p1 = bits & (P1_BIT | M1_BIT) != 0;
            let bl = bits & BL_BIT != 0;
            let pf = bits & PF_BIT != 0;
            t[half][e] = if bits & PRIORITY_BIT != 0 {
                // Playfield and ball above players; score mode is ignored.
                if pf || bl {
                    1
                } else if p0 {
                    2
                } else if p1 {
                    3
                } else {
                    0
                }
            } else {
                // Players above playfield and ball. In score mode the playfield takes the
                // colour of the player of its half, and left-half playfield hides player 1.
                let mut c = if bl { 1 } else { 0 };
                if pf {
                    c = if bits & SCORE_BIT != 0 {
                        if half == 0 { 2 } else { 3 }
                    } else {
                        1
                    };
                }
                if p1 {
                    c = if c != 2 { 3 } else { 2 };
                }
                if p0 {
                    c = 2;
                }
                c
            };
            e += 1;
        }
        half += 1;
    }
    t
}

/// Each byte with its bits in reverse order (REFPx); a load is cheaper than the bit
/// shuffle x86 needs for `u8::reverse_bits`.
pub static REVERSED: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = (i as u8).reverse_bits();
        i += 1;
    }
    t
};

#[cfg(test)]
mod tests {
    use super::*;

    /// The image bit column `x` shows, from the three bytes of [`PLAYFIELD`].
    fn playfield_bit(reflect: usize, x: usize) -> u32 {
        let [b0, b1, b2] = PLAYFIELD[reflect].map(|byte| u32::from(byte[x]));
        b0 | b1 << 8 | b2 << 16
    }

    #[test]
    fn playfield_covers_every_bit_four_times_per_half() {
        for reflect in 0..2 {
            let mut count = [0u32; 20];
            for x in 0..80 {
                let bit = playfield_bit(reflect, x);
                assert_eq!(bit.count_ones(), 1);
                count[bit.trailing_zeros() as usize] += 1;
            }
            assert!(count.iter().all(|&c| c == 4));
            // No column of the padding shows anything.
            assert!((160..PF_MASK_LEN).all(|x| playfield_bit(reflect, x) == 0));
        }
        // Reflected right half mirrors the left half.
        for x in 80..160 {
            assert_eq!(playfield_bit(1, x), playfield_bit(1, 159 - x));
        }
    }

    #[test]
    fn reset_when_has_whole_regions() {
        for number in 0..8u8 {
            for old in 0..160i16 {
                let (mut delay, mut shown) = (0, 0);
                for new in 0..160 {
                    match reset_when(number, old, new) {
                        -1 => delay += 1,
                        1 => shown += 1,
                        _ => {}
                    }
                }
                assert_eq!(delay % 4, 0);
                assert_eq!(shown % 8, 0);
            }
        }
    }

    #[test]
    fn cover_windows_match_the_masks() {
        let row = &PLAYER_MASK[2][0][3].px;
        let bits = PLAYER_MASK[2][0][3].cover;
        for start in [0usize, 1, 63, 64, 100, 159, 160, 200, 319] {
            for len in [0usize, 1, 5, 64, 65, 100, 160] {
                let w = cover_window(&bits, start, len);
                for i in 0..160 {
                    let want = i < len && start + i < 320 && row[start + i] != 0;
                    assert_eq!(
                        w[i / 64] >> (i % 64) & 1 == 1,
                        want,
                        "start {start} len {len} i {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn every_players_row_shows_a_graphic_from_its_planes_as_entry_by_entry() {
        let rows = PLAYER_MASK.iter().flatten().flatten();
        for (n, row) in rows.enumerate() {
            assert_eq!(usize::from(row.planes), n);
            for graphic in 0..=255u8 {
                let mut want = [0u64; 5];
                for x in 0..320 {
                    if row.px[x] & graphic != 0 {
                        want[x / 64] |= 1 << (x % 64);
                    }
                }
                assert_eq!(row.shows(graphic), want, "row {n}, graphic {graphic:#04x}");
            }
        }
        // A missile's row has no planes: entry by entry.
        let missile = &MISSILE_MASK[1][2][3];
        assert_eq!(missile.planes, NO_PLANES);
        assert_eq!(missile.shows(0xff), missile.cover);
    }

    #[test]
    fn double_width_player_is_one_pixel_late() {
        let row = &PLAYER_MASK[0][0][5].px;
        assert_eq!(row[0], 0);
        assert_eq!(row[1], 0x80);
        assert_eq!(row[2], 0x80);
        assert_eq!(row[16], 0x01);
        assert_eq!(row[17], 0);
    }
}
