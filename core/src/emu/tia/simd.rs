//! A drawn span's pixels with AVX-512 (F, BW and VBMI), 64 columns to a register.
//!
//! A byte test of an object's mask entries (against a player's graphic; a missile's or
//! the ball's against themselves; the playfield's three rows against its picture
//! bytes) gives a bit mask of the columns it shows at, what `ShownObjects::at` finds 16
//! columns at a time. Added into bytes, the six masks give each column's objects
//! ([`super::PF_BIT`], ...) as a 6-bit index, which byte permutes (`vpermb`) turn into
//! a colour: the priority row of the span's playfield settings
//! ([`super::tables::PRIORITY`], 64 entries from `prio`) is mapped through the four
//! colours once per span and half of the line, and a column then costs one permute per
//! half and a blend. The six masks also give the span's collisions.
//!
//! `unsafe` is confined here: the `#[target_feature]` function is only called through
//! [`paint`], which [`available`] guards and which checks the slices' lengths; its
//! loads and stores are masked to them.
#![allow(unsafe_code)]

/// Whether [`paint`] can run: the CPU has AVX-512 F, BW and VBMI, and the OS saves the
/// ZMM state (see [`crate::util::cpu`]).
#[inline(always)]
pub fn available() -> bool {
    crate::util::cpu::features().avx512_vbmi
}

/// What shows at each column of a span, as the mask tables give it (the slices start at
/// the span's first column and reach at least to its end): each player's entries and
/// shown graphic, each missile's and the ball's entries and whether it is enabled, the
/// playfield's three mask rows and picture bytes.
// (Read only by the x86_64 kernel; elsewhere `paint` paints nothing.)
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub struct Span<'a> {
    pub players: [(&'a [u8], u8); 2],
    pub movers: [(&'a [u8], bool); 3],
    pub playfield: ([&'a [u8]; 3], [u8; 3]),
}

/// Colours `px` (at most 160 pixels) from what `span` shows: pixel `i` gets
/// `colors[tables[right][objects | prio]]`, `right` from pixel `middle` on. Returns the
/// bitmaps of the pixels each object shows at, by the number of its bit (P0, M0, P1, M1,
/// BL, PF, then two empty ones), or None, painting nothing, when [`available`] is not.
#[inline(always)]
pub fn paint(
    px: &mut [u8],
    span: &Span,
    tables: [&[u8; 256]; 2],
    prio: u8,
    colors: [u8; 4],
    middle: usize,
) -> Option<[[u64; 3]; 8]> {
    #[cfg(target_arch = "x86_64")]
    {
        let len = px.len();
        let long_enough = |e: &[u8]| e.len() >= len;
        if available()
            && len <= 192
            && span.players.iter().all(|p| long_enough(p.0))
            && span.movers.iter().all(|m| long_enough(m.0))
            && span.playfield.0.iter().all(|r| long_enough(r))
        {
            // SAFETY: `available` saw AVX-512 F, BW and VBMI with the ZMM state saved;
            // every slice holds at least the `len` entries the function reads (masked
            // loads of pixels `0..len`) and `px` the `len` it stores.
            return Some(unsafe { x86::paint(px, span, tables, prio, colors, middle) });
        }
    }
    let _ = (px, span, tables, prio, colors, middle);
    None
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Span;
    use core::arch::x86_64::*;

    #[target_feature(enable = "avx512f,avx512bw,avx512vbmi")]
    pub unsafe fn paint(
        px: &mut [u8],
        span: &Span,
        tables: [&[u8; 256]; 2],
        prio: u8,
        colors: [u8; 4],
        middle: usize,
    ) -> [[u64; 3]; 8] {
        let prio = usize::from(prio & 0xc0);
        let palette = _mm512_castsi128_si512(_mm_cvtsi32_si128(i32::from_le_bytes(colors)));
        // SAFETY: `prio` is at most 192, so 64 bytes from it stay in the 256-byte rows.
        let (left, right) = unsafe {
            (
                _mm512_loadu_si512(tables[0].as_ptr().add(prio).cast()),
                _mm512_loadu_si512(tables[1].as_ptr().add(prio).cast()),
            )
        };
        // Objects to colours, for each half: the palette entry of the priority's slot.
        let left = _mm512_permutexvar_epi8(left, palette);
        let right = _mm512_permutexvar_epi8(right, palette);
        let [(p0, grp0), (p1, grp1)] = span.players;
        let [(m0, m0_on), (m1, m1_on), (bl, bl_on)] = span.movers;
        let (pf, picture) = span.playfield;
        let (grp0, grp1) = (_mm512_set1_epi8(grp0 as i8), _mm512_set1_epi8(grp1 as i8));
        let picture = picture.map(|b| _mm512_set1_epi8(b as i8));
        let len = px.len();
        let mut shows = [[0u64; 3]; 8];
        let mut w = 0;
        while 64 * w < len {
            let from = 64 * w;
            let n = len - from;
            let part = if n >= 64 { !0u64 } else { (1u64 << n) - 1 };
            // SAFETY: the masked loads read entries `from..len` of slices `len` long.
            let load =
                |e: &[u8]| unsafe { _mm512_maskz_loadu_epi8(part, e.as_ptr().add(from).cast()) };
            let mover = |e: &[u8], on: bool| {
                if on {
                    let v = load(e);
                    _mm512_test_epi8_mask(v, v)
                } else {
                    0
                }
            };
            let objects = [
                _mm512_test_epi8_mask(load(p0), grp0),
                mover(m0, m0_on),
                _mm512_test_epi8_mask(load(p1), grp1),
                mover(m1, m1_on),
                mover(bl, bl_on),
                _mm512_test_epi8_mask(load(pf[0]), picture[0])
                    | _mm512_test_epi8_mask(load(pf[1]), picture[1])
                    | _mm512_test_epi8_mask(load(pf[2]), picture[2]),
            ];
            let mut on = _mm512_setzero_si512();
            for (k, &bits) in objects.iter().enumerate() {
                on = _mm512_mask_add_epi8(on, bits, on, _mm512_set1_epi8(1 << k));
                shows[k][w] = bits;
            }
            let right_half = if middle <= from {
                !0u64
            } else if middle >= from + 64 {
                0
            } else {
                !0u64 << (middle - from)
            };
            let c = _mm512_mask_blend_epi8(
                right_half,
                _mm512_permutexvar_epi8(on, left),
                _mm512_permutexvar_epi8(on, right),
            );
            // SAFETY: the mask stores only pixels `from..len` of `px`.
            unsafe { _mm512_mask_storeu_epi8(px.as_mut_ptr().add(from).cast(), part, c) };
            w += 1;
        }
        shows
    }
}
