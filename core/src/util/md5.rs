//! MD5 (RFC 1321), the digest ALE uses to identify a ROM: its game table, the few
//! cartridges that start in an unusual bank and the bankswitching overrides are all keyed
//! by the MD5 of the ROM file's bytes.
//!
//! MD5 is long broken as a cryptographic hash; here it is only a name. The implementation
//! works on a stack buffer of one 64-byte block, so it needs neither `std` nor an
//! allocator, and it accepts any input (including the empty one) without panicking.

/// Per-round left-rotation amounts: four rounds of sixteen steps, each round cycling
/// through four amounts.
const SHIFTS: [[u32; 4]; 4] = [
    [7, 12, 17, 22],
    [5, 9, 14, 20],
    [4, 11, 16, 23],
    [6, 10, 15, 21],
];

/// The additive constants: floor(|sin(i + 1)| * 2^32) for i in 0..64 (RFC 1321, 3.4).
const SINES: [u32; 64] = [
    0xd76a_a478,
    0xe8c7_b756,
    0x2420_70db,
    0xc1bd_ceee,
    0xf57c_0faf,
    0x4787_c62a,
    0xa830_4613,
    0xfd46_9501,
    0x6980_98d8,
    0x8b44_f7af,
    0xffff_5bb1,
    0x895c_d7be,
    0x6b90_1122,
    0xfd98_7193,
    0xa679_438e,
    0x49b4_0821,
    0xf61e_2562,
    0xc040_b340,
    0x265e_5a51,
    0xe9b6_c7aa,
    0xd62f_105d,
    0x0244_1453,
    0xd8a1_e681,
    0xe7d3_fbc8,
    0x21e1_cde6,
    0xc337_07d6,
    0xf4d5_0d87,
    0x455a_14ed,
    0xa9e3_e905,
    0xfcef_a3f8,
    0x676f_02d9,
    0x8d2a_4c8a,
    0xfffa_3942,
    0x8771_f681,
    0x6d9d_6122,
    0xfde5_380c,
    0xa4be_ea44,
    0x4bde_cfa9,
    0xf6bb_4b60,
    0xbebf_bc70,
    0x289b_7ec6,
    0xeaa1_27fa,
    0xd4ef_3085,
    0x0488_1d05,
    0xd9d4_d039,
    0xe6db_99e5,
    0x1fa2_7cf8,
    0xc4ac_5665,
    0xf429_2244,
    0x432a_ff97,
    0xab94_23a7,
    0xfc93_a039,
    0x655b_59c3,
    0x8f0c_cc92,
    0xffef_f47d,
    0x8584_5dd1,
    0x6fa8_7e4f,
    0xfe2c_e6e0,
    0xa301_4314,
    0x4e08_11a1,
    0xf753_7e82,
    0xbd3a_f235,
    0x2ad7_d2bb,
    0xeb86_d391,
];

/// The chaining state before any block (RFC 1321, 3.3), as the words A, B, C, D.
const INITIAL: [u32; 4] = [0x6745_2301, 0xefcd_ab89, 0x98ba_dcfe, 0x1032_5476];

/// Folds one 64-byte block into the chaining state.
fn compress(state: &mut [u32; 4], block: &[u8; 64]) {
    let mut words = [0u32; 16];
    for (word, bytes) in words.iter_mut().zip(block.chunks_exact(4)) {
        *word = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
    }
    let [mut a, mut b, mut c, mut d] = *state;
    for step in 0..64 {
        let round = step / 16;
        // Each round mixes B, C, D with its own boolean function and walks the message
        // words in its own order.
        let (mix, index) = match round {
            0 => ((b & c) | (!b & d), step),
            1 => ((d & b) | (!d & c), (5 * step + 1) % 16),
            2 => (b ^ c ^ d, (3 * step + 5) % 16),
            _ => (c ^ (b | !d), (7 * step) % 16),
        };
        let sum = a
            .wrapping_add(mix)
            .wrapping_add(SINES[step])
            .wrapping_add(words[index]);
        let rotated = b.wrapping_add(sum.rotate_left(SHIFTS[round][step % 4]));
        a = d;
        d = c;
        c = b;
        b = rotated;
    }
    state[0] = state[0].wrapping_add(a);
    state[1] = state[1].wrapping_add(b);
    state[2] = state[2].wrapping_add(c);
    state[3] = state[3].wrapping_add(d);
}

/// The MD5 digest of `bytes`, in the usual byte order (the first byte printed first).
pub fn md5(bytes: &[u8]) -> [u8; 16] {
    let mut state = INITIAL;
    let mut blocks = bytes.chunks_exact(64);
    for chunk in &mut blocks {
        let mut block = [0u8; 64];
        block.copy_from_slice(chunk);
        compress(&mut state, &block);
    }

    // Padding: a 1 bit, zeros up to 56 bytes mod 64, then the bit length (mod 2^64)
    // little-endian. The tail plus padding fills one or two blocks.
    let tail = blocks.remainder();
    let mut last = [0u8; 128];
    last[..tail.len()].copy_from_slice(tail);
    last[tail.len()] = 0x80;
    let used = if tail.len() < 56 { 64 } else { 128 };
    let bit_length = (bytes.len() as u64).wrapping_mul(8);
    last[used - 8..used].copy_from_slice(&bit_length.to_le_bytes());
    for chunk in last[..used].chunks_exact(64) {
        let mut block = [0u8; 64];
        block.copy_from_slice(chunk);
        compress(&mut state, &block);
    }

    let mut digest = [0u8; 16];
    for (out, word) in digest.chunks_exact_mut(4).zip(state) {
        out.copy_from_slice(&word.to_le_bytes());
    }
    digest
}

/// Parses a 32-digit hexadecimal digest (either case), as ALE's tables spell them.
/// `None` for any other length or a non-hex digit.
pub const fn parse_hex(text: &str) -> Option<[u8; 16]> {
    super::hex::decode(text)
}

/// A digest as 32 lowercase hex digits (for messages; no allocation).
pub fn to_hex(digest: &[u8; 16]) -> [u8; 32] {
    let mut out = [0u8; 32];
    super::hex::encode_into(digest, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(text: &str) -> [u8; 16] {
        parse_hex(text).unwrap()
    }

    #[test]
    fn rfc_1321_test_suite() {
        // The seven strings of RFC 1321, appendix A.5.
        let cases: [(&str, &str); 7] = [
            ("", "d41d8cd98f00b204e9800998ecf8427e"),
            ("a", "0cc175b9c0f1b6a831c399e269772661"),
            ("abc", "900150983cd24fb0d6963f7d28e17f72"),
            ("message digest", "f96b697d7cb7938d525a2f31aaf161d0"),
            (
                "abcdefghijklmnopqrstuvwxyz",
                "c3fcd3d76192e4007dfb496cca67e13b",
            ),
            (
                "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789",
                "d174ab98d277d9f5a5611c2c9f419d9f",
            ),
            (
                "12345678901234567890123456789012345678901234567890123456789012345678901234567890",
                "57edf4a22be3c955ac49da2e2107b67a",
            ),
        ];
        for (input, expected) in cases {
            assert_eq!(md5(input.as_bytes()), hex(expected), "md5({input:?})");
        }
    }

    #[test]
    fn padding_boundaries() {
        // Lengths around the one-or-two padding block boundary (55, 56, 63, 64, 65 bytes);
        // digests from `head -c N /dev/zero | tr "\0" a | md5sum`.
        let cases: [(usize, &str); 5] = [
            (55, "ef1772b6dff9a122358552954ad0df65"),
            (56, "3b0c8ac703f828b04c6c197006d17218"),
            (63, "b06521f39153d618550606be297466d5"),
            (64, "014842d480b571495a4a0363793f7367"),
            (65, "c743a45e0d2e6a95cb859adae0248435"),
        ];
        let a = [b'a'; 65];
        for (len, expected) in cases {
            assert_eq!(md5(&a[..len]), hex(expected), "{len} bytes of 'a'");
        }
    }

    #[test]
    fn hex_round_trip_and_rejects() {
        let d = md5(b"abc");
        let text = to_hex(&d);
        assert_eq!(&text, b"900150983cd24fb0d6963f7d28e17f72");
        assert_eq!(parse_hex(core::str::from_utf8(&text).unwrap()), Some(d));
        assert_eq!(parse_hex("900150983CD24FB0D6963F7D28E17F72"), Some(d));
        assert_eq!(parse_hex("00"), None);
        assert_eq!(parse_hex("g00150983cd24fb0d6963f7d28e17f72"), None);
    }
}
