//! Small pieces every layer uses: what the CPU offers vector code ([`cpu`]), MD5 (ROM
//! identification), hexadecimal text, the Mersenne Twister that ALE's emulator and
//! environment draw from, and building big structures in place ([`in_place`]).

pub mod cpu;
pub mod hex;
pub mod in_place;
pub mod md5;
pub mod rng;
