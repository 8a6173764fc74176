//! The bodies of the fuzz targets: bytes from a fuzzer into the code that reads
//! untrusted input, where any input must give a value or an error, never a panic
//! (DESIGN.md: "No panics reachable from input").
//!
//! - [`rom`]: cartridge bytes through detection, the console and the ALE environment
//!   (a reset, then a few hundred frames of play);
//! - [`safetensors`]: the safetensors parser, every accessor of a tensor, and loading
//!   into both networks' parameters (with a save-and-reload round trip);
//! - [`checkpoint`]: `state.json` read back as `train --resume` reads it, next to the
//!   other files of a real checkpoint this module writes once.
//!
//! Each is a plain function so that two drivers share it: `cargo +nightly fuzz run
//! <target>` (libFuzzer, `fuzz_targets/*.rs`) and the stable smoke run
//! (`tests/fuzz_smoke.rs`, which includes this file as a module). Each returns how far
//! the input got ([`Reached`]): the smoke run checks that the seeds still reach the
//! deepest code, so a seed gone stale fails instead of fuzzing nothing.

use std::cell::RefCell;
use std::fs;
use std::path::{Path, PathBuf};

use dqn_core::ale::{Config, Game, Rom};
use dqn_core::emu::cart::detect;
use dqn_core::learn::agent::{AgentState, Counters};
use dqn_core::learn::net::safetensors::{SafeTensors, Stored};
use dqn_core::learn::net::{Nature2015, Nips2013, Params, tensor_specs};
use dqn_core::learn::net::{Nature2015Params, Nips2013Params, Nips2013Trainer};
use dqn_core::learn::preprocess::FRAME_LEN;
use dqn_core::learn::replay::{MIN_CAPACITY, ReplayMemory, Step};
use dqn_core::util::in_place::boxed;
use dqn_core::util::md5::md5;
use std_host::args::PrecisionArg;
use std_host::checkpoint::{self, SaveRequest};
use std_host::train::{Preset, RunConfig, Source, check_manifest};

/// How far an input got through a target, deepest last.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Reached {
    /// Refused at the first check (too short, bad framing, unreadable JSON).
    Refused,
    /// Parsed, then refused further in.
    Parsed,
    /// Accepted all the way: an environment that played, a network that loaded and
    /// round-tripped, a checkpoint whose networks and replay memory loaded.
    Loaded,
}

/// Agent steps played on an environment that built.
pub const ROM_STEPS: u32 = 300;

/// Game `pick` (modulo their number) of ALE's games then ours.
fn game(pick: u8) -> Game {
    let i = usize::from(pick) % (Game::ALL.len() + Game::OURS.len());
    Game::ALL
        .get(i)
        .copied()
        .unwrap_or_else(|| Game::OURS[i - Game::ALL.len()])
}

/// `data[0]` picks the game ([`Game::ALL`], then [`Game::OURS`]), `data[1]` the settings
/// (mode, difficulty, sticky actions, frame skip), the rest is the cartridge image.
/// The image is identified under the game's name, so a random image gets that game's
/// console properties and rules, as a renamed ROM would.
pub fn rom(data: &[u8]) -> Reached {
    let [pick, settings, image @ ..] = data else {
        return Reached::Refused;
    };
    let game = game(*pick);
    // Detection on its own, as `Cart::new` calls it, with and without the MD5 override.
    let digest = md5(image);
    let _ = detect::detect(image, &digest);
    let _ = detect::detect_by_content(image);

    let Ok(rom) = Rom::identify(image, game.name()) else {
        return Reached::Refused;
    };
    let spec = rom.game().spec();
    let pick_from = |list: &[u32], bits: u8| {
        (bits != 0 && !list.is_empty()).then(|| list[usize::from(bits) % list.len()])
    };
    let config = Config {
        frame_skip: u32::from(settings >> 6) + 1,
        repeat_action_probability: if settings & 0x20 != 0 { 0.25 } else { 0.0 },
        random_seed: u32::from(*settings),
        mode: pick_from(spec.modes, settings & 0x07),
        difficulty: pick_from(spec.difficulties, (settings >> 3) & 0x03),
        max_num_frames_per_episode: 200,
        ..Config::default()
    };
    let Ok(mut env) = rom.env(config) else {
        return Reached::Parsed;
    };
    // The configured mode and difficulty take effect from this reset on.
    if env.reset().is_err() {
        return Reached::Parsed;
    }
    let actions = env.minimal_action_set();
    let mut grey = [0u8; dqn_core::ale::SCREEN_PIXELS];
    for step in 0..ROM_STEPS {
        // Actions from the image's digest: deterministic, different per image.
        let a = actions[(usize::from(digest[step as usize % 16]) + step as usize) % actions.len()];
        env.act(a);
        if env.game_over() && env.reset().is_err() {
            return Reached::Parsed;
        }
    }
    env.screen_grayscale(&mut grey);
    let _ = (env.lives(), env.ram(), env.screen_height());
    Reached::Loaded
}

/// Every tensor name either network has, and the optimizer's.
fn tensor_names() -> Vec<String> {
    let mut names: Vec<String> = tensor_specs::<Nature2015>(18)
        .iter()
        .chain(tensor_specs::<Nips2013>(18).iter())
        .map(|s| s.name.to_string())
        .collect();
    let moments: Vec<String> = names
        .iter()
        .flat_map(|n| [format!("m.{n}"), format!("v.{n}")])
        .collect();
    names.extend(moments);
    names.extend(["__metadata__".to_string(), "x".to_string(), String::new()]);
    names.sort();
    names.dedup();
    names
}

struct Networks {
    names: Vec<String>,
    nips: [Box<Nips2013Params>; 2],
    nature: [Box<Nature2015Params>; 2],
}

thread_local! {
    static NETWORKS: RefCell<Option<Networks>> = const { RefCell::new(None) };
}

/// The safetensors bytes: parsed, every known tensor read through every accessor, then
/// loaded into both architectures' parameters as `eval`, `play` and `train` load them.
/// A network that loads is saved and loaded again and must come back bit for bit.
pub fn safetensors(data: &[u8]) -> Reached {
    let Ok(st) = SafeTensors::parse(data) else {
        return Reached::Refused;
    };
    NETWORKS.with(|cell| {
        let mut cell = cell.borrow_mut();
        let nets = cell.get_or_insert_with(|| {
            // Built in place: the parameters are too big for a thread's stack.
            Networks {
                names: tensor_names(),
                nips: [boxed(()), boxed(())],
                nature: [boxed(()), boxed(())],
            }
        });
        for name in &nets.names {
            let Ok(Some(t)) = st.find(name) else {
                continue;
            };
            let n = t.numel();
            assert_eq!(
                t.shape().iter().product::<usize>(),
                n,
                "{name}: the shape disagrees with the element count"
            );
            for i in [0, n.saturating_sub(1), n, n + 1, usize::MAX / 2, usize::MAX] {
                assert_eq!(
                    t.get_f64(i).is_some(),
                    i < n,
                    "{name}: get_f64({i}) of {n} elements"
                );
            }
            if t.check_float("fuzz").is_ok() {
                let mut values = vec![0f32; n];
                t.read_f32(&mut values)
                    .expect("a float tensor reads into as many values as it has");
            }
        }
        let [a, b] = &mut nets.nips;
        let nips = load_and_round_trip(data, a, b);
        let [a, b] = &mut nets.nature;
        let nature = load_and_round_trip(data, a, b);
        nips.max(nature)
    })
}

fn load_and_round_trip<A: dqn_core::learn::net::Arch, const P: usize>(
    data: &[u8],
    params: &mut Params<A, P>,
    again: &mut Params<A, P>,
) -> Reached {
    if checkpoint::load_network(data, Path::new("fuzz.safetensors"), params).is_err() {
        return Reached::Parsed;
    }
    let mut out = vec![0u8; params.safetensors_len(Stored::F32)];
    let n = params
        .save_safetensors(&mut out, Stored::F32)
        .expect("a loaded network saves");
    again
        .load_safetensors(&out[..n])
        .expect("a saved network loads");
    assert_eq!(params.n_actions(), again.n_actions());
    let same = params
        .flat()
        .iter()
        .zip(again.flat().iter())
        .all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same, "a network saved and loaded again changed");
    Reached::Loaded
}

/// The checkpoint the [`checkpoint`] target reads: written once per process by
/// [`checkpoint::save`] from a fixed network, replay memory and Catch run
/// configuration, into a fresh temporary run directory.
struct Bench {
    run: PathBuf,
    dir: PathBuf,
    trainer: Box<Nips2013Trainer>,
    storage: Vec<u8>,
    rom_md5: String,
}

impl Drop for Bench {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.run);
    }
}

/// Slots of the bench checkpoint's replay memory.
const REPLAY_CAPACITY: usize = MIN_CAPACITY + 3;
const CHECKPOINT_NAME: &str = "step-0000000007";
const GAME: Game = Game::Catch;

thread_local! {
    static BENCH: RefCell<Option<Bench>> = const { RefCell::new(None) };
}

fn run_config() -> RunConfig {
    let mut c = RunConfig::preset(Preset::Catch, GAME);
    c.replay_size = REPLAY_CAPACITY;
    c.learning_starts = 4;
    c.batch_size = 2;
    // The preset's precision is the machine's best; the seeds must not depend on it.
    c.precision = PrecisionArg::F32;
    c
}

fn bench() -> Bench {
    let run = std::env::temp_dir().join(format!(
        "dqn-fuzz-checkpoint-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = fs::remove_dir_all(&run);
    let config = run_config();
    let mut trainer = boxed::<Nips2013Trainer>(config.train_config());
    trainer
        .init(1, GAME.spec().minimal_actions.len())
        .expect("initialising the bench network");
    let mut storage = vec![0u8; ReplayMemory::bytes_for(REPLAY_CAPACITY)];
    let mut replay = ReplayMemory::new(&mut storage, REPLAY_CAPACITY).expect("bench replay");
    for i in 0..REPLAY_CAPACITY + 2 {
        let frame = [i as u8; FRAME_LEN];
        replay.push(&Step {
            frame: &frame,
            action: (i % 3) as u8,
            reward: (i % 2) as f32,
            terminal: i % 5 == 4,
            start: i % 5 == 0,
        });
    }
    let rom_md5 = "0123456789abcdef0123456789abcdef".to_string();
    let req = SaveRequest {
        arch: "nips2013",
        game: GAME.name(),
        rom_md5: &rom_md5,
        state: AgentState {
            counters: Counters {
                steps: 7,
                frames: 28,
                episodes: 1,
                updates: 3,
            },
            rng_key: *b"fuzz rng key 16b",
        },
        resumable: true,
        config: serde_json::to_value(run_config()).expect("the run configuration as JSON"),
        eval_mean_score: None,
    };
    let dir = checkpoint::save(
        &run.join("checkpoints"),
        CHECKPOINT_NAME,
        &trainer,
        Some(&replay),
        &req,
        2,
    )
    .expect("writing the bench checkpoint");
    Bench {
        run,
        dir,
        trainer,
        storage,
        rom_md5,
    }
}

/// The seed the checkpoint target starts from: flags 0 and the `state.json` the bench
/// checkpoint was written with (`fuzz/seeds/checkpoint/format-2-state.json`).
pub fn checkpoint_seed() -> Vec<u8> {
    BENCH.with(|cell| {
        let mut cell = cell.borrow_mut();
        let b = cell.get_or_insert_with(bench);
        let mut seed = vec![0u8];
        seed.extend(fs::read(b.dir.join("state.json")).expect("reading the bench state.json"));
        seed
    })
}

/// `data[0]` is flags (bit 0: no `state.digest`, as a format-1 checkpoint; bit 1: a
/// wrong one), the rest `state.json`, written into the bench checkpoint in place of
/// its own. Then everything `train --resume` does with a checkpoint before it trains:
/// the manifest, the counters, the run configuration and its validation, the checks
/// against the run, the networks and optimizer moments, the replay memory.
pub fn checkpoint(data: &[u8]) -> Reached {
    let [flags, json @ ..] = data else {
        return Reached::Refused;
    };
    BENCH.with(|cell| {
        let mut cell = cell.borrow_mut();
        let b = cell.get_or_insert_with(bench);
        let digest_path = b.dir.join("state.digest");
        fs::write(b.dir.join("state.json"), json).expect("writing state.json");
        if flags & 1 != 0 {
            let _ = fs::remove_file(&digest_path);
        } else {
            let mut d = checkpoint::digest(json);
            if flags & 2 != 0 {
                d.replace_range(..1, if d.starts_with('0') { "1" } else { "0" });
            }
            fs::write(&digest_path, d).expect("writing state.digest");
        }
        // As eval/play find it from the run directory, then as train --resume reads it.
        let _ = checkpoint::resolve(&b.run);
        let Ok(m) = checkpoint::read_manifest(&b.dir, checkpoint::Needed::Everything) else {
            return Reached::Refused;
        };
        let _ = m.agent_state();
        if let Ok(c) = serde_json::from_value::<RunConfig>(m.config.clone())
            && c.validate(Source::File(&b.dir.join("state.json"))).is_ok()
        {
            let _ = (c.train_config(), c.agent_config(), c.optimizer());
            let _ = c.eval_config(0.05, Some(c.eval_steps), 1);
        }
        let n_actions = GAME.spec().minimal_actions.len();
        if check_manifest(&m, &b.dir, "nips2013", GAME.name(), n_actions, &b.rom_md5).is_err() {
            return Reached::Parsed;
        }
        if checkpoint::load_trainer(&b.dir, &m, &mut b.trainer).is_err() {
            return Reached::Parsed;
        }
        // train --resume restores the replay memory only at the run's capacity.
        let Some(info) = m.replay.filter(|i| i.capacity == REPLAY_CAPACITY) else {
            return Reached::Parsed;
        };
        let Ok(mut r) = ReplayMemory::restore(&mut b.storage, info.capacity, info.cursor, info.len)
        else {
            return Reached::Parsed;
        };
        if checkpoint::load_replay(&b.dir, &m, &mut r).is_err() {
            return Reached::Parsed;
        }
        Reached::Loaded
    })
}
