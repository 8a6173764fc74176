//! The Atari 2600 console: CPU, TIA, RIOT and cartridge on one bus, run a frame at a
//! time as ALE 0.12.1 (Stella 2.4.2) runs them.
//!
//! The bus ([`System`]) folds the 6507's addresses onto the devices (A12 set: the
//! cartridge; else A7 set: the RIOT; else the TIA), keeps the system clock in CPU cycles
//! and remembers the last value on the data bus, which TIA reads return in their undriven
//! bits. A frame ([`Console::update`], ALE's `TIA::update`) runs the CPU until the TIA
//! ends the frame, at most 25,000 instructions; a frame that does not end there is
//! partial and the next update continues it. At the start of each frame the system clock
//! is reset to 0, and the devices shift the clocks they remember.
//!
//! Power-on follows ALE's console construction: the system's Mersenne Twister is seeded
//! with [`SYSTEM_RANDOM_SEED`], the RIOT fills its RAM from it, and then the display-format
//! detection runs 60 frames between two system resets, each of which draws the RIOT
//! timer again. If at least 15 of the last 30 of those frames had more than 285 lines
//! the ROM is PAL: PAL timing (342 lines before a forced frame end, colour loss) and,
//! where the height property is NTSC's 210, a 250-line screen.

use crate::emu::cart::{BoardState, Cart, RomError};
use crate::emu::controllers::{Ports, Switches};
use crate::emu::cpu::{self, Cpu, Polled};
use crate::emu::event::Events;
use crate::emu::riot::{RAM_SIZE, Riot, SYSTEM_RANDOM_SEED};
use crate::emu::tia::{Display, FrameBuffers, Tia};
use crate::util::rng::Mt19937;

/// Instructions after which ALE gives up on a frame (`M6502::execute(25000)`).
pub const MAX_INSTRUCTIONS_PER_FRAME: u32 = 25_000;

/// Frames the display-format detection runs while the console is built.
const FORMAT_DETECTION_FRAMES: u32 = 60;
/// Of the detection's second half, this many frames longer than [`PAL_MIN_LINES`] lines
/// make the ROM PAL (Stella's `AUTO-DETECT`, which every supported ROM's properties
/// leave the format at).
const PAL_MIN_FRAMES: u32 = 15;
const PAL_MIN_LINES: u32 = 285;
/// A PAL ROM whose `Display.Height` is NTSC's default gets PAL's 250 lines.
const NTSC_HEIGHT: u32 = 210;
const PAL_HEIGHT: u32 = 250;

/// The cartridge properties the emulator needs (ALE's `Properties` for a ROM).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Properties {
    pub display: Display,
    pub ports: Ports,
    pub switches: Switches,
}

/// The bus and the devices on it (ALE's `System`).
#[derive(Clone)]
pub struct System<'rom> {
    pub tia: Tia,
    /// The pictures the TIA draws.
    pub tv: FrameBuffers,
    pub riot: Riot,
    pub cart: Cart<'rom>,
    pub events: Events,
    cycles: u32,
    data_bus: u8,
    stop: bool,
    /// The last 5-byte loop found not to be a timer poll, with the bank it was in.
    not_polling: (u16, usize),
}

impl System<'_> {
    /// The system clock in CPU cycles since the start of the frame.
    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    /// A write; `after_read` tells whether the CPU's previous access was a read. RIOT RAM
    /// and a TIA write that changes nothing are handled inline, the rest out of line, so
    /// that the CPU's loop, where all of this is inlined at every store, stays small.
    /// Returns whether the CPU is to stop, which only a TIA write may ask.
    #[inline(always)]
    fn write_with(&mut self, addr: u16, value: u8, after_read: bool) -> bool {
        // (First: no device reads the data bus on a write, and the store then makes
        // the one of the operand fetch before it dead.)
        self.data_bus = value;
        if Riot::selects_ram(addr) {
            self.riot.write_ram(addr, value);
        } else if addr & 0x1080 == 0 {
            if !self.tia.write_changes_nothing(addr, value, self.cycles) {
                return self.write_tia(addr, value, after_read);
            }
        } else {
            self.write_device(addr, value);
        }
        false
    }

    /// Returns whether the CPU is to stop.
    #[inline(never)]
    fn write_tia(&mut self, addr: u16, value: u8, after_read: bool) -> bool {
        let effect = self
            .tia
            .write(addr, value, self.cycles, after_read, &mut self.tv);
        self.cycles = self.cycles.wrapping_add(effect.extra_cycles);
        self.stop |= effect.end_frame;
        self.stop
    }

    /// A write to the cartridge or to the RIOT's I/O and timer.
    #[cold]
    #[inline(never)]
    fn write_device(&mut self, addr: u16, value: u8) {
        if Cart::selects(addr) {
            self.cart.write(addr, value);
        } else {
            self.riot.write(addr, value, self.cycles);
        }
    }

    /// A read that neither the cartridge's window of plain ROM nor the RIOT's RAM
    /// answers: cartridge hotspots and RAM, the RIOT's I/O and timer, the TIA.
    #[inline(never)]
    fn read_device(&mut self, addr: u16) -> u8 {
        if Cart::selects(addr) {
            self.cart.read_board(addr, self.cycles)
        } else if Riot::selects(addr) {
            self.riot.read(addr, self.cycles, &self.events)
        } else {
            self.tia.read(
                addr,
                self.cycles,
                self.data_bus,
                self.riot.ports(),
                &self.events,
                &mut self.tv,
            )
        }
    }

    /// Zeroes the system clock, letting the devices shift what they remember.
    fn reset_cycles(&mut self) {
        self.tia.system_cycles_reset(self.cycles);
        self.riot.system_cycles_reset(self.cycles);
        self.cart.system_cycles_reset(self.cycles);
        self.cycles = 0;
    }
}

impl cpu::Bus for System<'_> {
    /// Plain ROM and RIOT RAM, most of the CPU's reads, inline; the rest out of line.
    /// (Written out rather than falling back on `read_low`: that measured 2% more host
    /// instructions a frame on Pong, from how the CPU loop was then compiled.)
    #[inline(always)]
    fn read(&mut self, addr: u16) -> u8 {
        let value = if let Some(byte) = self.cart.read_window(addr) {
            byte
        } else if Riot::selects_ram(addr) {
            self.riot.read_ram(addr)
        } else {
            self.read_device(addr)
        };
        self.data_bus = value;
        value
    }

    /// Below $0200 there is no cartridge: RIOT RAM or the TIA.
    #[inline(always)]
    fn read_low(&mut self, addr: u16) -> u8 {
        let value = if Riot::selects_ram(addr) {
            self.riot.read_ram(addr)
        } else {
            self.read_device(addr)
        };
        self.data_bus = value;
        value
    }

    #[inline(always)]
    fn write(&mut self, addr: u16, value: u8) -> bool {
        self.write_with(addr, value, true)
    }

    fn write_after_write(&mut self, addr: u16, value: u8) -> bool {
        self.write_with(addr, value, false)
    }

    #[inline(always)]
    fn plain_code_end(&self, pc: u16) -> u16 {
        self.cart.code_window_end(pc)
    }

    #[inline(always)]
    fn fetch_code(&mut self, addr: u16) -> u8 {
        let value = self.cart.read_in_window(addr);
        self.data_bus = value;
        value
    }

    #[inline(always)]
    fn peek_code(&self, addr: u16) -> u8 {
        self.cart.read_in_window(addr)
    }

    #[inline(always)]
    fn tick(&mut self, cycles: u32) {
        self.cycles = self.cycles.wrapping_add(cycles);
    }

    #[inline(always)]
    fn stop_requested(&self) -> bool {
        self.stop
    }

    /// Fast-forwards `LDA INTIM; Bxx loop` (or `LDX`, `LDY`), the wait for the RIOT timer
    /// almost every game spends its vertical blank and overscan in. An iteration is
    /// skipped only when its effect is certain: the loop sits in plain cartridge ROM (no
    /// hotspot or Superchip RAM among its five bytes, see [`Cart::is_plain_rom`]), the
    /// read would find the timer still counting (a read with no side effect) and the
    /// branch would be taken. Skipped iterations touch nothing but the clock: the data bus
    /// keeps the branch offset the last real iteration left on it, as the skipped ones
    /// would.
    fn skip_polling(&mut self, loop_pc: u16, branch_opcode: u8, max_iterations: u32) -> Polled {
        let here = (loop_pc, self.cart.bank());
        if here == self.not_polling {
            return Polled::default();
        }
        let plain = |a: u16| a & 0x1000 != 0 && self.cart.is_plain_rom(a);
        let addr = u16::from_le_bytes([
            self.cart.peek(loop_pc.wrapping_add(1)),
            self.cart.peek(loop_pc.wrapping_add(2)),
        ]);
        // LDA/LDX/LDY INTIM: RIOT (A12 = 0, A7 = 1), I/O (A9 = 1), register 4 or 6.
        let load = self.cart.peek(loop_pc);
        let polls_timer = (0..5).all(|k| plain(loop_pc.wrapping_add(k)))
            && matches!(load, 0xac..=0xae) // LDY, LDA, LDX abs
            && addr & 0x1080 == 0x0080
            && addr & 0x0200 != 0
            && addr & 0x05 == 0x04;
        if !polls_timer {
            self.not_polling = here;
            return Polled::default();
        }
        let crosses_page = (loop_pc.wrapping_add(5) ^ loop_pc) & 0xff00 != 0;
        // The load (4 cycles) and the taken branch (2, +1, +1 across a page).
        let per_iteration = 7 + u32::from(crosses_page);
        // After LDX or LDY the CPU sets nothing: one iteration is left to load for real.
        let max_iterations = if load == 0xad {
            max_iterations
        } else {
            max_iterations.saturating_sub(1)
        };
        let (mut iterations, mut last) = (0, 0);
        while iterations < max_iterations {
            let Some(value) = self.riot.peek_intim(self.cycles.wrapping_add(4)) else {
                break;
            };
            let taken = match branch_opcode {
                0x10 => value & 0x80 == 0,
                0x30 => value & 0x80 != 0,
                0xd0 => value != 0,
                0xf0 => value == 0,
                _ => false,
            };
            if !taken {
                break;
            }
            self.cycles = self.cycles.wrapping_add(per_iteration);
            iterations += 1;
            last = value;
        }
        Polled {
            iterations,
            load,
            value: last,
        }
    }
}

/// Everything a frame changes except the pictures: the state an undrawn frame is run
/// again from to draw it.
#[derive(Clone)]
struct BeforeFrame<'rom> {
    cpu: Cpu,
    tia: Tia,
    riot: Riot,
    cart: BoardState<'rom>,
    events: Events,
    cycles: u32,
    data_bus: u8,
    not_polling: (u16, usize),
}

/// A frame emulated without its picture: the state before it, and how much of its frame
/// buffer it would have written (the pixels `0..extent`).
#[derive(Clone)]
struct Undrawn<'rom> {
    before: BeforeFrame<'rom>,
    extent: usize,
}

/// A running console with a cartridge borrowed from the caller.
#[derive(Clone)]
pub struct Console<'rom> {
    pub cpu: Cpu,
    pub system: System<'rom>,
    rng: Mt19937,
    /// Per frame buffer, the frame last emulated into it if that frame was not drawn.
    /// Invariant: beyond that frame's extent the buffer holds exactly ALE's picture, so
    /// drawing that one frame makes the whole buffer exact.
    undrawn: [Option<Undrawn<'rom>>; 2],
}

impl<'rom> Console<'rom> {
    /// Builds and powers on a console, as ALE does when it loads a ROM (including the
    /// 60 frames of display-format detection and the system reset after them).
    /// `digest` is the ROM's MD5, which the cartridge detection reads.
    pub fn new(
        rom: &'rom [u8],
        digest: &[u8; 16],
        properties: Properties,
    ) -> Result<Self, RomError> {
        let cart = Cart::new(rom, digest)?;
        let mut rng = Mt19937::new(SYSTEM_RANDOM_SEED);
        let riot = Riot::new(&mut rng, properties.ports, properties.switches, 0);
        let mut console = Console {
            cpu: Cpu::new(),
            system: System {
                tia: Tia::new(properties.display),
                tv: FrameBuffers::new(),
                riot,
                cart,
                events: Events::new(),
                cycles: 0,
                data_bus: 0,
                stop: false,
                not_polling: (0, usize::MAX),
            },
            rng,
            undrawn: [None, None],
        };
        console.system_reset();
        let mut pal_frames = 0;
        for frame in 0..FORMAT_DETECTION_FRAMES {
            console.update();
            if frame >= FORMAT_DETECTION_FRAMES / 2
                && console.system.tia.lines_last_frame() > PAL_MIN_LINES
            {
                pal_frames += 1;
            }
        }
        if pal_frames >= PAL_MIN_FRAMES {
            let mut display = console.system.tia.display();
            display.pal = true;
            if display.height == NTSC_HEIGHT {
                display.height = PAL_HEIGHT;
            }
            console.system.tia.set_display(display);
        }
        console.system_reset();
        Ok(console)
    }

    /// ALE's `System::reset`: the clock to 0, then RIOT, TIA, cartridge and CPU to their
    /// reset state, in that order.
    pub fn system_reset(&mut self) {
        // (The TIA reset clears both buffers.)
        self.undrawn = [None, None];
        let s = &mut self.system;
        s.reset_cycles();
        s.riot.reset(&mut self.rng, 0);
        s.tia.reset(0, &mut s.tv);
        s.cart.reset(&mut self.rng);
        self.cpu.reset(s);
    }

    /// Emulates one frame (ALE's `TIA::update`).
    pub fn update(&mut self) {
        self.frame(true);
    }

    /// [`Console::update`] without drawing the picture, for a frame nobody looks at:
    /// everything else (RAM, collisions, timing) is the same as after `update` (see
    /// [`Tia::set_drawing`]), and [`Console::draw_last_frame`] can still give the frame its
    /// picture. The frame buffer holds no meaningful picture until then.
    ///
    /// The state before the frame is kept (a few KiB; no pictures) to run it again when
    /// its picture is needed after all: at `draw_last_frame`, or when a later frame into
    /// the same buffer turns out to write less of it, so that some of this frame's
    /// pixels would show. A frame that continues a cut-short one, or is cut short itself
    /// (whose unwritten lines ALE dims), is always drawn.
    pub fn update_undrawn(&mut self) {
        self.frame(false);
    }

    /// Gives the last frame its picture if [`Console::update_undrawn`] emulated it: the
    /// console is then exactly as if [`Console::update`] had.
    pub fn draw_last_frame(&mut self) {
        self.draw_undrawn(self.system.tia.buffer());
    }

    fn frame(&mut self, draw: bool) {
        // A continued frame draws into a buffer that an earlier update began.
        let draw = draw || self.system.tia.partial_frame();
        let before = self.save();
        self.run_frame(draw);
        let tia = &self.system.tia;
        let (buffer, extent, cut_short) = (tia.buffer(), tia.frame_extent(), tia.partial_frame());
        let older = self.undrawn[buffer].as_ref();
        // Pixels of an older undrawn frame would show beyond this frame's, or be dimmed.
        let uncovered = older.is_some_and(|u| u.extent > extent || cut_short);
        let drawn = draw;
        let draw = draw || cut_short;
        if uncovered || draw != drawn {
            self.restore(before.clone());
            self.draw_undrawn(buffer);
            self.run_frame(draw);
        }
        self.undrawn[buffer] = if draw {
            None
        } else {
            Some(Undrawn { before, extent })
        };
    }

    /// Draws the undrawn frame of `buffer`, if any, from the state kept before it, and
    /// comes back to the present state.
    fn draw_undrawn(&mut self, buffer: usize) {
        let Some(undrawn) = self.undrawn[buffer].take() else {
            return;
        };
        let now = self.save();
        self.restore(undrawn.before);
        self.run_frame(true);
        self.restore(now);
    }

    fn save(&self) -> BeforeFrame<'rom> {
        let s = &self.system;
        BeforeFrame {
            cpu: self.cpu,
            tia: s.tia.clone(),
            riot: s.riot.clone(),
            cart: s.cart.board_state(),
            events: s.events.clone(),
            cycles: s.cycles,
            data_bus: s.data_bus,
            not_polling: s.not_polling,
        }
    }

    fn restore(&mut self, before: BeforeFrame<'rom>) {
        let BeforeFrame {
            cpu,
            tia,
            riot,
            cart,
            events,
            cycles,
            data_bus,
            not_polling,
        } = before;
        self.cpu = cpu;
        let s = &mut self.system;
        (s.tia, s.riot, s.events) = (tia, riot, events);
        s.cart.set_board_state(cart);
        (s.cycles, s.data_bus, s.not_polling) = (cycles, data_bus, not_polling);
    }

    fn run_frame(&mut self, draw: bool) {
        let s = &mut self.system;
        s.tia.set_drawing(draw);
        if !s.tia.partial_frame() {
            let clocks = s.tia.clocks_into_line(s.cycles);
            s.reset_cycles();
            s.tia.start_frame(clocks);
        }
        s.tia.begin_update();
        s.stop = false;
        self.cpu.run(s, MAX_INSTRUCTIONS_PER_FRAME);
        s.tia.end_update(s.cycles, &mut s.tv);
    }

    /// The events (switches, joysticks, paddles) the devices read.
    pub fn events_mut(&mut self) -> &mut Events {
        &mut self.system.events
    }

    /// The 128 bytes of RIOT RAM.
    pub fn ram(&self) -> &[u8; RAM_SIZE] {
        self.system.riot.ram()
    }

    /// The current screen, `Display.Height` lines of 160 palette indices.
    pub fn screen(&self) -> &[u8] {
        self.system.tia.screen(&self.system.tv)
    }

    /// The system's random generator (ALE's `System::rng`).
    pub fn rng_mut(&mut self) -> &mut Mt19937 {
        &mut self.rng
    }
}
