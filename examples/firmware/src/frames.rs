//! Catch through the golden action sequences, step by step against ale-py's digests, as
//! `tests/ale_parity.rs` replays them on the desktop: sticky actions off, a reset after
//! every game over, every field of every step compared.

use core::fmt;

use dqn_core::ale::action::Action;
use dqn_core::ale::env::{Config, Env};
use dqn_core::ale::machine::Machine;
use dqn_core::ale::{EnvError, LoadError, Rom};

use crate::{Ticks, say};

const ROM: &[u8] = include_bytes!("../../../fixtures/roms/catch.bin");

/// The golden sequences: name, actions (ASCII ids), ale-py's digest.
pub const SEQUENCES: [(&str, &[u8], &[u8]); 2] = [
    (
        "catch.fs1",
        include_bytes!("../../../fixtures/ale/golden/catch.fs1.actions"),
        include_bytes!("../../../fixtures/ale/golden/catch.fs1.digest"),
    ),
    (
        "catch.fs4",
        include_bytes!("../../../fixtures/ale/golden/catch.fs4.actions"),
        include_bytes!("../../../fixtures/ale/golden/catch.fs4.digest"),
    ),
];

/// Digest v1: a 20-byte header, then 29 bytes per step (`fixtures/ale/README.md`).
const HEADER: usize = 20;
const RECORD: usize = 29;

/// Why a sequence failed.
#[derive(Clone, Copy, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Failure {
    Load(LoadError),
    Reset(EnvError),
    /// A fixture file is not what its format says.
    Fixture(&'static str),
    /// This step differs from ale-py's digest.
    Step(usize),
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Load(e) => write!(f, "Catch does not load: {e}"),
            Failure::Reset(e) => write!(f, "reset: {e}"),
            Failure::Fixture(what) => write!(f, "bad fixture: {what}"),
            Failure::Step(step) => write!(f, "step {step} differs from ale-py's digest"),
        }
    }
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn le_u64(b: &[u8], at: usize) -> u64 {
    u64::from(le_u32(b, at)) | (u64::from(le_u32(b, at + 4)) << 32)
}

/// One step as the digest file stores it.
#[derive(Clone, Copy, PartialEq, Eq)]
struct StepDigest {
    screen: u64,
    ram: u64,
    reward: i32,
    game_over: u8,
    lives: i32,
    frame: u32,
}

impl StepDigest {
    fn of<M: Machine>(env: &Env<M>, reward: i32) -> Self {
        StepDigest {
            screen: fnv1a64(env.screen()),
            ram: fnv1a64(env.ram()),
            reward,
            game_over: u8::from(env.game_over()),
            lives: env.lives(),
            frame: env.episode_frame_number() as u32,
        }
    }

    fn parse(r: &[u8]) -> Self {
        StepDigest {
            screen: le_u64(r, 0),
            ram: le_u64(r, 8),
            reward: le_u32(r, 16) as i32,
            game_over: r[20],
            lives: le_u32(r, 21) as i32,
            frame: le_u32(r, 25),
        }
    }
}

fn parse_id(token: &[u8]) -> Option<Action> {
    let text = core::str::from_utf8(token).ok()?;
    Action::from_id(text.parse().ok()?).ok()
}

/// Replays one sequence, printing every step's digest; the number of steps, or why not.
/// Times the construction of the environment and the steps' frames (resets excluded).
pub fn check(clock: &Ticks, name: &str, actions: &[u8], digest: &[u8]) -> Result<usize, Failure> {
    if digest.len() < HEADER || &digest[..8] != b"ALEDIGST" || le_u32(digest, 8) != 1 {
        return Err(Failure::Fixture("not an ALE digest v1"));
    }
    let steps = le_u32(digest, 12) as usize;
    let frame_skip = le_u32(digest, 16);
    if digest.len() != HEADER + steps * RECORD {
        return Err(Failure::Fixture("truncated digest"));
    }
    let config = Config {
        frame_skip,
        repeat_action_probability: 0.0,
        ..Config::default()
    };
    let t = clock.now();
    let mut env = Rom::identify(ROM, "catch")
        .and_then(|r| r.env(config))
        .map_err(Failure::Load)?;
    say!("ticks load 1 {}", clock.since(t));

    let ids = actions
        .split(u8::is_ascii_whitespace)
        .filter(|t| !t.is_empty());
    let mut done = 0;
    // Each step is timed on its own, well within one wrap of the counter.
    let (mut frames, mut ticks) = (0u64, 0u64);
    for (step, (id, want)) in ids.zip(digest[HEADER..].chunks_exact(RECORD)).enumerate() {
        let action = parse_id(id).ok_or(Failure::Fixture("an action id is not 0..17"))?;
        let before = env.episode_frame_number();
        let t = clock.now();
        let reward = env.act(action);
        ticks += u64::from(clock.since(t));
        frames += env.episode_frame_number() - before;
        let got = StepDigest::of(&env, reward);
        say!(
            "d {} {} {:016x} {:016x} {} {} {} {}",
            name,
            step,
            got.screen,
            got.ram,
            got.reward,
            got.game_over,
            got.lives,
            got.frame
        );
        if got != StepDigest::parse(want) {
            return Err(Failure::Step(step));
        }
        if env.game_over() {
            env.reset().map_err(Failure::Reset)?;
        }
        done += 1;
    }
    if done != steps {
        return Err(Failure::Fixture("fewer actions than digest records"));
    }
    say!("ticks frame {} {}", frames, ticks);
    Ok(done)
}
