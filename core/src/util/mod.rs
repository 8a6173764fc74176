//! Small pieces every layer uses: MD5 (ROM identification), hexadecimal text, and the
//! Mersenne Twister that ALE's emulator and environment draw from.

pub mod hex;
pub mod md5;
pub mod rng;
