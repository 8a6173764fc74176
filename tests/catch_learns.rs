//! DQN learns Catch, the game built into `std-host` (`fixtures/roms/catch.asm`), in a
//! few minutes on two cores.
//!
//! `std-host train`'s code runs exactly what `std-host train` does with no flags: the
//! `catch` preset (the paper's network, preprocessing, RMSProp and one update per step,
//! for 10,000 agent steps with a replay memory of all of them and epsilon annealed over
//! the first 5,000), seed 0, one thread, so the run is deterministic on a given machine
//! and is the one a new user sees. `std-host eval`'s code then
//! plays the trained network greedily (epsilon 0) and a uniformly random policy
//! (epsilon 1) on the same games, and the greedy score must be far above the random one.
//! Uniformly random play catches about one ball before its third miss; the trained agent
//! catches dozens. The same holds in both precisions: f32, and bf16 (products on bf16
//! operands with f32 sums; its two threads share every layer).
//!
//! Needs no ROM directory. Takes about two minutes per precision in release mode on two
//! cores.

use std::path::{Path, PathBuf};
use std::time::Instant;

use std_host::args::PrecisionArg;
use std_host::eval::{EvalArgs, evaluate};
use std_host::train::{Preset, TrainArgs, train};

/// Games of each evaluation.
const EVAL_GAMES: u64 = 10;

fn run_dir(precision: PrecisionArg) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "dqn-catch-learns-{precision:?}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Plays the run's final network with the given epsilon; (mean, best, games).
fn play(run: &Path, epsilon: f64, precision: PrecisionArg) -> (f64, i64, u64) {
    let report = evaluate(&EvalArgs {
        episodes: Some(EVAL_GAMES),
        epsilon,
        seed: 1234,
        precision: Some(precision),
        ..EvalArgs::of(run.to_path_buf())
    })
    .unwrap_or_else(|e| panic!("eval (epsilon {epsilon}): {e}"));
    assert_eq!(report.game, "catch");
    let s = report.stats;
    assert!(!s.partial, "an evaluation game did not finish");
    (s.mean, s.best, s.episodes)
}

#[test]
fn dqn_learns_catch_in_f32() {
    learns_catch(PrecisionArg::F32);
}

#[test]
fn dqn_learns_catch_in_bf16() {
    learns_catch(PrecisionArg::Bf16);
}

fn learns_catch(precision: PrecisionArg) {
    // The bf16 kernels may use AMX once the OS allows it, as `std-host` arranges.
    std_host::amx::request();
    let run = run_dir(precision);
    let t = Instant::now();
    // No --rom, no --preset: the built-in game and its default preset, `catch`.
    let summary = train(TrainArgs {
        run_dir: Some(run.clone()),
        precision: Some(precision),
        no_progress: true,
        ..TrainArgs::default()
    })
    .unwrap_or_else(|e| panic!("train: {e}"));
    let train_time = t.elapsed();
    let config: std_host::train::RunConfig =
        serde_json::from_slice(&std::fs::read(run.join("config.json")).unwrap()).unwrap();
    assert_eq!(config.preset, Preset::Catch);
    assert_eq!(summary.steps, config.steps);

    let t = Instant::now();
    let (greedy, greedy_best, games) = play(&run, 0.0, precision);
    let (random, random_best, _) = play(&run, 1.0, precision);
    println!(
        "catch ({precision:?}): {} agent steps, {} updates, {} episodes in {train_time:.0?} ({} threads); \
         over {games} games, greedy mean {greedy:.2} (best {greedy_best}), random mean {random:.2} \
         (best {random_best}); evaluation {:.0?}",
        summary.steps,
        summary.updates,
        summary.episodes,
        config.threads,
        t.elapsed()
    );
    let _ = std::fs::remove_dir_all(&run);

    assert!(
        greedy >= 10.0 * random.max(1.0) && greedy >= random + 15.0,
        "DQN did not learn Catch in {precision:?}: greedy mean {greedy:.2}, random policy {random:.2}"
    );
}
