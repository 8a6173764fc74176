//! Cartridges: the ROM image borrowed as `&[u8]`, and the bankswitching logic that maps
//! it into the 4 KiB cartridge window, as ALE 0.12.1 (Stella 2.4.2's `Cart*`) does it.
//!
//! The cartridge answers every address with A12 = 1 ([`Cart::selects`]); the console
//! passes the CPU's full 16-bit address (FE looks at A13) to [`Cart::read`] and
//! [`Cart::write`]. Bankswitching schemes watch "hotspot" addresses: in ALE both reads
//! and writes of a hotspot switch (except F4SC, whose writes never do, see [`f4`]),
//! and a read of a hotspot returns the byte of the newly selected bank. ALE reads most
//! ROM pages through direct pointers that skip the device, but the hotspots always sit
//! in pages that go through it, and writes always do, so "every access of a hotspot
//! switches" is exactly what a game observes.
//!
//! [`Cart::new`] picks the scheme as ALE's detector does ([`detect`](mod@detect)); schemes ALE knows
//! but this crate does not implement yield [`RomError::Unsupported`]. No ROM bytes make
//! anything here panic: every index is masked into an array whose size the type fixes.
//!
//! # Reset
//!
//! The console calls [`Cart::reset`] from its `System::reset`, after the RIOT and the
//! TIA, with the system's generator: Superchip carts draw their 128 RAM bytes from it,
//! then every scheme selects its reset bank (2K, 4K, FE: nothing; F8: bank 1, or bank 0
//! for the two swapped ROMs; F8SC: bank 1; F6, F6SC, F4, F4SC: bank 0; E0: slices
//! 4, 5, 6, 7).
//!
//! # Adding a scheme
//!
//! 1. Write `cart/<scheme>.rs` with a struct that borrows the image as a fixed-size array
//!    (`&'rom [u8; N]`, built with `rom.get(..N)?.try_into().ok()?` so short images give
//!    `None` instead of a panic) and `read`/`write`/`reset` taking the full address;
//!    mask every index so it stays in range by construction. Document the hotspots and
//!    the reset bank in its module doc, from the ALE source.
//! 2. Add a variant to [`Cart`] and arms to the `match`es in this file (`read`, `write`,
//!    `reset`, `scheme`, `bank`, `ram`), and to `Cart::with_scheme`.
//! 3. If ALE's detector can produce it, it already has a [`Scheme`]; otherwise add one
//!    and the detection rule in `detect.rs`, in ALE's order.
//! 4. Add a unit test of the hotspots and the reset bank, and let the fuzz test below
//!    cover its size.

pub mod detect;
pub mod dpc;
pub mod e0;
pub mod f4;
pub mod f6;
pub mod f8;
pub mod fe;
pub mod four_k;
pub mod superchip;
pub mod two_k;

use core::fmt;

use crate::util::rng::Mt19937;
pub use detect::{MAX_ROM_SIZE, detect};
pub use dpc::Dpc;
pub use e0::E0;
pub use f4::F4;
pub use f6::F6;
pub use f8::F8;
pub use fe::FE;
pub use four_k::Rom4K;
pub use superchip::SuperChip;
pub use two_k::Rom2K;

/// The bankswitching schemes ALE's detector can name, spelled as ALE spells them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Scheme {
    Rom2K,
    Rom4K,
    F8,
    /// F8 with bank 0 as the reset bank (two ROMs, by MD5).
    F8Swapped,
    F8SC,
    F6,
    F6SC,
    F4,
    F4SC,
    E0,
    FE,
    DPC,
    // Known to ALE, not implemented here:
    AR,
    CV,
    E7,
    FASC,
    MB,
    MC,
    ThreeE,
    ThreeF,
    UA,
}

impl Scheme {
    /// ALE's name of the scheme.
    pub const fn name(self) -> &'static str {
        match self {
            Scheme::Rom2K => "2K",
            Scheme::Rom4K => "4K",
            Scheme::F8 => "F8",
            Scheme::F8Swapped => "F8 swapped",
            Scheme::F8SC => "F8SC",
            Scheme::F6 => "F6",
            Scheme::F6SC => "F6SC",
            Scheme::F4 => "F4",
            Scheme::F4SC => "F4SC",
            Scheme::E0 => "E0",
            Scheme::FE => "FE",
            Scheme::AR => "AR",
            Scheme::CV => "CV",
            Scheme::DPC => "DPC",
            Scheme::E7 => "E7",
            Scheme::FASC => "FASC",
            Scheme::MB => "MB",
            Scheme::MC => "MC",
            Scheme::ThreeE => "3E",
            Scheme::ThreeF => "3F",
            Scheme::UA => "UA",
        }
    }

    /// The image size the scheme needs (its prefix is used if the ROM is longer).
    pub const fn image_size(self) -> Option<usize> {
        match self {
            Scheme::Rom2K => Some(2048),
            Scheme::Rom4K => Some(4096),
            Scheme::F8 | Scheme::F8Swapped | Scheme::F8SC | Scheme::E0 | Scheme::FE => Some(8192),
            Scheme::F6 | Scheme::F6SC => Some(16384),
            Scheme::F4 | Scheme::F4SC => Some(32768),
            Scheme::DPC => Some(10240),
            _ => None,
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a ROM image cannot be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum RomError {
    /// The image has no bytes.
    Empty,
    /// The image is longer than ALE reads ([`MAX_ROM_SIZE`]).
    TooLarge(usize),
    /// No scheme fits an image of this size.
    BadSize(usize),
    /// A scheme ALE supports but this crate does not (yet).
    Unsupported(Scheme),
    /// The image is too short for the scheme its MD5 names: (scheme, size).
    TooShort(Scheme, usize),
}

impl fmt::Display for RomError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RomError::Empty => f.write_str("the ROM image is empty"),
            RomError::TooLarge(n) => write!(
                f,
                "the ROM image has {n} bytes, more than the {MAX_ROM_SIZE} ALE reads"
            ),
            RomError::BadSize(n) => write!(f, "no cartridge scheme has a {n}-byte image"),
            RomError::Unsupported(s) => write!(f, "the {s} bankswitching scheme is not supported"),
            RomError::TooShort(s, n) => write!(
                f,
                "the ROM image has {n} bytes, too few for its {s} bankswitching scheme"
            ),
        }
    }
}

impl core::error::Error for RomError {}

/// A cartridge: its board, plus a copy of the 4 KiB that plain reads (no hotspot, no
/// Superchip RAM) see now, so the common read is one lookup. The copy follows the board
/// after every access that may switch banks.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cart<'rom> {
    board: Board<'rom>,
    rom: &'rom [u8],
    window: [u8; 4096],
    /// ROM offset the window was copied from (`usize::MAX`: not yet).
    window_base: usize,
    /// A12..A0 in `fast_from..fast_from + fast_len` read from the window (`fast_from`
    /// has A12 set, so one comparison also tells that the cartridge is selected).
    fast_from: u16,
    fast_len: u16,
    /// `fast_len - 2`: where all three bytes of an instruction are in the window.
    code_len: u16,
}

impl<'rom> Cart<'rom> {
    /// Whether the cartridge answers at `addr` (A12 = 1).
    #[inline]
    pub const fn selects(addr: u16) -> bool {
        addr & 0x1000 != 0
    }

    /// The cartridge for `rom`, whose MD5 is `md5`, with the scheme ALE would pick.
    /// Its state is that after ALE installs it; call [`Cart::reset`] before running.
    pub fn new(rom: &'rom [u8], md5: &[u8; 16]) -> Result<Self, RomError> {
        let scheme = detect(rom, md5)?;
        Self::with_scheme(rom, scheme)
    }

    /// [`Cart::new`], computing the MD5 itself.
    pub fn from_rom(rom: &'rom [u8]) -> Result<Self, RomError> {
        Self::new(rom, &crate::util::md5::md5(rom))
    }

    /// The cartridge for `rom` with a given scheme (no detection).
    pub fn with_scheme(rom: &'rom [u8], scheme: Scheme) -> Result<Self, RomError> {
        let board = Board::with_scheme(rom, scheme)?;
        let mut cart = Cart {
            board,
            rom,
            window: [0; 4096],
            window_base: usize::MAX,
            fast_from: 0,
            fast_len: 0,
            code_len: 0,
        };
        cart.follow_board();
        Ok(cart)
    }

    /// Points the window at what the board shows now.
    fn follow_board(&mut self) {
        let (from, until) = match &self.board {
            Board::Rom2K(_) | Board::Rom4K(_) => (0, 0x1000),
            Board::F8(_) => (0, 0x0ff8),
            Board::F8SC(..) => (0x100, 0x0ff8),
            Board::F6(_) => (0, 0x0ff6),
            Board::F6SC(..) => (0x100, 0x0ff6),
            Board::F4(_) => (0, 0x0ff4),
            Board::F4SC(..) => (0x100, 0x0ff4),
            // The chip's register pages and the hotspot page go to the board.
            Board::Dpc(_) => (0x080, 0xfc0),
            // Segments of 1 KiB (E0) or banks chosen by A13 (FE): always the board.
            Board::E0(_) | Board::FE(_) => (0, 0),
        };
        self.fast_from = 0x1000 | from;
        self.fast_len = until - from;
        self.code_len = self.fast_len.saturating_sub(2);
        let base = self.board.bank() << 12;
        if until > 0 && base != self.window_base {
            // A 2K image shows twice; banked images show their current 4 KiB bank.
            let size = if matches!(self.board, Board::Rom2K(_)) {
                0x800
            } else {
                0x1000
            };
            let Some(bank) = self.rom.get(base..base + size) else {
                self.fast_len = 0;
                self.code_len = 0;
                return;
            };
            for chunk in self.window.chunks_exact_mut(size) {
                chunk.copy_from_slice(bank);
            }
            self.window_base = base;
        }
    }

    /// The board's state (banks, Superchip RAM, DPC's registers): all a cartridge holds
    /// but the window, which follows from it.
    pub fn board_state(&self) -> BoardState<'rom> {
        BoardState(self.board.clone())
    }

    /// Puts the board back as [`Cart::board_state`] found it, and the window after it.
    pub fn set_board_state(&mut self, state: BoardState<'rom>) {
        self.board = state.0;
        self.follow_board();
    }

    /// The scheme of this cartridge.
    pub fn scheme(&self) -> Scheme {
        self.board.scheme()
    }

    /// `System::reset`: Superchip RAM from 128 draws of `rng`, then the reset bank.
    pub fn reset(&mut self, rng: &mut Mt19937) {
        self.board.reset(rng);
        self.follow_board();
    }

    /// Whether a read of `addr` (A12 = 1) is free of side effects, so [`Cart::peek`] tells
    /// what it returns: no hotspot there and no Superchip RAM window.
    pub fn is_plain_rom(&self, addr: u16) -> bool {
        self.board.is_plain_rom(addr)
    }

    /// The byte a read of `addr` would return, without triggering hotspots (look-ahead).
    pub fn peek(&self, addr: u16) -> u8 {
        self.board.peek(addr)
    }

    /// A read at the full address `addr` (A12 = 1), at system clock `cycles` (which only
    /// DPC's music fetchers look at).
    #[inline(always)]
    pub fn read(&mut self, addr: u16, cycles: u32) -> u8 {
        match self.read_window(addr) {
            Some(byte) => byte,
            None => self.read_board(addr, cycles),
        }
    }

    /// A read of plain ROM (no hotspot, no Superchip RAM; see [`Cart::is_plain_rom`])
    /// from the copy of the current bank, or `None` when `addr` is not one: outside the
    /// cartridge (A12 = 0) or where the board has to answer ([`Cart::read_board`]).
    #[inline(always)]
    pub fn read_window(&self, addr: u16) -> Option<u8> {
        if (addr & 0x1fff).wrapping_sub(self.fast_from) < self.fast_len {
            Some(self.read_in_window(addr))
        } else {
            None
        }
    }

    /// Where the instructions whose three bytes are all in the window of plain ROM end,
    /// if the one at `addr` is one of them (in the same mirror of the window); else
    /// `addr`. In the top mirror they end at $FFFD, before the ones whose PC runs on past
    /// $FFFF. The window's bounds depend only on the board, not on its bank (the boards
    /// refuse images too short for their banks, so the window always fills).
    #[inline(always)]
    pub fn code_window_end(&self, addr: u16) -> u16 {
        let offset = (addr & 0x1fff).wrapping_sub(self.fast_from);
        if offset < self.code_len {
            (addr + (self.code_len - offset)).min(0xfffd)
        } else {
            addr
        }
    }

    /// The window's byte at `addr`, which the caller knows to be in it.
    #[inline(always)]
    pub fn read_in_window(&self, addr: u16) -> u8 {
        self.window[usize::from(addr & 0x0fff)]
    }

    /// A read (A12 = 1) that the board answers: hotspots, Superchip RAM, the DPC chip.
    #[inline(never)]
    pub fn read_board(&mut self, addr: u16, cycles: u32) -> u8 {
        let byte = self.board.read(addr, cycles);
        self.follow_board();
        byte
    }

    /// The system clock is about to go back to 0 from `cycles`.
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        if let Board::Dpc(c) = &mut self.board {
            c.system_cycles_reset(cycles);
        }
    }

    /// A write at the full address `addr` (A12 = 1): hotspots and Superchip RAM.
    #[inline]
    pub fn write(&mut self, addr: u16, value: u8) {
        self.board.write(addr, value);
        self.follow_board();
    }

    /// The 4 KiB bank in the window (E0: the slice in segment 0; FE: the bank an
    /// $Fxxx address reads, always 0).
    pub fn bank(&self) -> usize {
        self.board.bank()
    }

    /// The Superchip RAM, if the cartridge has one.
    pub fn ram(&self) -> Option<&[u8; 128]> {
        self.board.ram()
    }
}

/// A cartridge's state without its window (see [`Cart::board_state`]): what the state
/// kept before an undrawn frame needs of it, 152 bytes of the cartridge's 4,280 (x86_64).
#[derive(Clone, Debug)]
pub struct BoardState<'rom>(Board<'rom>);

/// The board of a cartridge: one variant per bankswitching scheme.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Board<'rom> {
    Rom2K(Rom2K<'rom>),
    Rom4K(Rom4K<'rom>),
    /// F8 (also "F8 swapped": the reset bank is part of [`F8`]).
    F8(F8<'rom>),
    F8SC(F8<'rom>, SuperChip),
    F6(F6<'rom>),
    F6SC(F6<'rom>, SuperChip),
    F4(F4<'rom>),
    F4SC(F4<'rom>, SuperChip),
    E0(E0<'rom>),
    FE(FE<'rom>),
    Dpc(Dpc<'rom>),
}

impl<'rom> Board<'rom> {
    /// The board for `rom` with a given scheme (no detection).
    fn with_scheme(rom: &'rom [u8], scheme: Scheme) -> Result<Self, RomError> {
        if rom.is_empty() {
            return Err(RomError::Empty);
        }
        let cart = match scheme {
            Scheme::Rom2K => Rom2K::new(rom).map(Board::Rom2K),
            Scheme::Rom4K => Rom4K::new(rom).map(Board::Rom4K),
            Scheme::F8 => F8::new(rom, false).map(Board::F8),
            Scheme::F8Swapped => F8::new(rom, true).map(Board::F8),
            Scheme::F8SC => F8::new(rom, false).map(|c| Board::F8SC(c, SuperChip::new())),
            Scheme::F6 => F6::new(rom).map(Board::F6),
            Scheme::F6SC => F6::new(rom).map(|c| Board::F6SC(c, SuperChip::new())),
            Scheme::F4 => F4::new(rom, true).map(Board::F4),
            Scheme::F4SC => F4::new(rom, false).map(|c| Board::F4SC(c, SuperChip::new())),
            Scheme::E0 => E0::new(rom).map(Board::E0),
            Scheme::FE => FE::new(rom).map(Board::FE),
            Scheme::DPC => Dpc::new(rom).map(Board::Dpc),
            other => return Err(RomError::Unsupported(other)),
        };
        cart.ok_or(RomError::TooShort(scheme, rom.len()))
    }

    /// The scheme of this cartridge.
    fn scheme(&self) -> Scheme {
        match self {
            Board::Rom2K(_) => Scheme::Rom2K,
            Board::Rom4K(_) => Scheme::Rom4K,
            Board::F8(c) if c.is_swapped() => Scheme::F8Swapped,
            Board::F8(_) => Scheme::F8,
            Board::F8SC(..) => Scheme::F8SC,
            Board::F6(_) => Scheme::F6,
            Board::F6SC(..) => Scheme::F6SC,
            Board::F4(_) => Scheme::F4,
            Board::F4SC(..) => Scheme::F4SC,
            Board::E0(_) => Scheme::E0,
            Board::FE(_) => Scheme::FE,
            Board::Dpc(_) => Scheme::DPC,
        }
    }

    /// `System::reset`: Superchip RAM from 128 draws of `rng`, then the reset bank.
    fn reset(&mut self, rng: &mut Mt19937) {
        match self {
            Board::Rom2K(_) | Board::Rom4K(_) | Board::FE(_) => {}
            Board::F8(c) => c.reset(),
            Board::F8SC(c, ram) => {
                ram.reset(rng);
                c.reset();
            }
            Board::F6(c) => c.reset(),
            Board::F6SC(c, ram) => {
                ram.reset(rng);
                c.reset();
            }
            Board::F4(c) => c.reset(),
            Board::F4SC(c, ram) => {
                ram.reset(rng);
                c.reset();
            }
            Board::E0(c) => c.reset(),
            // Right after the system clock went to 0.
            Board::Dpc(c) => c.reset(0),
        }
    }

    /// Whether a read of `addr` (A12 = 1) is free of side effects, so [`Board::peek`] tells
    /// what it returns: no hotspot there and no Superchip RAM window.
    fn is_plain_rom(&self, addr: u16) -> bool {
        let a = addr & 0x0fff;
        let no_ram = a >= 0x100;
        match self {
            Board::Rom2K(_) | Board::Rom4K(_) | Board::FE(_) => true,
            Board::F8(_) => !(0xff8..=0xff9).contains(&a),
            Board::F8SC(..) => no_ram && !(0xff8..=0xff9).contains(&a),
            Board::F6(_) => !(0xff6..=0xff9).contains(&a),
            Board::F6SC(..) => no_ram && !(0xff6..=0xff9).contains(&a),
            Board::F4(_) => !(0xff4..=0xffb).contains(&a),
            Board::F4SC(..) => no_ram && !(0xff4..=0xffb).contains(&a),
            Board::E0(_) => a < 0xfe0,
            Board::Dpc(_) => Dpc::is_plain_rom(addr),
        }
    }

    /// The byte a read of `addr` would return, without triggering hotspots (look-ahead).
    fn peek(&self, addr: u16) -> u8 {
        match self {
            Board::Rom2K(c) => c.read(addr),
            Board::Rom4K(c) => c.read(addr),
            Board::F8(c) => c.peek(addr),
            Board::F8SC(c, ram) => ram.read(addr).unwrap_or_else(|| c.peek(addr)),
            Board::F6(c) => c.peek(addr),
            Board::F6SC(c, ram) => ram.read(addr).unwrap_or_else(|| c.peek(addr)),
            Board::F4(c) => c.peek(addr),
            Board::F4SC(c, ram) => ram.read(addr).unwrap_or_else(|| c.peek(addr)),
            Board::E0(c) => c.peek(addr),
            Board::FE(c) => c.read(addr),
            Board::Dpc(c) => c.peek(addr),
        }
    }

    /// A read at the full address `addr` (A12 = 1) at system clock `cycles`.
    #[inline(always)]
    fn read(&mut self, addr: u16, cycles: u32) -> u8 {
        match self {
            Board::Rom2K(c) => c.read(addr),
            Board::Rom4K(c) => c.read(addr),
            Board::F8(c) => c.read(addr),
            Board::F8SC(c, ram) => ram.read(addr).unwrap_or_else(|| c.read(addr)),
            Board::F6(c) => c.read(addr),
            Board::F6SC(c, ram) => ram.read(addr).unwrap_or_else(|| c.read(addr)),
            Board::F4(c) => c.read(addr),
            Board::F4SC(c, ram) => ram.read(addr).unwrap_or_else(|| c.read(addr)),
            Board::E0(c) => c.read(addr),
            Board::FE(c) => c.read(addr),
            Board::Dpc(c) => c.read(addr, cycles),
        }
    }

    /// A write at the full address `addr` (A12 = 1): hotspots and Superchip RAM.
    #[inline]
    fn write(&mut self, addr: u16, value: u8) {
        match self {
            Board::Rom2K(_) | Board::Rom4K(_) | Board::FE(_) => {}
            Board::F8(c) => c.write(addr),
            Board::F8SC(c, ram) => {
                if !ram.write(addr, value) {
                    c.write(addr);
                }
            }
            Board::F6(c) => c.write(addr),
            Board::F6SC(c, ram) => {
                if !ram.write(addr, value) {
                    c.write(addr);
                }
            }
            Board::F4(c) => c.write(addr),
            Board::F4SC(c, ram) => {
                if !ram.write(addr, value) {
                    c.write(addr);
                }
            }
            Board::E0(c) => c.write(addr),
            Board::Dpc(c) => c.write(addr, value),
        }
    }

    /// The 4 KiB bank in the window (E0: the slice in segment 0; FE: the bank an
    /// $Fxxx address reads, always 0).
    fn bank(&self) -> usize {
        match self {
            Board::Rom2K(_) | Board::Rom4K(_) | Board::FE(_) => 0,
            Board::F8(c) | Board::F8SC(c, _) => c.bank(),
            Board::F6(c) | Board::F6SC(c, _) => c.bank(),
            Board::F4(c) | Board::F4SC(c, _) => c.bank(),
            Board::E0(c) => usize::from(c.slices()[0]),
            Board::Dpc(c) => c.bank(),
        }
    }

    /// The Superchip RAM, if the cartridge has one.
    fn ram(&self) -> Option<&[u8; 128]> {
        match self {
            Board::F8SC(_, ram) | Board::F6SC(_, ram) | Board::F4SC(_, ram) => Some(ram.ram()),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::md5::{md5, parse_hex};

    /// An image whose byte at offset `i` tells the 4 KiB bank and the offset apart.
    fn image<const N: usize>() -> [u8; N] {
        let mut rom = [0u8; N];
        for (i, b) in rom.iter_mut().enumerate() {
            *b = ((i >> 12) as u8).wrapping_mul(0x40) ^ (i as u8) ^ ((i >> 8) as u8);
        }
        rom
    }

    #[test]
    fn two_k_mirrors() {
        let rom = image::<2048>();
        let mut c = Cart::from_rom(&rom).unwrap();
        assert_eq!(c.scheme(), Scheme::Rom2K);
        assert_eq!(c.read(0xf123, 0), rom[0x123]);
        assert_eq!(c.read(0xf923, 0), rom[0x123]);
        c.write(0x1000, 0xff);
        assert_eq!(c.read(0x1000, 0), rom[0]);
    }

    #[test]
    fn code_window_ends_before_code_that_runs_past_ffff() {
        let rom = image::<4096>();
        let c = Cart::from_rom(&rom).unwrap();
        // Three bytes in the window from $1000 to $1FFD, in every mirror but the top one.
        assert_eq!(c.code_window_end(0x1000), 0x1ffe);
        assert_eq!(c.code_window_end(0x1ffd), 0x1ffe);
        assert_eq!(c.code_window_end(0x1ffe), 0x1ffe);
        assert_eq!(c.code_window_end(0xf000), 0xfffd);
        assert_eq!(c.code_window_end(0xfffc), 0xfffd);
        assert_eq!(c.code_window_end(0xfffd), 0xfffd);
        assert_eq!(c.code_window_end(0x0080), 0x0080);
    }

    #[test]
    fn f8_hotspots_on_read_and_write() {
        let rom = image::<8192>();
        let mut c = Cart::from_rom(&rom).unwrap();
        assert_eq!(c.scheme(), Scheme::F8);
        let mut rng = Mt19937::new(1);
        c.reset(&mut rng);
        assert_eq!(c.bank(), 1);
        assert_eq!(c.read(0xf000, 0), rom[0x1000]);
        // Reading $1FF8 switches to bank 0 and returns bank 0's byte.
        assert_eq!(c.read(0x1ff8, 0), rom[0x0ff8]);
        assert_eq!(c.bank(), 0);
        assert_eq!(c.read(0xf000, 0), rom[0]);
        // A write of $FFF9 (a mirror) switches back.
        c.write(0xfff9, 0);
        assert_eq!(c.bank(), 1);
        // No RNG draws for a plain cartridge.
        assert_eq!(rng, Mt19937::new(1));
    }

    #[test]
    fn f8_swapped_by_md5_starts_in_bank_0() {
        let rom = image::<8192>();
        let md5 = parse_hex("75ee371ccfc4f43e7d9b8f24e1266b55").unwrap();
        let mut c = Cart::new(&rom, &md5).unwrap();
        assert_eq!(c.scheme(), Scheme::F8Swapped);
        assert_eq!(c.bank(), 1); // as installed
        c.reset(&mut Mt19937::new(1));
        assert_eq!(c.bank(), 0);
        assert_eq!(c.read(0x1000, 0), rom[0]);
        assert_eq!(
            Cart::new(&rom[..4096], &md5),
            Err(RomError::TooShort(Scheme::F8Swapped, 4096))
        );
    }

    #[test]
    fn f6_and_f4_hotspots() {
        let rom = image::<16384>();
        let mut c = Cart::with_scheme(&rom, Scheme::F6).unwrap();
        c.reset(&mut Mt19937::new(1));
        assert_eq!(c.bank(), 0);
        for (hotspot, bank) in [(0x1ff9u16, 3usize), (0x1ff7, 1), (0x1ff8, 2), (0x1ff6, 0)] {
            assert_eq!(
                c.read(hotspot, 0),
                rom[bank * 4096 + usize::from(hotspot & 0xfff)]
            );
            assert_eq!(c.bank(), bank);
        }
        c.write(0x1ff8, 0);
        assert_eq!(c.bank(), 2);

        let rom = image::<32768>();
        let mut c = Cart::with_scheme(&rom, Scheme::F4).unwrap();
        c.write(0x1ffb, 0);
        assert_eq!(c.bank(), 7);
        assert_eq!(c.read(0x1ff5, 0), rom[0x1ff5]);
        assert_eq!(c.bank(), 1);
    }

    #[test]
    fn superchip_windows_and_draws() {
        let mut rom = image::<8192>();
        // Uniform RAM windows make the detector pick F8SC.
        rom[..256].fill(0xaa);
        rom[4096..4096 + 256].fill(0xbb);
        let mut c = Cart::from_rom(&rom).unwrap();
        assert_eq!(c.scheme(), Scheme::F8SC);
        let mut rng = Mt19937::new(7);
        c.reset(&mut rng);
        let mut check = Mt19937::new(7);
        let expected: [u8; 128] = core::array::from_fn(|_| check.next_u32() as u8);
        assert_eq!(c.ram(), Some(&expected));
        assert_eq!(rng, check);
        assert_eq!(c.bank(), 1);
        // Write window stores, read window returns; reading the write window gives ROM.
        c.write(0x1005, 0x42);
        assert_eq!(c.read(0x1085, 0), 0x42);
        assert_eq!(c.read(0x1005, 0), 0xbb);
        c.write(0x1085, 0x99); // the read window ignores writes
        assert_eq!(c.read(0x1085, 0), 0x42);
        // The hotspots still work.
        assert_eq!(c.read(0x1ff8, 0), rom[0x0ff8]);
        assert_eq!(c.bank(), 0);
    }

    #[test]
    fn f4sc_writes_do_not_switch() {
        let mut rom = image::<32768>();
        for bank in 0..8 {
            rom[bank * 4096..bank * 4096 + 256].fill(0);
        }
        let mut c = Cart::from_rom(&rom).unwrap();
        assert_eq!(c.scheme(), Scheme::F4SC);
        c.reset(&mut Mt19937::new(3));
        c.write(0x1ff7, 0);
        assert_eq!(c.bank(), 0);
        c.read(0x1ff7, 0);
        assert_eq!(c.bank(), 3);
    }

    #[test]
    fn e0_segments() {
        let rom = image::<8192>();
        let mut c = Cart::with_scheme(&rom, Scheme::E0).unwrap();
        assert_eq!(c.read(0x1000, 0), rom[4 * 1024]);
        assert_eq!(c.read(0x1c00, 0), rom[7 * 1024]);
        c.read(0x1fe2, 0); // segment 0 <- slice 2
        c.write(0x1fe9, 0); // segment 1 <- slice 1
        c.read(0x1ff7, 0); // segment 2 <- slice 7
        assert_eq!(c.read(0x1003, 0), rom[2 * 1024 + 3]);
        assert_eq!(c.read(0x1403, 0), rom[1024 + 3]);
        assert_eq!(c.read(0x1803, 0), rom[7 * 1024 + 3]);
        c.reset(&mut Mt19937::new(1));
        assert_eq!(c.read(0x1403, 0), rom[5 * 1024 + 3]);
    }

    #[test]
    fn fe_follows_a13() {
        let rom = image::<8192>();
        let mut c = Cart::with_scheme(&rom, Scheme::FE).unwrap();
        assert_eq!(c.read(0xf010, 0), rom[0x0010]);
        assert_eq!(c.read(0xd010, 0), rom[0x1010]);
        assert_eq!(c.read(0x1010, 0), rom[0x1010]);
    }

    #[test]
    fn errors_display() {
        use core::fmt::Write;
        let mut s: heapless::String<128> = heapless::String::new();
        write!(s, "{}", RomError::Unsupported(Scheme::ThreeF)).unwrap();
        assert_eq!(s, "the 3F bankswitching scheme is not supported");
        assert_eq!(
            Cart::from_rom(&[0u8; 12288]),
            Err(RomError::Unsupported(Scheme::FASC))
        );
        assert_eq!(Cart::from_rom(&[]), Err(RomError::Empty));
    }

    /// No image of any size or content panics, whatever is then read or written.
    #[test]
    fn arbitrary_images_never_panic() {
        let mut rng = Mt19937::new(2024);
        let mut buf = [0u8; 40_000];
        let sizes = [
            0usize, 1, 2, 3, 5, 255, 256, 2047, 2048, 2049, 4095, 4096, 4097, 8191, 8192, 8193,
            8448, 10240, 12288, 16383, 16384, 16385, 32767, 32768, 32769, 39_999,
        ];
        for round in 0..6 {
            for b in buf.iter_mut() {
                // Mostly random, sometimes uniform runs (Superchip windows) or signatures.
                *b = match round {
                    0 => 0,
                    1 => 0x85,
                    _ => rng.next_u32() as u8,
                };
            }
            if round == 3 {
                buf[100..103].copy_from_slice(&[0xad, 0xe9, 0xff]);
            }
            if round == 4 {
                for i in (0..buf.len() - 1).step_by(97) {
                    buf[i] = 0x85;
                    buf[i + 1] = 0x3f;
                }
            }
            for &size in &sizes {
                let rom = &buf[..size];
                let md5 = md5(rom);
                let mut carts = [Cart::new(rom, &md5).ok(), None];
                for scheme in [
                    Scheme::Rom2K,
                    Scheme::F8SC,
                    Scheme::F6SC,
                    Scheme::F4SC,
                    Scheme::E0,
                    Scheme::FE,
                ] {
                    carts[1] = Cart::with_scheme(rom, scheme).ok();
                    for cart in carts.iter_mut().flatten() {
                        cart.reset(&mut rng);
                        for _ in 0..2_000 {
                            let r = rng.next_u32();
                            let addr = r as u16;
                            if r & 0x1_0000 == 0 {
                                let _ = cart.read(addr, 0);
                            } else {
                                cart.write(addr, (r >> 24) as u8);
                            }
                            let _ = (cart.bank(), cart.ram(), cart.scheme());
                        }
                    }
                }
            }
        }
    }
}
