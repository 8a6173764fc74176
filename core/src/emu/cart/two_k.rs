//! 2K: a single 2 KiB ROM, no bankswitching. The cartridge port has 4 KiB of address
//! space ($1000-$1FFF), so the image appears twice (A11 is not connected).

/// A 2K cartridge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rom2K<'rom> {
    rom: &'rom [u8; 2048],
}

impl<'rom> Rom2K<'rom> {
    /// The first 2 KiB of `rom` (ALE uses just those when a 4K image has equal halves);
    /// `None` if `rom` is shorter.
    pub fn new(rom: &'rom [u8]) -> Option<Self> {
        Some(Rom2K {
            rom: rom.get(..2048)?.try_into().ok()?,
        })
    }

    /// The byte at `addr` (A10..A0).
    #[inline(always)]
    pub fn read(&self, addr: u16) -> u8 {
        self.rom[usize::from(addr & 0x07ff)]
    }
}
