//! F4: Atari's 32K scheme, eight 4 KiB banks selected by an access of $1FF4..$1FFB
//! (bank 0..7). Reset selects bank 0.
//!
//! ALE's F4SC (the same with a Superchip) compares the *unmasked* address of a write
//! with $0FF4..$0FFB, which a cartridge address never is: on F4SC only reads switch
//! banks. `write_switches` carries that difference.

/// An F4 cartridge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct F4<'rom> {
    rom: &'rom [u8; 32768],
    bank: u8,
    write_switches: bool,
}

impl<'rom> F4<'rom> {
    /// The first 32 KiB of `rom`; `write_switches` = whether writes of the hotspots
    /// switch banks (true for F4, false for F4SC). `None` if `rom` is shorter.
    pub fn new(rom: &'rom [u8], write_switches: bool) -> Option<Self> {
        Some(F4 {
            rom: rom.get(..32768)?.try_into().ok()?,
            bank: 0,
            write_switches,
        })
    }

    /// Selects bank 0.
    pub fn reset(&mut self) {
        self.bank = 0;
    }

    #[inline]
    fn access(&mut self, addr: u16) {
        let a = addr & 0x0fff;
        if (0x0ff4..=0x0ffb).contains(&a) {
            self.bank = (a - 0x0ff4) as u8;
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
        let offset = usize::from(self.bank & 7) << 12;
        self.rom[offset | usize::from(addr & 0x0fff)]
    }

    /// A write: the hotspot check, if this variant's writes switch.
    #[inline]
    pub fn write(&mut self, addr: u16) {
        if self.write_switches {
            self.access(addr);
        }
    }

    /// The current bank (0..=7).
    pub fn bank(&self) -> usize {
        usize::from(self.bank)
    }
}
