//! The screen as ALE hands it out: palette indices, greyscale, RGB.
//!
//! The console renders palette indices (the TIA colour registers with bit 0 cleared,
//! so normally even). ALE's NTSC "standard" palette has 256 entries: each even index is
//! one of the 128 NTSC colours, and the odd index after it is that colour's luminance as
//! a grey, `round(0.2989 R + 0.5870 G + 0.1140 B)` (`ColourPalette.cpp`).
//!
//! - `getScreen`: the indices as stored, 210 rows x 160 pixels ([`SCREEN_PIXELS`]).
//! - `getScreenRGB`: `palette[index]`, three bytes R, G, B per pixel, row-major
//!   (ale-py's shape (210, 160, 3)).
//! - `getScreenGrayscale`: the blue byte of `palette[index + 1]`, which for an even
//!   index is the grey of its colour. For an odd index ALE reads the next colour's blue
//!   byte; for 255 it reads past its table, and here gives 0 (the first entry of the PAL
//!   table that follows it in ALE's binary is black).

/// Pixels per row, rows (NTSC `Display.Height`) and pixels per frame of the TIA's
/// frame buffer, which the screen is.
pub use crate::emu::tia::{HEIGHT as SCREEN_HEIGHT, SCREEN_PIXELS, WIDTH as SCREEN_WIDTH};
/// Bytes of an RGB frame.
pub const SCREEN_RGB_BYTES: usize = SCREEN_PIXELS * 3;

/// The 128 NTSC colours as 0xRRGGBB, 16 hues of 8 luminances (ALE's standard NTSC
/// palette, even entries).
const NTSC_COLOURS: [u32; 128] = [
    0x000000, 0x4a4a4a, 0x6f6f6f, 0x8e8e8e, 0xaaaaaa, 0xc0c0c0, 0xd6d6d6, 0xececec, 0x484800,
    0x69690f, 0x86861d, 0xa2a22a, 0xbbbb35, 0xd2d240, 0xe8e84a, 0xfcfc54, 0x7c2c00, 0x904811,
    0xa26221, 0xb47a30, 0xc3903d, 0xd2a44a, 0xdfb755, 0xecc860, 0x901c00, 0xa33915, 0xb55328,
    0xc66c3a, 0xd5824a, 0xe39759, 0xf0aa67, 0xfcbc74, 0x940000, 0xa71a1a, 0xb83232, 0xc84848,
    0xd65c5c, 0xe46f6f, 0xf08080, 0xfc9090, 0x840064, 0x97197a, 0xa8308f, 0xb846a2, 0xc659b3,
    0xd46cc3, 0xe07cd2, 0xec8ce0, 0x500084, 0x68199a, 0x7d30ad, 0x9246c0, 0xa459d0, 0xb56ce0,
    0xc57cee, 0xd48cfc, 0x140090, 0x331aa3, 0x4e32b5, 0x6848c6, 0x7f5cd5, 0x956fe3, 0xa980f0,
    0xbc90fc, 0x000094, 0x181aa7, 0x2d32b8, 0x4248c8, 0x545cd6, 0x656fe4, 0x7580f0, 0x8490fc,
    0x001c88, 0x183b9d, 0x2d57b0, 0x4272c2, 0x548ad2, 0x65a0e1, 0x75b5ef, 0x84c8fc, 0x003064,
    0x185080, 0x2d6d98, 0x4288b0, 0x54a0c5, 0x65b7d9, 0x75cceb, 0x84e0fc, 0x004030, 0x18624e,
    0x2d8169, 0x429e82, 0x54b899, 0x65d1ae, 0x75e7c2, 0x84fcd4, 0x004400, 0x1a661a, 0x328432,
    0x48a048, 0x5cba5c, 0x6fd26f, 0x80e880, 0x90fc90, 0x143c00, 0x355f18, 0x527e2d, 0x6e9c42,
    0x87b754, 0x9ed065, 0xb4e775, 0xc8fc84, 0x303800, 0x505916, 0x6d762b, 0x88923e, 0xa0ab4f,
    0xb7c25f, 0xccd86e, 0xe0ec7c, 0x482c00, 0x694d14, 0x866a26, 0xa28638, 0xbb9f47, 0xd2b656,
    0xe8cc63, 0xfce070,
];

/// Luminance of a colour with ALE's weights, rounded half up (all weighted sums are
/// positive, so this is C's `round`).
const fn luminance(rgb: u32) -> u8 {
    let r = ((rgb >> 16) & 0xFF) as f64;
    let g = ((rgb >> 8) & 0xFF) as f64;
    let b = (rgb & 0xFF) as f64;
    let y = r * 0.2989 + g * 0.5870 + b * 0.1140;
    (y + 0.5) as u8
}

const fn build_palette() -> [u32; 256] {
    let mut p = [0u32; 256];
    let mut i = 0;
    while i < 128 {
        let c = NTSC_COLOURS[i];
        let y = luminance(c) as u32;
        p[2 * i] = c;
        p[2 * i + 1] = (y << 16) | (y << 8) | y;
        i += 1;
    }
    p
}

const fn build_grey() -> [u8; 256] {
    let mut g = [0u8; 256];
    let mut i = 0;
    while i < 255 {
        g[i] = (NTSC_PALETTE[i + 1] & 0xFF) as u8;
        i += 1;
    }
    // g[255] stays 0: see the module docs.
    g
}

/// ALE's 256-entry NTSC palette, 0xRRGGBB.
pub const NTSC_PALETTE: [u32; 256] = build_palette();

/// What `getScreenGrayscale` makes of each index.
static GREY: [u8; 256] = build_grey();

/// The RGB bytes `getScreenRGB` gives for one palette index.
#[inline]
pub fn rgb_of(index: u8) -> [u8; 3] {
    let c = NTSC_PALETTE[usize::from(index)];
    [(c >> 16) as u8, (c >> 8) as u8, c as u8]
}

/// The grey byte `getScreenGrayscale` gives for one palette index.
#[inline]
pub fn grey_of(index: u8) -> u8 {
    GREY[usize::from(index)]
}

/// `getScreenGrayscale`: the grey of each palette index of `indices` into `out`, as far
/// as both reach. With AVX-512 VBMI, 64 pixels a step: the table's four 64-byte quarters
/// in four registers, two two-register byte permutes (`vpermi2b`, indices 0..127 of each
/// half) and a blend on each index's bit 7; else one look-up a pixel.
pub fn grey_into(indices: &[u8], out: &mut [u8]) {
    let n = indices.len().min(out.len());
    let (indices, out) = (&indices[..n], &mut out[..n]);
    #[cfg(target_arch = "x86_64")]
    if crate::util::cpu::features().avx512_vbmi {
        // SAFETY: the CPU has AVX-512 F, BW and VBMI with the ZMM state saved, and the
        // kernel's loads and stores are masked to the two slices, of the same length.
        #[allow(unsafe_code)]
        unsafe {
            grey_vbmi(indices, out)
        };
        return;
    }
    for (o, &i) in out.iter_mut().zip(indices) {
        *o = grey_of(i);
    }
}

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
#[target_feature(enable = "avx512f,avx512bw,avx512vbmi")]
unsafe fn grey_vbmi(indices: &[u8], out: &mut [u8]) {
    use core::arch::x86_64::*;
    let quarter = |k: usize| unsafe { _mm512_loadu_si512(GREY.as_ptr().add(64 * k).cast()) };
    let (q0, q1, q2, q3) = (quarter(0), quarter(1), quarter(2), quarter(3));
    for start in (0..indices.len()).step_by(64) {
        let len = (indices.len() - start).min(64);
        let lanes = u64::MAX >> (64 - len);
        // SAFETY: lanes `0..len` from `start` are within both slices.
        unsafe {
            let index = _mm512_maskz_loadu_epi8(lanes, indices.as_ptr().add(start).cast());
            let low = _mm512_permutex2var_epi8(q0, index, q1);
            let high = _mm512_permutex2var_epi8(q2, index, q3);
            let grey = _mm512_mask_blend_epi8(_mm512_movepi8_mask(index), low, high);
            _mm512_mask_storeu_epi8(out.as_mut_ptr().add(start).cast(), lanes, grey);
        }
    }
}

/// `getScreenRGB`: R, G, B of each palette index of `indices` into `out`, row-major, as
/// far as both reach.
pub fn rgb_into(indices: &[u8], out: &mut [u8]) {
    for (o, &i) in out.chunks_exact_mut(3).zip(indices) {
        o.copy_from_slice(&rgb_of(i));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spot_checks_against_ale_py() {
        // Obtained with ale-py 0.12.1: for several games, at frames where an index
        // appears in getScreen(), the getScreenRGB() and getScreenGrayscale() values at
        // the same pixel (/work/venv/bin/python, random_seed 0, 300 frames per game).
        let expected: [(u8, [u8; 3], u8); 12] = [
            (0, [0, 0, 0], 0),
            (14, [236, 236, 236], 236),
            (20, [134, 134, 29], 122),
            (42, [210, 164, 74], 167),
            (66, [167, 26, 26], 68),
            (84, [168, 48, 143], 95),
            (106, [181, 108, 224], 143),
            (144, [0, 28, 136], 32),
            (184, [84, 184, 153], 151),
            (200, [92, 186, 92], 147),
            (234, [183, 194, 95], 179),
            (250, [210, 182, 86], 179),
        ];
        for (index, rgb, grey) in expected {
            assert_eq!(rgb_of(index), rgb, "rgb of {index}");
            assert_eq!(grey_of(index), grey, "grey of {index}");
        }
    }

    #[test]
    fn grey_entries_equal_ale_table() {
        // The odd entries of ALE's NTSCPalette (common/Palettes.hpp), blue byte, in order.
        let table: [u8; 128] = [
            0, 74, 111, 142, 170, 192, 214, 236, 64, 95, 122, 148, 172, 193, 214, 233, 63, 87, 110,
            131, 150, 167, 184, 199, 59, 85, 107, 129, 148, 167, 183, 199, 44, 68, 90, 110, 128,
            146, 161, 176, 51, 74, 95, 115, 132, 149, 164, 178, 39, 63, 85, 107, 125, 143, 159,
            174, 22, 49, 73, 96, 116, 136, 153, 169, 17, 41, 64, 85, 104, 121, 137, 153, 32, 60,
            85, 109, 130, 150, 168, 186, 40, 69, 95, 120, 141, 162, 182, 200, 43, 74, 101, 127,
            151, 173, 193, 212, 40, 71, 98, 124, 147, 169, 189, 207, 41, 74, 104, 132, 157, 181,
            203, 223, 47, 79, 107, 133, 157, 179, 200, 220, 47, 79, 107, 133, 157, 179, 200, 220,
        ];
        for (i, &g) in table.iter().enumerate() {
            let odd = NTSC_PALETTE[2 * i + 1];
            assert_eq!(odd, u32::from(g) * 0x01_01_01, "entry {}", 2 * i + 1);
            assert_eq!(grey_of(2 * i as u8), g);
        }
        // Odd indices: the next colour's blue byte; 255: nothing after it.
        assert_eq!(grey_of(1), 0x4a);
        assert_eq!(grey_of(17), 0x0f);
        assert_eq!(grey_of(255), 0);
        assert_eq!(rgb_of(17), [0x40, 0x40, 0x40]);
    }

    /// Every index at every lane of a 64-pixel step, and lengths that end inside one,
    /// against the table one pixel at a time.
    #[test]
    fn grey_of_many_pixels_is_grey_of_each() {
        let indices: alloc::vec::Vec<u8> = (0..SCREEN_PIXELS)
            .map(|i| (i * 7 + i / 256) as u8)
            .collect();
        for n in [0, 1, 63, 64, 65, 200, SCREEN_PIXELS] {
            let mut out = alloc::vec![0x5au8; SCREEN_PIXELS];
            grey_into(&indices[..n], &mut out[..n]);
            for i in 0..SCREEN_PIXELS {
                let want = if i < n { grey_of(indices[i]) } else { 0x5a };
                assert_eq!(out[i], want, "pixel {i} of {n}");
            }
        }
    }

    #[test]
    fn whole_screen_conversions() {
        let mut screen = [0u8; SCREEN_PIXELS];
        screen[0] = 20;
        screen[SCREEN_PIXELS - 1] = 250;
        let mut grey = [1u8; SCREEN_PIXELS];
        let mut rgb = [1u8; SCREEN_RGB_BYTES];
        grey_into(&screen, &mut grey);
        rgb_into(&screen, &mut rgb);
        assert_eq!((grey[0], grey[1], grey[SCREEN_PIXELS - 1]), (122, 0, 179));
        assert_eq!(&rgb[..6], &[134, 134, 29, 0, 0, 0]);
        assert_eq!(&rgb[SCREEN_RGB_BYTES - 3..], &[210, 182, 86]);
    }
}
