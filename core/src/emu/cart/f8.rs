//! F8: Atari's 8K scheme, two 4 KiB banks. Any access (read or write) of $1FF8 selects
//! bank 0 and of $1FF9 bank 1 (A11..A0 = $FF8/$FF9 in any mirror); a read of a hotspot
//! returns the byte of the bank it has just selected.
//!
//! Reset selects bank 1, except for two ROMs whose banks were dumped in the opposite
//! order (see `detect`), which start in bank 0. Before the first reset ALE's cartridge
//! sits in bank 1 in both cases.

/// An F8 cartridge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct F8<'rom> {
    rom: &'rom [u8; 8192],
    bank: u8,
    reset_bank: u8,
}

impl<'rom> F8<'rom> {
    /// The first 8 KiB of `rom`; `swapped` makes bank 0 the reset bank. `None` if `rom`
    /// is shorter.
    pub fn new(rom: &'rom [u8], swapped: bool) -> Option<Self> {
        Some(F8 {
            rom: rom.get(..8192)?.try_into().ok()?,
            bank: 1,
            reset_bank: if swapped { 0 } else { 1 },
        })
    }

    /// Selects the reset bank.
    pub fn reset(&mut self) {
        self.bank = self.reset_bank;
    }

    /// The hotspot check every access makes.
    #[inline]
    fn access(&mut self, addr: u16) {
        match addr & 0x0fff {
            0x0ff8 => self.bank = 0,
            0x0ff9 => self.bank = 1,
            _ => {}
        }
    }

    /// A read: hotspot check, then the byte in the current bank.
    #[inline(always)]
    pub fn read(&mut self, addr: u16) -> u8 {
        self.access(addr);
        self.peek(addr)
    }

    /// The byte in the current bank, without the hotspot check.
    #[inline]
    pub fn peek(&self, addr: u16) -> u8 {
        let offset = usize::from(self.bank & 1) << 12;
        self.rom[offset | usize::from(addr & 0x0fff)]
    }

    /// A write: only the hotspot check (ROM cannot be written).
    #[inline]
    pub fn write(&mut self, addr: u16) {
        self.access(addr);
    }

    /// Whether bank 0 is the reset bank ("F8 swapped").
    pub fn is_swapped(&self) -> bool {
        self.reset_bank == 0
    }

    /// The current bank (0 or 1).
    pub fn bank(&self) -> usize {
        usize::from(self.bank)
    }
}
