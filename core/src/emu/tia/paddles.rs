//! The paddle inputs INPT0-INPT3.
//!
//! Each paddle is a variable resistor that charges a capacitor in the console; the input
//! reads high (data bit 7) once the capacitor's voltage has crossed the threshold.
//! VBLANK bit 7 grounds ("dumps") all four capacitors; a kernel releases them at the top
//! of the frame and counts the lines until its paddle reads charged.
//!
//! ALE's model, followed here: the charge time is t = 1.6 R C with C = 0.01 uF, counted
//! in CPU cycles at 1.19 MHz from the cycle VBLANK released the dump (compared in wrapping
//! `u32` arithmetic, as ALE compares). A resistance of 0 reads charged at once, even while
//! dumped; [`MAX_RESISTANCE`] (nothing plugged in) never charges.

use crate::emu::controllers::MAX_RESISTANCE;

/// The state the four capacitors share: whether they are dumped, and since when not.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Paddles {
    dumped: bool,
    /// The system cycle VBLANK last released the dump.
    released_at: i32,
}

impl Paddles {
    /// Power-on: not dumped, charging since cycle 0.
    pub const fn new() -> Self {
        Paddles {
            dumped: false,
            released_at: 0,
        }
    }

    /// VBLANK changes from `old` to `value` at system cycle `cycles`: bit 7 set grounds
    /// the capacitors, cleared lets them charge from now.
    #[inline]
    pub fn vblank(&mut self, old: u8, value: u8, cycles: u32) {
        if old & 0x80 == 0 && value & 0x80 != 0 {
            self.dumped = true;
        }
        if old & 0x80 != 0 && value & 0x80 == 0 {
            self.dumped = false;
            self.released_at = cycles as i32;
        }
    }

    /// Bit 7 of an INPT0-3 read at system cycle `cycles` of a paddle at `resistance`
    /// ohms: set once its capacitor has charged.
    pub fn inpt(&self, resistance: i32, cycles: u32) -> u8 {
        if resistance == 0 {
            return 0x80;
        }
        if resistance == MAX_RESISTANCE || self.dumped {
            return 0;
        }
        let t = 1.6 * f64::from(resistance) * 0.01e-6;
        let needed = (t * 1.19e6) as u32;
        if cycles > (self.released_at as u32).wrapping_add(needed) {
            0x80
        } else {
            0
        }
    }

    /// The system clock goes back to 0 from `cycles`.
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        self.released_at = self.released_at.wrapping_sub(cycles as i32);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cycles after release at which a paddle of `resistance` first reads charged.
    fn charge_cycles(p: &Paddles, resistance: i32, released: u32) -> u32 {
        (released..released + 100_000)
            .find(|&c| p.inpt(resistance, c) != 0)
            .expect("charges")
            - released
    }

    fn released_at(cycles: u32) -> Paddles {
        let mut p = Paddles::new();
        p.vblank(0x00, 0x80, cycles.saturating_sub(100));
        p.vblank(0x80, 0x00, cycles);
        p
    }

    #[test]
    fn charge_time_is_1_6_rc_at_the_cpu_clock() {
        // 1.6 * 100 kOhm * 0.01 uF = 1.6 ms = 1904 cycles at 1.19 MHz (the first read
        // after that many cycles sees it charged).
        let p = released_at(5000);
        let c = charge_cycles(&p, 100_000, 5000);
        assert!((1904..=1906).contains(&c), "{c}");
        // Proportional to the resistance.
        let c = charge_cycles(&p, 500_000, 5000);
        assert!((9520..=9522).contains(&c), "{c}");
        assert!(charge_cycles(&p, 1_000, 5000) <= 20);
    }

    #[test]
    fn dumped_capacitors_read_discharged() {
        let mut p = released_at(1000);
        assert_ne!(p.inpt(10_000, 50_000), 0);
        p.vblank(0x02, 0x82, 50_000);
        assert_eq!(p.inpt(10_000, 60_000), 0);
        // Other VBLANK bits neither dump nor release.
        p.vblank(0x82, 0x80, 60_000);
        assert_eq!(p.inpt(10_000, 90_000), 0);
        p.vblank(0x80, 0x00, 90_000);
        assert_eq!(p.inpt(10_000, 90_100), 0);
        assert_ne!(p.inpt(10_000, 90_300), 0);
    }

    #[test]
    fn zero_and_unplugged_resistances() {
        let mut p = released_at(1000);
        assert_eq!(p.inpt(0, 1000), 0x80);
        assert_eq!(p.inpt(MAX_RESISTANCE, u32::MAX), 0);
        p.vblank(0x00, 0x80, 2000);
        assert_eq!(p.inpt(0, 2000), 0x80);
    }

    #[test]
    fn charging_carries_over_a_clock_reset() {
        let mut p = released_at(30_000);
        p.system_cycles_reset(29_000);
        // Released at what is now cycle 1000.
        assert_eq!(
            charge_cycles(&p, 100_000, 1000),
            charge_cycles(&released_at(1000), 100_000, 1000)
        );
        assert_eq!(p.inpt(100_000, 1000 + 1900), 0);
        assert_ne!(p.inpt(100_000, 1000 + 1910), 0);
    }
}
