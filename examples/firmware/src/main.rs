//! `dqn-core` on a Cortex-M4F: QEMU's `mps2-an386` board runs Catch (the project's own
//! ROM) through the golden action sequences of the desktop parity suite, and the paper's
//! network (nips2013) on the PyTorch fixture states, then exits with a status.
//!
//! Everything it checks against is the desktop suites' own data, built into the image:
//!
//! - [`frames`]: `fixtures/ale/golden/catch.{fs1,fs4}.{actions,digest}`, ale-py's per-step
//!   FNV-1a 64 digests of screen and RAM, reward, game over, lives and frame number
//!   (`tests/ale_parity.rs` checks the desktop build against the same files);
//! - [`infer`]: `fixtures/torch/infer_*`, a PyTorch `state_dict` (bf16), six states and
//!   PyTorch's Q-values, compared with the tolerance of `std-host infer`'s test.
//!
//! Each part is a cargo feature (both on by default), so a build with one of them shows
//! the flash and RAM that part needs. The report, one line each, goes to the host through
//! semihosting (`check.sh` compares the digests and Q-values with a desktop run):
//!
//! ```text
//! size <what> <bytes>                                                   memory of each part
//! d <seq> <step> <screen> <ram> <reward> <game_over> <lives> <frame>   every step
//! q <state> <action> <value>                                           every Q-value
//! ticks <what> <count> <ticks>                                          SysTick, see below
//! ok ... | FAIL ...                                                    each check
//! PASS ... | FAIL ...                                                  the last line
//! ```
//!
//! Timing: SysTick counts the core clock (25 MHz on this board). Under
//! `qemu-system-arm -icount shift=0` every instruction advances the virtual clock by 1 ns,
//! so one tick is 40 instructions: the counts are instruction counts, not cycles (the line
//! `ticks calibrate N T` times a loop of N instructions to show the ratio). Without
//! `-icount` they follow the host's clock and mean little.
//!
//! Memory (`memory.x`): code and constants in the 4 MiB SSRAM the board boots from, the
//! stack in the 16 MiB PSRAM. The console, the parameters and the workspace are locals
//! of the checks, so nothing big is a `static` and no `unsafe` is needed.
#![no_std]
#![no_main]
#![deny(unsafe_code)]

#[cfg(feature = "frames")]
mod frames;
#[cfg(feature = "infer")]
mod infer;

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use panic_semihosting as _;

/// One line of the report, to the host's stdout through semihosting: text, or with the
/// `defmt` feature a defmt frame (`defmt-print` turns it into the same text). The format
/// strings use only what both accept: positional `{}` and `{:016x}`.
#[cfg(not(feature = "defmt"))]
macro_rules! say {
    ($($arg:tt)*) => {
        cortex_m_semihosting::hprintln!($($arg)*)
    };
}
#[cfg(feature = "defmt")]
macro_rules! say {
    ($($arg:tt)*) => {
        defmt::println!($($arg)*)
    };
}
#[cfg(feature = "defmt")]
use defmt_semihosting as _;
#[allow(unused_imports)] // by no check when both features are off
pub(crate) use say;

/// Iterations of the calibration loop: 100 million instructions, well within one wrap of
/// SysTick at 40 instructions per tick.
const CALIBRATION: u32 = 50_000_000 - 1;

#[entry]
fn main() -> ! {
    let ok = run();
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

fn run() -> bool {
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        say!("FAIL peripherals already taken");
        return false;
    };
    let clock = Ticks::start(&mut peripherals.SYST);
    say!(
        "dqn-firmware {}: Catch and nips2013 on a Cortex-M4F",
        env!("CARGO_PKG_VERSION")
    );
    sizes();
    let t = clock.now();
    // `delay(n)` runs n + 1 iterations of a two-instruction loop.
    cortex_m::asm::delay(CALIBRATION);
    say!(
        "ticks calibrate {} {}",
        2 * (CALIBRATION + 1),
        clock.since(t)
    );

    #[allow(unused_mut)]
    let mut failures = 0u32;
    #[cfg(feature = "frames")]
    for (name, actions, digest) in frames::SEQUENCES {
        match frames::check(&clock, name, actions, digest) {
            Ok(steps) => say!("ok {}: {} steps match the golden digests", name, steps),
            Err(e) => {
                failures += 1;
                say!("FAIL {}: {}", name, e);
            }
        }
    }
    #[cfg(feature = "infer")]
    match infer::check(&clock) {
        Ok(max_diff) => say!(
            "ok infer: Q-values within {} of PyTorch's (tolerance 1e-5, or 1e-4 relative)",
            max_diff
        ),
        Err(e) => {
            failures += 1;
            say!("FAIL infer: {}", e);
        }
    }
    if failures == 0 {
        say!("PASS firmware: every check matched");
    } else {
        say!("FAIL firmware: {} check(s) failed", failures);
    }
    failures == 0
}

/// `size_of` of what a device must hold for each part, as this target lays it out.
fn sizes() {
    use core::mem::size_of;
    use dqn_core::ale::env::Env;
    use dqn_core::emu::console::Console;
    use dqn_core::learn::net::{Nature2015F32Workspace, Nature2015Params, Nature2015Trainer};
    use dqn_core::learn::net::{Nips2013F32Workspace, Nips2013Params, Nips2013Trainer};
    use dqn_core::learn::replay::ReplayMemory;
    let lines: [(&str, usize); 10] = [
        ("console", size_of::<Console<'static>>()),
        ("env", size_of::<Env<Console<'static>>>()),
        ("params.nips2013", size_of::<Nips2013Params>()),
        ("params.nature2015", size_of::<Nature2015Params>()),
        ("workspace.nips2013", size_of::<Nips2013F32Workspace>()),
        ("workspace.nature2015", size_of::<Nature2015F32Workspace>()),
        ("trainer.nips2013", size_of::<Nips2013Trainer>()),
        ("trainer.nature2015", size_of::<Nature2015Trainer>()),
        ("replay.per1000", ReplayMemory::bytes_for(1000)),
        ("stack.of_checks", STACK_OF_CHECKS),
    ];
    for (what, bytes) in lines {
        say!("size {} {}", what, bytes);
    }
}

/// What the checks keep on the stack at most: the parameters and the workspace (`infer`),
/// or one environment (`frames`).
const STACK_OF_CHECKS: usize = {
    let infer = if cfg!(feature = "infer") {
        core::mem::size_of::<dqn_core::learn::net::Nips2013Params>()
            + core::mem::size_of::<dqn_core::learn::net::Nips2013F32Workspace>()
    } else {
        0
    };
    let frames =
        core::mem::size_of::<dqn_core::ale::env::Env<dqn_core::emu::console::Console<'static>>>();
    if infer > frames { infer } else { frames }
};

/// SysTick as a free-running 24-bit down-counter of core clock ticks.
pub(crate) struct Ticks;

impl Ticks {
    const MASK: u32 = 0x00FF_FFFF;

    fn start(syst: &mut SYST) -> Ticks {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(Self::MASK);
        syst.clear_current();
        syst.enable_counter();
        Ticks
    }

    pub(crate) fn now(&self) -> u32 {
        SYST::get_current()
    }

    /// Ticks since `start` (one wrap of the counter at most: 2^24 ticks).
    pub(crate) fn since(&self, start: u32) -> u32 {
        start.wrapping_sub(self.now()) & Self::MASK
    }
}
