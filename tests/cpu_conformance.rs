//! CPU conformance: the 6502 single-step tests (`SINGLESTEP_6502_DIR`, default
//! `../shared/conformance/6502`) and Klaus Dormann's functional test
//! (`KLAUS_6502_DIR`, default `../shared/conformance/klaus`). Every single-step case runs
//! both ways the CPU fetches instructions: byte by byte through the bus, and as plain
//! code (`Bus::plain_code_end`); Klaus's test runs as plain code.
//!
//! The single-step cases were recorded on an NMOS 6502. Our CPU follows ALE's core,
//! which deliberately differs in a few places; [`mask_for`] names those cases and the
//! fields they may differ in, and every other field of those cases is still checked.

use dqn_core::emu::cpu::{Bus, Cpu};
use dqn_tests::data_path;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;

#[derive(Clone, Debug)]
struct State {
    pc: u16,
    s: u8,
    a: u8,
    x: u8,
    y: u8,
    p: u8,
    ram: Vec<(u16, u8)>,
}

#[derive(Clone, Debug)]
struct Case {
    name: String,
    initial: State,
    last: State,
    cycles: usize,
}

fn parse(bytes: &[u8]) -> Result<Vec<Case>, String> {
    struct Reader<'a> {
        b: &'a [u8],
        at: usize,
    }
    impl Reader<'_> {
        fn take(&mut self, n: usize) -> Result<&[u8], String> {
            let s = self
                .b
                .get(self.at..self.at + n)
                .ok_or_else(|| format!("truncated at byte {}", self.at))?;
            self.at += n;
            Ok(s)
        }
        fn u8(&mut self) -> Result<u8, String> {
            Ok(self.take(1)?[0])
        }
        fn state(&mut self) -> Result<State, String> {
            let h = self.take(7)?;
            let (pc, s, a, x, y, p) = (
                u16::from_be_bytes([h[0], h[1]]),
                h[2],
                h[3],
                h[4],
                h[5],
                h[6],
            );
            let n = self.u8()? as usize;
            let mut ram = Vec::with_capacity(n);
            for _ in 0..n {
                let e = self.take(3)?;
                ram.push((u16::from_be_bytes([e[0], e[1]]), e[2]));
            }
            Ok(State {
                pc,
                s,
                a,
                x,
                y,
                p,
                ram,
            })
        }
    }
    let mut r = Reader { b: bytes, at: 0 };
    let mut cases = Vec::new();
    while r.at < bytes.len() {
        let name = r.take(10)?;
        let end = name.iter().position(|&c| c == 0).unwrap_or(10);
        let name = String::from_utf8_lossy(&name[..end]).into_owned();
        let initial = r.state()?;
        let last = r.state()?;
        let cycles = r.u8()? as usize;
        r.take(4 * cycles)?;
        cases.push(Case {
            name,
            initial,
            last,
            cycles,
        });
    }
    Ok(cases)
}

/// Memory that remembers which addresses were written.
struct TestBus {
    mem: Vec<u8>,
    /// Whether [`Bus::plain_code_end`] makes all memory plain code (but the last three
    /// bytes), so that the CPU fetches instructions from it, or none, so that it fetches
    /// byte by byte through `read`.
    plain_code: bool,
    written: Vec<u16>,
    cycles: u64,
}

impl Bus for TestBus {
    fn read(&mut self, addr: u16) -> u8 {
        self.mem[addr as usize]
    }
    fn write(&mut self, addr: u16, value: u8) -> bool {
        self.mem[addr as usize] = value;
        self.written.push(addr);
        false
    }
    fn tick(&mut self, cycles: u32) {
        self.cycles += u64::from(cycles);
    }
    fn plain_code_end(&self, pc: u16) -> u16 {
        if self.plain_code { 0xfffd } else { pc }
    }
}

/// Fields of a case that may differ from the NMOS recording.
#[derive(Clone, Copy, Default, PartialEq, Eq, Debug)]
struct Mask {
    pc: bool,
    a: bool,
    x: bool,
    s: bool,
    /// Status bits that may differ.
    p: u8,
    mem: bool,
    cycles: bool,
}

const N: u8 = 0x80;
const V: u8 = 0x40;
const Z: u8 = 0x02;
const C: u8 = 0x01;

fn is_bcd(v: u8) -> bool {
    v & 0x0f <= 9 && v >> 4 <= 9
}

/// The documented differences between ALE's core and the NMOS chip, per case, with
/// the reason. A case with no entry here must match in every field.
fn mask_for(op: u8, case: &Case) -> Option<(Mask, &'static str)> {
    let init = &case.initial;
    let decimal = init.p & 0x08 != 0;
    let mem = |addr: u16| init.ram.iter().find(|e| e.0 == addr).map(|e| e.1);
    let operand_addr = || -> Option<u16> {
        // Only the modes the masked opcodes below use.
        let pc = init.pc;
        let lo = mem(pc.wrapping_add(1))?;
        match op & 0x1f {
            0x09 | 0x0b => Some(pc.wrapping_add(1)), // immediate
            0x05 | 0x07 => Some(u16::from(lo)),      // zp
            0x15 | 0x17 => Some(u16::from(lo.wrapping_add(init.x))),
            0x0d | 0x0f => Some(u16::from_le_bytes([lo, mem(pc.wrapping_add(2))?])),
            0x1d | 0x1f => Some(
                u16::from_le_bytes([lo, mem(pc.wrapping_add(2))?]).wrapping_add(u16::from(init.x)),
            ),
            0x19 | 0x1b => Some(
                u16::from_le_bytes([lo, mem(pc.wrapping_add(2))?]).wrapping_add(u16::from(init.y)),
            ),
            0x01 | 0x03 => {
                let p = lo.wrapping_add(init.x);
                Some(u16::from_le_bytes([
                    mem(u16::from(p))?,
                    mem(u16::from(p.wrapping_add(1)))?,
                ]))
            }
            0x11 | 0x13 => Some(
                u16::from_le_bytes([mem(u16::from(lo))?, mem(u16::from(lo.wrapping_add(1)))?])
                    .wrapping_add(u16::from(init.y)),
            ),
            _ => None,
        }
    };
    const JAM: [u8; 12] = [
        0x02, 0x12, 0x22, 0x32, 0x42, 0x52, 0x62, 0x72, 0x92, 0xb2, 0xd2, 0xf2,
    ];
    if JAM.contains(&op) {
        return Some((
            Mask {
                pc: true,
                cycles: true,
                ..Mask::default()
            },
            "JAM: ALE stops with PC past the opcode after 2 cycles; the chip spins on the bus",
        ));
    }
    // Pointer high byte from $0100 instead of wrapping to $00 (Stella 2.4.2).
    let zp_pointer_wraps = match op & 0x1f {
        0x01 | 0x03 => mem(init.pc.wrapping_add(1)).map(|lo| lo.wrapping_add(init.x) == 0xff),
        0x11 | 0x13 => mem(init.pc.wrapping_add(1)).map(|lo| lo == 0xff),
        _ => None,
    };
    if zp_pointer_wraps == Some(true) && op & 0x03 != 0x02 {
        return Some((
            Mask {
                a: true,
                x: true,
                p: 0xff,
                mem: true,
                cycles: true,
                ..Mask::default()
            },
            "(zp,X)/(zp),Y pointer at $FF: ALE reads the high byte from $0100, not $00",
        ));
    }
    let adc_like = matches!(
        op & 0x1f,
        0x01 | 0x05 | 0x09 | 0x0d | 0x11 | 0x15 | 0x19 | 0x1d
    ) && matches!(op >> 5, 3 | 7)
        || op == 0xeb;
    let rmw_arith = matches!(op & 0x1f, 0x03 | 0x07 | 0x0f | 0x13 | 0x17 | 0x1b | 0x1f)
        && matches!(op >> 5, 3 | 7);
    if decimal && (adc_like || rmw_arith) {
        let operand = operand_addr().and_then(mem);
        let operand = match (operand, op >> 5, rmw_arith) {
            (Some(v), 3, true) => Some((v >> 1) | ((init.p & C) << 7)), // RRA adds the rotated value
            (Some(v), 7, true) => Some(v.wrapping_add(1)), // ISB subtracts the incremented value
            (v, _, _) => v,
        };
        let valid = operand.is_some_and(is_bcd) && is_bcd(init.a);
        return Some(if valid {
            (
                Mask {
                    p: N | V | Z,
                    ..Mask::default()
                },
                "decimal mode, valid BCD: ALE derives N, Z, V from its BCD result",
            )
        } else {
            (
                Mask {
                    a: true,
                    p: N | V | Z | C,
                    ..Mask::default()
                },
                "decimal mode, invalid BCD: ALE's table arithmetic",
            )
        });
    }
    // Cycle counts where ALE's table and the recording disagree.
    if op == 0xa7 {
        return Some((
            Mask {
                cycles: true,
                ..Mask::default()
            },
            "LAX zp: ALE's table charges 4 cycles (chip: 3)",
        ));
    }
    if op == 0x0c {
        return Some((
            Mask {
                cycles: true,
                ..Mask::default()
            },
            "NOP abs: ALE charges 4 cycles, the recording lists 3 bus cycles",
        ));
    }
    let crosses =
        mem(init.pc.wrapping_add(1)).is_some_and(|lo| u16::from(lo) + u16::from(init.x) > 0xff);
    if matches!(op, 0x1c | 0x3c | 0x5c | 0x7c | 0xdc | 0xfc) && crosses {
        return Some((
            Mask {
                cycles: true,
                ..Mask::default()
            },
            "NOP abs,X across a page: ALE adds the page-crossing cycle, the recording does not",
        ));
    }
    None
}

enum Verdict {
    Pass,
    Masked,
    Fail(String),
}

fn run_case(op: u8, case: &Case, bus: &mut TestBus) -> Verdict {
    let init = &case.initial;
    for &(addr, v) in &init.ram {
        bus.mem[addr as usize] = v;
    }
    bus.written.clear();
    bus.cycles = 0;
    let mut cpu = Cpu::new();
    cpu.pc = init.pc;
    cpu.sp = init.s;
    cpu.a = init.a;
    cpu.x = init.x;
    cpu.y = init.y;
    cpu.set_status(init.p);
    cpu.step(bus);

    let (mask, _) = mask_for(op, case).unwrap_or_default();
    let want = &case.last;
    let mut diffs = Vec::new();
    let mut masked = false;
    let mut check = |field: &str, ok: bool, allowed: bool, got: String, exp: String| {
        if !ok {
            if allowed {
                masked = true;
            } else {
                diffs.push(format!("{field}: got {got}, want {exp}"));
            }
        }
    };
    check(
        "PC",
        cpu.pc == want.pc,
        mask.pc,
        format!("{:04x}", cpu.pc),
        format!("{:04x}", want.pc),
    );
    check(
        "S",
        cpu.sp == want.s,
        mask.s,
        format!("{:02x}", cpu.sp),
        format!("{:02x}", want.s),
    );
    check(
        "A",
        cpu.a == want.a,
        mask.a,
        format!("{:02x}", cpu.a),
        format!("{:02x}", want.a),
    );
    check(
        "X",
        cpu.x == want.x,
        mask.x,
        format!("{:02x}", cpu.x),
        format!("{:02x}", want.x),
    );
    check(
        "Y",
        cpu.y == want.y,
        false,
        format!("{:02x}", cpu.y),
        format!("{:02x}", want.y),
    );
    // Bit 4 is not a register on the NMOS chip; ALE reports it set, the recording clear.
    let got_p = cpu.status() | 0x30;
    let want_p = want.p | 0x30;
    let p_diff = got_p ^ want_p;
    check(
        "P",
        p_diff == 0,
        p_diff & !mask.p == 0,
        format!("{got_p:02x}"),
        format!("{want_p:02x}"),
    );
    check(
        "cycles",
        bus.cycles as usize == case.cycles,
        mask.cycles,
        bus.cycles.to_string(),
        case.cycles.to_string(),
    );
    for &(addr, v) in &want.ram {
        let got = bus.mem[addr as usize];
        check(
            &format!("mem[{addr:04x}]"),
            got == v,
            mask.mem,
            format!("{got:02x}"),
            format!("{v:02x}"),
        );
    }
    for &addr in &bus.written {
        let listed = want.ram.iter().any(|e| e.0 == addr);
        check(
            &format!("stray write {addr:04x}"),
            listed,
            mask.mem,
            String::new(),
            String::new(),
        );
    }
    // Leave memory clean for the next case.
    for &(addr, _) in init.ram.iter().chain(&want.ram) {
        bus.mem[addr as usize] = 0;
    }
    for &addr in &bus.written {
        bus.mem[addr as usize] = 0;
    }
    if !diffs.is_empty() {
        Verdict::Fail(format!(
            "{} ({}): {}",
            case.name,
            op_name(op),
            diffs.join("; ")
        ))
    } else if masked {
        Verdict::Masked
    } else {
        Verdict::Pass
    }
}

fn op_name(op: u8) -> String {
    format!("${op:02x}")
}

/// Runs every file; returns false if any case failed.
fn single_step(dir: &Path) -> bool {
    let mut bus = TestBus {
        mem: vec![0; 0x10000],
        written: Vec::new(),
        plain_code: false,
        cycles: 0,
    };
    let mut totals = (0usize, 0usize, 0usize);
    let mut reasons: BTreeMap<&'static str, Vec<(u8, usize)>> = BTreeMap::new();
    let mut failures = Vec::new();
    println!("single-step suite: {}", dir.display());
    println!("  op   passed masked failed");
    let mut files = 0;
    for op in 0..=255u8 {
        let path = dir.join(format!("{op:02x}.bin"));
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) => {
                failures.push(format!("{}: {e}", path.display()));
                continue;
            }
        };
        let cases = match parse(&bytes) {
            Ok(c) => c,
            Err(e) => {
                failures.push(format!("{}: {e}", path.display()));
                continue;
            }
        };
        files += 1;
        let (mut pass, mut masked, mut failed) = (0, 0, 0);
        for case in &cases {
            // Each case both ways the CPU fetches: byte by byte, and as plain code.
            let mut verdict = Verdict::Pass;
            for plain in [false, true] {
                bus.plain_code = plain;
                verdict = match run_case(op, case, &mut bus) {
                    Verdict::Fail(msg) => Verdict::Fail(format!(
                        "{msg} (fetched {})",
                        if plain {
                            "as plain code"
                        } else {
                            "byte by byte"
                        }
                    )),
                    v => v,
                };
                if matches!(verdict, Verdict::Fail(_)) {
                    break;
                }
            }
            match verdict {
                Verdict::Pass => pass += 1,
                Verdict::Masked => {
                    masked += 1;
                    let (_, why) = mask_for(op, case).expect("masked implies a mask");
                    let e = reasons.entry(why).or_default();
                    match e.last_mut() {
                        Some((o, n)) if *o == op => *n += 1,
                        _ => e.push((op, 1)),
                    }
                }
                Verdict::Fail(msg) => {
                    failed += 1;
                    if failed <= 3 {
                        failures.push(msg);
                    }
                }
            }
        }
        println!("  ${op:02x}  {pass:6} {masked:6} {failed:6}");
        totals.0 += pass;
        totals.1 += masked;
        totals.2 += failed;
    }
    println!(
        "  all  {:6} {:6} {:6}   ({files} files)",
        totals.0, totals.1, totals.2
    );
    println!("masked cases by reason:");
    for (why, ops) in &reasons {
        let list: Vec<String> = ops.iter().map(|(o, n)| format!("${o:02x}:{n}")).collect();
        println!("  {why}\n    {}", list.join(" "));
    }
    for f in &failures {
        println!("FAIL {f}");
    }
    failures.is_empty() && totals.2 == 0
}

/// Klaus Dormann's functional test: load at $0000, start at $0400, passes at $3469.
fn klaus(dir: &Path) -> bool {
    const SUCCESS: u16 = 0x3469;
    let path = dir.join("6502_functional_test.bin");
    let image = match std::fs::read(&path) {
        Ok(b) if b.len() == 0x10000 => b,
        Ok(b) => {
            println!("FAIL {}: {} bytes, want 65536", path.display(), b.len());
            return false;
        }
        Err(e) => {
            println!("FAIL {}: {e}", path.display());
            return false;
        }
    };
    let mut bus = dqn_tests::FlatBus::default();
    bus.mem.copy_from_slice(&image);
    let mut cpu = Cpu::new();
    cpu.pc = 0x0400;
    let mut instructions = 0u64;
    loop {
        let pc = cpu.pc;
        cpu.step(&mut bus);
        instructions += 1;
        if cpu.pc == pc || cpu.jammed() || instructions > 200_000_000 {
            break;
        }
    }
    let ok = cpu.pc == SUCCESS;
    println!(
        "klaus functional test: stopped at ${:04x} after {instructions} instructions, {} cycles: {}",
        cpu.pc,
        bus.cycles,
        if ok {
            "PASS"
        } else {
            "FAIL (see 6502_functional_test.lst)"
        }
    );
    ok
}

fn main() -> ExitCode {
    let mut ok = true;
    if let Some(dir) = data_path(
        "cpu_conformance single-step",
        "SINGLESTEP_6502_DIR",
        "../shared/conformance/6502",
    ) {
        ok &= single_step(&dir);
    }
    if let Some(dir) = data_path(
        "cpu_conformance klaus",
        "KLAUS_6502_DIR",
        "../shared/conformance/klaus",
    ) {
        ok &= klaus(&dir);
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
