//! `std-host train` on a tiny configuration (Catch, the built-in game, with sticky
//! actions; a few hundred agent steps, a 1,000 transition replay, episodes truncated at
//! 400 frames so that checkpoints, taken at episode boundaries, come often):
//!
//! - an interrupted and resumed run ends byte-identical to an uninterrupted one: once
//!   after a clean stop, once after the training process is killed (SIGKILL) at a random
//!   moment, possibly inside a checkpoint write;
//! - the same seed and settings give the same result, on 1 thread or 2;
//! - damaged, truncated and mismatched checkpoints are refused with a message naming the
//!   problem, and a run directory that holds a run is never overwritten;
//! - `export` writes a bf16 model whose manifest entry `eval` reads back and replays
//!   game for game.
//!
//! Only `another_games_roms_are_refused` needs the Atari ROMs (it is reported ignored
//! without them; under `CI=true` missing ROMs fail it). `std-host/tests/train_signal.rs`
//! stops runs with SIGINT and SIGTERM and resumes them the same way.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::RwLock;
use std::time::{Duration, Instant};

use std_host::arch::NetArch;
use std_host::eval::{EvalArgs, evaluate};
use std_host::train::{Preset, TrainArgs};

/// Held for reading by every run of this process, for writing while a child process
/// is spawned. A child inherits the open files of its parent until it starts its own
/// program, the lock of a run directory among them (a `flock` lock belongs to the open
/// file, not to the process), so a child spawned while a run of another test held its
/// lock could hold it on after that run ended and make the next run on that directory
/// fail as "in use".
static SPAWN: RwLock<()> = RwLock::new(());

/// `std_host::train::train`, never while a child process is being spawned.
fn train(args: TrainArgs) -> std_host::error::Result<std_host::train::RunSummary> {
    let _guard = SPAWN.read().unwrap_or_else(|e| e.into_inner());
    std_host::train::train(args)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dqn-train-resume-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

/// The tiny configuration.
fn tiny(run_dir: &Path, steps: u64, threads: u64) -> TrainArgs {
    TrainArgs {
        rom: None, // the built-in game
        preset: Some(Preset::Nature2015),
        arch: Some(NetArch::Nips2013),
        steps: Some(steps),
        seed: Some(7),
        run_dir: Some(run_dir.to_path_buf()),
        replay_size: Some(1000),
        learning_starts: Some(200),
        train_every: Some(4),
        target_update_every: Some(100),
        batch_size: Some(8),
        epsilon_decay_steps: Some(500),
        max_episode_frames: Some(400),
        epoch_steps: Some(300),
        eval_steps: Some(100),
        q_states: Some(8),
        checkpoint_every: Some(100),
        checkpoint_replay: true,
        sticky_actions: Some(0.25),
        threads: Some(threads),
        no_progress: true,
        ..TrainArgs::default()
    }
}

/// `eval` of `ckpt` on Catch for 50 agent steps.
fn eval_args(ckpt: &Path) -> EvalArgs {
    EvalArgs {
        rom: Some("catch".to_string()),
        steps: Some(50),
        precision: Some(std_host::args::PrecisionArg::F32),
        ..EvalArgs::of(ckpt.to_path_buf())
    }
}

/// Every file of a run's final state, by name.
fn final_files(run: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = fs::read_dir(run.join("final"))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

fn assert_same(a: &Path, b: &Path, what: &str) {
    let (fa, fb) = (final_files(a), final_files(b));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "{what}: different files");
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(x == y, "{what}: final/{name} differs");
    }
}

fn eval_lines(run: &Path) -> Vec<String> {
    fs::read_to_string(run.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .filter(|l| l.contains("eval/mean_score"))
        .map(String::from)
        .collect()
}

/// The score `best/state.json` records.
fn best_score(run: &Path) -> Option<f64> {
    let text = fs::read_to_string(run.join("best/state.json")).ok()?;
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    m["eval_mean_score"].as_f64()
}

/// The highest mean score of the run's evaluations in which a game ended, and the step.
fn max_eval_score(run: &Path) -> Option<f64> {
    let scores: Vec<(u64, f64)> = eval_lines(run)
        .iter()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|v| v["eval/partial_episode"] == false)
        .map(|v| {
            (
                v["global_step"].as_u64().unwrap(),
                v["eval/mean_score"].as_f64().unwrap(),
            )
        })
        .collect();
    println!(
        "{}: evaluations (step, mean score) {scores:?}",
        run.display()
    );
    scores.into_iter().map(|s| s.1).reduce(f64::max)
}

#[test]
fn resumed_runs_end_identical_to_uninterrupted_ones() {
    let whole = scratch("whole");
    let t = Instant::now();
    let s = train(tiny(&whole, 600, 1)).unwrap();
    println!(
        "uninterrupted: {} steps, {} updates in {:?}",
        s.steps,
        s.updates,
        t.elapsed()
    );
    assert_eq!(s.steps, 600);
    assert!(s.updates >= 90, "{} updates", s.updates);
    assert!(s.episodes >= 4, "{} episodes", s.episodes);

    // Stopped at 350 steps, then resumed to 600.
    let split = scratch("split");
    train(tiny(&split, 350, 1)).unwrap();
    let resume = TrainArgs {
        resume: Some(split.clone()),
        steps: Some(600),
        no_progress: true,
        ..TrainArgs::default()
    };
    let r = train(resume).unwrap();
    assert_eq!(r.steps, 600);
    assert_same(&whole, &split, "stopped and resumed");
    // The evaluations after the resume point match too.
    let (we, se) = (eval_lines(&whole), eval_lines(&split));
    assert_eq!(we.last(), se.last());
    // Both keep the network of the best evaluation, the resumed run knowing the score
    // its first part's best/ got.
    assert_eq!(best_score(&whole), max_eval_score(&whole));
    assert_eq!(best_score(&split), max_eval_score(&split));
    let best_net = |run: &Path| fs::read(run.join("best/network.safetensors")).unwrap();
    assert!(best_net(&whole) == best_net(&split), "best/ differs");

    // A run that changes its settings on resume is refused.
    let bad = TrainArgs {
        resume: Some(split.clone()),
        lr: Some(0.1),
        ..TrainArgs::default()
    };
    let e = train(bad).err().unwrap().report();
    assert!(e.contains("--lr"), "{e}");
    let _ = fs::remove_dir_all(&split);
    let _ = fs::remove_dir_all(&whole);
}

#[test]
fn a_killed_run_resumes_bit_exactly() {
    if let Ok(dir) = std::env::var("DQN_TRAIN_CHILD") {
        // The child: train until killed.
        train(tiny(Path::new(&dir), 600, 1)).unwrap();
        return;
    }
    let whole = scratch("kill-whole");
    train(tiny(&whole, 600, 1)).unwrap();

    let killed = scratch("killed");
    let spawning = SPAWN.write().unwrap_or_else(|e| e.into_inner());
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "a_killed_run_resumes_bit_exactly", "--nocapture"])
        .env("DQN_TRAIN_CHILD", &killed)
        .spawn()
        .unwrap();
    drop(spawning);
    // Kill it once a second checkpoint exists (so the kill may land inside a write).
    let deadline = Instant::now() + Duration::from_secs(600);
    loop {
        let n = fs::read_dir(killed.join("checkpoints"))
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .filter(|e| e.file_name().to_string_lossy().starts_with("step-"))
                    .count()
            })
            .unwrap_or(0);
        if n >= 2 || Instant::now() > deadline {
            break;
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the child ended before it was killed: {status}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // Soon after, so that the kill lands before the run ends (Catch steps are quick).
    std::thread::sleep(Duration::from_millis(37));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    println!("child killed ({status})");
    assert!(
        !killed.join("final").exists(),
        "the child finished before the kill"
    );

    let resume = TrainArgs {
        resume: Some(killed.clone()),
        no_progress: true,
        ..TrainArgs::default()
    };
    train(resume).unwrap();
    assert_same(&whole, &killed, "killed and resumed");
    let _ = fs::remove_dir_all(&killed);
    let _ = fs::remove_dir_all(&whole);
}

#[test]
fn same_seed_same_result_and_thread_counts() {
    let a = scratch("t2a");
    let b = scratch("t2b");
    let c = scratch("t1");
    train(tiny(&a, 400, 2)).unwrap();
    train(tiny(&b, 400, 2)).unwrap();
    train(tiny(&c, 400, 1)).unwrap();
    assert_same(&a, &b, "two runs with 2 threads");
    // The threads split each layer's products, never a sum: the same bits as one thread.
    // Only the recorded thread count (and so the state's digest) differs.
    let (fa, fc) = (final_files(&a), final_files(&c));
    assert_eq!(fa.len(), fc.len());
    for ((name, x), (_, y)) in fa.iter().zip(&fc) {
        match name.as_str() {
            "state.digest" => {}
            "state.json" => {
                let without_threads = |b: &[u8]| {
                    let mut v: serde_json::Value = serde_json::from_slice(b).unwrap();
                    assert!(drop_key(&mut v, "threads"), "state.json has no threads");
                    v
                };
                assert_eq!(
                    without_threads(x),
                    without_threads(y),
                    "1 vs 2 threads: {name}"
                );
            }
            _ => assert!(x == y, "1 thread vs 2 threads: final/{name} differs"),
        }
    }
    for d in [a, b, c] {
        let _ = fs::remove_dir_all(d);
    }
}

/// Removes every `key` field in `v`; whether there was one.
fn drop_key(v: &mut serde_json::Value, key: &str) -> bool {
    match v {
        serde_json::Value::Object(m) => {
            let mut found = m.remove(key).is_some();
            for x in m.values_mut() {
                found |= drop_key(x, key);
            }
            found
        }
        serde_json::Value::Array(a) => a.iter_mut().fold(false, |f, x| drop_key(x, key) | f),
        _ => false,
    }
}

/// Flips one byte in the middle of a file.
fn corrupt(p: &Path) {
    let mut b = fs::read(p).unwrap();
    let i = b.len() / 2;
    b[i] ^= 0x55;
    fs::write(p, b).unwrap();
}

#[test]
fn bad_checkpoints_and_run_dirs_are_refused() {
    let run = scratch("bad");
    let mut args = tiny(&run, 250, 1);
    args.checkpoint_replay = false;
    train(args.clone()).unwrap();

    // A run directory holding a run is never reused.
    let e = train(args.clone()).err().unwrap().report();
    assert!(e.contains("already holds a run"), "{e}");

    // Without the replay memory in the checkpoint, a resume starts with an empty one.
    let r = train(TrainArgs {
        resume: Some(run.clone()),
        steps: Some(300),
        no_progress: true,
        ..TrainArgs::default()
    })
    .unwrap();
    assert_eq!(r.steps, 300);
    let metrics = fs::read_to_string(run.join("metrics.jsonl")).unwrap();
    assert!(metrics.contains("\"replay_restored\":false"), "{metrics}");

    let eval = |ckpt: &Path, rom: &str| EvalArgs {
        rom: Some(rom.to_string()),
        ..eval_args(ckpt)
    };
    let fin = run.join("final");
    evaluate(&eval(&fin, "catch")).unwrap();
    evaluate(&eval(&run, "catch")).unwrap();

    // A checkpoint written before state.digest existed (format 1) loads with a note; a
    // format-2 one without it is incomplete and refused.
    let old = scratch("format1");
    fs::create_dir_all(&old).unwrap();
    for f in fs::read_dir(&fin).unwrap() {
        let f = f.unwrap().path();
        fs::copy(&f, old.join(f.file_name().unwrap())).unwrap();
    }
    fs::remove_file(old.join("state.digest")).unwrap();
    let e = evaluate(&eval(&old, "catch")).err().unwrap().report();
    assert!(e.contains("state.digest") && e.contains("missing"), "{e}");
    let state = fs::read_to_string(old.join("state.json")).unwrap();
    assert!(state.contains("\"format\": 2"), "{state}");
    fs::write(
        old.join("state.json"),
        state.replace("\"format\": 2", "\"format\": 1"),
    )
    .unwrap();
    evaluate(&eval(&old, "catch")).unwrap();
    // Its run config, which no digest covers, is checked as train's flags are.
    let v1 = fs::read_to_string(old.join("state.json")).unwrap();
    let noop = with_number(&v1, "\"noop_max\": ", "4000000000");
    fs::write(old.join("state.json"), noop).unwrap();
    let e = evaluate(&eval(&old, "catch")).err().unwrap().report();
    assert!(
        e.contains("state.json: noop_max 4000000000 is not in 0..=10000"),
        "{e}"
    );
    // A run config that does not parse is refused, not replaced by the preset's.
    let bad_phi = v1.replacen("\"phi\": \"", "\"phi\": \"no-such-", 1);
    assert_ne!(bad_phi, v1, "state.json names its phi");
    fs::write(old.join("state.json"), bad_phi).unwrap();
    let e = evaluate(&eval(&old, "catch")).err().unwrap().report();
    assert!(
        e.contains("state.json: the run configuration it holds is not one"),
        "{e}"
    );
    let _ = fs::remove_dir_all(&old);

    // Another architecture.
    let mut other = eval(&fin, "catch");
    other.arch = Some(NetArch::Nature2015);
    let e = evaluate(&other).err().unwrap().report();
    assert!(e.contains("nips2013") && e.contains("nature2015"), "{e}");
    // A bare safetensors file.
    let bare = scratch("bare");
    fs::create_dir_all(&bare).unwrap();
    fs::copy(
        fin.join("network.safetensors"),
        bare.join("net.safetensors"),
    )
    .unwrap();
    evaluate(&eval(&bare.join("net.safetensors"), "catch")).unwrap();

    // Corrupted and truncated files, named.
    let ckpt = std_host::checkpoint::latest(&run).unwrap().unwrap();
    let net = ckpt.join("network.safetensors");
    corrupt(&net);
    let e = evaluate(&eval(&ckpt, "catch")).err().unwrap().report();
    assert!(
        e.contains("network.safetensors") && e.contains("corrupt"),
        "{e}"
    );
    let resume = TrainArgs {
        resume: Some(run.clone()),
        no_progress: true,
        ..TrainArgs::default()
    };
    let e = train(resume.clone()).err().unwrap().report();
    assert!(
        e.contains("network.safetensors") && e.contains("corrupt"),
        "{e}"
    );
    let b = fs::read(&net).unwrap();
    fs::write(&net, &b[..b.len() - 100]).unwrap();
    let e = train(resume.clone()).err().unwrap().report();
    assert!(
        e.contains("network.safetensors") && e.contains("truncated"),
        "{e}"
    );
    // One counter edited in otherwise valid JSON: caught by state.json's own digest.
    let state = fs::read_to_string(ckpt.join("state.json")).unwrap();
    let at = state.find("\"steps\": ").unwrap() + "\"steps\": ".len();
    let digit = state.as_bytes()[at];
    let mut edited = state.clone().into_bytes();
    edited[at] = if digit == b'9' { b'8' } else { digit + 1 };
    fs::write(ckpt.join("state.json"), &edited).unwrap();
    let e = train(resume.clone()).err().unwrap().report();
    assert!(e.contains("state.json") && e.contains("edited"), "{e}");
    fs::write(ckpt.join("state.json"), b"{\"format\": 1, \"arch\": ").unwrap();
    let e = train(resume).err().unwrap().report();
    assert!(e.contains("state.json") && e.contains("corrupt"), "{e}");
    // Garbage as a bare network.
    fs::write(
        bare.join("junk.safetensors"),
        b"not a safetensors file at all",
    )
    .unwrap();
    let e = evaluate(&eval(&bare.join("junk.safetensors"), "catch"))
        .err()
        .unwrap()
        .report();
    assert!(e.contains("junk.safetensors"), "{e}");
    let _ = fs::remove_dir_all(&run);
    let _ = fs::remove_dir_all(&bare);
}

#[test]
#[cfg_attr(
    no_atari_roms,
    ignore = "needs the Atari ROMs: set ATARI_ROM_DIR or pip install ale-py==0.12.1 into .venv"
)]
fn another_games_roms_are_refused() {
    let Some(roms) = dqn_tests::rom_dir("train_resume") else {
        return;
    };
    let run = scratch("other-game");
    let mut args = tiny(&run, 150, 1);
    args.checkpoint_replay = false;
    train(args).unwrap();
    let eval = |ckpt: &Path| EvalArgs {
        rom: Some(roms.join("breakout.bin").display().to_string()),
        steps: Some(50),
        precision: Some(std_host::args::PrecisionArg::F32),
        ..EvalArgs::of(ckpt.to_path_buf())
    };
    // A checkpoint of another game (Catch has 3 actions, Breakout 4): refused, naming both.
    let e = evaluate(&eval(&run.join("final"))).err().unwrap().report();
    assert!(e.contains("catch") && e.contains("breakout"), "{e}");
    // A bare safetensors file with the wrong action count.
    let bare = scratch("other-game-bare");
    fs::create_dir_all(&bare).unwrap();
    let net = bare.join("net.safetensors");
    fs::copy(run.join("final/network.safetensors"), &net).unwrap();
    let e = evaluate(&eval(&net)).err().unwrap().report();
    assert!(e.contains("3 actions") && e.contains("breakout"), "{e}");
    let _ = fs::remove_dir_all(&run);
    let _ = fs::remove_dir_all(&bare);
}

/// Whether every float of a checkpoint's networks and optimizer moments is finite.
fn all_finite(ckpt: &Path) -> bool {
    [
        "network.safetensors",
        "target.safetensors",
        "optimizer.safetensors",
    ]
    .iter()
    .all(|f| {
        let b = fs::read(ckpt.join(f)).unwrap();
        let header = u64::from_le_bytes(b[..8].try_into().unwrap()) as usize;
        b[8 + header..]
            .chunks_exact(4)
            .all(|c| f32::from_le_bytes(c.try_into().unwrap()).is_finite())
    })
}

#[test]
fn a_diverging_run_stops_and_keeps_its_finite_checkpoints() {
    let run = scratch("diverge");
    let mut args = tiny(&run, 600, 1);
    args.lr = Some(1e30);
    args.checkpoint_replay = false;
    let e = train(args)
        .expect_err("a run with --lr 1e30 diverges")
        .report();
    eprintln!("{e}");
    assert!(
        e.contains("diverged") && e.contains("--lr") && e.contains("newest finite one"),
        "{e}"
    );
    assert!(!run.join("final").exists(), "a final/ was written");
    let ckpts: Vec<PathBuf> = fs::read_dir(run.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    assert!(
        !ckpts.is_empty(),
        "the checkpoints before learning started are gone"
    );
    for c in &ckpts {
        assert!(all_finite(c), "{} holds non-finite values", c.display());
    }
    // `latest` names one of them, and it can still be played.
    let latest = std_host::checkpoint::latest(&run).unwrap().unwrap();
    assert!(ckpts.contains(&latest), "{}", latest.display());
    let _ = fs::remove_dir_all(&run);
}

#[test]
fn non_finite_weights_are_refused_naming_the_file_and_the_tensor() {
    let run = scratch("nan-weights");
    let mut args = tiny(&run, 150, 1);
    args.checkpoint_replay = false;
    train(args).unwrap();
    let fin = run.join("final");
    // A NaN in conv1.weight (element 1), as a network diverged elsewhere would hold.
    let net = fin.join("network.safetensors");
    let mut b = fs::read(&net).unwrap();
    let header = u64::from_le_bytes(b[..8].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&b[8..8 + header]).unwrap();
    let at = 8 + header + json["conv1.weight"]["data_offsets"][0].as_u64().unwrap() as usize;
    b[at + 4..at + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    let bare = scratch("nan-bare");
    fs::create_dir_all(&bare).unwrap();
    fs::write(bare.join("net.safetensors"), &b).unwrap();
    let e = evaluate(&eval_args(&bare.join("net.safetensors")))
        .err()
        .unwrap()
        .report();
    assert!(
        e.contains("net.safetensors")
            && e.contains("`conv1.weight` holds a non-finite value")
            && e.contains("element 1"),
        "{e}"
    );
    let _ = fs::remove_dir_all(&run);
    let _ = fs::remove_dir_all(&bare);
}

#[test]
fn oversized_runs_and_edited_configs_are_refused_before_anything_is_written() {
    // More replay memory than any machine here has: refused before the run directory
    // exists (it used to abort on the allocation after config.json was written).
    let big = scratch("too-big");
    let mut args = tiny(&big, 100, 1);
    args.replay_size = Some(100_000_000);
    let e = train(args).err().unwrap().report();
    assert!(
        e.starts_with("--replay-size 100000000 needs 706.2 GB for the replay memory and ")
            && e.contains("GB available"),
        "{e}"
    );
    assert!(!big.exists(), "{} was created", big.display());

    // Every value of config.json is checked on --resume as the flags are.
    let run = scratch("edited-config");
    let mut args = tiny(&run, 250, 1);
    args.checkpoint_replay = false;
    train(args).unwrap();
    let path = run.join("config.json");
    let original: serde_json::Value = serde_json::from_slice(&fs::read(&path).unwrap()).unwrap();
    let resume = || {
        train(TrainArgs {
            resume: Some(run.clone()),
            steps: Some(300),
            no_progress: true,
            ..TrainArgs::default()
        })
    };
    for (field, value) in [
        ("replay_size", serde_json::json!(1u64 << 62)),
        ("replay_size", serde_json::json!(2_000_000_000u64)),
        ("threads", serde_json::json!(100_000)),
        ("noop_max", serde_json::json!(4_000_000_000u64)),
        ("lr", serde_json::json!(-1)),
        ("gamma", serde_json::json!(5)),
        ("sticky_actions", serde_json::json!(7)),
        ("replay_size", serde_json::json!(50_000_000)),
    ] {
        let mut edited = original.clone();
        edited[field] = value.clone();
        let text = serde_json::to_vec_pretty(&edited).unwrap();
        fs::write(&path, &text).unwrap();
        let e = resume()
            .err()
            .unwrap_or_else(|| panic!("{field} {value} was accepted"))
            .report();
        eprintln!("{e}");
        assert!(
            e.contains(&format!("config.json: {field} {value} ")),
            "{field} {value}: {e}"
        );
        assert_eq!(fs::read(&path).unwrap(), text, "config.json was rewritten");
    }
    fs::write(&path, serde_json::to_vec_pretty(&original).unwrap()).unwrap();
    assert_eq!(resume().unwrap().steps, 300);
    let _ = fs::remove_dir_all(&run);
}

#[test]
fn eval_needs_only_the_network_and_a_removed_latest_checkpoint_falls_back() {
    let run = scratch("fallback");
    train(tiny(&run, 350, 1)).unwrap();
    // eval and play act with the online network: the replay memory and the optimizer
    // moments may be gone (moved away to save space).
    let fin = run.join("final");
    for f in ["replay.bin", "optimizer.safetensors"] {
        fs::remove_file(fin.join(f)).unwrap();
    }
    evaluate(&eval_args(&fin)).unwrap();

    // `latest` naming a checkpoint removed by hand: the run resumes from the older
    // complete one (metrics after its step are dropped as after any resume).
    let latest = std_host::checkpoint::latest(&run).unwrap().unwrap();
    let older: Vec<PathBuf> = fs::read_dir(run.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir() && *p != latest)
        .collect();
    assert_eq!(older.len(), 1, "{older:?}");
    let from =
        std_host::checkpoint::read_manifest(&older[0], std_host::checkpoint::Needed::Everything)
            .unwrap()
            .steps;
    fs::remove_dir_all(&latest).unwrap();
    assert_eq!(
        std_host::checkpoint::latest(&run).unwrap().as_ref(),
        Some(&older[0])
    );
    let r = train(TrainArgs {
        resume: Some(run.clone()),
        steps: Some(400),
        no_progress: true,
        ..TrainArgs::default()
    })
    .unwrap();
    assert_eq!((r.start_steps, r.steps), (from, 400));
    // With no complete checkpoint left, the dangling name is the error.
    for d in fs::read_dir(run.join("checkpoints")).unwrap() {
        let d = d.unwrap().path();
        if d.is_dir() {
            fs::remove_dir_all(d).unwrap();
        }
    }
    fs::write(run.join("checkpoints/latest"), "step-0000000399").unwrap();
    let e = std_host::checkpoint::latest(&run).unwrap_err().report();
    assert!(
        e.contains("names") && e.contains("step-0000000399, which does not exist"),
        "{e}"
    );
    let _ = fs::remove_dir_all(&run);
}

#[test]
fn a_rom_named_after_another_game_needs_force_game() {
    // The built-in game's bytes with one changed, saved as pong.bin: ALE would take it
    // for Pong by its name alone and play it with Pong's rules.
    let bare = scratch("force-game-rom");
    fs::create_dir_all(&bare).unwrap();
    let mut bytes = std_host::builtin::ROM.to_vec();
    bytes[100] ^= 1;
    let rom = bare.join("pong.bin");
    fs::write(&rom, &bytes).unwrap();
    let run = scratch("force-game");
    // Pong's rules never end a Catch game: episodes end at --max-episode-frames, and
    // 250 steps reach a checkpoint.
    let mut args = tiny(&run, 250, 1);
    args.rom = Some(rom.display().to_string());
    args.checkpoint_replay = false;
    let e = train(args.clone()).err().unwrap().report();
    assert!(
        e.contains("is pong only by its file name") && e.contains("--force-game"),
        "{e}"
    );
    assert!(!run.exists(), "{} was created", run.display());
    let mut eval = eval_args(&run);
    eval.rom = Some(rom.display().to_string());
    // Asked for, the run trains; its checkpoints then play on that ROM without the flag.
    args.force_game = true;
    train(args).unwrap();
    let config = fs::read_to_string(run.join("config.json")).unwrap();
    assert!(config.contains("\"force_game\": true"), "{config}");
    assert_eq!(evaluate(&eval).unwrap().game, "pong");
    let r = train(TrainArgs {
        resume: Some(run.clone()),
        steps: Some(300),
        no_progress: true,
        ..TrainArgs::default()
    });
    assert_eq!(r.unwrap().steps, 300);
    // A bare network file says nothing of how it was trained: the flag is needed.
    let net = bare.join("net.safetensors");
    fs::copy(run.join("final/network.safetensors"), &net).unwrap();
    eval.checkpoint = net;
    let e = evaluate(&eval).err().unwrap().report();
    assert!(e.contains("--force-game"), "{e}");
    eval.force_game = true;
    evaluate(&eval).unwrap();
    let _ = fs::remove_dir_all(&run);
    let _ = fs::remove_dir_all(&bare);
}

/// `text` with the number after the first `key` replaced by `value`.
fn with_number(text: &str, key: &str, value: &str) -> String {
    let at = text.find(key).unwrap() + key.len();
    let end = at + text[at..].find(|c: char| !c.is_ascii_digit()).unwrap();
    format!("{}{value}{}", &text[..at], &text[end..])
}

#[test]
fn an_exported_model_plays_as_its_manifest_says() {
    use std_host::export::{ExportArgs, MANIFEST, export, read_manifest};
    let run = scratch("export");
    train(tiny(&run, 600, 1)).unwrap();
    let models = run.join("models");
    fs::create_dir_all(&models).unwrap();
    let args = |ckpt: &Path, file: &str| ExportArgs {
        checkpoint: ckpt.to_path_buf(),
        out: models.join(file),
        rom: None,
        episodes: 3,
        epsilon: 0.05,
        seed: 0,
        precision: Some(std_host::args::PrecisionArg::F32),
    };
    let best = run.join("best");
    let m = export(&args(&best, "catch.safetensors")).unwrap();
    let file = fs::read(models.join("catch.safetensors")).unwrap();
    let state: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(best.join("state.json")).unwrap()).unwrap();
    assert_eq!(m.game, "catch");
    assert_eq!(m.preset.as_deref(), Some("nature2015"));
    assert_eq!(m.agent_steps, state["steps"].as_u64().unwrap());
    assert_eq!(
        m.training_eval_mean_score,
        state["eval_mean_score"].as_f64()
    );
    assert_eq!((m.dtype.as_str(), m.bytes), ("BF16", file.len() as u64));
    assert_eq!(
        m.md5,
        std_host::checkpoint::hex_encode(&dqn_core::util::md5::md5(&file))
    );
    assert_eq!(m.eval.episodes, 3);
    // Half the bytes of the f32 network, and a safetensors file PyTorch reads as bf16.
    let f32_len = fs::metadata(best.join("network.safetensors"))
        .unwrap()
        .len();
    assert!(
        file.len() as u64 <= f32_len / 2 + 512,
        "{} of {f32_len}",
        file.len()
    );
    let header_len = u64::from_le_bytes(file[..8].try_into().unwrap()) as usize;
    let header = std::str::from_utf8(&file[8..8 + header_len]).unwrap();
    assert!(
        header.contains("\"conv1.weight\":{\"dtype\":\"BF16\""),
        "{header}"
    );
    // The file alone plays the recorded games: eval takes the game and the settings
    // (here a run's own, episodes of at most 400 frames) from its manifest entry.
    let e = &m.eval;
    assert_eq!(e.max_episode_frames, 400);
    let replay = EvalArgs {
        episodes: Some(e.episodes),
        steps: None,
        rom: None,
        ..eval_args(&models.join("catch.safetensors"))
    };
    let r = evaluate(&replay).unwrap();
    assert_eq!((r.stats.mean, r.stats.best), (e.mean, e.best));
    assert_eq!(r.stats.steps, e.agent_steps);
    // A file replaced after the export no longer matches its entry.
    let mut other = file.clone();
    *other.last_mut().unwrap() ^= 1;
    fs::write(models.join("catch.safetensors"), &other).unwrap();
    let err = evaluate(&replay).unwrap_err().report();
    assert!(
        err.contains("its entry in") && err.contains("export it again"),
        "{err}"
    );
    fs::write(models.join("catch.safetensors"), &file).unwrap();
    // Its settings are read from a file, so checked as flags are.
    let listed = fs::read_to_string(models.join(MANIFEST)).unwrap();
    let edited = with_number(&listed, "\"noop_max\": ", "4000000000");
    assert!(edited.contains("\"noop_max\": 4000000000,"), "{edited}");
    fs::write(models.join(MANIFEST), edited).unwrap();
    let err = evaluate(&replay).unwrap_err().report();
    assert!(
        err.contains(MANIFEST) && err.contains("noop_max 4000000000"),
        "{err}"
    );
    fs::write(models.join(MANIFEST), listed).unwrap();
    // A second model gets its own entry; exporting a file again replaces its entry.
    export(&args(&run.join("final"), "catch-final.safetensors")).unwrap();
    export(&args(&best, "catch.safetensors")).unwrap();
    let listed = read_manifest(&models.join(MANIFEST)).unwrap().unwrap();
    let files: Vec<&str> = listed.models.iter().map(|m| m.file.as_str()).collect();
    assert_eq!(files, ["catch-final.safetensors", "catch.safetensors"]);
    // A bare safetensors file has no steps or game to record.
    let e = export(&ExportArgs {
        rom: Some("catch".into()),
        ..args(&models.join("catch.safetensors"), "again.safetensors")
    })
    .unwrap_err()
    .report();
    assert!(e.contains("needs a checkpoint directory"), "{e}");
    // A damaged manifest is named, and nothing is written.
    fs::write(models.join(MANIFEST), "{\"format\": 1, \"models\": [").unwrap();
    let e = export(&args(&best, "other.safetensors"))
        .unwrap_err()
        .report();
    assert!(
        e.contains(MANIFEST) && e.contains("not a models manifest"),
        "{e}"
    );
    assert!(!models.join("other.safetensors").exists());
    let _ = fs::remove_dir_all(&run);
}
