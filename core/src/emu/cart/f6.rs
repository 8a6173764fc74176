//! F6: Atari's 16K scheme, four 4 KiB banks selected by any access (read or write) of
//! $1FF6..$1FF9 (bank 0..3). Reset selects bank 0.

/// An F6 cartridge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct F6<'rom> {
    rom: &'rom [u8; 16384],
    bank: u8,
}

impl<'rom> F6<'rom> {
    /// The first 16 KiB of `rom`; `None` if `rom` is shorter.
    pub fn new(rom: &'rom [u8]) -> Option<Self> {
        Some(F6 {
            rom: rom.get(..16384)?.try_into().ok()?,
            bank: 0,
        })
    }

    /// Selects bank 0.
    pub fn reset(&mut self) {
        self.bank = 0;
    }

    #[inline]
    fn access(&mut self, addr: u16) {
        let a = addr & 0x0fff;
        if (0x0ff6..=0x0ff9).contains(&a) {
            self.bank = (a - 0x0ff6) as u8;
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
        let offset = usize::from(self.bank & 3) << 12;
        self.rom[offset | usize::from(addr & 0x0fff)]
    }

    /// A write: only the hotspot check.
    #[inline]
    pub fn write(&mut self, addr: u16) {
        self.access(addr);
    }

    /// The current bank (0..=3).
    pub fn bank(&self) -> usize {
        usize::from(self.bank)
    }
}
