//! DPC: Activision's Display Processor Chip (Pitfall II), as ALE 0.12.1's Stella 2.4.2
//! runs it. The image is 8 KiB of program in two F8-style banks, then 2 KiB of display
//! data the chip reads for the game (10,240 bytes; the dump ALE ships has 255 more,
//! ignored).
//!
//! - **Banks**: any access of $1FF8 selects bank 0, of $1FF9 bank 1; reset selects bank 1.
//! - **Data fetchers**: eight, each with an 8-bit top and bottom register, an 11-bit
//!   counter and a flag. Reading $1000-$103F ("function" = bits 3-5, fetcher = bits 0-2)
//!   first updates the flag (counter low byte = top: $FF, = bottom: $00), then returns:
//!   function 0: the random number (fetchers 0-3) or the music amplitude (4-7);
//!   1: the display byte at `2047 - counter`; 2: that byte AND the flag; 7: the flag;
//!   others 0. Then the counter counts down (mod 2048), except for fetchers 5-7 in music
//!   mode. Writing $1040-$107F sets, by function: 0 the top (and clears the flag), 1 the
//!   bottom, 2 the counter's low byte (in music mode it is loaded from the top), 3 the
//!   counter's high three bits (for fetchers 5-7 bit 4 also turns music mode on or off),
//!   6 resets the random number to 1.
//! - **Music**: fetchers 5-7 in music mode count down at the chip's 15,750 Hz oscillator
//!   instead: on a music read, the CPU cycles since the last update are turned into
//!   oscillator clocks (`15750 * cycles / 1193191.66666667` plus the fraction kept from
//!   before, in double precision, as Stella computes it); each such fetcher's low counter
//!   moves down by the whole clocks modulo `top + 1` (0 if the top is 0) and its flag
//!   follows the bottom/top window. The amplitude is a table entry indexed by the three
//!   flags.
//! - **Random numbers**: an 8-bit shift register shifted left once on every access the
//!   chip sees, the new bit 0 being NOT(b7 ^ b5 ^ b4 ^ b3). Stella only lets the chip see
//!   the accesses of its two register pages ($1000-$107F), the page of the hotspots
//!   ($1FC0-$1FFF) and every write; reads of $1080-$1FBF go straight to the ROM and do
//!   not clock it. That is kept here: those reads are plain ROM.
//!
//! The fetchers, flags, music modes and random number survive a system reset (Stella
//! initialises them once, when the cartridge is built).

/// The amplitude of the three music channels' flags (bit 0: fetcher 5, ...).
const MUSIC_AMPLITUDES: [u8; 8] = [0x00, 0x04, 0x05, 0x09, 0x06, 0x0a, 0x0b, 0x0f];

/// CPU clock and the chip's oscillator, in Hz, as Stella writes them.
const CPU_HZ: f64 = 1_193_191.666_666_67;
const OSC_HZ: f64 = 15_750.0;

/// A DPC cartridge.
#[derive(Clone, Debug, PartialEq)]
pub struct Dpc<'rom> {
    program: &'rom [u8; 8192],
    display: &'rom [u8; 2048],
    bank: u8,
    tops: [u8; 8],
    bottoms: [u8; 8],
    counters: [u16; 8],
    flags: [u8; 8],
    music: [bool; 3],
    random: u8,
    /// System cycles at the last music update.
    cycles: u32,
    fractional_clocks: f64,
}

impl Eq for Dpc<'_> {}

impl<'rom> Dpc<'rom> {
    /// Program and display data from the first 10 KiB of `rom`; `None` if it is shorter.
    pub fn new(rom: &'rom [u8]) -> Option<Self> {
        Some(Dpc {
            program: rom.get(..8192)?.try_into().ok()?,
            display: rom.get(8192..10240)?.try_into().ok()?,
            bank: 1,
            tops: [0; 8],
            bottoms: [0; 8],
            counters: [0; 8],
            flags: [0; 8],
            music: [false; 3],
            random: 1,
            cycles: 0,
            fractional_clocks: 0.0,
        })
    }

    /// `reset`: the music clock restarts at the system clock `cycles`; bank 1.
    pub fn reset(&mut self, cycles: u32) {
        self.cycles = cycles;
        self.fractional_clocks = 0.0;
        self.bank = 1;
    }

    /// The system clock goes back to 0 from `cycles`.
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        self.cycles = self.cycles.wrapping_sub(cycles);
    }

    /// The current bank (0 or 1).
    pub fn bank(&self) -> usize {
        usize::from(self.bank)
    }

    /// Whether a read of `addr` goes straight to the ROM (no chip access).
    pub fn is_plain_rom(addr: u16) -> bool {
        (0x080..0xfc0).contains(&(addr & 0x0fff))
    }

    /// The program byte at `addr` in the current bank (what a plain read returns).
    pub fn peek(&self, addr: u16) -> u8 {
        self.program[(usize::from(self.bank & 1) << 12) | usize::from(addr & 0x0fff)]
    }

    fn clock_random(&mut self) {
        let r = self.random;
        let taps = (r >> 7) ^ (r >> 5) ^ (r >> 4) ^ (r >> 3);
        self.random = (r << 1) | (!taps & 1);
    }

    fn hotspot(&mut self, a: u16) {
        match a {
            0x0ff8 => self.bank = 0,
            0x0ff9 => self.bank = 1,
            _ => {}
        }
    }

    /// Brings the music fetchers up to system clock `now`.
    fn update_music(&mut self, now: u32) {
        let cycles = now.wrapping_sub(self.cycles) as i32;
        self.cycles = now;
        let clocks = (OSC_HZ * f64::from(cycles)) / CPU_HZ + self.fractional_clocks;
        let whole = clocks as i32;
        self.fractional_clocks = clocks - f64::from(whole);
        if whole <= 0 {
            return;
        }
        for x in 5..8 {
            if !self.music[x - 5] {
                continue;
            }
            let top = i32::from(self.tops[x]);
            let mut low = i32::from(self.counters[x] & 0x00ff);
            if top != 0 {
                low -= whole % (top + 1);
                if low < 0 {
                    low += top + 1;
                }
            } else {
                low = 0;
            }
            if low <= i32::from(self.bottoms[x]) {
                self.flags[x] = 0x00;
            } else if low <= top {
                self.flags[x] = 0xff;
            }
            self.counters[x] = (self.counters[x] & 0x0700) | low as u16;
        }
    }

    /// A read of `addr` at system clock `cycles` (addresses the chip sees; plain ROM
    /// reads are the cartridge window's).
    pub fn read(&mut self, addr: u16, cycles: u32) -> u8 {
        let a = addr & 0x0fff;
        self.clock_random();
        if a >= 0x040 {
            self.hotspot(a);
            return self.peek(addr);
        }
        let index = usize::from(a & 0x07);
        let function = (a >> 3) & 0x07;
        let low = (self.counters[index] & 0x00ff) as u8;
        if low == self.tops[index] {
            self.flags[index] = 0xff;
        } else if low == self.bottoms[index] {
            self.flags[index] = 0x00;
        }
        let display = self.display[usize::from(2047 - (self.counters[index] & 0x07ff))];
        let result = match function {
            0 if index < 4 => self.random,
            0 => {
                self.update_music(cycles);
                let channels = (0..3)
                    .filter(|&k| self.music[k] && self.flags[5 + k] != 0)
                    .fold(0, |acc, k| acc | (1 << k));
                MUSIC_AMPLITUDES[channels]
            }
            1 => display,
            2 => display & self.flags[index],
            7 => self.flags[index],
            _ => 0,
        };
        if index < 5 || !self.music[index - 5] {
            self.counters[index] = self.counters[index].wrapping_sub(1) & 0x07ff;
        }
        result
    }

    /// A write of `value` to `addr`.
    pub fn write(&mut self, addr: u16, value: u8) {
        let a = addr & 0x0fff;
        self.clock_random();
        if !(0x040..0x080).contains(&a) {
            self.hotspot(a);
            return;
        }
        let index = usize::from(a & 0x07);
        let music = index >= 5 && self.music[index - 5];
        match (a >> 3) & 0x07 {
            0 => {
                self.tops[index] = value;
                self.flags[index] = 0x00;
            }
            1 => self.bottoms[index] = value,
            2 => {
                let low = if music { self.tops[index] } else { value };
                self.counters[index] = (self.counters[index] & 0x0700) | u16::from(low);
            }
            3 => {
                self.counters[index] =
                    (u16::from(value & 0x07) << 8) | (self.counters[index] & 0x00ff);
                if index >= 5 {
                    self.music[index - 5] = value & 0x10 != 0;
                }
            }
            6 => self.random = 1,
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image() -> Vec<u8> {
        let mut rom = vec![0u8; 10495];
        for (i, b) in rom.iter_mut().enumerate() {
            *b = (i % 251) as u8;
        }
        rom
    }

    #[test]
    fn banks_and_reset() {
        let rom = image();
        let mut c = Dpc::new(&rom).unwrap();
        assert_eq!(c.bank(), 1);
        assert_eq!(c.read(0x1ff8, 0), rom[0x0ff8]);
        assert_eq!(c.bank(), 0);
        c.write(0x1ff9, 0);
        assert_eq!(c.bank(), 1);
        assert_eq!(c.peek(0x1123), rom[0x1123]);
        c.write(0x1ff8, 0);
        c.reset(0);
        assert_eq!(c.bank(), 1);
        assert!(Dpc::new(&rom[..10239]).is_none());
        assert!(Dpc::is_plain_rom(0x1080) && !Dpc::is_plain_rom(0x107f));
        assert!(!Dpc::is_plain_rom(0x1fc0) && Dpc::is_plain_rom(0x1fbf));
    }

    #[test]
    fn random_number_register() {
        let rom = image();
        let mut c = Dpc::new(&rom).unwrap();
        // The read itself clocks the register first: 1 -> 3 (taps all 0, so bit 0 = 1).
        assert_eq!(c.read(0x1000, 0), 0x03);
        assert_eq!(c.read(0x1001, 0), 0x07);
        // Shift-register sequence: bit 0 = NOT(b7 ^ b5 ^ b4 ^ b3).
        let mut r: u8 = 0x07;
        for _ in 0..300 {
            let bit = !((r >> 7) ^ (r >> 5) ^ (r >> 4) ^ (r >> 3)) & 1;
            r = (r << 1) | bit;
            assert_eq!(c.read(0x1002, 0), r);
        }
        c.write(0x1070, 0); // function 6: reset to 1 (after this access's clock)
        assert_eq!(c.random, 1);
    }

    #[test]
    fn data_fetcher_reads_count_down_with_flags() {
        let rom = image();
        let mut c = Dpc::new(&rom).unwrap();
        // Fetcher 2: top 0x05, bottom 0x02, counter 0x106.
        c.write(0x1042, 0x05);
        c.write(0x104a, 0x02);
        c.write(0x1052, 0x06);
        c.write(0x105a, 0x01);
        assert_eq!(c.counters[2], 0x106);
        let disp = |counter: usize| rom[8192 + 2047 - counter];
        assert_eq!(c.read(0x100a, 0), disp(0x106)); // function 1
        assert_eq!(c.read(0x103a, 0), 0xff); // function 7: the low byte met the top (5)
        assert_eq!(c.read(0x1012, 0), disp(0x104)); // function 2: AND flag 0xff
        assert_eq!(c.read(0x1012, 0), disp(0x103));
        assert_eq!(c.read(0x1012, 0), 0); // low = bottom: flag cleared
        assert_eq!(c.counters[2], 0x101);
        // Counters wrap modulo 2048.
        c.write(0x1050, 0x00);
        c.write(0x1058, 0x00);
        c.read(0x1008, 0);
        assert_eq!(c.counters[0], 0x7ff);
    }

    #[test]
    fn music_fetchers_follow_the_oscillator() {
        let rom = image();
        let mut c = Dpc::new(&rom).unwrap();
        // Fetcher 5 in music mode: top 9, bottom 4, low counter loaded from the top.
        c.write(0x1045, 9);
        c.write(0x104d, 4);
        c.write(0x105d, 0x10);
        c.write(0x1055, 0);
        assert!(c.music[0]);
        assert_eq!(c.counters[5] & 0xff, 9);
        // 1193191.67 / 15750 = 75.76 cycles per oscillator clock: 76 cycles are one.
        assert_eq!(c.read(0x1005, 76), MUSIC_AMPLITUDES[1]);
        assert_eq!(c.counters[5] & 0xff, 8);
        // Five more clocks: low 3 <= bottom, flag off.
        assert_eq!(c.read(0x1005, 76 + 5 * 76), MUSIC_AMPLITUDES[0]);
        assert_eq!(c.counters[5] & 0xff, 3);
        // Music reads do not clock a music fetcher's counter.
        assert_eq!(c.counters[5] >> 8, 0);
    }
}
