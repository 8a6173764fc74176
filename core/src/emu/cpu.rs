//! The 6507: an NMOS 6502 with 13 address lines, as the Arcade Learning Environment
//! 0.12.1 emulates it (Stella 2.4.2's default `M6502Low` core).
//!
//! That core is instruction-granular, and its quirks are part of what ALE's games see:
//!
//! - **Cycle accounting.** The whole base cost of an instruction (from [`CYCLES`]) is
//!   charged right after the opcode fetch, before any operand access. A page-crossing
//!   read (abs,X / abs,Y / (zp),Y) charges its extra cycle just before the operand read,
//!   a taken branch charges one cycle (two across a page) after the offset fetch. So a
//!   TIA or RIOT access inside an instruction sees the clock as it is at the end of the
//!   instruction; the bus reads it through [`Bus::tick`].
//! - **Bus traffic.** Only the accesses the core makes are performed: no dummy reads of
//!   implied or indexed modes and a single write in read-modify-write instructions, but
//!   the stack dummy reads of JSR, RTS, RTI, PLA and PLP, the padding-byte read of BRK and
//!   the read of the byte after RTS's return address. Every access moves the data bus,
//!   which the TIA's undriven bits expose, so the order is kept exactly.
//! - **Pointers.** `(zp,X)` and `(zp),Y` fetch the pointer's high byte from `pointer + 1`
//!   without wrapping in page zero ($FF reads $0100). `JMP ($xxFF)` wraps within its page.
//! - **Decimal mode** works from BCD tables: for valid BCD, A and C are those of the real
//!   chip; N and Z follow the BCD result and V its own rule. Invalid BCD gives what the
//!   tables give, including the one out-of-table read of a large SBC borrow.
//! - **Status.** B is not a latch: the status always reads with bits 4 and 5 set, BRK and
//!   PHP push it that way and interrupts push it with bit 4 clear. Interrupts also clear
//!   D, and push the return address minus one.
//! - **JAM.** The twelve halting opcodes leave the CPU jammed (see [`Cpu::jammed`]) with
//!   PC past the opcode; it executes nothing more until [`Cpu::reset`].
//! - **Unstable opcodes** (ANE, LXA, SHA, SHS, SHX, SHY) use magic constant $EE and the
//!   unmodified address high byte plus one.

/// What the CPU is connected to: memory-mapped devices and the system clock.
///
/// The CPU passes the full 16-bit address; folding it onto the 6507's 13 lines is the
/// console's business (the FE bankswitching scheme watches the upper bits).
pub trait Bus {
    /// Reads a byte; devices may react (strobes, bank switches).
    fn read(&mut self, addr: u16) -> u8;
    /// Reads a byte below $0200 (page zero or the stack page), as [`Bus::read`] does;
    /// a bus may answer sooner for knowing that.
    fn read_low(&mut self, addr: u16) -> u8 {
        self.read(addr)
    }
    /// Writes a byte; the CPU's previous bus access was a read. Returns
    /// [`Bus::stop_requested`] as the write leaves it, or false where the write cannot
    /// have raised it (a bus may answer so from knowing where a request comes from).
    fn write(&mut self, addr: u16, value: u8) -> bool;
    /// Writes a byte right after another write: the second and third pushes of JSR, BRK
    /// and an interrupt, the only back-to-back writes (the TIA's WSYNC tells them apart).
    fn write_after_write(&mut self, addr: u16, value: u8) -> bool {
        self.write(addr, value)
    }
    /// Where the plain ROM around `pc` ends for instructions: every instruction that
    /// starts in `pc..end` has its three bytes in plain ROM, whose reads have no effect but
    /// to return them and leave them on the data bus; `pc` itself when the instruction at
    /// `pc` has not. The CPU fetches such instructions with [`Bus::fetch_code`], and asks
    /// again only when it jumps or runs past `end`, so the answer for an address must not
    /// change while the CPU runs, and `end` is at most $FFFD (the PC of an instruction
    /// past it may wrap to $0000). The default says none: every byte through [`Bus::read`].
    fn plain_code_end(&self, pc: u16) -> u16 {
        pc
    }
    /// A byte of an instruction that [`Bus::plain_code_end`] found plain, as
    /// [`Bus::read`] would return it.
    fn fetch_code(&mut self, addr: u16) -> u8 {
        self.read(addr)
    }
    /// A byte of an instruction that [`Bus::plain_code_end`] found plain, without reading
    /// it: the data bus stays as it is. The CPU looks ahead with it for delay loops (a
    /// `DEX` or `DEY` and a branch back to it). The default answers 0, which ends every
    /// look ahead.
    fn peek_code(&self, addr: u16) -> u8 {
        let _ = addr;
        0
    }
    /// Advances the system clock by `cycles` CPU cycles.
    fn tick(&mut self, cycles: u32);
    /// True when a device has asked the CPU to stop after the current instruction
    /// (the TIA at the end of a frame). Only a write may raise it: [`Cpu::run`] looks at
    /// what every write returns (and at this once when it starts), not at this after
    /// every instruction.
    fn stop_requested(&self) -> bool {
        false
    }
    /// Called by [`Cpu::run`] when a taken branch (`branch_opcode`, one of BPL BMI BNE
    /// BEQ) has jumped 5 bytes back to `loop_pc`: the shape of a polling loop, a 3-byte
    /// load (`LDA`, `LDX` or `LDY abs`) and the branch. A bus that can prove what the next
    /// iterations would do may skip up to `max_iterations` of them (each the load and the
    /// taken branch), advancing its clock as they would, and says how many it skipped,
    /// which load and the last byte loaded. The CPU sets A (and N and Z) from that byte
    /// after an `LDA`; after an `LDX` or `LDY` it sets nothing, so the bus must leave at
    /// least one iteration to run for real (skip at most `max_iterations - 1`), whose load
    /// sets the register. The default skips none.
    fn skip_polling(&mut self, loop_pc: u16, branch_opcode: u8, max_iterations: u32) -> Polled {
        let _ = (loop_pc, branch_opcode, max_iterations);
        Polled::default()
    }
}

/// Iterations of a polling loop a bus skipped (see [`Bus::skip_polling`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Polled {
    /// Iterations skipped, each the load and the taken branch.
    pub iterations: u32,
    /// The load's opcode: `LDA abs` ($AD), `LDX abs` ($AE) or `LDY abs` ($AC).
    pub load: u8,
    /// The byte the last of them loaded.
    pub value: u8,
}

/// Base cycles of each opcode, before page-crossing and branch penalties.
/// The JAM opcodes are charged two cycles before the CPU halts.
pub const CYCLES: [u8; 256] = [
    7, 6, 2, 8, 3, 3, 5, 5, 3, 2, 2, 2, 4, 4, 6, 6, // 0x
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7, // 1x
    6, 6, 2, 8, 3, 3, 5, 5, 4, 2, 2, 2, 4, 4, 6, 6, // 2x
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7, // 3x
    6, 6, 2, 8, 3, 3, 5, 5, 3, 2, 2, 2, 3, 4, 6, 6, // 4x
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7, // 5x
    6, 6, 2, 8, 3, 3, 5, 5, 4, 2, 2, 2, 5, 4, 6, 6, // 6x
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7, // 7x
    2, 6, 2, 6, 3, 3, 3, 3, 2, 2, 2, 2, 4, 4, 4, 4, // 8x
    2, 6, 2, 6, 4, 4, 4, 4, 2, 5, 2, 5, 5, 5, 5, 5, // 9x
    2, 6, 2, 6, 3, 3, 3, 4, 2, 2, 2, 2, 4, 4, 4, 4, // Ax
    2, 5, 2, 5, 4, 4, 4, 4, 2, 4, 2, 4, 4, 4, 4, 4, // Bx
    2, 6, 2, 8, 3, 3, 5, 5, 2, 2, 2, 2, 4, 4, 6, 6, // Cx
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7, // Dx
    2, 6, 2, 8, 3, 3, 5, 5, 2, 2, 2, 2, 4, 4, 6, 6, // Ex
    2, 5, 2, 8, 4, 4, 6, 6, 2, 4, 2, 7, 4, 4, 7, 7, // Fx
];

const FLAG_C: u8 = 0x01;
const FLAG_Z: u8 = 0x02;
const FLAG_I: u8 = 0x04;
const FLAG_D: u8 = 0x08;
const FLAG_B: u8 = 0x10;
const FLAG_U: u8 = 0x20;
const FLAG_V: u8 = 0x40;
const FLAG_N: u8 = 0x80;

const IRQ_PENDING: u8 = 0x01;
const NMI_PENDING: u8 = 0x02;

/// A packed BCD byte as a binary number; nibbles above 9 count as their value (0..=165).
#[inline]
fn bcd_value(byte: u8) -> u8 {
    (byte >> 4) * 10 + (byte & 0x0f)
}

/// The BCD encoding of `n mod 100` (tens, ones).
#[inline]
fn bcd_encode(n: u8) -> u8 {
    let n = n % 100;
    ((n / 10) << 4) | (n % 10)
}

/// The BCD encoding that a decimal subtraction's result index selects. The index is
/// negative only for invalid BCD; the table the core uses is then read just before the
/// encoding row, i.e. in the decoding row at `256 + index`.
#[inline]
fn bcd_encode_signed(index: i16) -> u8 {
    if index >= 0 {
        bcd_encode(index as u8)
    } else {
        bcd_value((256 + index) as u8)
    }
}

/// The 6507 register file and execution state.
#[derive(Clone, Copy, Debug)]
pub struct Cpu {
    pub a: u8,
    pub x: u8,
    pub y: u8,
    pub sp: u8,
    pub pc: u16,
    /// N and Z, kept lazily: Z is set when the low byte is 0, N when bit 7 or bit 8 is
    /// set (bit 8 lets N and Z both be set, after PLP or BIT).
    nz: u16,
    /// V, D and I, as their status bits (one register's worth).
    vdi: u8,
    c: bool,
    jammed: bool,
    pending: u8,
    /// Instructions [`Cpu::run`] may still execute, the current one included (counted
    /// down at its end, so that the count and the loop's test are one instruction).
    budget: u32,
    /// Instructions starting below this address are plain code ([`Bus::plain_code_end`]);
    /// 0 (ask the bus again) after a jump, and at the start of [`Cpu::run`] and
    /// [`Cpu::step`], so that a PC set from outside is looked at afresh.
    plain_end: u16,
    /// The instructions left after the current one when a write asked the CPU to stop
    /// (which leaves `budget` at 1, the current one), so that [`Cpu::run`] still reports
    /// the instructions it executed.
    left_at_stop: u32,
}

/// Equal when the registers, the status and the execution state are (whatever the lazy
/// N/Z encoding).
impl PartialEq for Cpu {
    fn eq(&self, other: &Self) -> bool {
        let key = |c: &Cpu| {
            (
                c.a,
                c.x,
                c.y,
                c.sp,
                c.pc,
                c.status(),
                c.jammed,
                c.pending,
                c.budget,
                c.left_at_stop,
            )
        };
        key(self) == key(other)
    }
}

impl Eq for Cpu {}

impl Default for Cpu {
    fn default() -> Self {
        Self::new()
    }
}

impl Cpu {
    /// A CPU in its reset state with PC = 0; call [`Cpu::reset`] to load the vector.
    pub const fn new() -> Self {
        Cpu {
            a: 0,
            x: 0,
            y: 0,
            sp: 0xff,
            pc: 0,
            nz: 1,
            vdi: 0,
            c: false,
            jammed: false,
            pending: 0,
            budget: 0,
            plain_end: 0,
            left_at_stop: 0,
        }
    }

    /// Power-on/reset: A = X = Y = 0, SP = $FF, P = $20 (reads as $30), PC from $FFFC.
    pub fn reset<B: Bus>(&mut self, bus: &mut B) {
        *self = Cpu::new();
        self.set_status(FLAG_U);
        let lo = bus.read(0xfffc);
        let hi = bus.read(0xfffd);
        self.pc = u16::from_le_bytes([lo, hi]);
    }

    /// True once a JAM opcode has halted the CPU.
    pub fn jammed(&self) -> bool {
        self.jammed
    }

    /// The status register as the core reports it (bits 4 and 5 always set).
    pub fn status(&self) -> u8 {
        let mut p = FLAG_U | FLAG_B;
        if self.n() {
            p |= FLAG_N;
        }
        if self.flag(FLAG_V) {
            p |= FLAG_V;
        }
        if self.flag(FLAG_D) {
            p |= FLAG_D;
        }
        if self.flag(FLAG_I) {
            p |= FLAG_I;
        }
        if self.z() {
            p |= FLAG_Z;
        }
        if self.c {
            p |= FLAG_C;
        }
        p
    }

    /// Loads the status register (bit 4 and 5 are not stored).
    pub fn set_status(&mut self, p: u8) {
        self.set_n_z(p & FLAG_N != 0, p & FLAG_Z != 0);
        self.set_flag(FLAG_V, p & FLAG_V != 0);
        self.set_flag(FLAG_D, p & FLAG_D != 0);
        self.set_flag(FLAG_I, p & FLAG_I != 0);
        self.c = p & FLAG_C != 0;
    }

    /// Requests a maskable interrupt, taken before the next instruction if I is clear
    /// and dropped otherwise.
    pub fn irq(&mut self) {
        self.pending |= IRQ_PENDING;
    }

    /// Requests a non-maskable interrupt, taken before the next instruction.
    pub fn nmi(&mut self) {
        self.pending |= NMI_PENDING;
    }

    /// Executes one instruction (and first any pending interrupt). A jammed CPU does
    /// nothing.
    #[inline]
    pub fn step<B: Bus>(&mut self, bus: &mut B) {
        if self.jammed {
            return;
        }
        self.plain_end = 0;
        if self.pending != 0 {
            self.interrupt(bus);
        }
        self.instruction(bus);
        // (A JAM leaves the 1 that `run` counts down.)
        self.budget = 0;
    }

    /// Executes up to `max` instructions, stopping early after an instruction at whose
    /// end [`Bus::stop_requested`] is true, or when the CPU jams. Returns the number of
    /// instructions executed. Same effect as repeated [`Cpu::step`], in one call.
    pub fn run<B: Bus>(&mut self, bus: &mut B, max: u32) -> u32 {
        // Only the caller can raise an interrupt, so it is looked at once per run.
        if self.pending != 0 && !self.jammed {
            self.interrupt(bus);
        }
        // `budget` counts the instructions left, the current one included; a skipped
        // polling or delay loop takes its instructions from it.
        // The loop runs on a local copy, whose address never escapes, so the registers
        // stay in machine registers across the calls into the bus.
        let mut cpu = *self;
        cpu.plain_end = 0;
        cpu.budget = if cpu.jammed { 0 } else { max };
        cpu.left_at_stop = 0;
        if bus.stop_requested() && cpu.budget > 1 {
            // Asked before the run: one instruction, as if the request came from it.
            cpu.left_at_stop = cpu.budget - 1;
            cpu.budget = 1;
        }
        // A write that asks to stop leaves `budget` at 1 (see `Cpu::write`), so the loop
        // looks at the bus's request only after writes, not after every instruction.
        while cpu.budget > 0 {
            cpu.instruction(bus);
            cpu.budget -= 1;
        }
        let done = max - cpu.budget - cpu.left_at_stop;
        cpu.budget = 0;
        cpu.left_at_stop = 0;
        *self = cpu;
        done
    }

    /// Fetches and executes one instruction. The opcode matrix is inlined twice: for
    /// plain code (almost every instruction of a game) each byte is one look-up, for the
    /// rest (next to a hotspot, in RAM, on E0 and FE boards) each goes through the bus.
    /// Which it is, is one comparison with the end of the plain code last found, while
    /// the CPU runs on in it without a jump.
    #[inline(always)]
    fn instruction<B: Bus>(&mut self, bus: &mut B) {
        let plain = self.pc < self.plain_end || {
            self.plain_end = bus.plain_code_end(self.pc);
            self.pc < self.plain_end
        };
        if plain {
            self.fetch_and_execute::<true, B>(bus);
        } else {
            self.fetch_and_execute::<false, B>(bus);
        }
    }

    #[inline(always)]
    fn fetch_and_execute<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B) {
        let opcode = self.fetch::<PLAIN, B>(bus);
        self.execute::<PLAIN, B>(bus, opcode);
    }

    fn interrupt<B: Bus>(&mut self, bus: &mut B) {
        let vector = if self.pending & IRQ_PENDING != 0 && !self.flag(FLAG_I) {
            Some(0xfffe)
        } else if self.pending & NMI_PENDING != 0 {
            Some(0xfffa)
        } else {
            None
        };
        self.pending = 0;
        if let Some(vector) = vector {
            bus.tick(7);
            let ret = self.pc.wrapping_sub(1);
            // (The 6507 has no interrupt lines; the first push is taken to follow a read.)
            self.push(bus, (ret >> 8) as u8);
            self.push_again(bus, ret as u8);
            self.push_again(bus, self.status() & !FLAG_B);
            self.set_flag(FLAG_D, false);
            if vector == 0xfffe {
                self.set_flag(FLAG_I, true);
            }
            let lo = bus.read(vector);
            let hi = bus.read(vector + 1);
            self.jump(u16::from_le_bytes([lo, hi]));
        }
    }

    // ---- bus helpers -------------------------------------------------------------

    /// The next byte of the instruction: through [`Bus::fetch_code`] when the bus said
    /// the instruction is plain ROM (`PLAIN`), else [`Bus::read`].
    #[inline(always)]
    fn fetch<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B) -> u8 {
        let v = if PLAIN {
            bus.fetch_code(self.pc)
        } else {
            bus.read(self.pc)
        };
        self.pc = self.pc.wrapping_add(1);
        if !PLAIN && self.pc == 0 {
            // Past $FFFF, and below the `plain_end` the instruction left.
            self.plain_end = 0;
        }
        v
    }

    #[inline(always)]
    fn fetch_word<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B) -> u16 {
        let lo = self.fetch::<PLAIN, B>(bus);
        let hi = self.fetch::<PLAIN, B>(bus);
        u16::from_le_bytes([lo, hi])
    }

    /// Sets PC other than by fetching: the plain code it was in may end there.
    #[inline(always)]
    fn jump(&mut self, to: u16) {
        self.pc = to;
        self.plain_end = 0;
    }

    /// A write after a read. A device that then asks the CPU to stop ends [`Cpu::run`]
    /// after the current instruction.
    #[inline(always)]
    fn write<B: Bus>(&mut self, bus: &mut B, addr: u16, v: u8) {
        let stop = bus.write(addr, v);
        self.stop_if(stop);
    }

    /// A write right after a write (see [`Bus::write_after_write`]).
    #[inline(always)]
    fn write_again<B: Bus>(&mut self, bus: &mut B, addr: u16, v: u8) {
        let stop = bus.write_after_write(addr, v);
        self.stop_if(stop);
    }

    #[inline(always)]
    fn stop_if(&mut self, requested: bool) {
        // (Once at 1, `budget` stays so for the rest of the instruction.)
        if requested && self.budget > 1 {
            self.left_at_stop = self.budget - 1;
            self.budget = 1;
        }
    }

    #[inline(always)]
    fn push<B: Bus>(&mut self, bus: &mut B, v: u8) {
        self.write(bus, 0x0100 | u16::from(self.sp), v);
        self.sp = self.sp.wrapping_sub(1);
    }

    /// A push right after a push.
    #[inline(always)]
    fn push_again<B: Bus>(&mut self, bus: &mut B, v: u8) {
        self.write_again(bus, 0x0100 | u16::from(self.sp), v);
        self.sp = self.sp.wrapping_sub(1);
    }

    /// The stack read after a dummy read at the current SP: what PLA, PLP, RTS and RTI do.
    #[inline(always)]
    fn stack_dummy_read<B: Bus>(&mut self, bus: &mut B) {
        bus.read_low(0x0100 | u16::from(self.sp));
        self.sp = self.sp.wrapping_add(1);
    }

    // ---- addressing modes (return the effective address) --------------------------

    #[inline(always)]
    fn zp<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B) -> u16 {
        u16::from(self.fetch::<PLAIN, B>(bus))
    }

    #[inline(always)]
    fn zp_indexed<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B, index: u8) -> u16 {
        u16::from(self.fetch::<PLAIN, B>(bus).wrapping_add(index))
    }

    #[inline(always)]
    fn abs_indexed<const PLAIN: bool, B: Bus>(
        &mut self,
        bus: &mut B,
        index: u8,
        read: bool,
    ) -> u16 {
        let base = self.fetch_word::<PLAIN, B>(bus);
        let addr = base.wrapping_add(u16::from(index));
        if read && (base ^ addr) & 0xff00 != 0 {
            bus.tick(1);
        }
        addr
    }

    /// The pointer in page zero; its high byte comes from `pointer + 1`, unwrapped.
    #[inline(always)]
    fn pointer<B: Bus>(bus: &mut B, pointer: u8) -> u16 {
        let lo = bus.read_low(u16::from(pointer));
        let hi = bus.read_low(u16::from(pointer) + 1);
        u16::from_le_bytes([lo, hi])
    }

    #[inline(always)]
    fn ind_x<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B) -> u16 {
        let p = self.fetch::<PLAIN, B>(bus).wrapping_add(self.x);
        Self::pointer(bus, p)
    }

    #[inline(always)]
    fn ind_y<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B, read: bool) -> u16 {
        let p = self.fetch::<PLAIN, B>(bus);
        let base = Self::pointer(bus, p);
        let addr = base.wrapping_add(u16::from(self.y));
        if read && (base ^ addr) & 0xff00 != 0 {
            bus.tick(1);
        }
        addr
    }

    // ---- operations ---------------------------------------------------------------

    #[inline(always)]
    fn flag(&self, bit: u8) -> bool {
        self.vdi & bit != 0
    }

    #[inline(always)]
    fn set_flag(&mut self, bit: u8, on: bool) {
        self.vdi = if on { self.vdi | bit } else { self.vdi & !bit };
    }

    /// N and Z from a result byte.
    #[inline(always)]
    fn set_nz(&mut self, v: u8) {
        self.nz = u16::from(v);
    }

    #[inline(always)]
    fn set_n_z(&mut self, n: bool, z: bool) {
        self.nz = (u16::from(n) << 8) | u16::from(!z);
    }

    #[inline(always)]
    fn n(&self) -> bool {
        self.nz & 0x180 != 0
    }

    #[inline(always)]
    fn z(&self) -> bool {
        self.nz & 0xff == 0
    }

    #[inline(always)]
    fn adc(&mut self, operand: u8) {
        let old_a = self.a;
        let carry = u16::from(self.c);
        if !self.flag(FLAG_D) {
            let signed = i16::from(self.a as i8) + i16::from(operand as i8) + carry as i16;
            self.set_flag(FLAG_V, !(-128..=127).contains(&signed));
            let sum = u16::from(self.a) + u16::from(operand) + carry;
            self.a = sum as u8;
            self.c = sum > 0xff;
            self.set_nz(self.a);
        } else {
            let sum = u16::from(bcd_value(self.a)) + u16::from(bcd_value(operand)) + carry;
            self.c = sum > 99;
            self.a = bcd_encode(sum as u8);
            self.set_nz(self.a);
            self.set_flag(
                FLAG_V,
                (old_a ^ self.a) & 0x80 != 0 && (self.a ^ operand) & 0x80 != 0,
            );
        }
    }

    #[inline(always)]
    fn sbc(&mut self, operand: u8) {
        let old_a = self.a;
        if !self.flag(FLAG_D) {
            self.adc_binary_inverted(operand);
        } else {
            let borrow = i16::from(!self.c);
            let mut diff = i16::from(bcd_value(self.a)) - i16::from(bcd_value(operand)) - borrow;
            if diff < 0 {
                diff += 100;
            }
            self.a = bcd_encode_signed(diff);
            self.set_nz(self.a);
            self.c = i16::from(old_a) >= i16::from(operand) + borrow;
            self.set_flag(
                FLAG_V,
                (old_a ^ self.a) & 0x80 != 0 && (self.a ^ operand) & 0x80 != 0,
            );
        }
    }

    /// Binary SBC: addition of the complement.
    #[inline(always)]
    fn adc_binary_inverted(&mut self, operand: u8) {
        let saved_d = self.flag(FLAG_D);
        self.set_flag(FLAG_D, false);
        self.adc(!operand);
        self.set_flag(FLAG_D, saved_d);
    }

    #[inline(always)]
    fn compare(&mut self, reg: u8, operand: u8) {
        let diff = u16::from(reg).wrapping_sub(u16::from(operand));
        self.set_nz(diff as u8);
        self.c = diff & 0x100 == 0;
    }

    #[inline(always)]
    fn asl(&mut self, v: u8) -> u8 {
        self.c = v & 0x80 != 0;
        let r = v << 1;
        self.set_nz(r);
        r
    }

    #[inline(always)]
    fn lsr(&mut self, v: u8) -> u8 {
        self.c = v & 0x01 != 0;
        let r = v >> 1;
        self.set_nz(r);
        r
    }

    #[inline(always)]
    fn rol(&mut self, v: u8) -> u8 {
        let r = (v << 1) | u8::from(self.c);
        self.c = v & 0x80 != 0;
        self.set_nz(r);
        r
    }

    #[inline(always)]
    fn ror(&mut self, v: u8) -> u8 {
        let r = (v >> 1) | (u8::from(self.c) << 7);
        self.c = v & 0x01 != 0;
        self.set_nz(r);
        r
    }

    #[inline(always)]
    fn arr(&mut self, operand: u8) {
        let value = self.a & operand;
        let rotated = (value >> 1) | (u8::from(self.c) << 7);
        if !self.flag(FLAG_D) {
            self.a = rotated;
            self.c = rotated & 0x40 != 0;
            self.set_flag(FLAG_V, ((rotated >> 6) ^ (rotated >> 5)) & 1 != 0);
            self.set_nz(rotated);
        } else {
            self.a = rotated;
            self.set_n_z(self.c, rotated == 0);
            self.set_flag(FLAG_V, (value ^ rotated) & 0x40 != 0);
            if (value & 0x0f) + (value & 0x01) > 0x05 {
                self.a = (self.a & 0xf0) | (self.a.wrapping_add(0x06) & 0x0f);
            }
            if u16::from(value & 0xf0) + u16::from(value & 0x10) > 0x50 {
                self.a = self.a.wrapping_add(0x60);
                self.c = true;
            } else {
                self.c = false;
            }
        }
    }

    /// The SHA/SHX/SHY/SHS store: `value & (high byte of the address + 1)`.
    #[inline(always)]
    fn store_and_high<B: Bus>(&mut self, bus: &mut B, addr: u16, value: u8) {
        let high = ((addr >> 8) as u8).wrapping_add(1);
        self.write(bus, addr, value & high);
    }

    #[inline(always)]
    fn branch<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B, opcode: u8, taken: bool) {
        let offset = self.fetch::<PLAIN, B>(bus) as i8;
        if taken {
            let target = self.pc.wrapping_add(offset as u16);
            bus.tick(if (self.pc ^ target) & 0xff00 != 0 {
                2
            } else {
                1
            });
            self.jump(target);
            if offset == -5 && self.budget >= 3 {
                let (iterations, last) =
                    Self::skip_polling(bus, self.pc, opcode, self.budget - 1, self.a);
                if iterations > 0 {
                    self.a = last;
                    self.set_nz(last);
                    self.budget -= 2 * iterations;
                }
            }
        }
    }

    /// Lets the bus fast-forward a polling loop (see [`Bus::skip_polling`]) within the
    /// `budget` of instructions after the current one. Returns the iterations skipped and
    /// the value A then holds, from which N and Z are set: the last byte loaded for `LDA`;
    /// A as it was (`a`) for `LDX` and `LDY`, whose next real load then sets X or Y, N
    /// and Z.
    #[cold]
    fn skip_polling<B: Bus>(bus: &mut B, pc: u16, opcode: u8, budget: u32, a: u8) -> (u32, u8) {
        let polled = bus.skip_polling(pc, opcode, budget / 2);
        (
            polled.iterations,
            if polled.load == 0xad { polled.value } else { a },
        )
    }

    /// At a `DEX` or `DEY` of plain code (its opcode fetched, `counter` the register)
    /// followed by `BPL` or `BNE` back to it: the delay loop games time their writes
    /// with. Every iteration but the last, the decrement and the taken branch, touches
    /// nothing but the register and the clock, so they are skipped within the budget:
    /// the clock advances as they would and the register comes back as the last of them
    /// leaves it, for the current decrement to go on from. The data bus is then set by
    /// the current decrement's fetch, as after a real iteration.
    #[inline(always)]
    fn skip_delay_loop<B: Bus>(&mut self, bus: &mut B, counter: u8) -> u8 {
        if bus.peek_code(self.pc.wrapping_add(1)) != 0xfd {
            return counter;
        }
        // Iterations whose branch is taken: down to 0 for BPL (none from a negative
        // count), down to 1 for BNE (from 0, all 255 of them).
        let taken = match bus.peek_code(self.pc) {
            0x10 if counter <= 0x80 => counter,
            0xd0 => counter.wrapping_sub(1),
            _ => 0,
        };
        let skipped = u32::from(taken).min(self.budget.saturating_sub(1) / 2);
        let dex_pc = self.pc.wrapping_sub(1);
        let crosses_page = (dex_pc.wrapping_add(3) ^ dex_pc) & 0xff00 != 0;
        // The decrement (2 cycles) and the taken branch (3, 4 across a page).
        bus.tick(skipped * (5 + u32::from(crosses_page)));
        self.budget -= 2 * skipped;
        counter.wrapping_sub(skipped as u8)
    }

    /// A read-modify-write of `addr` (in page zero if `page_zero`).
    #[inline(always)]
    fn rmw<B: Bus>(
        &mut self,
        bus: &mut B,
        addr: u16,
        page_zero: bool,
        op: impl FnOnce(&mut Self, u8) -> u8,
    ) {
        let v = if page_zero {
            bus.read_low(addr)
        } else {
            bus.read(addr)
        };
        let r = op(self, v);
        self.write(bus, addr, r);
    }

    // ---- the opcode matrix ----------------------------------------------------------

    #[inline(always)]
    fn execute<const PLAIN: bool, B: Bus>(&mut self, bus: &mut B, opcode: u8) {
        // Effective address of the read-type operand for the column/row patterns below.
        macro_rules! read {
            (imm) => {
                self.fetch::<PLAIN, B>(bus)
            };
            (zp) => {{
                let addr = addr!(zp);
                bus.read_low(addr)
            }};
            (zpx) => {{
                let addr = addr!(zpx);
                bus.read_low(addr)
            }};
            (zpy) => {{
                let addr = addr!(zpy);
                bus.read_low(addr)
            }};
            ($mode:ident) => {{
                let addr = addr!($mode);
                bus.read(addr)
            }};
        }
        macro_rules! addr {
            (zp) => {
                self.zp::<PLAIN, B>(bus)
            };
            (zpx) => {
                self.zp_indexed::<PLAIN, B>(bus, self.x)
            };
            (zpy) => {
                self.zp_indexed::<PLAIN, B>(bus, self.y)
            };
            (abs) => {
                self.fetch_word::<PLAIN, B>(bus)
            };
            (absx_r) => {
                self.abs_indexed::<PLAIN, B>(bus, self.x, true)
            };
            (absy_r) => {
                self.abs_indexed::<PLAIN, B>(bus, self.y, true)
            };
            (absx) => {
                self.abs_indexed::<PLAIN, B>(bus, self.x, false)
            };
            (absy) => {
                self.abs_indexed::<PLAIN, B>(bus, self.y, false)
            };
            (indx) => {
                self.ind_x::<PLAIN, B>(bus)
            };
            (indy_r) => {
                self.ind_y::<PLAIN, B>(bus, true)
            };
            (indy) => {
                self.ind_y::<PLAIN, B>(bus, false)
            };
        }
        // Whether an addressing mode's operand is in page zero.
        macro_rules! page_zero {
            (zp) => {
                true
            };
            (zpx) => {
                true
            };
            ($mode:ident) => {
                false
            };
        }
        macro_rules! load {
            ($reg:ident, $mode:tt) => {{
                let v = read!($mode);
                self.$reg = v;
                self.set_nz(v);
            }};
        }
        macro_rules! logic {
            ($op:tt, $mode:tt) => {{
                let v = read!($mode);
                self.a $op v;
                self.set_nz(self.a);
            }};
        }
        macro_rules! store {
            ($value:expr, $mode:tt) => {{
                let addr = addr!($mode);
                let value = $value;
                self.write(bus, addr, value);
            }};
        }
        macro_rules! modify {
            ($f:expr, $mode:tt) => {{
                let addr = addr!($mode);
                self.rmw(bus, addr, page_zero!($mode), $f);
            }};
        }
        macro_rules! modify_acc {
            ($f:expr) => {{
                let f: fn(&mut Self, u8) -> u8 = $f;
                self.a = f(self, self.a);
            }};
        }

        // Every arm charges the opcode's base cycles before its first operand access:
        // each arm knows its opcode, so the charge is the addition of a constant, not a
        // look-up that every instruction would share.
        macro_rules! charged {
            ($body:expr) => {{
                bus.tick(u32::from(CYCLES[opcode as usize]));
                $body
            }};
        }

        match opcode {
            // --- loads and stores ---
            0xa9 => charged!(load!(a, imm)),
            0xa5 => charged!(load!(a, zp)),
            0xb5 => charged!(load!(a, zpx)),
            0xad => charged!(load!(a, abs)),
            0xbd => charged!(load!(a, absx_r)),
            0xb9 => charged!(load!(a, absy_r)),
            0xa1 => charged!(load!(a, indx)),
            0xb1 => charged!(load!(a, indy_r)),
            0xa2 => charged!(load!(x, imm)),
            0xa6 => charged!(load!(x, zp)),
            0xb6 => charged!(load!(x, zpy)),
            0xae => charged!(load!(x, abs)),
            0xbe => charged!(load!(x, absy_r)),
            0xa0 => charged!(load!(y, imm)),
            0xa4 => charged!(load!(y, zp)),
            0xb4 => charged!(load!(y, zpx)),
            0xac => charged!(load!(y, abs)),
            0xbc => charged!(load!(y, absx_r)),
            0x85 => charged!(store!(self.a, zp)),
            0x95 => charged!(store!(self.a, zpx)),
            0x8d => charged!(store!(self.a, abs)),
            0x9d => charged!(store!(self.a, absx)),
            0x99 => charged!(store!(self.a, absy)),
            0x81 => charged!(store!(self.a, indx)),
            0x91 => charged!(store!(self.a, indy)),
            0x86 => charged!(store!(self.x, zp)),
            0x96 => charged!(store!(self.x, zpy)),
            0x8e => charged!(store!(self.x, abs)),
            0x84 => charged!(store!(self.y, zp)),
            0x94 => charged!(store!(self.y, zpx)),
            0x8c => charged!(store!(self.y, abs)),

            // --- transfers and stack ---
            0xaa => charged!({
                self.x = self.a;
                self.set_nz(self.x);
            }),
            0xa8 => charged!({
                self.y = self.a;
                self.set_nz(self.y);
            }),
            0x8a => charged!({
                self.a = self.x;
                self.set_nz(self.a);
            }),
            0x98 => charged!({
                self.a = self.y;
                self.set_nz(self.a);
            }),
            0xba => charged!({
                self.x = self.sp;
                self.set_nz(self.x);
            }),
            0x9a => charged!(self.sp = self.x),
            0x48 => charged!(self.push(bus, self.a)),
            0x08 => charged!(self.push(bus, self.status())),
            0x68 => charged!({
                self.stack_dummy_read(bus);
                self.a = bus.read_low(0x0100 | u16::from(self.sp));
                self.set_nz(self.a);
            }),
            0x28 => charged!({
                self.stack_dummy_read(bus);
                let p = bus.read_low(0x0100 | u16::from(self.sp));
                self.set_status(p);
            }),

            // --- arithmetic and logic ---
            0x69 => charged!({
                let v = read!(imm);
                self.adc(v)
            }),
            0x65 => charged!({
                let v = read!(zp);
                self.adc(v)
            }),
            0x75 => charged!({
                let v = read!(zpx);
                self.adc(v)
            }),
            0x6d => charged!({
                let v = read!(abs);
                self.adc(v)
            }),
            0x7d => charged!({
                let v = read!(absx_r);
                self.adc(v)
            }),
            0x79 => charged!({
                let v = read!(absy_r);
                self.adc(v)
            }),
            0x61 => charged!({
                let v = read!(indx);
                self.adc(v)
            }),
            0x71 => charged!({
                let v = read!(indy_r);
                self.adc(v)
            }),
            0xe9 | 0xeb => charged!({
                let v = read!(imm);
                self.sbc(v)
            }),
            0xe5 => charged!({
                let v = read!(zp);
                self.sbc(v)
            }),
            0xf5 => charged!({
                let v = read!(zpx);
                self.sbc(v)
            }),
            0xed => charged!({
                let v = read!(abs);
                self.sbc(v)
            }),
            0xfd => charged!({
                let v = read!(absx_r);
                self.sbc(v)
            }),
            0xf9 => charged!({
                let v = read!(absy_r);
                self.sbc(v)
            }),
            0xe1 => charged!({
                let v = read!(indx);
                self.sbc(v)
            }),
            0xf1 => charged!({
                let v = read!(indy_r);
                self.sbc(v)
            }),
            0x29 => charged!(logic!(&=, imm)),
            0x25 => charged!(logic!(&=, zp)),
            0x35 => charged!(logic!(&=, zpx)),
            0x2d => charged!(logic!(&=, abs)),
            0x3d => charged!(logic!(&=, absx_r)),
            0x39 => charged!(logic!(&=, absy_r)),
            0x21 => charged!(logic!(&=, indx)),
            0x31 => charged!(logic!(&=, indy_r)),
            0x09 => charged!(logic!(|=, imm)),
            0x05 => charged!(logic!(|=, zp)),
            0x15 => charged!(logic!(|=, zpx)),
            0x0d => charged!(logic!(|=, abs)),
            0x1d => charged!(logic!(|=, absx_r)),
            0x19 => charged!(logic!(|=, absy_r)),
            0x01 => charged!(logic!(|=, indx)),
            0x11 => charged!(logic!(|=, indy_r)),
            0x49 => charged!(logic!(^=, imm)),
            0x45 => charged!(logic!(^=, zp)),
            0x55 => charged!(logic!(^=, zpx)),
            0x4d => charged!(logic!(^=, abs)),
            0x5d => charged!(logic!(^=, absx_r)),
            0x59 => charged!(logic!(^=, absy_r)),
            0x41 => charged!(logic!(^=, indx)),
            0x51 => charged!(logic!(^=, indy_r)),
            0xc9 => charged!({
                let v = read!(imm);
                self.compare(self.a, v)
            }),
            0xc5 => charged!({
                let v = read!(zp);
                self.compare(self.a, v)
            }),
            0xd5 => charged!({
                let v = read!(zpx);
                self.compare(self.a, v)
            }),
            0xcd => charged!({
                let v = read!(abs);
                self.compare(self.a, v)
            }),
            0xdd => charged!({
                let v = read!(absx_r);
                self.compare(self.a, v)
            }),
            0xd9 => charged!({
                let v = read!(absy_r);
                self.compare(self.a, v)
            }),
            0xc1 => charged!({
                let v = read!(indx);
                self.compare(self.a, v)
            }),
            0xd1 => charged!({
                let v = read!(indy_r);
                self.compare(self.a, v)
            }),
            0xe0 => charged!({
                let v = read!(imm);
                self.compare(self.x, v)
            }),
            0xe4 => charged!({
                let v = read!(zp);
                self.compare(self.x, v)
            }),
            0xec => charged!({
                let v = read!(abs);
                self.compare(self.x, v)
            }),
            0xc0 => charged!({
                let v = read!(imm);
                self.compare(self.y, v)
            }),
            0xc4 => charged!({
                let v = read!(zp);
                self.compare(self.y, v)
            }),
            0xcc => charged!({
                let v = read!(abs);
                self.compare(self.y, v)
            }),
            0x24 | 0x2c => charged!({
                let v = if opcode == 0x24 {
                    read!(zp)
                } else {
                    read!(abs)
                };
                self.set_n_z(v & 0x80 != 0, self.a & v == 0);
                self.set_flag(FLAG_V, v & 0x40 != 0);
            }),

            // --- increments and decrements ---
            0xe8 => charged!({
                self.x = self.x.wrapping_add(1);
                self.set_nz(self.x);
            }),
            0xc8 => charged!({
                self.y = self.y.wrapping_add(1);
                self.set_nz(self.y);
            }),
            0xca => charged!({
                if PLAIN {
                    self.x = self.skip_delay_loop(bus, self.x);
                }
                self.x = self.x.wrapping_sub(1);
                self.set_nz(self.x);
            }),
            0x88 => charged!({
                if PLAIN {
                    self.y = self.skip_delay_loop(bus, self.y);
                }
                self.y = self.y.wrapping_sub(1);
                self.set_nz(self.y);
            }),
            0xe6 => charged!(modify!(inc, zp)),
            0xf6 => charged!(modify!(inc, zpx)),
            0xee => charged!(modify!(inc, abs)),
            0xfe => charged!(modify!(inc, absx)),
            0xc6 => charged!(modify!(dec, zp)),
            0xd6 => charged!(modify!(dec, zpx)),
            0xce => charged!(modify!(dec, abs)),
            0xde => charged!(modify!(dec, absx)),

            // --- shifts and rotates ---
            0x0a => charged!(modify_acc!(Self::asl)),
            0x06 => charged!(modify!(Self::asl, zp)),
            0x16 => charged!(modify!(Self::asl, zpx)),
            0x0e => charged!(modify!(Self::asl, abs)),
            0x1e => charged!(modify!(Self::asl, absx)),
            0x4a => charged!(modify_acc!(Self::lsr)),
            0x46 => charged!(modify!(Self::lsr, zp)),
            0x56 => charged!(modify!(Self::lsr, zpx)),
            0x4e => charged!(modify!(Self::lsr, abs)),
            0x5e => charged!(modify!(Self::lsr, absx)),
            0x2a => charged!(modify_acc!(Self::rol)),
            0x26 => charged!(modify!(Self::rol, zp)),
            0x36 => charged!(modify!(Self::rol, zpx)),
            0x2e => charged!(modify!(Self::rol, abs)),
            0x3e => charged!(modify!(Self::rol, absx)),
            0x6a => charged!(modify_acc!(Self::ror)),
            0x66 => charged!(modify!(Self::ror, zp)),
            0x76 => charged!(modify!(Self::ror, zpx)),
            0x6e => charged!(modify!(Self::ror, abs)),
            0x7e => charged!(modify!(Self::ror, absx)),

            // --- control flow ---
            0x4c => charged!({
                let target = self.fetch_word::<PLAIN, B>(bus);
                self.jump(target);
            }),
            0x6c => charged!({
                let ptr = self.fetch_word::<PLAIN, B>(bus);
                let hi_addr = (ptr & 0xff00) | (ptr.wrapping_add(1) & 0x00ff);
                let lo = bus.read(ptr);
                let hi = bus.read(hi_addr);
                self.jump(u16::from_le_bytes([lo, hi]));
            }),
            0x20 => charged!({
                let lo = self.fetch::<PLAIN, B>(bus);
                bus.read_low(0x0100 | u16::from(self.sp));
                self.push(bus, (self.pc >> 8) as u8);
                self.push_again(bus, self.pc as u8);
                let hi = self.fetch::<PLAIN, B>(bus);
                self.jump(u16::from_le_bytes([lo, hi]));
            }),
            0x60 => charged!({
                self.stack_dummy_read(bus);
                let lo = bus.read_low(0x0100 | u16::from(self.sp));
                self.sp = self.sp.wrapping_add(1);
                let hi = bus.read_low(0x0100 | u16::from(self.sp));
                self.jump(u16::from_le_bytes([lo, hi]));
                bus.read(self.pc);
                self.pc = self.pc.wrapping_add(1);
            }),
            0x40 => charged!({
                self.stack_dummy_read(bus);
                let p = bus.read_low(0x0100 | u16::from(self.sp));
                self.set_status(p);
                self.sp = self.sp.wrapping_add(1);
                let lo = bus.read_low(0x0100 | u16::from(self.sp));
                self.sp = self.sp.wrapping_add(1);
                let hi = bus.read_low(0x0100 | u16::from(self.sp));
                self.jump(u16::from_le_bytes([lo, hi]));
            }),
            0x00 => charged!({
                self.fetch::<PLAIN, B>(bus);
                self.push(bus, (self.pc >> 8) as u8);
                self.push_again(bus, self.pc as u8);
                self.push_again(bus, self.status());
                self.set_flag(FLAG_I, true);
                let lo = bus.read(0xfffe);
                let hi = bus.read(0xffff);
                self.jump(u16::from_le_bytes([lo, hi]));
            }),
            0x10 => charged!(self.branch::<PLAIN, B>(bus, 0x10, !self.n())),
            0x30 => charged!(self.branch::<PLAIN, B>(bus, 0x30, self.n())),
            0x50 => charged!(self.branch::<PLAIN, B>(bus, 0x50, !self.flag(FLAG_V))),
            0x70 => charged!(self.branch::<PLAIN, B>(bus, 0x70, self.flag(FLAG_V))),
            0x90 => charged!(self.branch::<PLAIN, B>(bus, 0x90, !self.c)),
            0xb0 => charged!(self.branch::<PLAIN, B>(bus, 0xb0, self.c)),
            0xd0 => charged!(self.branch::<PLAIN, B>(bus, 0xd0, !self.z())),
            0xf0 => charged!(self.branch::<PLAIN, B>(bus, 0xf0, self.z())),

            // --- flags ---
            0x18 => charged!(self.c = false),
            0x38 => charged!(self.c = true),
            0x58 => charged!(self.set_flag(FLAG_I, false)),
            0x78 => charged!(self.set_flag(FLAG_I, true)),
            0xb8 => charged!(self.set_flag(FLAG_V, false)),
            0xd8 => charged!(self.set_flag(FLAG_D, false)),
            0xf8 => charged!(self.set_flag(FLAG_D, true)),

            // --- NOPs, documented and not; the operand is still read ---
            0xea | 0x1a | 0x3a | 0x5a | 0x7a | 0xda | 0xfa => charged!(()),
            0x80 | 0x82 | 0x89 | 0xc2 | 0xe2 => charged!({
                read!(imm);
            }),
            0x04 | 0x44 | 0x64 => charged!({
                read!(zp);
            }),
            0x14 | 0x34 | 0x54 | 0x74 | 0xd4 | 0xf4 => charged!({
                read!(zpx);
            }),
            0x0c => charged!({
                read!(abs);
            }),
            0x1c | 0x3c | 0x5c | 0x7c | 0xdc | 0xfc => charged!({
                read!(absx_r);
            }),

            // --- undocumented combined operations ---
            0x03 => charged!(modify!(slo, indx)),
            0x07 => charged!(modify!(slo, zp)),
            0x0f => charged!(modify!(slo, abs)),
            0x13 => charged!(modify!(slo, indy)),
            0x17 => charged!(modify!(slo, zpx)),
            0x1b => charged!(modify!(slo, absy)),
            0x1f => charged!(modify!(slo, absx)),
            0x23 => charged!(modify!(rla, indx)),
            0x27 => charged!(modify!(rla, zp)),
            0x2f => charged!(modify!(rla, abs)),
            0x33 => charged!(modify!(rla, indy)),
            0x37 => charged!(modify!(rla, zpx)),
            0x3b => charged!(modify!(rla, absy)),
            0x3f => charged!(modify!(rla, absx)),
            0x43 => charged!(modify!(sre, indx)),
            0x47 => charged!(modify!(sre, zp)),
            0x4f => charged!(modify!(sre, abs)),
            0x53 => charged!(modify!(sre, indy)),
            0x57 => charged!(modify!(sre, zpx)),
            0x5b => charged!(modify!(sre, absy)),
            0x5f => charged!(modify!(sre, absx)),
            0x63 => charged!(modify!(rra, indx)),
            0x67 => charged!(modify!(rra, zp)),
            0x6f => charged!(modify!(rra, abs)),
            0x73 => charged!(modify!(rra, indy)),
            0x77 => charged!(modify!(rra, zpx)),
            0x7b => charged!(modify!(rra, absy)),
            0x7f => charged!(modify!(rra, absx)),
            0xc3 => charged!(modify!(dcp, indx)),
            0xc7 => charged!(modify!(dcp, zp)),
            0xcf => charged!(modify!(dcp, abs)),
            0xd3 => charged!(modify!(dcp, indy)),
            0xd7 => charged!(modify!(dcp, zpx)),
            0xdb => charged!(modify!(dcp, absy)),
            0xdf => charged!(modify!(dcp, absx)),
            0xe3 => charged!(modify!(isb, indx)),
            0xe7 => charged!(modify!(isb, zp)),
            0xef => charged!(modify!(isb, abs)),
            0xf3 => charged!(modify!(isb, indy)),
            0xf7 => charged!(modify!(isb, zpx)),
            0xfb => charged!(modify!(isb, absy)),
            0xff => charged!(modify!(isb, absx)),
            0x83 => charged!(store!(self.a & self.x, indx)),
            0x87 => charged!(store!(self.a & self.x, zp)),
            0x8f => charged!(store!(self.a & self.x, abs)),
            0x97 => charged!(store!(self.a & self.x, zpy)),
            0xa3 => charged!({
                let v = read!(indx);
                load_ax(self, v)
            }),
            0xa7 => charged!({
                let v = read!(zp);
                load_ax(self, v)
            }),
            0xaf => charged!({
                let v = read!(abs);
                load_ax(self, v)
            }),
            0xb3 => charged!({
                let v = read!(indy_r);
                load_ax(self, v)
            }),
            0xb7 => charged!({
                let v = read!(zpy);
                load_ax(self, v)
            }),
            0xbf => charged!({
                let v = read!(absy_r);
                load_ax(self, v)
            }),
            0x0b | 0x2b => charged!({
                let v = read!(imm);
                self.a &= v;
                self.set_nz(self.a);
                self.c = self.n();
            }),
            0x4b => charged!({
                let v = read!(imm);
                self.a &= v;
                self.a = self.lsr(self.a);
            }),
            0x6b => charged!({
                let v = read!(imm);
                self.arr(v);
            }),
            0x8b => charged!({
                let v = read!(imm);
                self.a = (self.a | 0xee) & self.x & v;
                self.set_nz(self.a);
            }),
            0xab => charged!({
                let v = read!(imm);
                self.a = (self.a | 0xee) & v;
                self.x = self.a;
                self.set_nz(self.a);
            }),
            0xcb => charged!({
                let v = read!(imm);
                let diff = u16::from(self.x & self.a).wrapping_sub(u16::from(v));
                self.x = diff as u8;
                self.set_nz(self.x);
                self.c = diff & 0x100 == 0;
            }),
            0xbb => charged!({
                let v = read!(absy_r);
                let r = self.sp & v;
                self.a = r;
                self.x = r;
                self.sp = r;
                self.set_nz(r);
            }),
            0x93 => charged!({
                let addr = addr!(indy);
                self.store_and_high(bus, addr, self.a & self.x);
            }),
            0x9f => charged!({
                let addr = addr!(absy);
                self.store_and_high(bus, addr, self.a & self.x);
            }),
            0x9b => charged!({
                let addr = addr!(absy);
                self.sp = self.a & self.x;
                self.store_and_high(bus, addr, self.a & self.x);
            }),
            0x9e => charged!({
                let addr = addr!(absy);
                self.store_and_high(bus, addr, self.x);
            }),
            0x9c => charged!({
                let addr = addr!(absx);
                self.store_and_high(bus, addr, self.y);
            }),

            // --- JAM ---
            0x02 | 0x12 | 0x22 | 0x32 | 0x42 | 0x52 | 0x62 | 0x72 | 0x92 | 0xb2 | 0xd2 | 0xf2 => {
                charged!({
                    // Ends `run` too: nothing executes until reset.
                    self.jammed = true;
                    // (The current instruction, which `run` counts down.)
                    self.budget = 1;
                    // `run` reports its whole budget used, even after a stop request.
                    self.left_at_stop = 0;
                })
            }
        }
    }
}

#[inline(always)]
fn load_ax(cpu: &mut Cpu, v: u8) {
    cpu.a = v;
    cpu.x = v;
    cpu.set_nz(v);
}

fn inc(cpu: &mut Cpu, v: u8) -> u8 {
    let r = v.wrapping_add(1);
    cpu.set_nz(r);
    r
}

fn dec(cpu: &mut Cpu, v: u8) -> u8 {
    let r = v.wrapping_sub(1);
    cpu.set_nz(r);
    r
}

fn slo(cpu: &mut Cpu, v: u8) -> u8 {
    cpu.c = v & 0x80 != 0;
    let r = v << 1;
    cpu.a |= r;
    cpu.set_nz(cpu.a);
    r
}

fn rla(cpu: &mut Cpu, v: u8) -> u8 {
    let r = (v << 1) | u8::from(cpu.c);
    cpu.c = v & 0x80 != 0;
    cpu.a &= r;
    cpu.set_nz(cpu.a);
    r
}

fn sre(cpu: &mut Cpu, v: u8) -> u8 {
    cpu.c = v & 0x01 != 0;
    let r = v >> 1;
    cpu.a ^= r;
    cpu.set_nz(cpu.a);
    r
}

fn rra(cpu: &mut Cpu, v: u8) -> u8 {
    let r = (v >> 1) | (u8::from(cpu.c) << 7);
    cpu.c = v & 0x01 != 0;
    cpu.adc(r);
    r
}

fn dcp(cpu: &mut Cpu, v: u8) -> u8 {
    let r = v.wrapping_sub(1);
    cpu.compare(cpu.a, r);
    r
}

fn isb(cpu: &mut Cpu, v: u8) -> u8 {
    let r = v.wrapping_add(1);
    cpu.sbc(r);
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Ram {
        mem: [u8; 0x10000],
        cycles: u32,
    }

    impl Bus for Ram {
        fn read(&mut self, addr: u16) -> u8 {
            self.mem[addr as usize]
        }
        fn write(&mut self, addr: u16, value: u8) -> bool {
            self.mem[addr as usize] = value;
            false
        }
        fn tick(&mut self, cycles: u32) {
            self.cycles += cycles;
        }
    }

    fn ram_with(program: &[u8], at: u16) -> Box<Ram> {
        let mut ram = Box::new(Ram {
            mem: [0; 0x10000],
            cycles: 0,
        });
        ram.mem[at as usize..at as usize + program.len()].copy_from_slice(program);
        ram.mem[0xfffc] = at as u8;
        ram.mem[0xfffd] = (at >> 8) as u8;
        ram
    }

    #[test]
    fn reset_state_matches_ale() {
        let mut ram = ram_with(&[0xea], 0xf000);
        let mut cpu = Cpu::new();
        cpu.a = 5;
        cpu.set_status(0xff);
        cpu.reset(&mut *ram);
        assert_eq!(
            (cpu.a, cpu.x, cpu.y, cpu.sp, cpu.pc),
            (0, 0, 0, 0xff, 0xf000)
        );
        assert_eq!(cpu.status(), 0x30);
        assert!(!cpu.jammed());
    }

    #[test]
    fn jam_halts_until_reset() {
        let mut ram = ram_with(&[0xa9, 0x01, 0x02, 0xa9, 0x07], 0xf000);
        let mut cpu = Cpu::new();
        cpu.reset(&mut *ram);
        cpu.step(&mut *ram);
        cpu.step(&mut *ram);
        assert!(cpu.jammed());
        assert_eq!(cpu.pc, 0xf003);
        assert_eq!(ram.cycles, 4);
        for _ in 0..10 {
            cpu.step(&mut *ram);
        }
        assert_eq!((cpu.pc, cpu.a, ram.cycles), (0xf003, 1, 4));
        cpu.reset(&mut *ram);
        assert!(!cpu.jammed());
    }

    #[test]
    fn every_jam_opcode_jams() {
        for op in [
            0x02u8, 0x12, 0x22, 0x32, 0x42, 0x52, 0x62, 0x72, 0x92, 0xb2, 0xd2, 0xf2,
        ] {
            let mut ram = ram_with(&[op], 0x1000);
            let mut cpu = Cpu::new();
            cpu.reset(&mut *ram);
            cpu.step(&mut *ram);
            assert!(cpu.jammed(), "opcode {op:02x}");
        }
    }

    #[test]
    fn brk_pushes_b_and_rti_returns() {
        // BRK at $F000 -> handler at $F100: RTI.
        let mut ram = ram_with(&[0x00, 0xff, 0xea], 0xf000);
        ram.mem[0xf100] = 0x40;
        ram.mem[0xfffe] = 0x00;
        ram.mem[0xffff] = 0xf1;
        let mut cpu = Cpu::new();
        cpu.reset(&mut *ram);
        cpu.set_status(0x09); // D and C
        cpu.step(&mut *ram);
        assert_eq!(cpu.pc, 0xf100);
        assert_eq!(cpu.sp, 0xfc);
        assert_eq!(&ram.mem[0x1fd..0x200], &[0x39, 0x02, 0xf0]);
        assert_eq!(
            cpu.status() & (FLAG_I | FLAG_D),
            FLAG_I | FLAG_D,
            "BRK keeps D"
        );
        assert_eq!(ram.cycles, 7);
        cpu.step(&mut *ram);
        assert_eq!(cpu.pc, 0xf002, "RTI returns past the padding byte");
        assert_eq!(cpu.status(), 0x39);
        assert_eq!(ram.cycles, 13);
    }

    #[test]
    fn irq_is_taken_when_enabled_and_dropped_when_masked() {
        let mut ram = ram_with(&[0xea, 0xea, 0xea], 0xf000);
        ram.mem[0xf200] = 0xea;
        ram.mem[0xf201] = 0xea;
        ram.mem[0xfffe] = 0x00;
        ram.mem[0xffff] = 0xf2;
        let mut cpu = Cpu::new();
        cpu.reset(&mut *ram);
        cpu.set_status(0x0c); // I and D
        cpu.irq();
        cpu.step(&mut *ram);
        assert_eq!(cpu.pc, 0xf001, "masked IRQ is dropped");
        cpu.set_status(0x08);
        cpu.irq();
        cpu.step(&mut *ram);
        // Serviced (7 cycles, return address minus one, B clear, D cleared) then the
        // handler's NOP.
        assert_eq!(cpu.pc, 0xf201);
        assert_eq!(&ram.mem[0x1fd..0x200], &[0x28, 0x00, 0xf0]);
        assert_eq!(cpu.status() & (FLAG_I | FLAG_D), FLAG_I);
        assert_eq!(ram.cycles, 2 + 7 + 2);
        cpu.irq();
        cpu.step(&mut *ram);
        assert_eq!(cpu.pc, 0xf202, "I set by the IRQ masks the next one");
    }

    #[test]
    fn nmi_ignores_i_and_leaves_it() {
        let mut ram = ram_with(&[0xea], 0xf000);
        ram.mem[0xf300] = 0xea;
        ram.mem[0xfffa] = 0x00;
        ram.mem[0xfffb] = 0xf3;
        let mut cpu = Cpu::new();
        cpu.reset(&mut *ram);
        cpu.set_status(0x04);
        cpu.nmi();
        cpu.step(&mut *ram);
        assert_eq!(cpu.pc, 0xf301);
        assert_eq!(cpu.status() & FLAG_I, FLAG_I);
    }

    #[test]
    fn cycles_are_charged_before_the_operand_access() {
        struct Probe {
            mem: [u8; 0x10000],
            cycles: u32,
            seen: Option<u32>,
        }
        impl Bus for Probe {
            fn read(&mut self, addr: u16) -> u8 {
                self.mem[addr as usize]
            }
            fn write(&mut self, addr: u16, value: u8) -> bool {
                if addr == 0x0002 {
                    self.seen = Some(self.cycles);
                }
                self.mem[addr as usize] = value;
                false
            }
            fn tick(&mut self, cycles: u32) {
                self.cycles += cycles;
            }
        }
        // STA WSYNC ($02) with absolute addressing: the write sees all 4 cycles.
        let mut p = Box::new(Probe {
            mem: [0; 0x10000],
            cycles: 0,
            seen: None,
        });
        p.mem[0xf000..0xf003].copy_from_slice(&[0x8d, 0x02, 0x00]);
        let mut cpu = Cpu::new();
        cpu.pc = 0xf000;
        cpu.step(&mut *p);
        assert_eq!(p.seen, Some(4));
    }

    #[test]
    fn only_the_pushes_after_the_first_follow_a_write() {
        // The bus log: 'r' read, 'w' write after a read, 'W' write after a write.
        struct Log {
            mem: [u8; 0x10000],
            log: Vec<char>,
        }
        impl Bus for Log {
            fn read(&mut self, addr: u16) -> u8 {
                self.log.push('r');
                self.mem[addr as usize]
            }
            fn write(&mut self, addr: u16, value: u8) -> bool {
                self.log.push('w');
                self.mem[addr as usize] = value;
                false
            }
            fn write_after_write(&mut self, addr: u16, value: u8) -> bool {
                self.log.push('W');
                self.mem[addr as usize] = value;
                false
            }
            fn tick(&mut self, _: u32) {}
        }
        // JSR, PHA, INC zp (one write after its read), BRK.
        let program = [0x20, 0x00, 0xf1, 0x00];
        let mut bus = Box::new(Log {
            mem: [0; 0x10000],
            log: Vec::new(),
        });
        bus.mem[0xf000..0xf004].copy_from_slice(&program);
        bus.mem[0xf100..0xf104].copy_from_slice(&[0x48, 0xe6, 0x80, 0x00]);
        let mut cpu = Cpu::new();
        cpu.pc = 0xf000;
        let steps: Vec<String> = (0..4)
            .map(|_| {
                bus.log.clear();
                cpu.step(&mut *bus);
                bus.log.iter().collect()
            })
            .collect();
        assert_eq!(steps, ["rrrwWr", "rw", "rrrw", "rrwWWrr"]);
    }

    /// Memory whose every byte is plain code, so that the CPU may look ahead.
    struct PlainRam(Box<Ram>);

    impl Bus for PlainRam {
        fn read(&mut self, addr: u16) -> u8 {
            self.0.read(addr)
        }
        fn write(&mut self, addr: u16, value: u8) -> bool {
            self.0.write(addr, value)
        }
        fn tick(&mut self, cycles: u32) {
            self.0.tick(cycles);
        }
        fn plain_code_end(&self, _: u16) -> u16 {
            0xfffe
        }
        fn peek_code(&self, addr: u16) -> u8 {
            self.0.mem[addr as usize]
        }
    }

    /// Plain code in `$F000..$FFFD`, which remembers any fetch outside it.
    struct PlainWindow {
        ram: Box<Ram>,
        fetched_outside: Option<u16>,
    }

    impl Bus for PlainWindow {
        fn read(&mut self, addr: u16) -> u8 {
            self.ram.read(addr)
        }
        fn write(&mut self, addr: u16, value: u8) -> bool {
            self.ram.write(addr, value)
        }
        fn tick(&mut self, cycles: u32) {
            self.ram.tick(cycles);
        }
        fn plain_code_end(&self, pc: u16) -> u16 {
            if (0xf000..0xfffd).contains(&pc) {
                0xfffd
            } else {
                pc
            }
        }
        fn fetch_code(&mut self, addr: u16) -> u8 {
            if !(0xf000..0xffff).contains(&addr) {
                self.fetched_outside.get_or_insert(addr);
            }
            self.ram.read(addr)
        }
    }

    #[test]
    fn code_that_runs_past_ffff_is_not_plain() {
        // NOPs from $FFFB on, wrapping to $0000; and a three-byte NOP at $FFFE.
        for (at_fffe, pc) in [(0xea, 0x0002), (0x0c, 0x0004)] {
            let mut ram = ram_with(&[], 0);
            ram.mem[0xfffb..].fill(0xea);
            ram.mem[0xfffe] = at_fffe;
            ram.mem[..8].fill(0xea);
            let mut bus = PlainWindow {
                ram,
                fetched_outside: None,
            };
            let mut cpu = Cpu::new();
            cpu.pc = 0xfffb;
            assert_eq!(cpu.run(&mut bus, 7), 7);
            assert_eq!(cpu.pc, pc);
            assert_eq!(bus.fetched_outside, None);
        }
    }

    #[test]
    fn skipped_delay_loops_end_as_executed_ones() {
        // DEX or DEY, then BPL or BNE back to it, then INX; at $F040 and across a page.
        for at in [0xf040u16, 0xf0fe] {
            for (dec, branch) in [(0xca, 0x10), (0xca, 0xd0), (0x88, 0x10), (0x88, 0xd0)] {
                for count in [0u8, 1, 2, 5, 0x7f, 0x80, 0x81, 0xfe, 0xff] {
                    for max in (1..12).chain([40, 300, 600, 1000]) {
                        let program = [dec, branch, 0xfd, 0xe8];
                        let mut skipping = PlainRam(ram_with(&program, at));
                        let mut stepping = ram_with(&program, at);
                        let (mut a, mut b) = (Cpu::new(), Cpu::new());
                        a.reset(&mut skipping);
                        b.reset(&mut *stepping);
                        (a.x, a.y, b.x, b.y) = (count, count, count, count);
                        let done = a.run(&mut skipping, max);
                        // `step` has no budget to skip within: every iteration runs.
                        for _ in 0..done {
                            b.step(&mut *stepping);
                        }
                        let what = format!("{dec:02x} {branch:02x} at {at:04x}, {count} {max}");
                        assert_eq!(done, max, "{what}");
                        assert_eq!(a, b, "{what}");
                        assert_eq!(skipping.0.cycles, stepping.cycles, "{what}");
                    }
                }
            }
        }
    }

    /// Memory where a write to `stop_at` asks the CPU to stop (and the request stays).
    struct Stopper {
        ram: Box<Ram>,
        stop_at: Option<u16>,
        stop: bool,
    }

    impl Bus for Stopper {
        fn read(&mut self, addr: u16) -> u8 {
            self.ram.read(addr)
        }
        fn write(&mut self, addr: u16, value: u8) -> bool {
            self.stop |= Some(addr) == self.stop_at;
            self.ram.write(addr, value);
            self.stop
        }
        fn tick(&mut self, cycles: u32) {
            self.ram.tick(cycles);
        }
        fn stop_requested(&self) -> bool {
            self.stop
        }
    }

    #[test]
    fn run_is_repeated_step_until_a_stop_or_a_jam() {
        // LDA #1; STA $80; JSR $F010; NOP; JAM, and at $F010: INX; STA $0200; RTS.
        let mut program = vec![0xa9, 0x01, 0x85, 0x80, 0x20, 0x10, 0xf0, 0xea, 0x02];
        program.resize(0x10, 0xea);
        program.extend([0xe8, 0x8d, 0x00, 0x02, 0x60]);
        // No stop; STA zp; JSR's first and second push; STA abs; and asked before the run.
        let stops = [None, Some(0x80), Some(0x01ff), Some(0x01fe), Some(0x0200)];
        for (stop_at, before) in stops.iter().map(|&s| (s, false)).chain([(None, true)]) {
            for max in 0..14 {
                let bus = || Stopper {
                    ram: ram_with(&program, 0xf000),
                    stop_at,
                    stop: before,
                };
                let (mut running, mut stepping) = (bus(), bus());
                let (mut a, mut b) = (Cpu::new(), Cpu::new());
                a.reset(&mut running);
                b.reset(&mut stepping);
                let done = a.run(&mut running, max);
                // One instruction at a time: up to `max`, one if the stop was asked
                // before, else up to the one whose write asks, or the JAM.
                let limit = if before { max.min(1) } else { max };
                let mut stepped = 0;
                while stepped < limit && !b.jammed() {
                    b.step(&mut stepping);
                    stepped += 1;
                    if stepping.stop {
                        break;
                    }
                }
                // A JAM counts as the whole budget used.
                let expected = if b.jammed() { max } else { stepped };
                let what = format!("stop at {stop_at:?} (before: {before}), max {max}");
                assert_eq!(done, expected, "{what}");
                assert_eq!(a, b, "{what}");
                assert_eq!(running.ram.cycles, stepping.ram.cycles, "{what}");
            }
        }
    }

    #[test]
    fn decimal_sbc_with_large_borrow_reads_the_decoding_row() {
        // $00 - $FF - 1 in decimal: difference -166 + 100 = -66 selects decode($BE) = 124.
        let mut ram = ram_with(&[0xe9, 0xff], 0xf000);
        let mut cpu = Cpu::new();
        cpu.reset(&mut *ram);
        cpu.set_status(0x08);
        cpu.step(&mut *ram);
        assert_eq!(cpu.a, 124);
    }
}
