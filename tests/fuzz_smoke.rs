//! The fuzz targets of `fuzz/` on the stable toolchain: each target's committed seeds
//! (`fuzz/seeds/<target>/`, which must be the ones this build generates, plus the full
//! networks our own code writes and, given `ATARI_ROM_DIR`, one Atari ROM per
//! bankswitching scheme), then deterministic mutations of them (bit flips, interesting
//! integers, tokens of `fuzz/dict/<target>.dict`, insertions, deletions, splices) for a
//! few seconds per target. Any panic fails the test, with the input saved under
//! `target/fuzz-smoke/failures/` to replay with `cargo +nightly fuzz run <target> FILE`.
//! Far shorter than a libFuzzer run and blind to coverage, it keeps the targets compiling
//! and catches what a change breaks on the paths the seeds reach; the seeds themselves
//! must still reach the deepest code.

#[path = "../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod targets;

use std::fs;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use dqn_core::ale::Game;
use dqn_core::emu::cart::detect;
use dqn_core::learn::net::safetensors::{F32Tensor, Stored, write};
use dqn_core::learn::net::{Nature2015Params, Nips2013Params};
use dqn_core::util::in_place::boxed;
use dqn_core::util::md5::md5;
use rand_core::{RngCore, SeedableRng};
use rand_xorshift::XorShiftRng;
use targets::Reached;

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz")
}

/// Where failing inputs and freshly written seeds go.
fn out_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fuzz-smoke")
}

/// The checked-in seeds of `target`, by file name.
fn seeds(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = fuzz_dir().join("seeds").join(target);
    let mut v: Vec<(String, Vec<u8>)> = fs::read_dir(&dir)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (the seed corpus of the {target} target)",
                dir.display()
            )
        })
        .map(|e| {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    assert!(!v.is_empty(), "{} holds no seeds", dir.display());
    v
}

/// The tokens of a libFuzzer dictionary (`name="value"` or `"value"` lines, `\xNN`,
/// `\\` and `\"` escapes).
fn dictionary(target: &str) -> Vec<Vec<u8>> {
    let p = fuzz_dir().join("dict").join(format!("{target}.dict"));
    let Ok(text) = fs::read_to_string(&p) else {
        return Vec::new();
    };
    let mut tokens = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (Some(a), Some(b)) = (line.find('"'), line.rfind('"')) else {
            panic!("{}: not a dictionary line: {line}", p.display());
        };
        assert!(b > a, "{}: not a dictionary line: {line}", p.display());
        let body = &line.as_bytes()[a + 1..b];
        let mut tok = Vec::new();
        let mut i = 0;
        while i < body.len() {
            if body[i] == b'\\' && body.get(i + 1) == Some(&b'x') {
                let hex = std::str::from_utf8(&body[i + 2..i + 4]).unwrap();
                tok.push(u8::from_str_radix(hex, 16).unwrap());
                i += 4;
            } else if body[i] == b'\\' {
                tok.push(body[i + 1]);
                i += 2;
            } else {
                tok.push(body[i]);
                i += 1;
            }
        }
        tokens.push(tok);
    }
    tokens
}

/// libFuzzer-style mutations, deterministic for a given generator.
struct Mutator {
    rng: XorShiftRng,
    dict: Vec<Vec<u8>>,
}

const INTERESTING: [u64; 12] = [
    0,
    1,
    0x7f,
    0x80,
    0xff,
    0x100,
    0x7fff,
    0xffff,
    0x7fff_ffff,
    0xffff_ffff,
    0x7fff_ffff_ffff_ffff,
    u64::MAX,
];

impl Mutator {
    fn below(&mut self, n: usize) -> usize {
        (self.rng.next_u64() % n.max(1) as u64) as usize
    }

    /// A position: half the time in the first kilobyte (headers, JSON), else anywhere.
    fn pos(&mut self, len: usize) -> usize {
        if self.rng.next_u32() & 1 == 0 {
            self.below(len.min(1024))
        } else {
            self.below(len)
        }
    }

    fn mutate(&mut self, data: &mut Vec<u8>, others: &[(String, Vec<u8>)]) {
        for _ in 0..1 + self.below(4) {
            let len = data.len();
            match self.below(10) {
                0 if len > 0 => {
                    let i = self.pos(len);
                    data[i] ^= 1 << self.below(8);
                }
                1 if len > 0 => {
                    let i = self.pos(len);
                    data[i] = self.rng.next_u32() as u8;
                }
                2 if len > 0 => {
                    let v = INTERESTING[self.below(INTERESTING.len())];
                    let width = [1, 2, 4, 8][self.below(4)];
                    let i = self.pos(len);
                    let end = (i + width).min(len);
                    data[i..end].copy_from_slice(&v.to_le_bytes()[..end - i]);
                }
                3 | 4 if !self.dict.is_empty() => {
                    let k = self.below(self.dict.len());
                    let tok = self.dict[k].clone();
                    let i = self.pos(len + 1);
                    if self.rng.next_u32() & 1 == 0 {
                        data.splice(i..i, tok);
                    } else {
                        let end = (i + tok.len()).min(len);
                        data.splice(i..end, tok);
                    }
                }
                5 if len > 0 => {
                    let i = self.pos(len);
                    let n = 1 + self.below(16.min(len - i));
                    data.drain(i..i + n);
                }
                6 if len > 0 => {
                    let i = self.pos(len);
                    let n = 1 + self.below(64.min(len - i));
                    let chunk = data[i..i + n].to_vec();
                    let j = self.pos(len);
                    data.splice(j..j, chunk);
                }
                7 => {
                    let (_, other) = &others[self.below(others.len())];
                    if !other.is_empty() {
                        let i = self.below(other.len());
                        let n = 1 + self.below(256.min(other.len() - i));
                        let j = self.pos(len + 1);
                        let end = (j + n).min(len);
                        data.splice(j..end, other[i..i + n].iter().copied());
                    }
                }
                8 if len > 0 => {
                    let keep = self.pos(len);
                    data.truncate(keep);
                }
                _ => {
                    // A run of ASCII digits becomes a large or negative number.
                    let i = self.pos(len + 1);
                    if let Some(start) = (i..len).find(|&k| data[k].is_ascii_digit()) {
                        let end = (start..len)
                            .find(|&k| !data[k].is_ascii_digit())
                            .unwrap_or(len);
                        let n = ["18446744073709551616", "4294967296", "-1", "1e30", "0"]
                            [self.below(5)];
                        data.splice(start..end, n.bytes());
                    }
                }
            }
        }
    }
}

/// How long the mutation loop of a target runs: at least `min` mutated inputs (so the
/// assertions on what they reached see the same inputs on any machine), then more, in
/// the same fixed order, until `seconds` have passed since the target started.
struct Budget {
    min: usize,
    seconds: u64,
}

/// Runs `body` on every seed, then on mutated inputs for the [`Budget`]. Returns how
/// many inputs reached each depth; panics (after saving the input) on the first input
/// that panics.
fn smoke(
    target: &str,
    body: fn(&[u8]) -> Reached,
    seeds: &[(String, Vec<u8>)],
    budget: Budget,
) -> [usize; 3] {
    let t0 = Instant::now();
    let mut reached = [0usize; 3];
    let mut run = |label: &str, input: &[u8]| match catch_unwind(AssertUnwindSafe(|| body(input))) {
        Ok(r) => reached[r as usize] += 1,
        Err(_) => {
            let dir = out_dir().join("failures");
            fs::create_dir_all(&dir).unwrap();
            let p = dir.join(format!("{target}-{label}"));
            fs::write(&p, input).unwrap();
            panic!(
                "fuzz target {target} panicked on {label} ({} bytes), saved as {}; \
                     replay with `cd fuzz && cargo +nightly fuzz run {target} {}`",
                input.len(),
                p.display(),
                p.display()
            );
        }
    };
    for (name, seed) in seeds {
        run(name, seed);
    }
    let mut m = Mutator {
        rng: XorShiftRng::seed_from_u64(0x5eed_f022),
        dict: dictionary(target),
    };
    let deadline = Duration::from_secs(budget.seconds);
    let mut mutations = 0;
    while mutations < budget.min || t0.elapsed() < deadline {
        let (name, seed) = &seeds[mutations % seeds.len()];
        let mut input = seed.clone();
        m.mutate(&mut input, seeds);
        run(&format!("{name}-mutation-{mutations}"), &input);
        mutations += 1;
    }
    println!(
        "{target}: {} seeds and {mutations} mutations in {:.1} s (refused {}, parsed {}, loaded {})",
        seeds.len(),
        t0.elapsed().as_secs_f64(),
        reached[0],
        reached[1],
        reached[2]
    );
    reached
}

/// Asserts that every seed reaches [`Reached::Loaded`].
fn assert_seeds_reach_deep(target: &str, body: fn(&[u8]) -> Reached, seeds: &[(String, Vec<u8>)]) {
    for (name, seed) in seeds {
        let r = body(seed);
        assert_eq!(
            r,
            Reached::Loaded,
            "seed {name} of the {target} target no longer reaches the loaders ({r:?})"
        );
    }
}

/// Writes the seeds of `target` as this build generates them under
/// `target/fuzz-smoke/seeds/<target>/` and asserts that `fuzz/seeds/<target>/` holds
/// exactly them, so the corpus a fuzzer starts from is the current format, not a stale
/// one. Returns the committed seeds.
fn committed_seeds(target: &str, generated: &[(String, Vec<u8>)]) -> Vec<(String, Vec<u8>)> {
    let dir = out_dir().join("seeds").join(target);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in generated {
        fs::write(dir.join(name), bytes).unwrap();
    }
    let committed = seeds(target);
    let stale = format!(
        "fuzz/seeds/{target}/ differs from the seeds this build generates; if the change \
         is intended, copy them over from {}",
        dir.display()
    );
    let mut names: Vec<&String> = generated.iter().map(|(n, _)| n).collect();
    names.sort();
    assert_eq!(
        committed.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        names,
        "{stale}"
    );
    for (name, bytes) in &committed {
        let (_, fresh) = generated.iter().find(|(n, _)| n == name).unwrap();
        assert!(bytes == fresh, "{name}: {stale}");
    }
    committed
}

/// A cartridge of our own: one frame loop (VSYNC, 37 lines of VBLANK, 192 lines of
/// picture, 30 of overscan) that copies the switches and the fire button into RAM, the
/// same in each of `banks` 4K banks (one 2K bank if `banks` is 0). Each bank ends its
/// frame by reading the hot spot of the next bank, at `hot_spot + next`, so that a
/// bankswitched image runs its frames in every bank in turn. With `superchip`, each
/// bank's first 256 bytes are left to the cartridge RAM (as detection wants) and the
/// loop writes a frame counter there and reads it back.
fn frame_loop(banks: usize, hot_spot: u16, superchip: bool) -> Vec<u8> {
    let (size, origin) = if banks == 0 {
        (2048, 0xf800u16)
    } else {
        (4096 * banks, 0xf000u16)
    };
    let code_at: u16 = if superchip { 0x100 } else { 0 };
    let bank_len = size.min(4096);
    let mut image = vec![0xeau8; size]; // NOP
    for bank in 0..banks.max(1) {
        let start = origin + code_at;
        let frame = start + 0x0c;
        let mut c: Vec<u8> = vec![
            0x78, 0xd8, // SEI; CLD
            0xa2, 0xff, 0x9a, // LDX #$FF; TXS
            0xa9, 0x00, 0x95, 0x00, 0xca, 0xd0, 0xfb, // zero the TIA and RAM
            // frame:
            0xa9, 0x02, 0x85, 0x01, 0x85, 0x00, // VBLANK and VSYNC on
            0x85, 0x02, 0x85, 0x02, 0x85, 0x02, // three lines of VSYNC
            0xa9, 0x00, 0x85, 0x00, // VSYNC off
            0xa2, 0x25, 0x85, 0x02, 0xca, 0xd0, 0xfb, // 37 lines of VBLANK
            0x85, 0x01, // VBLANK off
            0xa2, 0xc0, 0x86, 0x09, 0x86, 0x06, 0x85, 0x02, 0xca, 0xd0,
            0xf7, // 192 lines, a colour per line
            0xa9, 0x02, 0x85, 0x01, // VBLANK on
            0xa2, 0x1e, 0x85, 0x02, 0xca, 0xd0, 0xfb, // 30 lines of overscan
            0xad, 0x80, 0x02, 0x85, 0x80, // SWCHA to RAM
            0xad, 0x82, 0x02, 0x85, 0x81, // SWCHB to RAM
            0xa5, 0x0c, 0x85, 0x82, // INPT4 to RAM
            0xe6, 0x83, // INC $83: a frame counter
        ];
        if superchip {
            // The counter into the cartridge RAM's write port, back from its read port.
            c.extend([0xa5, 0x83, 0x8d, 0x00, 0x10, 0xad, 0x80, 0x10, 0x85, 0x84]);
        }
        if banks > 1 {
            let next = hot_spot + ((bank + 1) % banks) as u16;
            c.extend([0xad, next as u8, (next >> 8) as u8]); // LDA hot spot
        }
        c.extend([0x4c, frame as u8, (frame >> 8) as u8]); // JMP frame
        let base = bank * bank_len;
        let at = base + usize::from(code_at);
        image[at..at + c.len()].copy_from_slice(&c);
        if superchip {
            image[base..base + 256].fill(0xff);
        }
        // NMI, RESET and IRQ vectors.
        for v in image[base + bank_len - 6..base + bank_len].chunks_exact_mut(2) {
            v.copy_from_slice(&start.to_le_bytes());
        }
    }
    image
}

/// The index `data[0]` of the rom target gives `game`.
fn pick(game: Game) -> u8 {
    let i = Game::ALL
        .iter()
        .chain(Game::OURS)
        .position(|&g| g == game)
        .expect("a game of ALE or ours");
    u8::try_from(i).expect("fewer than 256 games")
}

fn rom_seed(game: Game, settings: u8, image: &[u8]) -> Vec<u8> {
    let mut seed = vec![pick(game), settings];
    seed.extend_from_slice(image);
    seed
}

/// The committed seeds of the rom target, as this build generates them: our Catch ROM
/// (`fixtures/roms/catch.bin`) as itself and renamed, and [`frame_loop`] images of the
/// schemes a synthetic image can exercise (2K, F8, F6 with a Superchip) under the
/// names of games whose rules and console properties they then get.
fn generated_rom_seeds() -> Vec<(String, Vec<u8>)> {
    let catch_path = dqn_tests::workspace_root().join("fixtures/roms/catch.bin");
    let catch = fs::read(&catch_path).unwrap_or_else(|e| panic!("{}: {e}", catch_path.display()));
    // Settings byte: frame skip - 1 (bits 6-7), sticky actions (bit 5), difficulty
    // (bits 3-4) and mode (bits 0-2) as indices into the game's lists. The modes stay
    // the default: these loops ignore SELECT, so asking for a mode fails (correctly).
    vec![
        ("catch".to_string(), rom_seed(Game::Catch, 0x00, &catch)),
        // Identified as Catch by its MD5; a mutation of it is taken for Space Invaders.
        (
            "catch-sticky-skip-3-named-space_invaders".to_string(),
            rom_seed(Game::SpaceInvaders, 0xa8, &catch),
        ),
        (
            "frame-loop-2k-as-pong".to_string(),
            rom_seed(Game::Pong, 0x00, &frame_loop(0, 0, false)),
        ),
        (
            "frame-loop-f8-as-breakout-paddles".to_string(),
            rom_seed(Game::Breakout, 0x68, &frame_loop(2, 0x1ff8, false)),
        ),
        (
            "frame-loop-f6sc-as-boxing".to_string(),
            rom_seed(Game::Boxing, 0x10, &frame_loop(4, 0x1ff6, true)),
        ),
    ]
}

/// Atari's ROMs from `ATARI_ROM_DIR` (never committed): the first, by name, of each
/// bankswitching scheme, each under its own game. `None` without ROMs outside CI.
fn atari_rom_seeds() -> Option<Vec<(String, Vec<u8>)>> {
    let dir = dqn_tests::rom_dir("fuzz_smoke rom")?;
    let mut paths: Vec<PathBuf> = fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "bin"))
        .collect();
    paths.sort();
    let mut schemes = Vec::new();
    let mut seeds = Vec::new();
    for p in paths {
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let Some(game) = Game::from_name(&stem) else {
            continue;
        };
        let bytes = fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let Ok(scheme) = detect::detect(&bytes, &md5(&bytes)) else {
            continue;
        };
        if schemes.contains(&scheme) {
            continue;
        }
        schemes.push(scheme);
        seeds.push((format!("{stem}.bin"), rom_seed(game, 0x00, &bytes)));
    }
    assert!(
        seeds.len() >= 5,
        "{}: only {} bankswitching schemes among the ROMs",
        dir.display(),
        seeds.len()
    );
    Some(seeds)
}

#[test]
fn rom_bytes_through_the_console_and_the_environment() {
    let mut seeds = committed_seeds("rom", &generated_rom_seeds());
    seeds.extend(atari_rom_seeds().unwrap_or_default());
    assert_seeds_reach_deep("rom", targets::rom, &seeds);
    let budget = Budget {
        min: 40,
        seconds: 20,
    };
    let reached = smoke("rom", targets::rom, &seeds, budget);
    assert!(reached[2] > seeds.len(), "no mutated image played");
}

/// The network files our own code writes, which load (too large to commit).
fn network_seeds() -> Vec<(String, Vec<u8>)> {
    // Built in place on the heap: the test thread's stack would not hold them.
    let mut p = boxed::<Nips2013Params>(());
    p.init(7, 3).unwrap();
    let mut q = boxed::<Nature2015Params>(());
    q.init(8, 18).unwrap();
    let (nips, nature) = (
        std_host::checkpoint::network_bytes(&p, Stored::F32),
        std_host::checkpoint::network_bytes(&q, Stored::F32),
    );
    vec![
        ("nips2013-3-actions.safetensors".to_string(), nips),
        ("nature2015-18-actions.safetensors".to_string(), nature),
    ]
}

/// A small f32 file from our writer: `out.weight` and `out.bias` of the output layer of
/// a 3-action network, nothing else.
fn out_layer_seed() -> Vec<u8> {
    let w = vec![0.5f32; 3 * 256];
    let b = [0.25f32, -1.0, 3.0];
    let tensors = [
        F32Tensor {
            name: "out.weight",
            shape: [3, 256, 0, 0],
            rank: 2,
            data: &w,
        },
        F32Tensor {
            name: "out.bias",
            shape: [3, 0, 0, 0],
            rank: 1,
            data: &b,
        },
    ];
    let mut buf = vec![0u8; 16 << 10];
    let n = write(&mut buf, &tensors, Stored::F32).unwrap();
    buf.truncate(n);
    buf
}

/// A file as another writer might make it, which our writer cannot: metadata, and one
/// tensor of each other dtype the accessors read (bf16 1, -1, NaN and a subnormal; f16
/// 1, infinity and a subnormal; an i64 scalar; an empty u8; f64), under names the
/// networks look up, so loading meets a wrong dtype.
fn mixed_dtypes_seed() -> Vec<u8> {
    let header = concat!(
        r#"{"__metadata__":{"format":"pt"},"#,
        r#""conv1.bias":{"dtype":"BF16","shape":[2,2],"data_offsets":[0,8]},"#,
        r#""conv2.bias":{"dtype":"F16","shape":[3],"data_offsets":[8,14]},"#,
        r#""x":{"dtype":"I64","shape":[],"data_offsets":[14,22]},"#,
        r#""m.out.bias":{"dtype":"U8","shape":[0],"data_offsets":[22,22]},"#,
        r#""out.bias":{"dtype":"F64","shape":[2],"data_offsets":[22,38]}}"#
    );
    let mut file = (header.len() as u64).to_le_bytes().to_vec();
    file.extend_from_slice(header.as_bytes());
    for bf16 in [0x3f80u16, 0xbf80, 0x7fc0, 0x0001] {
        file.extend(bf16.to_le_bytes());
    }
    for f16 in [0x3c00u16, 0x7c00, 0x0001] {
        file.extend(f16.to_le_bytes());
    }
    file.extend((-5i64).to_le_bytes());
    for f in [1.5f64, -2.25] {
        file.extend(f.to_le_bytes());
    }
    file
}

#[test]
fn safetensors_parsing_and_loading_into_params() {
    let generated = [
        ("mixed-dtypes.safetensors".to_string(), mixed_dtypes_seed()),
        ("out-layer-f32.safetensors".to_string(), out_layer_seed()),
    ];
    let mut seeds = committed_seeds("safetensors", &generated);
    for (name, bytes) in &seeds {
        assert_eq!(
            targets::safetensors(bytes),
            Reached::Parsed,
            "seed {name} of the safetensors target no longer parses"
        );
    }
    let networks = network_seeds();
    assert_seeds_reach_deep("safetensors", targets::safetensors, &networks);
    seeds.extend(networks);
    let budget = Budget {
        min: 300,
        seconds: 15,
    };
    let reached = smoke("safetensors", targets::safetensors, &seeds, budget);
    assert!(reached[2] > 2, "no mutated network loaded");
}

/// The seeds of the checkpoint target as this build writes them: the bench
/// checkpoint's `state.json` (format 2, with its digest), and the same as format 1.
fn checkpoint_seeds() -> Vec<(String, Vec<u8>)> {
    let seed = targets::checkpoint_seed();
    let text = String::from_utf8(seed[1..].to_vec()).unwrap();
    let old = text.replacen("\"format\": 2", "\"format\": 1", 1);
    assert_ne!(old, text, "state.json has no \"format\": 2");
    let mut format_1 = vec![1u8];
    format_1.extend(old.into_bytes());
    vec![
        ("format-2-state.json".to_string(), seed),
        ("format-1-state.json".to_string(), format_1),
    ]
}

#[test]
fn checkpoint_manifests_read_back_as_a_resume_does() {
    let seeds = committed_seeds("checkpoint", &checkpoint_seeds());
    assert_seeds_reach_deep("checkpoint", targets::checkpoint, &seeds);
    let budget = Budget {
        min: 200,
        seconds: 15,
    };
    let reached = smoke("checkpoint", targets::checkpoint, &seeds, budget);
    assert!(reached[2] > seeds.len(), "no mutated checkpoint loaded");
}
