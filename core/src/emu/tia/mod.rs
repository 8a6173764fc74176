//! The TIA (Television Interface Adaptor) as ALE 0.12.1's Stella 2.4.2 emulates it.
//!
//! The TIA draws a 228-colour-clock line (68 clocks of horizontal blank, 160 visible
//! pixels) from five movable objects (players P0/P1, missiles M0/M1, the ball) and the
//! 40-bit-wide playfield. There are 3 colour clocks per CPU cycle.
//!
//! Stella 2.4.2 does not step the beam pixel by pixel: the picture is brought up to date
//! lazily whenever the CPU touches the TIA ([`Tia::read`], [`Tia::write`]). A write first
//! draws up to the current clock plus a per-register delay ([`tables::WRITE_DELAY`]),
//! then changes the register. Objects are drawn from precomputed masks, re-selected on
//! every position or size change and at the end of every line. The quirks ALE's games
//! see come from that design and are kept here:
//!
//! - the frame buffer holds the 210 (`height`) lines from `ystart` on; two buffers
//!   alternate, so lines a short frame never reaches keep the picture of two frames ago;
//! - a pixel stores its colour register & $FE; 0 under VBLANK and in the 8-pixel HMOVE
//!   blank, which starts on the next line when HMOVE is written at the end of a line;
//! - RESPx/RESMx/RESBL positions come from the clock of the write (with ALE's special
//!   cases for a few games' timings), HMOVE moves by [`tables::MOTION`];
//! - a frame ends on the instruction that clears VSYNC at least one line after setting
//!   it, or when a write happens past line 290 (NTSC);
//! - reads return the undriven low six bits from the last value on the data bus;
//! - INPT0-3 read a paddle's capacitor as charged once enough cycles have passed since
//!   VBLANK bit 7 released the dump, computed from the resistance as ALE does.

pub mod ball;
pub mod collision;
pub mod missile;
pub mod paddles;
pub mod player;
pub mod playfield;
pub mod regs;
mod simd;
pub mod tables;

use crate::emu::controllers::{AnalogPin, DigitalPin, Jack, Ports};
use crate::emu::event::Events;
use ball::Ball;
use collision::{Collision, LATCHES, PAIR_OF_LATCH};
use missile::Missile;
use paddles::Paddles;
use player::Player;
use playfield::Playfield;
use regs::*;
use tables::*;

/// Colour clocks per line.
pub const H_CLOCKS: i32 = 228;
/// Colour clocks of horizontal blank at the start of a line.
pub const HBLANK: i32 = 68;
/// Visible pixels per line.
pub const WIDTH: usize = 160;
/// Lines in ALE's screen.
pub const HEIGHT: usize = 210;
/// Pixels of ALE's screen.
pub const SCREEN_PIXELS: usize = WIDTH * HEIGHT;
/// Lines of frame buffer (Stella's size; the first frame after a reset can draw past
/// `HEIGHT` lines).
pub const BUFFER_LINES: usize = 300;
const BUFFER_SIZE: usize = WIDTH * BUFFER_LINES;

/// Lines after which a frame is forced to end.
const MAX_LINES_NTSC: i32 = 290;
const MAX_LINES_PAL: i32 = 342;

/// Display settings of a cartridge (ALE's `Display.*` and `Emulation.*` properties).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Display {
    /// First frame line shown (ALE default 34; Q*bert 40).
    pub ystart: u32,
    /// Lines shown (210 for NTSC).
    pub height: u32,
    /// Whether HMOVE blanks are drawn (ALE default yes).
    pub hmove_blanks: bool,
    /// PAL timing: colour loss and 342 lines before a forced frame end.
    pub pal: bool,
}

impl Default for Display {
    fn default() -> Self {
        Display {
            ystart: 34,
            height: 210,
            hmove_blanks: true,
            pal: false,
        }
    }
}

/// What a TIA write asks of the rest of the system.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteEffect {
    /// CPU cycles to add (WSYNC).
    pub extra_cycles: u32,
    /// The frame is over: the CPU stops after this instruction.
    pub end_frame: bool,
}

/// The two frame buffers the TIA draws into, one frame each in turn (about 94 KiB). They
/// live beside the [`Tia`], not in it, so that the chip's state can be saved and restored
/// without copying pictures (see [`Tia::set_drawing`]).
#[derive(Clone)]
pub struct FrameBuffers {
    buffers: [[u8; BUFFER_SIZE]; 2],
}

impl FrameBuffers {
    pub fn new() -> Self {
        FrameBuffers {
            buffers: [[0; BUFFER_SIZE]; 2],
        }
    }
}

impl Default for FrameBuffers {
    fn default() -> Self {
        Self::new()
    }
}

/// The TIA state (registers, objects, beam and frame timing; the pictures are in
/// [`FrameBuffers`]).
#[derive(Clone)]
pub struct Tia {
    /// Which of the [`FrameBuffers`] the current frame is drawn into.
    current: usize,
    /// Whether pixels are written (see [`Tia::set_drawing`]).
    drawing: bool,
    frame_ptr: usize,
    /// The frame's pixels `0..frame_extent` of the buffer are written (or would be, when
    /// not drawing): `frame_ptr`, or beyond it where an HMOVE blank reaches.
    frame_extent: usize,
    display: Display,
    start_display_offset: i32,
    stop_display_offset: i32,

    clock_when_frame_started: i32,
    clock_start_display: i32,
    clock_stop_display: i32,
    clock_at_last_update: i32,
    clocks_to_end_of_line: i32,
    lines_last_frame: i32,
    current_line: u32,
    /// Colour clocks from the frame start from which a write ends the frame.
    frame_limit_clocks: i32,
    /// For registers whose write depends on nothing but the value (see [`REPEATABLE`]),
    /// the value last written, or `NOT_WRITTEN`: writing it again changes nothing. GRP0
    /// and GRP1 too, while a write would latch what the delayed copies hold already
    /// ([`Tia::note_repeatable_graphics`]), and CTRLPF while the line is reflected as it
    /// says.
    last_written: [u16; 64],
    vsync_finish_clock: i32,
    partial_frame: bool,
    frame_greyed: bool,
    frames: u32,

    enabled: u8,
    vsync: u8,
    vblank: u8,
    /// COLUBK, COLUPF, COLUP0, COLUP1 (value & $FE).
    color: [u8; 4],
    playfield: Playfield,
    collision: Collision,

    p0: Player,
    p1: Player,
    ball: Ball,
    m0: Missile,
    m1: Missile,

    paddles: Paddles,
    last_hmove_clock: i32,
    hmove_blank_enabled: bool,

    /// The pixels the players' and playfield's masks last showed, for the collisions of
    /// frames not drawn (derived state, checked against what it came from at each use).
    p0_bits: GraphicBits,
    p1_bits: GraphicBits,
    pf_bits: PlayfieldBits,
}

impl Tia {
    /// A TIA in its power-on state for a cartridge's display settings.
    pub fn new(display: Display) -> Self {
        let mut tia = Tia {
            current: 0,
            drawing: true,
            frame_ptr: 0,
            frame_extent: 0,
            display,
            start_display_offset: 0,
            stop_display_offset: 0,
            clock_when_frame_started: 0,
            clock_start_display: 0,
            clock_stop_display: 0,
            clock_at_last_update: 0,
            clocks_to_end_of_line: H_CLOCKS,
            lines_last_frame: 0,
            current_line: 0,
            frame_limit_clocks: (MAX_LINES_NTSC + 1) * H_CLOCKS,
            last_written: [NOT_WRITTEN; 64],
            vsync_finish_clock: i32::MAX,
            partial_frame: false,
            frame_greyed: false,
            frames: 0,
            enabled: 0,
            vsync: 0,
            vblank: 0,
            color: [0; 4],
            playfield: Playfield::new(),
            collision: Collision::new(),
            p0: Player::new(),
            p1: Player::new(),
            ball: Ball::new(),
            m0: Missile::new(),
            m1: Missile::new(),
            paddles: Paddles::new(),
            last_hmove_clock: 0,
            hmove_blank_enabled: false,
            p0_bits: GraphicBits::EMPTY,
            p1_bits: GraphicBits::EMPTY,
            pf_bits: PlayfieldBits::EMPTY,
        };
        tia.reset(0, &mut FrameBuffers::new());
        tia
    }

    /// Power-on state of the registers and a fresh frame (`cycles`: the system clock,
    /// which a system reset has just set to 0).
    pub fn reset(&mut self, cycles: u32, tv: &mut FrameBuffers) {
        self.enabled = 0;
        self.vsync = 0;
        self.vblank = 0;
        self.color = [0; 4];
        self.playfield = Playfield::new();
        self.collision = Collision::new();
        self.p0 = Player::new();
        self.p1 = Player::new();
        self.ball = Ball::new();
        self.m0 = Missile::new();
        self.m1 = Missile::new();
        self.last_hmove_clock = 0;
        self.hmove_blank_enabled = false;
        self.paddles = Paddles::new();
        let max_lines = if self.display.pal {
            MAX_LINES_PAL
        } else {
            MAX_LINES_NTSC
        };
        self.frame_limit_clocks = (max_lines + 1) * H_CLOCKS;
        self.last_written = [NOT_WRITTEN; 64];
        self.frame_reset(cycles, tv);
    }

    /// Clears both buffers and restarts frame timing at the current clock.
    fn frame_reset(&mut self, cycles: u32, tv: &mut FrameBuffers) {
        for b in tv.buffers.iter_mut() {
            b.fill(0);
        }
        self.frame_ptr = 0;
        self.frame_extent = 0;
        self.start_display_offset = H_CLOCKS * self.display.ystart as i32;
        self.stop_display_offset =
            self.start_display_offset + H_CLOCKS * self.display.height as i32;
        self.clock_when_frame_started = cycles.wrapping_mul(3) as i32;
        self.clock_start_display = self.clock_when_frame_started + self.start_display_offset;
        self.clock_stop_display = self.clock_when_frame_started + self.stop_display_offset;
        self.clock_at_last_update = self.clock_when_frame_started;
        self.clocks_to_end_of_line = H_CLOCKS;
        self.vsync_finish_clock = i32::MAX;
        self.lines_last_frame = 0;
        self.current_line = 0;
    }

    /// The system clock is about to go back to 0 from `cycles`: shift remembered clocks.
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        self.paddles.system_cycles_reset(cycles);
        let clocks = cycles.wrapping_mul(3) as i32;
        self.clock_when_frame_started -= clocks;
        self.clock_start_display -= clocks;
        self.clock_stop_display -= clocks;
        self.clock_at_last_update -= clocks;
        self.vsync_finish_clock = self.vsync_finish_clock.wrapping_sub(clocks);
        self.last_hmove_clock -= clocks;
    }

    /// True if the last frame was cut short (the CPU ran out of instructions or jammed);
    /// the next frame then continues it instead of starting anew.
    pub fn partial_frame(&self) -> bool {
        self.partial_frame
    }

    /// Colour clocks into the current line at system clock `cycles`.
    pub fn clocks_into_line(&self, cycles: u32) -> u32 {
        cycles
            .wrapping_mul(3)
            .wrapping_sub(self.clock_when_frame_started as u32)
            % H_CLOCKS as u32
    }

    /// Begins a frame. The console has just reset the system clock to 0; `clocks_into_line`
    /// is [`Tia::clocks_into_line`] from before that, so line timing carries over.
    pub fn start_frame(&mut self, clocks_into_line: u32) {
        self.current ^= 1;
        self.clock_when_frame_started = -(clocks_into_line as i32);
        self.clock_start_display = self.clock_when_frame_started + self.start_display_offset;
        self.clock_stop_display = self.clock_when_frame_started + self.stop_display_offset;
        self.clock_at_last_update = self.clock_start_display;
        self.clocks_to_end_of_line = H_CLOCKS;
        self.frame_ptr = 0;
        self.frame_extent = 0;
        if self.display.pal {
            let odd = self.lines_last_frame & 1 != 0;
            for c in self.color.iter_mut() {
                *c = if odd { *c | 1 } else { *c & 0xfe };
            }
        }
        self.frame_greyed = false;
    }

    /// Marks the start of the CPU's run for this frame (ALE sets the partial flag until
    /// VSYNC clears it).
    pub fn begin_update(&mut self) {
        self.partial_frame = true;
    }

    /// Finishes an update at system clock `cycles`: a complete frame is counted, a
    /// partial one has its remaining lines dimmed once, as ALE does.
    pub fn end_update(&mut self, cycles: u32, tv: &mut FrameBuffers) {
        let total = cycles
            .wrapping_mul(3)
            .wrapping_sub(self.clock_when_frame_started as u32);
        self.current_line = total / H_CLOCKS as u32;
        if self.partial_frame {
            if !self.frame_greyed && self.drawing {
                self.grey_out_frame(cycles, tv);
            }
            self.frame_greyed = true;
        } else {
            self.lines_last_frame = self.current_line as i32;
            self.frames = self.frames.wrapping_add(1);
            self.frame_greyed = false;
        }
    }

    fn grey_out_frame(&mut self, cycles: u32, tv: &mut FrameBuffers) {
        let ystart = self.display.ystart;
        let first = self.scanlines(cycles).max(ystart);
        let buf = &mut tv.buffers[self.current];
        for line in first..self.display.height + ystart {
            let row = ((line - ystart) as usize) * WIDTH;
            if let Some(px) = buf.get_mut(row..row + WIDTH) {
                for p in px {
                    *p = (*p & 0x0f) >> 1;
                }
            }
        }
    }

    /// Lines of the current frame at system clock `cycles`.
    pub fn scanlines(&self, cycles: u32) -> u32 {
        cycles
            .wrapping_mul(3)
            .wrapping_sub(self.clock_when_frame_started as u32)
            / H_CLOCKS as u32
    }

    /// Lines the last complete frame had.
    pub fn lines_last_frame(&self) -> u32 {
        self.lines_last_frame as u32
    }

    /// Completed frames since power-on.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// The screen: the first `height` lines of the current frame buffer (the game's
    /// `Display.Height`, at most [`BUFFER_LINES`]), 160 palette indices (colour & $FE)
    /// each.
    pub fn screen<'tv>(&self, tv: &'tv FrameBuffers) -> &'tv [u8] {
        let lines = (self.display.height as usize).min(BUFFER_LINES);
        &tv.buffers[self.current][..lines * WIDTH]
    }

    /// Whether the frames that start from now on are drawn. A frame not drawn does
    /// everything else a drawn one does (the beam, the collision latches, the timing, the
    /// frame end) but writes no pixel, so its buffer keeps the picture of two frames
    /// before; the partial-frame dimming is skipped too. The caller that wants exact
    /// pictures must not show such a frame: it can restore the state saved before it and
    /// run the frame again, drawing (see [`Console::update_undrawn`]).
    ///
    /// [`Console::update_undrawn`]: crate::emu::console::Console::update_undrawn
    pub fn set_drawing(&mut self, drawing: bool) {
        self.drawing = drawing;
    }

    /// Which of the [`FrameBuffers`] the current frame is drawn into (0 or 1; they
    /// alternate from frame to frame).
    pub fn buffer(&self) -> usize {
        self.current
    }

    /// How much of its buffer the current frame has written so far: pixels
    /// `0..frame_extent()`, the rest keeping the picture of an earlier frame.
    pub fn frame_extent(&self) -> usize {
        self.frame_extent
    }

    /// The display settings in use.
    pub fn display(&self) -> Display {
        self.display
    }

    /// New display settings (Stella re-reads the properties at the next reset, which
    /// the caller runs next).
    pub fn set_display(&mut self, display: Display) {
        self.display = display;
    }

    // ---- drawing --------------------------------------------------------------------

    /// Brings the picture up to colour clock `clock`.
    #[inline(always)]
    fn update_frame(&mut self, clock: i32, tv: &mut FrameBuffers) {
        if clock < self.clock_start_display
            || self.clock_at_last_update >= self.clock_stop_display
            || self.clock_at_last_update >= clock
        {
            return;
        }
        self.catch_up(clock, tv);
    }

    /// [`Tia::update_frame`] past its tests: out of line, so that its callers stay small
    /// on their common path, where the tests find nothing to draw.
    #[inline(never)]
    fn catch_up(&mut self, clock: i32, tv: &mut FrameBuffers) {
        if !self.drawing && !self.may_collide() {
            self.skip_until(clock);
        } else {
            self.draw_until(clock, tv);
        }
    }

    /// Whether a span drawn now may set a collision latch not yet set: not under VBLANK,
    /// and two enabled objects (the playfield counts) whose latch is clear. (Once all the
    /// latches the enabled objects can set are set, their spans change nothing.)
    #[inline(always)]
    fn may_collide(&self) -> bool {
        self.vblank & 0x02 == 0
            && self
                .collision
                .clear(LATCHES[usize::from(self.enabled & 63)])
                != 0
    }

    /// What [`Tia::draw_until`] does where it writes no pixel and latches no collision:
    /// the beam moves on to `clock`, and each line it leaves ends as a drawn one would.
    /// (A line ends once the beam goes past its last clock, as in `draw_until`, not when
    /// it reaches it: a write at that clock still comes before the line's end.)
    #[inline(always)]
    fn skip_until(&mut self, clock: i32) {
        let clock = clock.min(self.clock_stop_display);
        // Clocks from the start of the current line, before and after.
        let from = H_CLOCKS - self.clocks_to_end_of_line;
        let to = from + (clock - self.clock_at_last_update);
        self.clock_at_last_update = clock;
        if to > H_CLOCKS {
            self.skip_lines(from, to);
            return;
        }
        let visible = |c: i32| (c - HBLANK).max(0);
        if self.hmove_blank_enabled && from < HBLANK + 8 {
            let ptr = self.frame_ptr;
            self.skip_hmove_blank(from, to, |c| ptr + (visible(c) - visible(from)) as usize);
        }
        self.frame_ptr += (visible(to) - visible(from)) as usize;
        self.frame_extent = self.frame_extent.max(self.frame_ptr.min(BUFFER_SIZE));
        self.clocks_to_end_of_line = H_CLOCKS - to;
    }

    /// [`Tia::skip_until`] from clock `from` of the current line to clock `to` of the
    /// lines from its start, past its end.
    #[inline(never)]
    fn skip_lines(&mut self, from: i32, to: i32) {
        // Visible pixels from the start of the current line to clock `c` of the lines.
        let pixels = |c: i32| (c / H_CLOCKS) * WIDTH as i32 + (c % H_CLOCKS - HBLANK).max(0);
        let ptr = self.frame_ptr as i32;
        let ptr_at = |c: i32| (ptr + pixels(c) - pixels(from)) as usize;
        if self.hmove_blank_enabled {
            // The blank waits for the first line start the beam has not passed column 8
            // of: this line's, or the next one's.
            let line = if from < HBLANK + 8 { 0 } else { H_CLOCKS };
            self.skip_hmove_blank(from - line, to - line, |c| ptr_at(line + c));
        }
        self.frame_ptr = ptr_at(to);
        self.frame_extent = self.frame_extent.max(self.frame_ptr.min(BUFFER_SIZE));
        let lines_ended = (to - 1) / H_CLOCKS;
        self.clocks_to_end_of_line = H_CLOCKS - (to - lines_ended * H_CLOCKS);
        for _ in 0..lines_ended {
            self.end_of_line();
        }
    }

    /// What the HMOVE blank pending for a line does to a span that skips it, from clock
    /// `from` (negative: before the line) to `to` of that line; `ptr_at(c)` is the frame
    /// pointer at its clock `c`. As in `draw_until`, the blank reaches column 8 from where
    /// the beam starts to draw the line, or from where it stops in horizontal blank.
    #[inline(always)]
    fn skip_hmove_blank(&mut self, from: i32, to: i32, ptr_at: impl Fn(i32) -> usize) {
        let start = from.max(to.min(HBLANK));
        if to > 0 && start < HBLANK + 8 {
            let end = (ptr_at(start) + (HBLANK + 8 - start) as usize).min(BUFFER_SIZE);
            self.frame_extent = self.frame_extent.max(end);
            if to >= HBLANK + 8 {
                self.hmove_blank_enabled = false;
            }
        }
    }

    #[inline(never)]
    fn draw_until(&mut self, mut clock: i32, tv: &mut FrameBuffers) {
        if clock > self.clock_stop_display {
            clock = self.clock_stop_display;
        }
        loop {
            let mut clocks_from_line_start = H_CLOCKS - self.clocks_to_end_of_line;
            let mut count;
            if clock > self.clock_at_last_update + self.clocks_to_end_of_line {
                count = self.clocks_to_end_of_line;
                self.clocks_to_end_of_line = H_CLOCKS;
                self.clock_at_last_update += count;
            } else {
                count = clock - self.clock_at_last_update;
                self.clocks_to_end_of_line -= count;
                self.clock_at_last_update = clock;
            }
            // Nothing is drawn in horizontal blank.
            if clocks_from_line_start < HBLANK {
                let skip = (HBLANK - clocks_from_line_start).min(count);
                clocks_from_line_start += skip;
                count -= skip;
            }
            let span_start = self.frame_ptr;
            if count != 0 {
                self.draw_span(
                    count as usize,
                    (clocks_from_line_start - HBLANK) as usize,
                    tv,
                );
            }
            if self.hmove_blank_enabled && clocks_from_line_start < HBLANK + 8 {
                // The blank covers the first 8 pixels even past what was drawn so far.
                let blanks = (HBLANK + 8 - clocks_from_line_start) as usize;
                let end = (span_start + blanks).min(BUFFER_SIZE);
                self.frame_extent = self.frame_extent.max(end);
                if self.drawing {
                    tv.buffers[self.current][span_start.min(end)..end].fill(0);
                }
                if count + clocks_from_line_start >= HBLANK + 8 {
                    self.hmove_blank_enabled = false;
                }
            }
            if self.clocks_to_end_of_line == H_CLOCKS {
                self.end_of_line();
            }
            if self.clock_at_last_update >= clock {
                break;
            }
        }
    }

    /// Re-selects the masks a line starts from. Once a line, out of line: inlined, it lets
    /// the compiler carry every object's mask in registers through `draw_until`'s loop,
    /// which costs more than it saves when most calls draw one span.
    #[inline(never)]
    fn end_of_line(&mut self) {
        self.playfield.end_of_line();
        self.p0.end_of_line();
        self.p1.end_of_line();
        // Only HMM0 starts ALE's Cosmic Ark motion.
        self.m0.end_of_line();
    }

    /// Draws `count` pixels of the current line from visible column `hpos`.
    fn draw_span(&mut self, count: usize, hpos: usize, tv: &mut FrameBuffers) {
        let start = self.frame_ptr.min(BUFFER_SIZE);
        let end = (self.frame_ptr + count).min(BUFFER_SIZE);
        self.frame_ptr += count;
        self.frame_extent = self.frame_extent.max(end);
        if !self.drawing {
            self.latch_collisions(hpos, end - start);
            return;
        }
        let px = &mut tv.buffers[self.current][start..end];
        if self.vblank & 0x02 != 0 {
            px.fill(0);
            return;
        }
        let [bk, pf_color, p0_color, p1_color] = self.color;
        match self.enabled {
            0 => px.fill(bk),
            PF_BIT => {
                // With only the playfield on, ALE colours it by half in score mode even
                // when playfield priority is set.
                let (left, right) = if self.playfield.priority & SCORE_BIT != 0 {
                    (p0_color, p1_color)
                } else {
                    (pf_color, pf_color)
                };
                self.playfield.paint(px, hpos, [left, right], bk);
            }
            objects => {
                let middle = 80usize.saturating_sub(hpos);
                if !simd::available() || !self.paint_wide(px, hpos, objects, middle) {
                    self.paint_narrow(px, hpos, objects, middle);
                }
            }
        }
    }

    /// [`Tia::draw_span`]'s pixels and collisions for a span where `objects` (a mover
    /// among them) are enabled: the playfield and background first. Other colours and
    /// every collision need a movable object, so only the pixels some object's mask
    /// covers are then recomputed from all objects, with the full priority rules.
    #[inline(always)]
    fn paint_narrow(&mut self, px: &mut [u8], hpos: usize, objects: u8, middle: usize) {
        let bk = self.color[0];
        let prio = self.playfield.priority;
        if objects & PF_BIT != 0 {
            let left = self.color[PRIORITY[0][(PF_BIT | prio) as usize] as usize];
            let right = self.color[PRIORITY[1][(PF_BIT | prio) as usize] as usize];
            self.playfield.paint(px, hpos, [left, right], bk);
        } else {
            px.fill(bk);
        }
        let colors = self.color;
        let collision = self.covered_pixels(hpos, px.len(), middle, |i, on, right| {
            // (The masks keep the look-ups' indices in range without a test.)
            let slot = PRIORITY[usize::from(right)][(on | prio) as usize];
            px[i] = colors[usize::from(slot & 3)]
        });
        self.collision.latch(collision);
    }

    /// What [`Tia::paint_narrow`] does, 64 columns at a time with [`simd::paint`]; false,
    /// painting nothing, where no mover covers a column of the span (the playfield and
    /// background alone cost less the narrow way) or `simd::paint` cannot run.
    #[inline(never)]
    fn paint_wide(&mut self, px: &mut [u8], hpos: usize, objects: u8, middle: usize) -> bool {
        // (The bitmaps stay here: returned, they would be copied out for nothing.)
        self.paint_wide_showing(px, hpos, objects, middle).is_some()
    }

    /// [`Tia::paint_wide`], returning the objects' bitmaps it found (see [`Tia::shows`])
    /// or None.
    #[inline(always)]
    fn paint_wide_showing(
        &mut self,
        px: &mut [u8],
        hpos: usize,
        objects: u8,
        middle: usize,
    ) -> Option<[[u64; 3]; 8]> {
        if self.mover_cover(hpos, px.len()) == [0; 3] {
            return None;
        }
        let enabled = |bit: u8| objects & bit != 0;
        let span = simd::Span {
            players: [
                (self.p0.mask.entries_from(hpos), self.p0.shown),
                (self.p1.mask.entries_from(hpos), self.p1.shown),
            ],
            movers: [
                (self.m0.mask.entries_from(hpos), enabled(M0_BIT)),
                (self.m1.mask.entries_from(hpos), enabled(M1_BIT)),
                (self.ball.mask.entries_from(hpos), enabled(BL_BIT)),
            ],
            playfield: (
                self.playfield.mask.each_ref().map(|row| &row[hpos..]),
                self.playfield.picture_bytes(),
            ),
        };
        let tables = [&PRIORITY[0], &PRIORITY[1]];
        let prio = self.playfield.priority;
        let shows = simd::paint(px, &span, tables, prio, self.color, middle)?;
        let clear = self.collision.clear(LATCHES[usize::from(objects & 63)]);
        self.collision.latch(collisions(&shows, clear));
        Some(shows)
    }

    /// What an undrawn span does: the collision latches its pixels would set. Each
    /// object of a pair whose latch is clear is taken as a bitmap of the columns of the
    /// span it draws, and a pair collides where the two bitmaps meet.
    fn latch_collisions(&mut self, hpos: usize, count: usize) {
        let clear = self
            .collision
            .clear(LATCHES[usize::from(self.enabled & 63)]);
        if self.vblank & 0x02 != 0 || clear == 0 {
            return;
        }
        let mut needed = 0u8;
        for_each_bit(u64::from(clear), |bit| {
            let [a, b] = PAIR_OF_LATCH[bit];
            needed |= (1 << a) | (1 << b);
        });
        let drawn = self.shows(needed, hpos, count);
        self.collision.latch(collisions(&drawn, clear));
    }

    /// The columns `hpos..hpos + count` each of `objects` ([`P0_BIT`], ...) shows at, as
    /// bitmaps by the number of the object's bit (P0, M0, P1, M1, BL, PF), and two empty
    /// ones; those of the other objects empty too.
    #[inline(always)]
    fn shows(&mut self, objects: u8, hpos: usize, count: usize) -> [[u64; 3]; 8] {
        let mut drawn = [[0u64; 3]; 8];
        let wanted = |bit: u8| objects & bit != 0;
        if wanted(P0_BIT) {
            drawn[0] = self
                .p0_bits
                .window(&self.p0.mask, self.p0.shown, hpos, count);
        }
        if wanted(M0_BIT) {
            drawn[1] = self.m0.mask.cover(hpos, count);
        }
        if wanted(P1_BIT) {
            drawn[2] = self
                .p1_bits
                .window(&self.p1.mask, self.p1.shown, hpos, count);
        }
        if wanted(M1_BIT) {
            drawn[3] = self.m1.mask.cover(hpos, count);
        }
        if wanted(BL_BIT) {
            drawn[4] = self.ball.mask.cover(hpos, count);
        }
        if wanted(PF_BIT) {
            drawn[5] = self
                .pf_bits
                .window(self.playfield.mask, self.playfield.bits, hpos, count);
        }
        drawn
    }

    /// Calls `pixel(i, objects, right)` for every pixel `i` of the span of `len` pixels
    /// from visible column `hpos` that a movable object's mask covers, with the objects
    /// ([`PF_BIT`], ...) showing there and whether `i` is `middle` or past it; returns
    /// the collision latches they set. (Split so, each of a group's two loops has its
    /// half of the line fixed: the priorities differ between the halves.)
    ///
    /// Columns go in groups of [`GROUP`], and a group with a covered pixel is evaluated
    /// whole: a fixed-length loop without branches, which the compiler turns into a few
    /// vector instructions. That costs less than testing each object at each covered
    /// pixel, even for a group with a single one.
    #[inline(always)]
    fn covered_pixels(
        &self,
        hpos: usize,
        len: usize,
        middle: usize,
        mut pixel: impl FnMut(usize, u8, bool),
    ) -> u16 {
        let shown = ShownObjects::of(self);
        let cover = self.mover_cover(hpos, len);
        const GROUP_BITS: u64 = (1 << GROUP) - 1;
        let mut collision = 0u16;
        let mut show = |i: usize, on: u8, right: bool| {
            collision |= LATCHES[usize::from(on) % LATCHES.len()];
            pixel(i, on, right);
        };
        for (k, mut word) in cover.into_iter().enumerate() {
            while word != 0 {
                let first = word.trailing_zeros() as usize & !(GROUP - 1);
                let start = 64 * k + first;
                let covered = (word >> first) & GROUP_BITS;
                word &= !(GROUP_BITS << first);
                let on = shown.at(hpos + start);
                let left = (1u64 << middle.saturating_sub(start).min(GROUP)) - 1;
                for_each_bit(covered & left, |j| show(start + j, on[j], false));
                for_each_bit(covered & !left, |j| show(start + j, on[j], true));
            }
        }
        collision
    }

    /// The union of what the enabled movers' masks may cover of the `len` columns from
    /// visible column `hpos`, as a bitmap from bit 0.
    #[inline(always)]
    fn mover_cover(&self, hpos: usize, len: usize) -> [u64; 3] {
        let movers = [
            (P0_BIT, &self.p0.mask),
            (P1_BIT, &self.p1.mask),
            (M0_BIT, &self.m0.mask),
            (M1_BIT, &self.m1.mask),
            (BL_BIT, &self.ball.mask),
        ];
        let mut cover = [0u64; 3];
        for (bit, mask) in movers {
            if self.enabled & bit != 0 {
                let w = mask.cover(hpos, len);
                for (c, w) in cover.iter_mut().zip(w) {
                    *c |= w;
                }
            }
        }
        cover
    }

    // ---- register access ------------------------------------------------------------

    /// Reads a TIA register at system clock `cycles`; `data_bus` is the last value on the
    /// bus (the undriven bits), `ports` what is plugged into the jacks.
    pub fn read(
        &mut self,
        addr: u16,
        cycles: u32,
        data_bus: u8,
        ports: &Ports,
        events: &Events,
        tv: &mut FrameBuffers,
    ) -> u8 {
        // Only the collision latches (CXM0P..=CXPPMM, A3 clear) depend on the picture
        // drawn so far.
        if addr & 0x08 == 0 {
            self.update_frame(cycles.wrapping_mul(3) as i32, tv);
        }
        let noise = data_bus & 0x3f;
        match usize::from(addr & 0x0f) {
            // One arm per register keeps the dispatch a single jump table.
            CXM0P => self.collision.read(CXM0P) | noise,
            CXM1P => self.collision.read(CXM1P) | noise,
            CXP0FB => self.collision.read(CXP0FB) | noise,
            CXP1FB => self.collision.read(CXP1FB) | noise,
            CXM0FB => self.collision.read(CXM0FB) | noise,
            CXM1FB => self.collision.read(CXM1FB) | noise,
            CXBLPF => self.collision.read(CXBLPF) | noise,
            CXPPMM => self.collision.read(CXPPMM) | noise,
            INPT0 => {
                let resistance = ports.analog(Jack::Left, AnalogPin::Nine, events);
                self.paddles.inpt(resistance, cycles) | noise
            }
            INPT1 => {
                let resistance = ports.analog(Jack::Left, AnalogPin::Five, events);
                self.paddles.inpt(resistance, cycles) | noise
            }
            INPT2 => {
                let resistance = ports.analog(Jack::Right, AnalogPin::Nine, events);
                self.paddles.inpt(resistance, cycles) | noise
            }
            INPT3 => {
                let resistance = ports.analog(Jack::Right, AnalogPin::Five, events);
                self.paddles.inpt(resistance, cycles) | noise
            }
            INPT4 => {
                (if ports.digital(Jack::Left, DigitalPin::Six, events) {
                    0x80
                } else {
                    0
                }) | noise
            }
            INPT5 => {
                (if ports.digital(Jack::Right, DigitalPin::Six, events) {
                    0x80
                } else {
                    0
                }) | noise
            }
            _ => noise,
        }
    }

    /// Writes a TIA register at system clock `cycles`. `last_access_was_read` tells
    /// whether the CPU's previous bus access was a read (WSYNC only halts then).
    /// Only for a write that may change something: the caller has found
    /// [`Tia::write_changes_nothing`] false (a write that changes nothing needs no call).
    #[inline(always)]
    pub fn write(
        &mut self,
        addr: u16,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
        tv: &mut FrameBuffers,
    ) -> WriteEffect {
        debug_assert!(!self.write_changes_nothing(addr, value, cycles));
        let clock = cycles.wrapping_mul(3) as i32;
        let addr = (addr & 0x3f) as usize;
        if addr == WSYNC && self.before_frame_limit(clock) {
            // Once a line, and it only makes the CPU wait: nothing to draw first.
            return WriteEffect {
                extra_cycles: self.wsync_wait(cycles, last_access_was_read),
                end_frame: false,
            };
        }
        self.write_register(addr, value, clock, cycles, last_access_was_read, tv)
    }

    /// The CPU cycles a WSYNC written at system clock `cycles` halts the CPU for: to the
    /// end of the line, unless it is already there. The 6507 halts only on a read cycle,
    /// so a write that follows a write does not wait.
    #[inline(always)]
    fn wsync_wait(&self, cycles: u32, last_access_was_read: bool) -> u32 {
        let into_line = cycles.wrapping_sub((self.clock_when_frame_started / 3) as u32) % 76;
        if last_access_was_read && into_line != 0 {
            76 - into_line
        } else {
            0
        }
    }

    /// Whether a write of `value` at `addr` at system clock `cycles` does nothing at all:
    /// kernels mostly store what a register already holds, and such a write only matters
    /// if it is the one that ends the frame.
    #[inline(always)]
    pub fn write_changes_nothing(&self, addr: u16, value: u8, cycles: u32) -> bool {
        let clock = cycles.wrapping_mul(3) as i32;
        self.last_written[usize::from(addr & 0x3f)] == u16::from(value)
            && self.before_frame_limit(clock)
    }

    /// Whether a write at colour clock `clock` comes before the line past which a write
    /// ends the frame.
    #[inline(always)]
    fn before_frame_limit(&self, clock: i32) -> bool {
        clock - self.clock_when_frame_started < self.frame_limit_clocks
    }

    #[inline(never)]
    fn write_register(
        &mut self,
        addr: usize,
        value: u8,
        clock: i32,
        cycles: u32,
        last_access_was_read: bool,
        tv: &mut FrameBuffers,
    ) -> WriteEffect {
        if REPEATABLE[addr] && !(self.display.pal && (COLUP0..=COLUBK).contains(&addr)) {
            // (A PAL colour also depends on the frame's parity.)
            self.last_written[addr] = u16::from(value);
        }
        let mut effect = WriteEffect::default();
        let since_frame_start = clock - self.clock_when_frame_started;
        let past_last_line = !self.before_frame_limit(clock);
        // The colour clock within the line, which only a few registers need.
        let hpos = || since_frame_start % H_CLOCKS;
        // ALE brings the picture up to date before every write. Writes that change
        // nothing the picture or the collisions depend on can leave that to the next
        // access: the same pixels get drawn from the same state either way.
        if past_last_line || self.changes_picture(addr, value) {
            let delay = match WRITE_DELAY[addr] {
                -1 => PF_DELAY[((hpos() / 3) & 3) as usize],
                d => i32::from(d),
            };
            self.update_frame(clock + delay, tv);
        }
        if past_last_line {
            effect.end_frame = true;
            self.partial_frame = false;
        }
        match addr {
            VSYNC => {
                // VSYNC: the frame ends when it is cleared at least a line after being set.
                self.vsync = value;
                if value & 0x02 != 0 {
                    self.vsync_finish_clock = clock + H_CLOCKS;
                } else if clock >= self.vsync_finish_clock {
                    self.vsync_finish_clock = i32::MAX;
                    effect.end_frame = true;
                    self.partial_frame = false;
                }
            }
            VBLANK => {
                self.paddles.vblank(self.vblank, value, cycles);
                self.vblank = value;
            }
            WSYNC => effect.extra_cycles = self.wsync_wait(cycles, last_access_was_read),
            RSYNC => {} // RSYNC: not emulated by ALE
            NUSIZ0 => {
                self.p0.nusiz(value);
                self.m0.nusiz(value);
            }
            NUSIZ1 => {
                self.p1.nusiz(value);
                self.m1.nusiz(value);
            }
            COLUP0..=COLUBK => self.color[COLOR_SLOT[addr - COLUP0]] = self.color_value(value),
            CTRLPF => {
                self.playfield.ctrlpf(value, hpos());
                self.ball.ctrlpf(value);
                // Written again, it changes nothing unless it would reflect the line anew.
                self.last_written[CTRLPF] = if self.playfield.reflection_follows_ctrlpf() {
                    u16::from(value)
                } else {
                    NOT_WRITTEN
                };
            }
            REFP0 => self.p0.refp(value),
            REFP1 => self.p1.refp(value),
            PF0 => {
                self.playfield.pf0(value);
                self.set_enabled(PF_BIT, self.playfield.on());
            }
            PF1 => {
                self.playfield.pf1(value);
                self.set_enabled(PF_BIT, self.playfield.on());
            }
            PF2 => {
                self.playfield.pf2(value);
                self.set_enabled(PF_BIT, self.playfield.on());
            }
            RESP0 => self.resp0(hpos(), clock, tv),
            RESP1 => self.resp1(hpos(), clock, tv),
            RESM0 => self.resm0(hpos(), clock),
            RESM1 => self.resm1(hpos(), clock),
            RESBL => self.resbl(hpos(), clock),
            AUDC0..=AUDV1 => {} // audio: accepted, not emulated
            GRP0 => {
                self.p0.grp(value);
                self.p1.latch_delayed();
                self.refresh_players();
                self.note_repeatable_graphics();
            }
            GRP1 => {
                self.p1.grp(value);
                self.p0.latch_delayed();
                self.ball.latch_delayed();
                self.refresh_players();
                self.refresh_ball();
                self.note_repeatable_graphics();
            }
            ENAM0 => {
                self.m0.enam(value);
                self.set_enabled(M0_BIT, self.m0.on());
            }
            ENAM1 => {
                self.m1.enam(value);
                self.set_enabled(M1_BIT, self.m1.on());
            }
            ENABL => {
                self.ball.enabl(value);
                self.refresh_ball();
                self.note_repeatable_graphics();
            }
            HMP0 => self.p0.hmp(value),
            HMP1 => self.p1.hmp(value),
            HMM0 => self.hmm0(value, clock),
            HMM1 => self.m1.hmm(value),
            HMBL => self.ball.hmbl(value),
            VDELP0 => {
                self.p0.vdelp(value);
                self.set_enabled(P0_BIT, self.p0.on());
            }
            VDELP1 => {
                self.p1.vdelp(value);
                self.set_enabled(P1_BIT, self.p1.on());
            }
            VDELBL => {
                self.ball.vdelbl(value);
                self.refresh_ball();
            }
            RESMP0 => {
                self.m0.resmp(value, &self.p0);
                self.set_enabled(M0_BIT, self.m0.on());
            }
            RESMP1 => {
                self.m1.resmp(value, &self.p1);
                self.set_enabled(M1_BIT, self.m1.on());
            }
            HMOVE => self.hmove(clock),
            HMCLR => {
                self.last_written[HMP0..=HMBL].fill(NOT_WRITTEN);
                self.p0.hmclr();
                self.p1.hmclr();
                self.m0.hmclr();
                self.m1.hmclr();
                self.ball.hmclr();
            }
            CXCLR => self.collision.cxclr(),
            _ => {}
        }
        effect
    }

    fn hmove(&mut self, clock: i32) {
        let cycle = (((clock - self.clock_when_frame_started) % H_CLOCKS) / 3) as usize;
        if self.display.hmove_blanks && hmove_blanks_at(cycle) {
            self.hmove_blank_enabled = true;
        }
        let motion = &MOTION[cycle];
        self.p0.hmove(motion);
        self.p1.hmove(motion);
        self.m0.hmove(motion);
        self.m1.hmove(motion);
        self.ball.hmove(motion);
        self.last_hmove_clock = clock;
    }

    /// Marks GRP0 and GRP1 in `last_written` for the writes that would change nothing:
    /// GRP0's value when GRP1's delayed copy holds GRP1 (the write latches it again), and
    /// GRP1's when the delayed copies of GRP0 and ENABL hold theirs.
    #[inline]
    fn note_repeatable_graphics(&mut self) {
        let ((grp0, p0_latched), (grp1, p1_latched)) = (self.p0.graphics(), self.p1.graphics());
        let repeatable = |value: u8, latched: bool| {
            if latched {
                u16::from(value)
            } else {
                NOT_WRITTEN
            }
        };
        self.last_written[GRP0] = repeatable(grp0, p1_latched);
        self.last_written[GRP1] = repeatable(grp1, p0_latched && self.ball.delayed_is_current());
    }

    #[inline]
    fn set_enabled(&mut self, bit: u8, on: bool) {
        if on {
            self.enabled |= bit;
        } else {
            self.enabled &= !bit;
        }
    }

    fn refresh_players(&mut self) {
        self.set_enabled(P0_BIT, self.p0.on());
        self.set_enabled(P1_BIT, self.p1.on());
    }

    fn resp0(&mut self, hpos: i32, clock: i32, tv: &mut FrameBuffers) {
        let reset = self.p0.reset_at(hpos);
        if reset.in_copy() {
            self.update_frame(clock + 11, tv);
        }
        self.p0.resp(reset);
    }

    fn resp1(&mut self, hpos: i32, clock: i32, tv: &mut FrameBuffers) {
        let reset = self.p1.reset_at(hpos);
        if reset.in_copy() {
            self.update_frame(clock + 11, tv);
        }
        self.p1.resp(reset);
    }

    fn refresh_ball(&mut self) {
        self.set_enabled(BL_BIT, self.ball.on());
    }

    fn resm0(&mut self, hpos: i32, clock: i32) {
        // ALE's special case for a RESM0 20 cycles after HMOVE (Dolphin).
        if clock - self.last_hmove_clock == 20 * 3 && hpos == 69 {
            self.m0.move_to(8);
        } else {
            self.m0.resm(hpos);
        }
    }

    fn resm1(&mut self, hpos: i32, clock: i32) {
        // ALE's special case for a RESM1 3 cycles after HMOVE (Pitfall II).
        if clock - self.last_hmove_clock == 3 * 3 && hpos == 18 {
            self.m1.move_to(3);
        } else {
            self.m1.resm(hpos);
        }
    }

    fn hmm0(&mut self, value: u8, clock: i32) {
        // ALE starts its Cosmic Ark motion on this exact HMM0 sequence.
        if clock == self.last_hmove_clock + 21 * 3 && self.m0.motion() == 7 && value >> 4 == 6 {
            self.m0.start_cosmic_ark();
        }
        self.m0.hmm(value);
    }

    fn resbl(&mut self, hpos: i32, clock: i32) {
        // ALE's special cases for RESBL shortly after HMOVE (Escape from the Mindmaster,
        // Decathlon, Robot Tank, Hole Hunter), by CPU cycles since HMOVE and colour clock.
        let since = clock - self.last_hmove_clock;
        if since == 18 * 3 && (hpos == 60 || hpos == 69) {
            self.ball.move_to(10);
        } else if since == 3 * 3 && hpos == 18 {
            self.ball.move_to(3);
        } else if since == 7 * 3 && hpos == 30 {
            self.ball.move_to(6);
        } else if since == 6 * 3 && hpos == 27 {
            self.ball.move_to(5);
        } else {
            self.ball.resbl(hpos);
        }
    }

    /// What a colour register holds after `value` is written to it.
    fn color_value(&self, value: u8) -> u8 {
        let odd_pal_frame = self.display.pal && self.lines_last_frame & 1 != 0;
        value & 0xfe | u8::from(odd_pal_frame)
    }

    /// Whether writing `value` to register `addr` changes anything the drawing reads
    /// (the colours, playfield, shown graphics, enabled objects, masks and positions,
    /// VBLANK's blanking bit) or ends the frame. Most of the writes of a typical kernel
    /// store what the register already holds.
    fn changes_picture(&self, addr: usize, value: u8) -> bool {
        match addr {
            // WSYNC, RSYNC, audio, HMxx, HMCLR.
            WSYNC | RSYNC | AUDC0..=AUDV1 | HMP0..=HMBL | HMCLR => false,
            VBLANK => (value ^ self.vblank) & 0x02 != 0,
            // Colours are only seen, and a frame not drawn shows nothing.
            COLUP0..=COLUBK => {
                self.drawing && self.color[COLOR_SLOT[addr - COLUP0]] != self.color_value(value)
            }
            PF0 => self.playfield.pf0_changes(value),
            PF1 => self.playfield.pf1_changes(value),
            PF2 => self.playfield.pf2_changes(value),
            // GRP0 sets the shown GRP0 unless delayed, and the delayed GRP1 to GRP1.
            GRP0 => self.p0.grp_changes(value) || self.p1.latch_changes(),
            // GRP1 sets the shown GRP1 unless delayed, and the delayed GRP0 and ENABL.
            GRP1 => {
                self.p0.latch_changes() || self.p1.grp_changes(value) || self.ball.latch_changes()
            }
            ENAM0 => self.m0.enam_changes(value),
            ENAM1 => self.m1.enam_changes(value),
            ENABL => self.ball.enabl_changes(value),
            _ => true,
        }
    }
}

/// What the drawing of a span reads to tell which objects show at a column: the
/// playfield's picture and mask, the players' graphics, every mover's mask, and which of
/// the missiles and ball are enabled.
struct ShownObjects {
    pf: [u8; 3],
    pf_mask: &'static PlayfieldMask,
    grp0: u8,
    grp1: u8,
    p0: Mask,
    p1: Mask,
    m0: Mask,
    m1: Mask,
    bl: Mask,
    /// `M0_BIT`, `M1_BIT`, `BL_BIT` if that object is enabled, else 0.
    m0_bit: u8,
    m1_bit: u8,
    bl_bit: u8,
}

impl ShownObjects {
    #[inline(always)]
    fn of(tia: &Tia) -> Self {
        ShownObjects {
            pf: tia.playfield.picture_bytes(),
            pf_mask: tia.playfield.mask,
            grp0: tia.p0.shown,
            grp1: tia.p1.shown,
            p0: tia.p0.mask,
            p1: tia.p1.mask,
            m0: tia.m0.mask,
            m1: tia.m1.mask,
            bl: tia.ball.mask,
            m0_bit: tia.enabled & M0_BIT,
            m1_bit: tia.enabled & M1_BIT,
            bl_bit: tia.enabled & BL_BIT,
        }
    }

    /// The objects ([`PF_BIT`], ...) showing at each of the visible columns
    /// `x..x + GROUP` (`x` < 160; the masks are padded for a group past the line's end).
    #[inline(always)]
    fn at(&self, x: usize) -> [u8; GROUP] {
        let pf =
            |byte: usize| -> &[u8; GROUP] { self.pf_mask[byte][x..x + GROUP].try_into().unwrap() };
        let (s0, s1, s2) = (pf(0), pf(1), pf(2));
        let (p0, p1) = (self.p0.group(x), self.p1.group(x));
        let (m0, m1, bl) = (self.m0.group(x), self.m1.group(x), self.bl.group(x));
        let bit = |on: bool, bit: u8| if on { bit } else { 0 };
        let mut on = [0u8; GROUP];
        for (j, o) in on.iter_mut().enumerate() {
            *o = bit(playfield::shows(self.pf, [s0[j], s1[j], s2[j]]), PF_BIT)
                | bit(bl[j] != 0, self.bl_bit)
                | bit(self.grp1 & p1[j] != 0, P1_BIT)
                | bit(m1[j] != 0, self.m1_bit)
                | bit(self.grp0 & p0[j] != 0, P0_BIT)
                | bit(m0[j] != 0, self.m0_bit);
        }
        on
    }
}

/// Of the latches `clear`, those set where the bitmaps of a pair's two objects meet
/// (`shows`: by the number of the object's bit, P0, M0, P1, M1, BL, PF, and two empty).
#[inline(always)]
fn collisions(shows: &[[u64; 3]; 8], clear: u16) -> u16 {
    let mut collision = 0u16;
    for_each_bit(u64::from(clear), |bit| {
        let [a, b] = PAIR_OF_LATCH[bit & 15];
        let (a, b) = (&shows[a & 7], &shows[b & 7]);
        if (a[0] & b[0]) | (a[1] & b[1]) | (a[2] & b[2]) != 0 {
            collision |= 1 << bit;
        }
    });
    collision
}

/// Calls `f(j)` for each set bit `j` of `bits`, lowest first.
#[inline(always)]
fn for_each_bit(mut bits: u64, mut f: impl FnMut(usize)) {
    while bits != 0 {
        f(bits.trailing_zeros() as usize);
        bits &= bits - 1;
    }
}

/// The column an object reset (RESPx, RESMx, RESBL) at colour clock `hpos` of the line
/// starts at: `delay` pixels past the beam, or `delay - 2` during horizontal blank.
#[inline]
fn reset_column(hpos: i32, delay: i32) -> i16 {
    (if hpos < HBLANK {
        delay - 2
    } else {
        (hpos - HBLANK + delay) % 160
    }) as i16
}

/// Column `pos` moved `by` pixels right (left if negative), wrapping at the line's ends.
#[inline]
fn moved(pos: i16, by: i16) -> i16 {
    let p = pos + by;
    if p >= 160 {
        p - 160
    } else if p < 0 {
        p + 160
    } else {
        p
    }
}

/// Registers whose state is set by their own writes alone, from the value alone:
/// COLUxx, REFPx, PF0-2, ENAM0/1, ENABL, HMxx (HMCLR forgets those) and VDELxx. Writing
/// one the value it last got changes nothing.
const REPEATABLE: [bool; 64] = {
    let mut t = [false; 64];
    let mut a = 0;
    while a < 64 {
        t[a] = matches!(
            a,
            COLUP0..=COLUBK
                | REFP0
                | REFP1
                | PF0..=PF2
                | ENAM0..=ENABL
                | HMP0..=HMBL
                | VDELP0..=VDELBL
        );
        a += 1;
    }
    t
};

/// `Tia::last_written` for a register with no repeatable value.
const NOT_WRITTEN: u16 = 0x100;

/// The slot in `Tia::color` of COLUP0, COLUP1, COLUPF, COLUBK.
const COLOR_SLOT: [usize; 4] = [2, 3, 1, 0];

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::{RngCore, SeedableRng};
    use rand_xorshift::XorShiftRng;

    /// The objects showing at column `x`, each object tested on its own.
    fn column(tia: &Tia, x: usize) -> u8 {
        let enabled = |bit: u8| tia.enabled & bit != 0;
        let mut on = 0;
        if tia.playfield.covers(x) {
            on |= PF_BIT;
        }
        if enabled(BL_BIT) && tia.ball.mask.at(x) != 0 {
            on |= BL_BIT;
        }
        if tia.p0.shown & tia.p0.mask.at(x) != 0 {
            on |= P0_BIT;
        }
        if tia.p1.shown & tia.p1.mask.at(x) != 0 {
            on |= P1_BIT;
        }
        if enabled(M0_BIT) && tia.m0.mask.at(x) != 0 {
            on |= M0_BIT;
        }
        if enabled(M1_BIT) && tia.m1.mask.at(x) != 0 {
            on |= M1_BIT;
        }
        on
    }

    /// Whether an enabled mover's mask covers column `x`.
    fn covered(tia: &Tia, x: usize) -> bool {
        let movers = [
            (P0_BIT, tia.p0.mask),
            (P1_BIT, tia.p1.mask),
            (M0_BIT, tia.m0.mask),
            (M1_BIT, tia.m1.mask),
            (BL_BIT, tia.ball.mask),
        ];
        movers
            .iter()
            .any(|(bit, mask)| tia.enabled & bit != 0 && mask.at(x) != 0)
    }

    /// Random playfield (and its priority and score mode), positions, sizes, graphics
    /// and enables for every object.
    fn scramble_objects(tia: &mut Tia, mut byte: impl FnMut() -> u8) {
        tia.playfield.pf0(byte());
        tia.playfield.pf1(byte());
        tia.playfield.pf2(byte());
        let ctrlpf = byte();
        tia.playfield.ctrlpf(ctrlpf, 0);
        tia.ball.ctrlpf(ctrlpf);
        tia.ball.move_to(i16::from(byte()) % 160);
        tia.ball.enabl(byte());
        for p in [&mut tia.p0, &mut tia.p1] {
            p.nusiz(byte());
            let reset = p.reset_at(i32::from(byte()) % H_CLOCKS);
            p.resp(reset);
            p.grp(byte());
        }
        for m in [&mut tia.m0, &mut tia.m1] {
            m.nusiz(byte());
            m.move_to(i16::from(byte()) % 160);
            m.enam(byte());
        }
        tia.enabled = 0;
        let on = [
            (PF_BIT, tia.playfield.on()),
            (P0_BIT, tia.p0.on()),
            (P1_BIT, tia.p1.on()),
            (M0_BIT, tia.m0.on()),
            (M1_BIT, tia.m1.on()),
            (BL_BIT, tia.ball.on()),
        ];
        for (bit, on) in on {
            tia.set_enabled(bit, on);
        }
    }

    #[test]
    fn groups_of_columns_and_bitmaps_show_what_each_column_shows() {
        let mut rng = XorShiftRng::seed_from_u64(15);
        let mut byte = || rng.next_u32() as u8;
        let mut tia = Tia::new(Display::default());
        for _ in 0..3000 {
            scramble_objects(&mut tia, &mut byte);
            let hpos = usize::from(byte()) % WIDTH;
            let len = 1 + usize::from(byte()) % (WIDTH - hpos);
            let middle = usize::from(byte()) % (WIDTH + 1);
            let mut seen = [None; WIDTH];
            let latches = tia.covered_pixels(hpos, len, middle, |i, on, right| {
                seen[i] = Some((on, right))
            });
            let mut expected_latches = 0;
            for (i, seen) in seen.iter().enumerate() {
                let x = hpos + i;
                let expected =
                    (i < len && covered(&tia, x)).then(|| (column(&tia, x), i >= middle));
                assert_eq!(
                    *seen, expected,
                    "column {x} of a span from {hpos}, {len} long"
                );
                expected_latches |= expected.map_or(0, |(on, _)| LATCHES[usize::from(on)]);
            }
            assert_eq!(latches, expected_latches);
            // An undrawn span's bitmaps find the same latches, from any latches set before.
            let before = u16::from(byte()) << 8 | u16::from(byte());
            tia.collision = Collision::new();
            tia.collision.latch(before);
            tia.latch_collisions(hpos, len);
            let mut want = Collision::new();
            want.latch(before | expected_latches);
            assert_eq!(tia.collision, want, "a span from {hpos}, {len} long");
        }
    }

    /// On a CPU with AVX-512 VBMI, the wide painting gives every pixel and latch the
    /// narrow one gives, and the bitmaps of frames not drawn, over spans of random
    /// objects, colours and priorities, from any latches set before. (Elsewhere only the narrow one exists, and this test says so.)
    #[test]
    fn painting_64_columns_at_a_time_gives_what_the_narrow_painting_gives() {
        if !simd::available() {
            eprintln!("no AVX-512 VBMI here: only the narrow painting runs on this CPU");
            return;
        }
        let mut rng = XorShiftRng::seed_from_u64(17);
        let mut byte = || rng.next_u32() as u8;
        let mut tia = Tia::new(Display::default());
        let mut wide_spans = 0;
        for _ in 0..20_000 {
            scramble_objects(&mut tia, &mut byte);
            tia.color = [byte() & 0xfe, byte() & 0xfe, byte() & 0xfe, byte() & 0xfe];
            tia.collision = Collision::new();
            tia.collision
                .latch(u16::from(byte()) << 8 | u16::from(byte()));
            let objects = tia.enabled;
            if objects & !PF_BIT == 0 {
                continue;
            }
            let hpos = usize::from(byte()) % WIDTH;
            let len = 1 + usize::from(byte()) % (WIDTH - hpos);
            let middle = 80usize.saturating_sub(hpos);
            let (mut narrow, mut wide) = (tia.clone(), tia.clone());
            let (mut want, mut got) = ([0xffu8; WIDTH], [0xffu8; WIDTH]);
            narrow.paint_narrow(&mut want[..len], hpos, objects, middle);
            let Some(shows) = wide.paint_wide_showing(&mut got[..len], hpos, objects, middle)
            else {
                assert_eq!(tia.mover_cover(hpos, len), [0; 3]);
                continue;
            };
            wide_spans += 1;
            let bitmaps = tia.clone().shows(objects, hpos, len);
            assert_eq!(
                shows, bitmaps,
                "the objects of a span from {hpos}, {len} long"
            );
            assert_eq!(
                got, want,
                "a span from {hpos}, {len} long, objects {objects:#x}"
            );
            assert_eq!(
                wide.collision, narrow.collision,
                "a span from {hpos}, {len} long"
            );
        }
        assert!(wide_spans > 5000, "{wide_spans} spans painted wide");
    }

    #[test]
    fn skipping_a_span_moves_the_beam_as_drawing_it_does() {
        let mut rng = XorShiftRng::seed_from_u64(16);
        let mut tv = FrameBuffers::new();
        let mut tia = Tia::new(Display::default());
        tia.set_drawing(false);
        let mut skips = 0;
        while skips < 20_000 {
            tia.start_frame(rng.next_u32() % H_CLOCKS as u32);
            let mut clock = tia.clock_at_last_update;
            while clock < tia.clock_stop_display {
                // Mostly a few clocks, sometimes lines: a pending HMOVE blank, a RESP0 that
                // hides the first copy until the line ends.
                let r = rng.next_u32();
                clock += 1 + (r % if r & 0x300 == 0 { 700 } else { 40 }) as i32;
                tia.hmove_blank_enabled |= r & 0x3000 == 0;
                if r & 0xc000 == 0 {
                    let reset = tia.p0.reset_at((r >> 16) as i32 % H_CLOCKS);
                    tia.p0.resp(reset);
                }
                let mut drawn = tia.clone();
                drawn.draw_until(clock, &mut tv);
                tia.skip_until(clock);
                skips += 1;
                let beam = |t: &Tia| {
                    (
                        t.frame_ptr,
                        t.frame_extent,
                        t.clock_at_last_update,
                        t.clocks_to_end_of_line,
                        t.hmove_blank_enabled,
                    )
                };
                assert_eq!(beam(&tia), beam(&drawn), "skip {skips} to clock {clock}");
                for x in 0..WIDTH {
                    assert_eq!(tia.p0.mask.at(x), drawn.p0.mask.at(x), "skip {skips}");
                }
            }
        }
    }

    #[test]
    fn a_write_found_to_change_nothing_changes_nothing() {
        let mut rng = XorShiftRng::seed_from_u64(18);
        let mut tv = FrameBuffers::new();
        let mut tia = Tia::new(Display::default());
        // What the drawing reads, and what the next writes are compared with.
        let state = |t: &Tia| {
            let columns: [u8; WIDTH] = core::array::from_fn(|x| column(t, x));
            let latched = (
                t.p0.graphics(),
                t.p1.graphics(),
                t.ball.delayed_is_current(),
            );
            let shown = (t.p0.shown, t.p1.shown, t.playfield.priority, t.vblank);
            (columns, t.enabled, t.color, shown, latched, t.last_written)
        };
        const REGISTERS: [usize; 17] = [
            GRP0, GRP1, ENABL, ENAM0, VDELP0, VDELP1, VDELBL, REFP0, REFP1, CTRLPF, PF0, PF1, PF2,
            COLUP0, COLUBK, HMP0, NUSIZ0,
        ];
        let mut repeats = 0;
        for cycles in 0..19_000u32 {
            let r = rng.next_u32();
            let addr = REGISTERS[r as usize % REGISTERS.len()];
            // Few values, so that writes often repeat one.
            let value = [0x00, 0x0a, 0x30, 0xff][(r >> 8) as usize % 4];
            // The picture as the write finds it (past any write's delay): a write that is
            // skipped leaves the drawing to the next access.
            let clock = cycles as i32 * 3;
            tia.update_frame(clock + 8, &mut tv);
            let before = state(&tia);
            let nothing = tia.write_changes_nothing(addr as u16, value, cycles);
            tia.write_register(addr, value, clock, cycles, true, &mut tv);
            if nothing {
                repeats += 1;
                assert!(
                    before == state(&tia),
                    "writing {value:#x} to {addr:#x} changed something"
                );
            }
        }
        assert!(repeats > 1000, "{repeats} repeats");
    }

    #[test]
    fn drawing_left_to_the_next_access_draws_what_drawing_first_draws() {
        leave_updates_to_the_writes(true, 19);
    }

    #[test]
    fn a_frame_not_drawn_left_to_the_next_access_latches_what_updating_first_latches() {
        // Undrawn, colour writes change nothing either; CXCLR keeps unlatching collisions.
        leave_updates_to_the_writes(false, 23);
    }

    /// The beam, the collision latches and every object, as text.
    fn state(t: &Tia) -> alloc::string::String {
        alloc::format!(
            "{:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?}",
            (
                t.frame_ptr,
                t.frame_extent,
                t.hmove_blank_enabled,
                t.clock_at_last_update,
                t.clocks_to_end_of_line,
            ),
            t.collision,
            t.playfield,
            t.p0,
            t.p1,
            t.m0,
            t.m1,
            t.ball
        )
    }

    /// Two TIAs get the same random writes. One draws and brings the picture up to each
    /// write's clock before it; the other, drawing if `drawing`, leaves that to the
    /// write, which may defer it. Their frames (when both draw), collisions, beams and
    /// objects must come out the same, and so must they when brought up to date after
    /// any write.
    fn leave_updates_to_the_writes(drawing: bool, seed: u64) {
        let mut rng = XorShiftRng::seed_from_u64(seed);
        let (mut tv_first, mut tv_left) = (FrameBuffers::new(), FrameBuffers::new());
        let mut tv_scratch = FrameBuffers::new();
        let mut first = Tia::new(Display::default());
        // Colours unlike the blank's black.
        first.color = [0x12, 0x34, 0x56, 0x78];
        const REGISTERS: [usize; 26] = [
            HMOVE, HMOVE, HMP0, HMP1, HMM0, HMM1, HMBL, HMCLR, RESP0, NUSIZ0, RESM1, GRP0, GRP1,
            ENABL, ENAM0, ENAM1, PF0, PF1, COLUP0, COLUBK, CTRLPF, REFP1, VDELP1, VBLANK, CXCLR,
            CXCLR,
        ];
        let mut deferred = 0;
        for frame in 0..60 {
            first.start_frame(0);
            let mut left = first.clone();
            left.set_drawing(drawing);
            let mut clock = first.clock_start_display - 3 * H_CLOCKS;
            while clock < first.clock_stop_display + H_CLOCKS {
                let r = rng.next_u32();
                // A few cycles on, or to a cycle where HMOVE blanks (or just does not) of
                // this line or the next.
                let line_start = clock - (clock - first.clock_when_frame_started) % H_CLOCKS;
                clock = if r & 3 == 0 {
                    let cycle = [0, 3, 9, 20, 21, 60, 75][(r >> 2) as usize % 7];
                    let line = if r & 0x20 == 0 {
                        line_start
                    } else {
                        line_start + H_CLOCKS
                    };
                    (line + cycle * 3).max(clock + 3)
                } else {
                    clock + 3 * (1 + (r >> 2) as i32 % 8)
                };
                let addr = REGISTERS[(r >> 8) as usize % REGISTERS.len()];
                // Motion mostly none, objects mostly on.
                let value =
                    [0x00, 0x00, 0x00, 0xf0, 0x10, 0x82, 0xff, 0x02][(r >> 16) as usize % 8];
                let cycles = (clock / 3) as u32;
                first.update_frame(clock, &mut tv_first);
                first.write_register(addr, value, clock, cycles, true, &mut tv_first);
                let before = left.clock_at_last_update;
                left.write_register(addr, value, clock, cycles, true, &mut tv_left);
                if left.clock_at_last_update == before && first.clock_at_last_update > before {
                    deferred += 1;
                }
                if (r >> 24) & 3 == 0 {
                    // Brought up past any write's delay, the two are the same.
                    let later = clock + 3 * H_CLOCKS / 2;
                    let (mut f, mut l) = (first.clone(), left.clone());
                    f.update_frame(later, &mut tv_scratch);
                    l.update_frame(later, &mut tv_scratch);
                    assert_eq!(state(&l), state(&f), "frame {frame}, clock {clock}");
                }
            }
            first.update_frame(first.clock_stop_display, &mut tv_first);
            left.update_frame(left.clock_stop_display, &mut tv_left);
            assert_eq!(state(&left), state(&first), "frame {frame}");
            let (a, b) = (
                &tv_left.buffers[left.current],
                &tv_first.buffers[first.current],
            );
            if drawing && let Some(x) = (0..BUFFER_SIZE).find(|&x| a[x] != b[x]) {
                panic!("frame {frame}: pixel {x} (line {}) differs", x / WIDTH);
            }
        }
        assert!(deferred > 1000, "{deferred} deferred");
    }
}
