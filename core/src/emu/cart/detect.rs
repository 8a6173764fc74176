//! Which bankswitching scheme a ROM uses, decided as ALE 0.12.1 decides it: a few ROMs
//! are named by MD5, every other one is classified by its size and then by byte
//! signatures of the code that drives each scheme.
//!
//! The order of the tests matters (an 8K image that looks like a Superchip cart is F8SC
//! even if it also contains an E0 signature), so [`detect`] keeps ALE's order exactly,
//! including the quirks of its signature search (see [`count_signature`]).

use super::{RomError, Scheme};
use crate::util::md5::parse_hex;

/// The largest image ALE reads from a ROM file (it silently ignores the rest; we refuse).
pub const MAX_ROM_SIZE: usize = 512 * 1024;

/// ROMs whose scheme ALE takes from its properties table or a hard-wired list rather
/// than from the bytes: two 8K images built with their banks in the opposite order, and
/// the three entries of the properties table that name a cartridge type.
const BY_MD5: [(&str, Scheme); 5] = [
    ("bc24440b59092559a1ec26055fd1270e", Scheme::F8Swapped),
    ("75ee371ccfc4f43e7d9b8f24e1266b55", Scheme::F8Swapped),
    ("52a0003efb3b1c49fcde4dbc2c685d8f", Scheme::Rom2K),
    ("5bcc83677d68f7ef74c1b4a0697ba2a8", Scheme::Rom4K),
    ("6dda84fb8e442ecf34241ac0d1d91d69", Scheme::F6SC),
];

/// The scheme named for this MD5, if any (it overrides detection).
pub fn scheme_by_md5(md5: &[u8; 16]) -> Option<Scheme> {
    BY_MD5
        .iter()
        .find(|(hex, _)| parse_hex(hex).as_ref() == Some(md5))
        .map(|&(_, scheme)| scheme)
}

/// The scheme of `rom`, whose MD5 is `md5`, whether or not this crate implements it.
pub fn detect(rom: &[u8], md5: &[u8; 16]) -> Result<Scheme, RomError> {
    if rom.is_empty() {
        return Err(RomError::Empty);
    }
    if rom.len() > MAX_ROM_SIZE {
        return Err(RomError::TooLarge(rom.len()));
    }
    if let Some(scheme) = scheme_by_md5(md5) {
        return Ok(scheme);
    }
    detect_by_content(rom)
}

/// ALE's size-and-signature classification (no MD5 overrides).
pub fn detect_by_content(rom: &[u8]) -> Result<Scheme, RomError> {
    let size = rom.len();
    if size == 0 {
        return Err(RomError::Empty);
    }
    let halves_equal = |half: usize| size == 2 * half && rom[..half] == rom[half..];
    let scheme = match size {
        // Supercharger tapes are multiples of 8448-byte loads; tested before anything.
        _ if size.is_multiple_of(8448) => Scheme::AR,
        2048 => cv_or(rom, Scheme::Rom2K),
        4096 if halves_equal(2048) => cv_or(rom, Scheme::Rom2K),
        4096 => cv_or(rom, Scheme::Rom4K),
        8192 => {
            if is_superchip(rom) {
                Scheme::F8SC
            } else if halves_equal(4096) {
                Scheme::Rom4K
            } else if is_e0(rom) {
                Scheme::E0
            } else if is_3e(rom) {
                Scheme::ThreeE
            } else if is_3f(rom) {
                Scheme::ThreeF
            } else if is_ua(rom) {
                Scheme::UA
            } else if is_fe(rom) {
                Scheme::FE
            } else {
                Scheme::F8
            }
        }
        10240 | 10495 | 10496 => Scheme::DPC,
        // ALE assumes every 12K image is CBS RAM Plus.
        12288 => Scheme::FASC,
        16384 => {
            if is_superchip(rom) {
                Scheme::F6SC
            } else if is_e7(rom) {
                Scheme::E7
            } else {
                three_e_three_f_or(rom, Scheme::F6)
            }
        }
        32768 => {
            if is_superchip(rom) {
                Scheme::F4SC
            } else {
                three_e_three_f_or(rom, Scheme::F4)
            }
        }
        65536 => three_e_three_f_or(rom, Scheme::MB),
        131072 => three_e_three_f_or(rom, Scheme::MC),
        _ if is_3e(rom) => Scheme::ThreeE,
        _ if is_3f(rom) => Scheme::ThreeF,
        _ => return Err(RomError::BadSize(size)),
    };
    Ok(scheme)
}

fn cv_or(rom: &[u8], otherwise: Scheme) -> Scheme {
    if is_cv(rom) { Scheme::CV } else { otherwise }
}

fn three_e_three_f_or(rom: &[u8], otherwise: Scheme) -> Scheme {
    if is_3e(rom) {
        Scheme::ThreeE
    } else if is_3f(rom) {
        Scheme::ThreeF
    } else {
        otherwise
    }
}

/// Whether `signature` occurs at least `min_hits` times, counted as ALE counts: start
/// offsets `0..len - sig_len` (the last possible offset is never tried), and after a hit
/// the search resumes one byte past the end of the match.
pub fn count_signature(rom: &[u8], signature: &[u8], min_hits: usize) -> bool {
    if signature.len() > rom.len() {
        return false;
    }
    let end = rom.len() - signature.len();
    let mut hits = 0;
    let mut i = 0;
    while i < end {
        if rom[i..].starts_with(signature) {
            hits += 1;
            i += signature.len();
        }
        if hits >= min_hits {
            break;
        }
        i += 1;
    }
    hits >= min_hits
}

fn any_signature(rom: &[u8], signatures: &[&[u8]]) -> bool {
    signatures.iter().any(|s| count_signature(rom, s, 1))
}

/// Superchip carts leave their RAM window (the first 256 bytes of every 4K bank) filled
/// with one value in the image.
fn is_superchip(rom: &[u8]) -> bool {
    rom.chunks_exact(4096).all(|bank| {
        let window = &bank[..256];
        window.iter().all(|&b| b == window[0])
    })
}

/// `STA $3F` at least twice (3F carts switch by writing the bank number there).
fn is_3f(rom: &[u8]) -> bool {
    count_signature(rom, &[0x85, 0x3f], 2)
}

/// `STA $3E; LDA #$00` (3E carts select RAM this way).
fn is_3e(rom: &[u8]) -> bool {
    count_signature(rom, &[0x85, 0x3e, 0xa9, 0x00], 1)
}

/// Absolute accesses of E0 hotspots that are known to occur in E0 games.
fn is_e0(rom: &[u8]) -> bool {
    any_signature(
        rom,
        &[
            &[0x8d, 0xe0, 0x1f], // STA $1FE0
            &[0x8d, 0xe0, 0x5f], // STA $5FE0
            &[0x8d, 0xe9, 0xff], // STA $FFE9
            &[0xad, 0xe9, 0xff], // LDA $FFE9
            &[0xad, 0xed, 0xff], // LDA $FFED
            &[0xad, 0xf3, 0xbf], // LDA $BFF3
        ],
    )
}

/// E7's second RAM block shows up as a uniform $3800..$3A00 in the image; a uniform
/// neighbourhood as well means it is just unused space.
fn is_e7(rom: &[u8]) -> bool {
    let (Some(block), Some(before), Some(after)) = (
        rom.get(0x3800..0x3a00),
        rom.get(0x3800 - 32..0x3800),
        rom.get(0x3a00..0x3a00 + 32),
    ) else {
        return false;
    };
    let first = block[0];
    block.iter().all(|&b| b == first)
        && (before.iter().any(|&b| b != first) || after.iter().any(|&b| b != first))
}

/// `STA $240` (UA's switch to bank 1).
fn is_ua(rom: &[u8]) -> bool {
    count_signature(rom, &[0x8d, 0x40, 0x02], 1)
}

/// CommaVid RAM accesses.
fn is_cv(rom: &[u8]) -> bool {
    any_signature(
        rom,
        &[
            &[0x9d, 0xff, 0xf3], // STA $F3FF,X
            &[0x99, 0x00, 0xf4], // STA $F400,Y
        ],
    )
}

/// Subroutine calls typical of the FE games.
fn is_fe(rom: &[u8]) -> bool {
    any_signature(
        rom,
        &[
            &[0x20, 0x00, 0xd0, 0xc6, 0xc5], // JSR $D000; DEC $C5
            &[0x20, 0xc3, 0xf8, 0xa5, 0x82], // JSR $F8C3; LDA $82
            &[0xd0, 0xfb, 0x20, 0x73, 0xfe], // BNE *-3; JSR $FE73
            &[0x20, 0x00, 0xf0, 0x84, 0xd6], // JSR $F000; STY $D6
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signature_search_quirks() {
        // The last start offset is never tried.
        assert!(!count_signature(&[0, 0, 0x85, 0x3f], &[0x85, 0x3f], 1));
        assert!(count_signature(&[0, 0x85, 0x3f, 0], &[0x85, 0x3f], 1));
        // After a hit the search skips one byte past the match: "ab ab" adjacent pairs
        // at 0 and 2 count once, at 0 and 3 twice.
        let sig = [0x85, 0x3f];
        assert!(!count_signature(&[0x85, 0x3f, 0x85, 0x3f, 0, 0], &sig, 2));
        assert!(count_signature(&[0x85, 0x3f, 0, 0x85, 0x3f, 0], &sig, 2));
        assert!(!count_signature(&[0x85], &sig, 1));
        assert!(!count_signature(&[], &sig, 1));
    }

    #[test]
    fn by_size() {
        let mut rom = [0u8; 8192];
        for (i, b) in rom.iter_mut().enumerate() {
            *b = (i * 7 + i / 256) as u8;
        }
        assert_eq!(detect_by_content(&rom[..2048]), Ok(Scheme::Rom2K));
        assert_eq!(detect_by_content(&rom[..4096]), Ok(Scheme::Rom4K));
        assert_eq!(detect_by_content(&rom), Ok(Scheme::F8));
        // Two identical halves are the smaller image.
        let mut doubled = [0u8; 4096];
        doubled[..2048].copy_from_slice(&rom[..2048]);
        doubled[2048..].copy_from_slice(&rom[..2048]);
        assert_eq!(detect_by_content(&doubled), Ok(Scheme::Rom2K));
        assert_eq!(
            detect_by_content(&rom[..1000]),
            Err(RomError::BadSize(1000))
        );
        assert_eq!(detect_by_content(&[]), Err(RomError::Empty));
        assert_eq!(detect_by_content(&[0u8; 8448]), Ok(Scheme::AR));
        assert_eq!(detect_by_content(&rom[..3]), Err(RomError::BadSize(3)));
    }

    #[test]
    fn superchip_and_signatures() {
        let mut rom = [0x11u8; 8192];
        // A uniform RAM window in both banks, distinct halves elsewhere.
        rom[4096 + 300] = 0x22;
        assert_eq!(detect_by_content(&rom), Ok(Scheme::F8SC));
        rom[5] = 0x33; // break the window of bank 0
        assert_eq!(detect_by_content(&rom), Ok(Scheme::F8));
        rom[100..103].copy_from_slice(&[0xad, 0xe9, 0xff]);
        assert_eq!(detect_by_content(&rom), Ok(Scheme::E0));
    }

    #[test]
    fn md5_overrides() {
        let md5 = parse_hex("bc24440b59092559a1ec26055fd1270e").unwrap();
        assert_eq!(detect(&[0u8; 8192], &md5), Ok(Scheme::F8Swapped));
        assert_eq!(detect(&[], &md5), Err(RomError::Empty));
        let too_big = [0u8; MAX_ROM_SIZE + 1];
        assert_eq!(
            detect(&too_big, &[0; 16]),
            Err(RomError::TooLarge(MAX_ROM_SIZE + 1))
        );
    }
}
