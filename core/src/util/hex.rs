//! Hexadecimal text of bytes, the one codec every layer uses (ROM digests in ALE's
//! tables, checkpoint digests and keys in the host's files). No allocation: the caller
//! owns the buffers.

const DIGITS: &[u8; 16] = b"0123456789abcdef";

/// Writes `bytes` as lowercase hex digits into `out`, which must be twice as long (a
/// caller's bug otherwise: it panics).
pub fn encode_into(bytes: &[u8], out: &mut [u8]) {
    assert_eq!(out.len(), 2 * bytes.len(), "hex output of the wrong length");
    for (pair, byte) in out.chunks_exact_mut(2).zip(bytes) {
        pair[0] = DIGITS[usize::from(byte >> 4)];
        pair[1] = DIGITS[usize::from(byte & 0x0f)];
    }
}

/// Reads hex digits (either case) into `out`; `false` (with `out` partly written) when
/// `text` is not exactly `2 * out.len()` hex digits.
pub const fn decode_into(text: &[u8], out: &mut [u8]) -> bool {
    if text.len() != 2 * out.len() {
        return false;
    }
    let mut i = 0;
    while i < out.len() {
        let (Some(hi), Some(lo)) = (digit(text[2 * i]), digit(text[2 * i + 1])) else {
            return false;
        };
        out[i] = (hi << 4) | lo;
        i += 1;
    }
    true
}

/// `N` bytes from `2 N` hex digits, or `None`.
pub const fn decode<const N: usize>(text: &str) -> Option<[u8; N]> {
    let mut out = [0u8; N];
    if decode_into(text.as_bytes(), &mut out) {
        Some(out)
    } else {
        None
    }
}

const fn digit(c: u8) -> Option<u8> {
    match c {
        b'0'..=b'9' => Some(c - b'0'),
        b'a'..=b'f' => Some(c - b'a' + 10),
        b'A'..=b'F' => Some(c - b'A' + 10),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_either_case_and_rejects() {
        let bytes = [0x00, 0x9f, 0xa0, 0xff, 0x12];
        let mut text = [0u8; 10];
        encode_into(&bytes, &mut text);
        assert_eq!(&text, b"009fa0ff12");
        assert_eq!(decode::<5>("009fa0ff12"), Some(bytes));
        assert_eq!(decode::<5>("009FA0FF12"), Some(bytes));
        assert_eq!(decode::<5>("009fa0ff1"), None, "odd length");
        assert_eq!(decode::<5>("009fa0ff1234"), None, "too long");
        assert_eq!(decode::<5>("009fa0ff1g"), None, "not a digit");
        assert_eq!(decode::<0>(""), Some([]));
    }
}
