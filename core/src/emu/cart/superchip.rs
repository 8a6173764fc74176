//! The Superchip: 128 bytes of RAM that F8SC, F6SC and F4SC cartridges add to their
//! bankswitched ROM. The RAM takes the first 256 bytes of the cartridge space in every
//! bank: writes to $1000-$107F store into it, reads of $1080-$10FF return it (the
//! cartridge port has no read/write line, hence two windows).
//!
//! As ALE emulates it, a read of the write window returns the ROM byte underneath (of the
//! current bank) and a write to the read window does nothing. Every reset refills the
//! RAM with 128 draws from the system's random generator (the low byte of each draw),
//! after the RIOT's draw, then selects the reset bank.

use crate::util::rng::Mt19937;

/// The Superchip RAM.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SuperChip {
    ram: [u8; 128],
}

impl Default for SuperChip {
    fn default() -> Self {
        Self::new()
    }
}

impl SuperChip {
    /// Zeroed RAM (ALE's contents before the first reset are never observable).
    pub const fn new() -> Self {
        SuperChip { ram: [0; 128] }
    }

    /// 128 draws from `rng`, one per byte.
    pub fn reset(&mut self, rng: &mut Mt19937) {
        for byte in self.ram.iter_mut() {
            *byte = rng.next_u32() as u8;
        }
    }

    /// The byte a read of `addr` returns if `addr` is in the read window.
    #[inline]
    pub fn read(&self, addr: u16) -> Option<u8> {
        let a = addr & 0x0fff;
        (0x0080..0x0100)
            .contains(&a)
            .then(|| self.ram[usize::from(a & 0x7f)])
    }

    /// Stores a write to the write window; `false` if `addr` is outside it.
    #[inline]
    pub fn write(&mut self, addr: u16, value: u8) -> bool {
        let a = addr & 0x0fff;
        if a < 0x0080 {
            self.ram[usize::from(a)] = value;
            true
        } else {
            false
        }
    }

    /// Whether `addr` is in either window (accesses there never reach the hotspots).
    #[inline]
    pub fn covers(addr: u16) -> bool {
        addr & 0x0fff < 0x0100
    }

    /// The 128 bytes.
    pub fn ram(&self) -> &[u8; 128] {
        &self.ram
    }
}
