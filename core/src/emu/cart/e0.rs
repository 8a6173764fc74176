//! E0: Parker Brothers' 8K scheme. The cartridge space is four 1 KiB segments; the last
//! always shows the image's last 1 KiB (slice 7), and each of the first three can show
//! any of the eight slices: an access (read or write) of $1FE0-$1FE7 puts slice 0..7 in
//! segment 0, $1FE8-$1FEF in segment 1, $1FF0-$1FF7 in segment 2. Reset (and power-on)
//! selects slices 4, 5, 6 for segments 0, 1, 2.

/// An E0 cartridge.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct E0<'rom> {
    rom: &'rom [u8; 8192],
    slices: [u8; 4],
}

const RESET_SLICES: [u8; 4] = [4, 5, 6, 7];

impl<'rom> E0<'rom> {
    /// The first 8 KiB of `rom`; `None` if `rom` is shorter.
    pub fn new(rom: &'rom [u8]) -> Option<Self> {
        Some(E0 {
            rom: rom.get(..8192)?.try_into().ok()?,
            slices: RESET_SLICES,
        })
    }

    /// Slices 4, 5, 6 (and the fixed 7).
    pub fn reset(&mut self) {
        self.slices = RESET_SLICES;
    }

    #[inline]
    fn access(&mut self, addr: u16) {
        let a = addr & 0x0fff;
        if (0x0fe0..0x0ff8).contains(&a) {
            let segment = usize::from((a - 0x0fe0) >> 3);
            self.slices[segment] = (a & 7) as u8;
        }
    }

    /// A read: hotspot check, then the byte of the slice in that segment.
    #[inline]
    pub fn read(&mut self, addr: u16) -> u8 {
        self.access(addr);
        self.peek(addr)
    }

    /// The byte at `addr`, without the hotspot check.
    #[inline]
    pub fn peek(&self, addr: u16) -> u8 {
        let a = usize::from(addr & 0x0fff);
        let slice = usize::from(self.slices[a >> 10] & 7);
        self.rom[(slice << 10) | (a & 0x03ff)]
    }

    /// A write: only the hotspot check.
    #[inline]
    pub fn write(&mut self, addr: u16) {
        self.access(addr);
    }

    /// The slices shown in the four segments.
    pub fn slices(&self) -> [u8; 4] {
        self.slices
    }
}
