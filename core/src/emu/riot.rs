//! The 6532 RIOT ("RAM, I/O, timer") as ALE 0.12.1 emulates it (Stella 2.4.2's `M6532`).
//! It reads the controllers on port A and the console switches on port B
//! ([`crate::emu::controllers`]).
//!
//! # Address decoding
//!
//! On the 13-bit bus the RIOT answers when A12 = 0 and A7 = 1 (`addr & 0x1080 == 0x0080`,
//! see [`Riot::selects`]); A9 then picks RAM (0) or the I/O and timer registers (1). All
//! other lines are ignored, so the 128 bytes of RAM repeat at $80, $180, $480, ... and the
//! registers at every address with A9 set.
//!
//! - **RAM**: byte `addr & 0x7F`. ALE maps it straight into its page table, so RAM
//!   accesses never reach the device logic and have no side effects.
//! - **Reads** of the registers decode only A2..A0: 0 SWCHA (port A pins), 1 SWACNT
//!   (port A direction), 2 SWCHB (console switches), 3 SWBCNT (port B direction), 4 and 6
//!   INTIM (timer), 5 and 7 TIMINT (interrupt flag in bit 7, other bits 0).
//! - **Writes** decode A4 and A2..A0: A2..A0 = 0 is SWCHA (the value goes to the
//!   controllers, which ignore it), 1 SWACNT, 2 SWCHB and 3 SWBCNT are ignored (ALE's
//!   SWBCNT write is disabled, so SWBCNT always reads 0); with A2 = 1, A4 = 1 writes the
//!   timer (A1..A0 = 0/1/2/3 for intervals of 1/8/64/1024 cycles, TIM1T/TIM8T/TIM64T/
//!   T1024T) and A4 = 0 selects the edge-detect control, which ALE ignores.
//!
//! Port reads ignore the direction registers: SWCHA is always the eight controller pins
//! and SWCHB always the switches, whatever SWACNT and SWBCNT say.
//!
//! # The interval timer
//!
//! ALE does not count the timer down; it remembers the value written (`T`, 0..=255), the
//! interval (`2^s` cycles) and the system cycle `W` of the write, and derives INTIM at a
//! read at system cycle `C` from `d = C - 1 - W` (wrapping 32-bit arithmetic):
//!
//! - while `T - (d >> s) - 1 >= 0`, INTIM is that value: the timer reads `T - 1` right
//!   after the write and decrements once per interval;
//! - at `d = T << s` exactly it reads `$FF` (the underflow);
//! - from the first INTIM read with `d > T << s`, the RIOT latches "read after
//!   interrupt" at that read's cycle `R` and from then on returns
//!   `T - (d >> s) - (R - W - (T << s))` truncated to a byte. This is ALE's (unphysical)
//!   formula and it is kept as is: the real chip would count down once per cycle.
//!   A read at `d > T << s` before the latch returns `(T << s) - d - 1`.
//!
//! TIMINT reads `$80` once `T - (d >> s) - 1 < 0` until the latch is set by an INTIM
//! read, `$00` otherwise; reading it changes nothing. Writing the timer clears the latch.
//!
//! # What the console must pass
//!
//! Every `cycles` argument is ALE's system cycle counter at the moment of the access, in
//! CPU cycles: with the CPU's charge-at-fetch accounting, that is the count *after* the
//! whole base cost of the current instruction (and a page-crossing penalty) has been
//! added, including cycles the TIA stalled the CPU for (WSYNC). ALE zeroes that counter
//! at every frame start (and on `System::reset`), after calling
//! [`Riot::system_cycles_reset`] with the value it had. Only differences of cycle counts
//! enter the formulas (mod 2^32), so a console may instead pass a free-running wrapping
//! `u32` counter and never call the hook; both give identical results.
//!
//! # Power-on and reset, and ALE's random draws
//!
//! ALE's `System` owns one `Random` (an `std::mt19937`, here [`Mt19937`]) seeded in the
//! `System` constructor with the setting `system_random_seed`, **4753849** by default
//! (ALE's `Settings`; ale-py never changes it). Nothing in ALE turns this
//! randomisation off; it is deterministic because the seed is fixed. The draws, in order:
//!
//! 1. Constructing the console: [`Riot::new`] draws 128 numbers for the RAM (byte `i` is
//!    the low 8 bits of draw `i`), then calls [`Riot::reset`].
//! 2. Every [`Riot::reset`] draws one number `r` and sets `T = 25 + r % 75` with the
//!    64-cycle interval and `W` = the reset cycle; DDRA and DDRB go to 0. RAM is *not*
//!    redrawn, and the console switches keep their state.
//! 3. `System::reset` zeroes the cycle counter, then resets the devices in the order they
//!    were attached: RIOT (one draw), TIA (no draws), cartridge (128 draws for the RAM of
//!    the Superchip schemes, none otherwise), then the CPU.
//!
//! ALE resets the system once more while constructing the console (display format
//! auto-detection runs 60 frames between two `System::reset`s for ROMs whose properties
//! do not fix the format, which is all seven DQN games), then again on every
//! `reset_game`.

use crate::emu::controllers::{Ports, Switches};
use crate::emu::event::Events;
use crate::util::rng::Mt19937;

/// ALE's default `system_random_seed`, with which the system's [`Mt19937`] is seeded.
pub const SYSTEM_RANDOM_SEED: u32 = 4_753_849;

/// Timer intervals as shifts: 1, 8, 64 and 1024 cycles, selected by A1..A0 of a write.
const INTERVAL_SHIFTS: [u32; 4] = [0, 3, 6, 10];

/// The interval shift a reset selects (64 cycles).
const RESET_SHIFT: u32 = 6;

/// Bytes of RIOT RAM, mapped at 0x80..=0xFF (ALE's `RAM_LENGTH`).
pub const RAM_SIZE: usize = 128;

/// The 6532: RAM, the two ports and the interval timer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Riot {
    ram: [u8; RAM_SIZE],
    /// The value last written to the timer (`T`).
    timer: u32,
    /// log2 of the interval (`s`).
    shift: u32,
    /// The system cycle of the timer write (`W`).
    set_at: u32,
    /// The cycle of the first INTIM read after the underflow (`R`), valid when latched.
    latched_at: u32,
    /// Whether INTIM has been read after the underflow since the last timer write.
    latched: bool,
    ddra: u8,
    ddrb: u8,
    switches: Switches,
    ports: Ports,
}

impl Riot {
    /// Whether the RIOT answers at `addr` (A12 = 0, A7 = 1 on the 13-bit bus).
    #[inline]
    pub const fn selects(addr: u16) -> bool {
        addr & 0x1080 == 0x0080
    }

    /// Power-on: 128 draws from `rng` fill the RAM, then [`Riot::reset`] at `cycles`
    /// (one more draw). ALE constructs its RIOT while the system counter is 0.
    pub fn new(rng: &mut Mt19937, ports: Ports, switches: Switches, cycles: u32) -> Self {
        let mut ram = [0u8; 128];
        for byte in ram.iter_mut() {
            *byte = rng.next_u32() as u8;
        }
        let mut riot = Riot {
            ram,
            timer: 0,
            shift: RESET_SHIFT,
            set_at: 0,
            latched_at: 0,
            latched: false,
            ddra: 0,
            ddrb: 0,
            switches,
            ports,
        };
        riot.reset(rng, cycles);
        riot
    }

    /// Reset (`System::reset`): one draw sets the timer to 25..=99 with the 64-cycle
    /// interval, as if written at `cycles` (0 in ALE, whose counter was just zeroed);
    /// the direction registers clear. RAM and switches keep their contents.
    pub fn reset(&mut self, rng: &mut Mt19937, cycles: u32) {
        self.timer = 25 + rng.next_u32() % 75;
        self.shift = RESET_SHIFT;
        self.set_at = cycles;
        self.latched_at = cycles;
        self.latched = false;
        self.ddra = 0;
        self.ddrb = 0;
    }

    /// ALE's `systemCyclesReset`: the system counter, now at `cycles`, is about to go
    /// back to 0; the remembered cycles move with it.
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        self.set_at = self.set_at.wrapping_sub(cycles);
        self.latched_at = self.latched_at.wrapping_sub(cycles);
    }

    /// Whether `addr` selects the RAM (A12 = 0, A9 = 0, A7 = 1), which
    /// [`Riot::read_ram`] and [`Riot::write_ram`] access without side effects.
    #[inline(always)]
    pub const fn selects_ram(addr: u16) -> bool {
        addr & 0x1280 == 0x0080
    }

    /// A read of the RAM byte at `addr` (any address [`Riot::selects_ram`]).
    #[inline(always)]
    pub fn read_ram(&self, addr: u16) -> u8 {
        self.ram[usize::from(addr & 0x7f)]
    }

    /// A write of the RAM byte at `addr` (any address [`Riot::selects_ram`]).
    #[inline(always)]
    pub fn write_ram(&mut self, addr: u16, value: u8) {
        self.ram[usize::from(addr & 0x7f)] = value;
    }

    /// A read at `addr` (any address [`Riot::selects`]) at system cycle `cycles`.
    /// RAM, the CPU's zero page and stack, is read inline; the I/O registers are not.
    #[inline(always)]
    pub fn read(&mut self, addr: u16, cycles: u32, events: &Events) -> u8 {
        if addr & 0x0200 == 0 {
            return self.ram[usize::from(addr & 0x7f)];
        }
        self.read_io(addr, cycles, events)
    }

    #[inline(never)]
    fn read_io(&mut self, addr: u16, cycles: u32, events: &Events) -> u8 {
        match addr & 0x07 {
            0 => self.ports.swcha(events),
            1 => self.ddra,
            2 => self.switches.read(events),
            3 => self.ddrb,
            4 | 6 => self.intim(cycles),
            _ => self.timint(cycles),
        }
    }

    /// A write at `addr` (any address [`Riot::selects`]) at system cycle `cycles`.
    #[inline(always)]
    pub fn write(&mut self, addr: u16, value: u8, cycles: u32) {
        if addr & 0x0200 == 0 {
            self.ram[usize::from(addr & 0x7f)] = value;
            return;
        }
        self.write_io(addr, value, cycles);
    }

    #[inline(never)]
    fn write_io(&mut self, addr: u16, value: u8, cycles: u32) {
        match addr & 0x07 {
            // SWCHA: joysticks and paddles ignore what the port drives.
            0 => {}
            1 => self.ddra = value,
            // SWCHB is input only and ALE leaves SWBCNT write-protected.
            2 | 3 => {}
            // A4 = 0: edge-detect control, not emulated.
            _ if addr & 0x10 == 0 => {}
            _ => {
                self.timer = u32::from(value);
                self.shift = INTERVAL_SHIFTS[usize::from(addr & 0x03)];
                self.set_at = cycles;
                self.latched = false;
            }
        }
    }

    /// `T - (d >> s) - 1` and `d` at a read at `cycles` (see the module doc).
    #[inline]
    fn elapsed(&self, cycles: u32) -> (i32, u32) {
        let delta = cycles.wrapping_sub(1).wrapping_sub(self.set_at);
        let intervals = (delta >> self.shift) as i32;
        (
            (self.timer as i32).wrapping_sub(intervals).wrapping_sub(1),
            delta,
        )
    }

    /// What an INTIM read at `cycles` would return while the timer is still counting
    /// down, when such a read has no side effect; `None` once it has expired.
    #[inline]
    pub fn peek_intim(&self, cycles: u32) -> Option<u8> {
        let (count, _) = self.elapsed(cycles);
        (count >= 0).then_some(count as u8)
    }

    /// INTIM, latching "read after interrupt" on the first read past the underflow.
    fn intim(&mut self, cycles: u32) -> u8 {
        let (count, delta) = self.elapsed(cycles);
        if count >= 0 {
            return count as u8;
        }
        let span = self.timer << self.shift;
        let past = (span as i32).wrapping_sub(delta as i32).wrapping_sub(1);
        if past <= -2 && !self.latched {
            self.latched = true;
            self.latched_at = cycles;
        }
        if !self.latched {
            return past as u8;
        }
        let offset = self.latched_at.wrapping_sub(self.set_at.wrapping_add(span)) as i32;
        (self.timer as i32)
            .wrapping_sub((delta >> self.shift) as i32)
            .wrapping_sub(offset) as u8
    }

    /// TIMINT: bit 7 set from the underflow until an INTIM read latches it.
    fn timint(&self, cycles: u32) -> u8 {
        let (count, _) = self.elapsed(cycles);
        if count >= 0 || self.latched {
            0x00
        } else {
            0x80
        }
    }

    /// The 128 bytes of RAM ($80..$FF), as ALE's `getRAM` reports them.
    pub fn ram(&self) -> &[u8; RAM_SIZE] {
        &self.ram
    }

    /// Mutable RAM, for ALE's `setRAM` and state restore.
    pub fn ram_mut(&mut self) -> &mut [u8; RAM_SIZE] {
        &mut self.ram
    }

    /// The console switches.
    pub fn switches(&self) -> &Switches {
        &self.switches
    }

    /// Replaces the console switches (e.g. a game's properties).
    pub fn set_switches(&mut self, switches: Switches) {
        self.switches = switches;
    }

    /// The controller ports (the TIA needs them for INPT0..INPT5).
    pub fn ports(&self) -> &Ports {
        &self.ports
    }

    /// Replaces the controller ports.
    pub fn set_ports(&mut self, ports: Ports) {
        self.ports = ports;
    }

    /// The timer's raw state: value written, interval shift, cycle of the write, latch
    /// cycle, latch flag (for checkpoints and debugging).
    pub fn timer_state(&self) -> (u8, u32, u32, u32, bool) {
        (
            self.timer as u8,
            self.shift,
            self.set_at,
            self.latched_at,
            self.latched,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emu::controllers::*;
    use crate::emu::event::EventType;

    const INTIM: u16 = 0x284;
    const TIMINT: u16 = 0x285;
    const TIM1T: u16 = 0x294;
    const TIM8T: u16 = 0x295;
    const TIM64T: u16 = 0x296;
    const T1024T: u16 = 0x297;

    fn riot() -> Riot {
        let mut rng = Mt19937::new(SYSTEM_RANDOM_SEED);
        Riot::new(&mut rng, Ports::default(), Switches::default(), 0)
    }

    /// INTIM and TIMINT at `cycles`, INTIM read second so TIMINT sees the state before.
    fn sample(r: &mut Riot, cycles: u32) -> (u8, u8) {
        let flag = r.read(TIMINT, cycles, &Events::new());
        (r.read(INTIM, cycles, &Events::new()), flag)
    }

    #[test]
    fn power_on_draws_ram_then_timer() {
        let mut rng = Mt19937::new(SYSTEM_RANDOM_SEED);
        let r = Riot::new(&mut rng, Ports::default(), Switches::default(), 0);
        let mut check = Mt19937::new(SYSTEM_RANDOM_SEED);
        for i in 0..128 {
            assert_eq!(r.ram()[i], check.next_u32() as u8, "RAM byte {i}");
        }
        let (t, s, w, _, latched) = r.timer_state();
        assert_eq!(u32::from(t), 25 + check.next_u32() % 75);
        assert_eq!((s, w, latched), (6, 0, false));
        // The shared generator has advanced by exactly 129 draws.
        assert_eq!(rng, check);
    }

    #[test]
    fn divide_by_one() {
        // T = 10, s = 0, W = 100: d = C - 101, INTIM = 10 - d - 1 = 110 - C while >= 0.
        let mut r = riot();
        r.write(TIM1T, 10, 100);
        assert_eq!(sample(&mut r, 102), (8, 0x00)); // d = 1
        assert_eq!(sample(&mut r, 110), (0, 0x00)); // d = 9, the last count
        // d = 10 = T << s: the first formula gives -1 and the second (10 - 10 - 1) = -1,
        // which does not latch: $FF with the flag up.
        assert_eq!(sample(&mut r, 111), (0xff, 0x80));
        // d = 12: second formula 10 - 12 - 1 = -3 <= -2 latches at R = 113; then
        // offset = R - (W + T) = 3 and INTIM = 10 - 12 - 3 = -5 = $FB. TIMINT was still
        // up when read before INTIM at the same cycle.
        assert_eq!(sample(&mut r, 113), (0xfb, 0x80));
        // Latched: offset stays 3, INTIM = 10 - d - 3, flag down.
        assert_eq!(sample(&mut r, 120), (0xf4, 0x00)); // d = 19: -12
        assert_eq!(sample(&mut r, 370), (0xfa, 0x00)); // d = 269: -262 = $FA
    }

    #[test]
    fn divide_by_eight() {
        // T = 3, s = 3, W = 0: d = C - 1, INTIM = 3 - (d >> 3) - 1.
        let mut r = riot();
        r.write(TIM8T, 3, 0);
        assert_eq!(sample(&mut r, 1), (2, 0x00)); // d = 0
        assert_eq!(sample(&mut r, 8), (2, 0x00)); // d = 7
        assert_eq!(sample(&mut r, 9), (1, 0x00)); // d = 8
        assert_eq!(sample(&mut r, 24), (0, 0x00)); // d = 23
        // d = 24 = T << s: 3 - 3 - 1 = -1 and 24 - 24 - 1 = -1: $FF, no latch.
        assert_eq!(sample(&mut r, 25), (0xff, 0x80));
        // d = 30: 24 - 30 - 1 = -7 latches at R = 31; offset = 31 - 24 = 7;
        // INTIM = 3 - (30 >> 3) - 7 = 3 - 3 - 7 = -7 = $F9.
        assert_eq!(sample(&mut r, 31), (0xf9, 0x80));
        // d = 40: 3 - 5 - 7 = -9 = $F7.
        assert_eq!(sample(&mut r, 41), (0xf7, 0x00));
    }

    #[test]
    fn divide_by_sixty_four_reading_only_timint() {
        // T = 2, s = 6, W = 1000: INTIM = 2 - ((C - 1001) >> 6) - 1.
        let mut r = riot();
        r.write(TIM64T, 2, 1000);
        let e = Events::new();
        assert_eq!(r.read(INTIM, 1003, &e), 1); // d = 2
        assert_eq!(r.read(INTIM, 1065, &e), 0); // d = 64
        assert_eq!(r.read(TIMINT, 1128, &e), 0x00); // d = 127: 2 - 1 - 1 = 0
        assert_eq!(r.read(TIMINT, 1129, &e), 0x80); // d = 128: -1
        // Reading TIMINT changes nothing: still up much later.
        assert_eq!(r.read(TIMINT, 5000, &e), 0x80);
        // First INTIM read at C = 5000: d = 3999, 128 - 3999 - 1 <= -2 latches;
        // offset = 5000 - (1000 + 128) = 3872; INTIM = 2 - (3999 >> 6) - 3872
        // = 2 - 62 - 3872 = -3932 = $A4 (mod 256).
        assert_eq!(r.read(INTIM, 5000, &e), 0xa4);
        assert_eq!(r.read(TIMINT, 5001, &e), 0x00);
    }

    #[test]
    fn divide_by_1024_and_rewrite_clears_the_latch() {
        // T = 1, s = 10, W = 0: INTIM = 1 - ((C - 1) >> 10) - 1.
        let mut r = riot();
        r.write(T1024T, 1, 0);
        assert_eq!(sample(&mut r, 1024), (0, 0x00)); // d = 1023
        assert_eq!(sample(&mut r, 1025), (0xff, 0x80)); // d = 1024 = T << s
        // d = 1025: 1024 - 1025 - 1 = -2 latches at R = 1026: offset = 2,
        // INTIM = 1 - 1 - 2 = -2 = $FE.
        assert_eq!(sample(&mut r, 1026), (0xfe, 0x80));
        assert!(r.timer_state().4);
        // A new write clears the latch and restarts the count.
        r.write(TIM64T, 5, 2000);
        assert!(!r.timer_state().4);
        assert_eq!(sample(&mut r, 2002), (4, 0x00));
    }

    #[test]
    fn reset_timer_counts_from_its_random_value() {
        // After reset: T in 25..=99, s = 6, W = 0. At C = 1 (d = 0) INTIM = T - 1.
        let mut r = riot();
        let t = r.timer_state().0;
        assert!((25..=99).contains(&t));
        assert_eq!(sample(&mut r, 1).0, t - 1);
        // C = 64 * 10 + 1: d = 640, ten intervals gone.
        assert_eq!(sample(&mut r, 641).0, t - 11);
    }

    #[test]
    fn cycle_counter_reset_is_transparent() {
        // Rebasing the counter (ALE's frame start) gives the same reads as a free-running
        // counter, before and after the latch.
        let mut a = riot();
        let mut b = riot();
        a.write(TIM8T, 20, 50);
        b.write(TIM8T, 20, 50);
        b.system_cycles_reset(120); // b's counter is now 120 behind a's
        for c in [121u32, 150, 211, 212, 230, 400, 401, 9_000] {
            assert_eq!(sample(&mut a, c), sample(&mut b, c - 120), "cycle {c}");
        }
        // Wrapping: the same arithmetic across the u32 boundary.
        let mut w = riot();
        w.write(TIM1T, 10, u32::MAX - 2);
        assert_eq!(sample(&mut w, 3), (4, 0x00)); // d = 5
    }

    #[test]
    fn timer_write_decoding() {
        let mut r = riot();
        // A4 = 0 with A2 = 1 is the edge-detect control: the timer is untouched.
        let before = r.timer_state();
        r.write(0x284, 7, 10);
        r.write(0x287, 7, 10);
        assert_eq!(r.timer_state(), before);
        // Any mirror with A4 = 1 and A2 = 1 writes the timer: $29F is T1024T.
        r.write(0xf29f, 7, 10);
        assert_eq!(r.timer_state().0, 7);
        assert_eq!(r.timer_state().1, 10);
        // Reads decode A2..A0 only: $28C is INTIM, $28F TIMINT.
        assert_eq!(r.read(0x28c, 11, &Events::new()), 6);
        assert_eq!(r.read(0x28f, 11, &Events::new()), 0);
    }

    #[test]
    fn ram_mirrors_and_registers() {
        let mut r = riot();
        assert!(Riot::selects(0x80) && Riot::selects(0x1ff) && Riot::selects(0x280));
        assert!(!Riot::selects(0x7f) && !Riot::selects(0x1080) && !Riot::selects(0x100));
        r.write(0x80, 0x12, 0);
        r.write(0x1ff, 0x34, 0);
        let e = Events::new();
        assert_eq!(r.read(0x180, 0, &e), 0x12);
        assert_eq!(r.read(0xff, 0, &e), 0x34);
        assert_eq!((r.ram()[0], r.ram()[127]), (0x12, 0x34));
        // DDRA is writable and readable; DDRB stays 0; SWCHB writes are ignored.
        r.write(0x281, 0xa5, 0);
        r.write(0x283, 0xff, 0);
        r.write(0x282, 0x00, 0);
        assert_eq!(r.read(0x281, 0, &e), 0xa5);
        assert_eq!(r.read(0x283, 0, &e), 0x00);
        assert_eq!(r.read(0x282, 0, &e), 0x3f);
        // A reset clears DDRA but keeps RAM.
        let mut rng = Mt19937::new(1);
        r.reset(&mut rng, 0);
        assert_eq!(r.read(0x281, 0, &e), 0);
        assert_eq!(r.read(0x80, 0, &e), 0x12);
    }

    #[test]
    fn joystick_directions_on_swcha() {
        let mut r = riot();
        let mut e = Events::new();
        assert_eq!(r.read(0x280, 0, &e), 0xff);
        e.set(EventType::JoystickZeroUp, 1);
        e.set(EventType::JoystickZeroRight, 1);
        e.set(EventType::JoystickOneLeft, 1);
        // Left jack: up = bit 4, right = bit 7; right jack: left = bit 2. Fire is not
        // on SWCHA.
        e.set(EventType::JoystickZeroFire, 1);
        assert_eq!(r.read(0x280, 0, &e), 0x6b); // $FF without bits 4, 7 and 2
        // DDRA does not affect the read.
        r.write(0x281, 0xff, 0);
        r.write(0x280, 0x00, 0);
        assert_eq!(r.read(0x280, 0, &e), 0x6b);
        // Fire is on pin Six for the TIA.
        assert!(!r.ports().digital(Jack::Left, DigitalPin::Six, &e));
        assert!(r.ports().digital(Jack::Right, DigitalPin::Six, &e));
        assert_eq!(
            r.ports().analog(Jack::Left, AnalogPin::Nine, &e),
            MAX_RESISTANCE
        );
    }

    #[test]
    fn paddle_fire_buttons_are_on_swcha() {
        let mut e = Events::new();
        e.set(EventType::PaddleZeroFire, 1);
        e.set(EventType::PaddleZeroResistance, 1234);
        e.set(EventType::PaddleOneResistance, 777);
        // Breakout: left paddles, not swapped: paddle zero's fire on pin Four (bit 7).
        let p = Ports::new(
            ControllerKind::Paddles,
            ControllerKind::Joystick,
            false,
            false,
        );
        assert_eq!(p.swcha(&e), 0x7f);
        assert_eq!(p.analog(Jack::Left, AnalogPin::Nine, &e), 1234);
        assert_eq!(p.analog(Jack::Left, AnalogPin::Five, &e), 777);
        assert!(p.digital(Jack::Left, DigitalPin::Six, &e));
        // Pong: paddles on both jacks, swapped: paddle zero's fire on pin Three (bit 6).
        let p = Ports::new(
            ControllerKind::Paddles,
            ControllerKind::Paddles,
            false,
            true,
        );
        assert_eq!(p.swcha(&e), 0xbf);
        assert_eq!(p.analog(Jack::Left, AnalogPin::Five, &e), 1234);
        e.set(EventType::PaddleThreeFire, 1);
        assert_eq!(p.swcha(&e), 0xb7); // right jack pin Four (bit 3) swapped = three
        // Swapped ports: the left jack holds the right-hand joystick.
        let mut e = Events::new();
        e.set(EventType::JoystickOneUp, 1);
        let p = Ports::new(
            ControllerKind::Joystick,
            ControllerKind::Joystick,
            true,
            false,
        );
        assert_eq!(p.swcha(&e), 0xef);
    }

    #[test]
    fn switches_toggle_and_momentary() {
        let mut s = Switches::default();
        let mut e = Events::new();
        assert_eq!(s.read(&e), 0x3f);
        e.set(EventType::ConsoleReset, 1);
        e.set(EventType::ConsoleLeftDifficultyA, 1);
        assert_eq!(s.read(&e), 0x3e | 0x40);
        // Releasing everything: reset pops back up, the difficulty stays at A.
        e.clear();
        assert_eq!(s.read(&e), 0x7f);
        e.set(EventType::ConsoleBlackWhite, 1);
        e.set(EventType::ConsoleSelect, 1);
        assert_eq!(s.read(&e), 0x75);
        e.clear();
        e.set(EventType::ConsoleColor, 1);
        e.set(EventType::ConsoleBlackWhite, 1);
        assert_eq!(s.read(&e), 0x7f); // "on" wins
        assert_eq!(Switches::new(true, true, false).bits(), 0xf7);
    }
}
