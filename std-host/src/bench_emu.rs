//! `std-host bench emu`: emulated frames per second. The workload is the one
//! `fixtures/ale/bench.py` gives ale-py: actions of the game's minimal set, each held for
//! 1..=16 `act`s of `--frame-skip` frames, no sticky actions, a reset whenever a game
//! ends. As `bench.py` does for ale-py, the clock starts once the environment is built
//! (ALE's `loadROM`, with its first reset), and the frames counted are those of
//! `getFrameNumber` meanwhile: the frames `act` emulated (a reset's are not), whether or
//! not their screen was drawn. `--phi` says which screens are drawn: every frame's (as
//! ALE does), or only those the preprocessing reads (the last of each skip for
//! `nips2013`, the last two for `nature2015`'s max-pool, none for a RAM-only agent). For
//! a preprocessing's (`nips2013`, `nature2015`) the greyscale screen is also read after
//! every `act`, as `bench.py --read-screen` reads ale-py's.
//!
//! `--envs N` steps N environments (the `i`th with the action sequence of seed `i`) on
//! as many threads as there are cores, each environment emulating `--frames` frames; the
//! rate is all their frames over the wall time from when all of them are built. An
//! environment's run depends only on its seed, so each one ends exactly as it does alone
//! (`run_env`).

use crate::error::{Result, ResultExt};
use crate::rom;
use clap::{Args, ValueEnum};
use dqn_core::ale::Rom;
use dqn_core::ale::env::Config;
use dqn_core::ale::env::Env;
use dqn_core::ale::screen::SCREEN_PIXELS;
use dqn_core::emu::console::Console;
use dqn_core::util::md5::md5;
use rand_core::{RngCore, SeedableRng};
use rand_xorshift::XorShiftRng;
use std::sync::Barrier;
use std::time::{Duration, Instant};

/// Which screens of a frame skip are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ScreensRead {
    /// Every frame's, as ALE draws them.
    EveryFrame,
    /// The last frame's of each skip (the paper's phi).
    Nips2013,
    /// The last two frames' of each skip (Nature's max-pool).
    Nature2015,
    /// None: a RAM-only agent.
    RamOnly,
}

impl ScreensRead {
    /// How many of the last frames of a skip of `frame_skip` are drawn.
    pub fn drawn(self, frame_skip: u32) -> u32 {
        match self {
            ScreensRead::EveryFrame => frame_skip,
            ScreensRead::Nips2013 => 1,
            ScreensRead::Nature2015 => 2,
            ScreensRead::RamOnly => 0,
        }
    }
}

#[derive(Args, Debug)]
pub struct EmuBenchArgs {
    /// ROM file, or a game name looked up in $ATARI_ROM_DIR and ale-py's ROMs.
    #[arg(long)]
    rom: String,
    /// Play a ROM named after a game whose MD5 it does not have with that game's rules.
    #[arg(long)]
    force_game: bool,
    /// Frames per run (per environment).
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..))]
    frames: u64,
    /// Frames per `act`, the action repeated.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    frame_skip: u32,
    /// Which screens are drawn: every frame's, or only those this preprocessing reads.
    #[arg(long, value_enum, default_value_t = ScreensRead::EveryFrame)]
    phi: ScreensRead,
    /// Environments stepped at once, spread over the cores.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4096))]
    envs: u32,
    /// Runs; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    runs: u32,
    /// Print one JSON line `{"rom", "frames", "frame_skip", "fps"}` (and `envs` when
    /// more than one).
    #[arg(long)]
    json: bool,
}

/// How one environment's run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EnvRun {
    /// Frames emulated by `act` (`getFrameNumber`).
    pub frames: u64,
    /// Every `act`'s reward, summed.
    pub reward: i64,
    /// Games ended.
    pub games: u64,
    /// MD5 of the RAM and the screen at the end.
    pub digest: [u8; 16],
}

/// An environment of the benchmark, built (ALE's `loadROM`, with its first reset) before
/// the clock starts, as `bench.py` builds ale-py's.
pub type BenchEnv<'rom> = Env<Console<'rom>>;

/// Builds the environment [`play`] steps: no sticky actions, `frame_skip` frames an `act`.
pub fn start_env<'rom>(rom: &Rom<'rom>, frame_skip: u32) -> Result<BenchEnv<'rom>> {
    let config = Config {
        repeat_action_probability: 0.0,
        frame_skip,
        ..Config::default()
    };
    Ok(rom.env(config)?)
}

/// `frames` frames of the workload on `env` with the action sequence of `seed`, drawing
/// the screens `phi` reads. The frames counted are those of `env.frame_number()` (ALE's
/// `getFrameNumber`, as `bench.py` counts them).
pub fn play(
    env: &mut BenchEnv<'_>,
    frame_skip: u32,
    phi: ScreensRead,
    seed: u64,
    frames: u64,
) -> Result<EnvRun> {
    let minimal = env.minimal_action_set();
    let drawn = phi.drawn(frame_skip);
    let mut rng = XorShiftRng::seed_from_u64(0x2600 + seed);
    let mut run = EnvRun {
        frames: 0,
        reward: 0,
        games: 0,
        digest: [0; 16],
    };
    let read_screen = matches!(phi, ScreensRead::Nips2013 | ScreensRead::Nature2015);
    let mut grey = Box::new([0u8; SCREEN_PIXELS]);
    let first = env.frame_number();
    while run.frames < frames {
        let action = minimal[rng.next_u32() as usize % minimal.len()];
        let hold = 1 + rng.next_u32() % 16;
        for _ in 0..hold {
            if run.frames >= frames {
                break;
            }
            run.reward += i64::from(env.act_drawing_last(action, drawn));
            if read_screen {
                env.screen_grayscale(&mut grey);
                std::hint::black_box(&grey);
            }
            if env.game_over() {
                run.games += 1;
                env.reset()?;
            }
            run.frames = env.frame_number() - first;
        }
    }
    let mut end = env.ram().to_vec();
    // Undrawn, the screen holds no picture (RAM-only), so only what was drawn counts.
    if drawn > 0 {
        end.extend_from_slice(env.screen());
    }
    run.digest = md5(&end);
    Ok(run)
}

/// One environment of the benchmark alone: built, then [`play`]ed.
pub fn run_env(
    rom: &Rom<'_>,
    frame_skip: u32,
    phi: ScreensRead,
    seed: u64,
    frames: u64,
) -> Result<EnvRun> {
    play(
        &mut start_env(rom, frame_skip)?,
        frame_skip,
        phi,
        seed,
        frames,
    )
}

/// Runs `envs` environments (seeds `0..envs`) over `threads` threads, environment `i` on
/// thread `i % threads`; the runs in seed order, and the wall time from when every
/// environment has been built to when the last one is done.
pub fn run_envs(
    rom: &Rom<'_>,
    frame_skip: u32,
    phi: ScreensRead,
    envs: u32,
    frames: u64,
    threads: usize,
) -> Result<(Vec<EnvRun>, Duration)> {
    let envs = envs as usize;
    let workers = threads.clamp(1, envs);
    // The workers and this thread: the clock starts once all have arrived.
    let built = Barrier::new(workers + 1);
    let mut runs: Vec<Option<Result<EnvRun>>> = (0..envs).map(|_| None).collect();
    let elapsed = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let built = &built;
                scope.spawn(move || {
                    let mine: Vec<_> = (w..envs)
                        .step_by(workers)
                        .map(|i| (i, start_env(rom, frame_skip)))
                        .collect();
                    built.wait();
                    mine.into_iter()
                        .map(|(i, env)| {
                            let run = env.and_then(|mut env| {
                                play(&mut env, frame_skip, phi, i as u64, frames)
                            });
                            (i, run)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        built.wait();
        let start = Instant::now();
        for h in handles {
            for (i, r) in h.join().expect("a benchmark thread panicked") {
                runs[i] = Some(r);
            }
        }
        start.elapsed()
    });
    let runs = runs
        .into_iter()
        .map(|r| r.expect("every environment is run"))
        .collect::<Result<Vec<_>>>()?;
    Ok((runs, elapsed))
}

pub fn run(args: EmuBenchArgs) -> Result<()> {
    let rom = rom::load(&args.rom)?;
    let path = rom.path.display().to_string();
    let identified = rom::identify(&rom.bytes, &rom.stem(), &path, args.force_game)?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut fps = Vec::new();
    for _ in 0..args.runs {
        let (runs, elapsed) = run_envs(
            &identified,
            args.frame_skip,
            args.phi,
            args.envs,
            args.frames,
            threads,
        )
        .with_context(|| format!("ROM {}", rom.path.display()))?;
        let frames: u64 = runs.iter().map(|r| r.frames).sum();
        fps.push(frames as f64 / elapsed.as_secs_f64());
    }
    fps.sort_by(f64::total_cmp);
    let median = fps[fps.len() / 2];
    let frames = args.frames * u64::from(args.envs);
    if args.json {
        let envs = if args.envs > 1 {
            format!(", \"envs\": {}", args.envs)
        } else {
            String::new()
        };
        println!(
            "{{\"rom\": \"{}\", \"frames\": {frames}, \"frame_skip\": {}{envs}, \"fps\": {median:.1}}}",
            rom.stem(),
            args.frame_skip,
        );
    } else {
        println!(
            "{}: {median:.0} frames/s (median of {} runs of {frames} frames, {} environment(s), frame skip {}, screens drawn: {:?})",
            rom.stem(),
            args.runs,
            args.envs,
            args.frame_skip,
            args.phi,
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Environments stepped together on several threads end exactly as each alone.
    #[test]
    fn parallel_environments_end_as_single_runs() {
        let rom = crate::rom::built_in();
        let identified = Rom::identify(&rom.bytes, &rom.stem()).unwrap();
        for phi in [ScreensRead::EveryFrame, ScreensRead::Nature2015] {
            let (together, _) = run_envs(&identified, 4, phi, 5, 3_000, 3).unwrap();
            for (seed, got) in together.iter().enumerate() {
                let alone = run_env(&identified, 4, phi, seed as u64, 3_000).unwrap();
                assert_eq!(*got, alone, "environment {seed}, {phi:?}");
                assert!(got.frames >= 3_000 && got.games > 0, "{got:?}");
            }
            assert_ne!(together[0].digest, together[1].digest, "seeds differ");
        }
    }
}
