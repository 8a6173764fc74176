//! FE: Activision's 8K scheme (Decathlon, Robot Tank), as ALE simplifies it: the bank is
//! chosen by address line A13 of each access, which the 6507 does not have but which
//! these games' JSR/RTS targets set (code at $Dxxx runs from the second 4 KiB of the
//! image, code at $Fxxx from the first). So the console must pass the CPU's full 16-bit
//! address. There is no state and writes do nothing.

/// An FE cartridge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FE<'rom> {
    rom: &'rom [u8; 8192],
}

impl<'rom> FE<'rom> {
    /// The first 8 KiB of `rom`; `None` if `rom` is shorter.
    pub fn new(rom: &'rom [u8]) -> Option<Self> {
        Some(FE {
            rom: rom.get(..8192)?.try_into().ok()?,
        })
    }

    /// The byte at the full 16-bit `addr`: A13 = 1 reads bank 0, A13 = 0 bank 1.
    #[inline]
    pub fn read(&self, addr: u16) -> u8 {
        let bank = if addr & 0x2000 == 0 { 0x1000 } else { 0 };
        self.rom[bank | usize::from(addr & 0x0fff)]
    }

    /// The bank the last 4 KiB window shows for `addr`.
    pub fn bank_for(addr: u16) -> usize {
        usize::from(addr & 0x2000 == 0)
    }
}
