//! 4K: a single 4 KiB ROM filling the cartridge space, no bankswitching.

/// A 4K cartridge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rom4K<'rom> {
    rom: &'rom [u8; 4096],
}

impl<'rom> Rom4K<'rom> {
    /// The first 4 KiB of `rom` (an 8K image with equal halves is a 4K game); `None` if
    /// `rom` is shorter.
    pub fn new(rom: &'rom [u8]) -> Option<Self> {
        Some(Rom4K {
            rom: rom.get(..4096)?.try_into().ok()?,
        })
    }

    /// The byte at `addr` (A11..A0).
    #[inline(always)]
    pub fn read(&self, addr: u16) -> u8 {
        self.rom[usize::from(addr & 0x0fff)]
    }
}
