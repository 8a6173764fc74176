//! `std-host train` stopped by a signal, as a person stops it with Ctrl-C, on the built-in
//! game (no ROMs needed):
//!
//! - SIGINT or SIGTERM: the run plays to the end of its game, writes a checkpoint, prints
//!   the resume command and exits non-zero; resumed with that command it ends
//!   byte-identical to an uninterrupted run, and its `metrics.jsonl` holds each step once
//!   (the lines written after the checkpoint are removed on resume);
//! - a second signal ends the process at once (status 128 + the signal);
//! - a run directory without a checkpoint is refused by `--resume`.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_std-host");

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dqn-train-signal-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

/// A small Catch run of `steps`, checkpoints (with the replay memory) every 500.
fn tiny(run_dir: &Path, steps: u64) -> Command {
    let mut c = Command::new(BIN);
    c.args(["train", "--steps", &steps.to_string()]);
    c.args([
        "--seed",
        "3",
        "--replay-size",
        "3000",
        "--learning-starts",
        "300",
        "--epsilon-decay-steps",
        "1000",
        "--batch-size",
        "8",
        "--train-every",
        "4",
        "--epoch-steps",
        "1000",
        "--eval-steps",
        "200",
        "--q-states",
        "8",
        "--checkpoint-every",
        "500",
        "--checkpoint-replay",
        "--no-progress",
        "--run-dir",
    ])
    .arg(run_dir);
    c
}

fn run(mut c: Command) -> Output {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{c:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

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

/// The lines of `metrics.jsonl` that do not depend on timing: episodes and evaluations,
/// and of the loss lines (means over the updates of the session since the last line)
/// only the step.
fn learning_lines(run: &Path) -> Vec<String> {
    fs::read_to_string(run.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .filter_map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            let o = v.as_object_mut().unwrap();
            if o.contains_key("event") || o.keys().any(|k| k.starts_with("perf/")) {
                return None;
            }
            if o.contains_key("losses/td_loss") {
                return Some(format!("losses at {}", o["global_step"]));
            }
            Some(v.to_string())
        })
        .collect()
}

fn checkpoints(run: &Path) -> usize {
    fs::read_dir(run.join("checkpoints"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().starts_with("step-"))
                .count()
        })
        .unwrap_or(0)
}

/// Starts `c` and waits until its run directory has a checkpoint.
fn start_and_wait_for_checkpoint(mut c: Command, run: &Path) -> Child {
    let mut child = c.stderr(Stdio::piped()).spawn().unwrap();
    let deadline = Instant::now() + Duration::from_secs(300);
    while checkpoints(run) == 0 {
        assert!(Instant::now() < deadline, "no checkpoint after 300 s");
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the run ended before its first checkpoint: {status}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child
}

fn signal(child: &Child, sig: libc::c_int) {
    // SAFETY: kill only sends a signal to our own child process.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, sig) }, 0);
}

#[test]
fn a_signalled_run_checkpoints_and_resumes_to_the_uninterrupted_result() {
    let whole = scratch("whole");
    run(tiny(&whole, 3000));

    for (sig, name) in [(libc::SIGINT, "SIGINT"), (libc::SIGTERM, "SIGTERM")] {
        let split = scratch(name);
        let child = start_and_wait_for_checkpoint(tiny(&split, 3000), &split);
        signal(&child, sig);
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: exit status {}", out.status);
        let resume = format!("std-host train --resume {}", split.display());
        assert!(
            stderr.contains(name) && stderr.contains(&resume),
            "{name}: no resume command in\n{stderr}"
        );
        assert!(
            !split.join("final").exists(),
            "{name}: the run finished before the signal"
        );
        let resumed = run({
            let mut c = Command::new(BIN);
            c.args(["train", "--no-progress", "--resume"]).arg(&split);
            c
        });
        let stderr = String::from_utf8_lossy(&resumed.stderr);
        assert!(stderr.contains("done:"), "{stderr}");
        assert_eq!(
            final_files(&whole),
            final_files(&split),
            "{name}: the resumed run's final state differs from the uninterrupted one's"
        );
        assert_eq!(
            learning_lines(&whole),
            learning_lines(&split),
            "{name}: metrics.jsonl differs from the uninterrupted run's"
        );
        let _ = fs::remove_dir_all(&split);
    }
    let _ = fs::remove_dir_all(&whole);
}

#[test]
fn a_second_signal_stops_at_once() {
    let run_dir = scratch("twice");
    // Long enough that it cannot finish by itself while the test waits.
    let c = tiny(&run_dir, 1_000_000);
    let child = start_and_wait_for_checkpoint(c, &run_dir);
    // Back to back, so that the second comes before the game can end (a Catch game is a
    // fraction of a second); two of the same kind could merge into one while pending.
    signal(&child, libc::SIGINT);
    signal(&child, libc::SIGTERM);
    let t = Instant::now();
    let out = child.wait_with_output().unwrap();
    // 128 + the second signal handled; a clean stop would exit with 1.
    let code = out.status.code();
    assert!(
        code == Some(128 + libc::SIGINT) || code == Some(128 + libc::SIGTERM),
        "exit status {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    let _ = fs::remove_dir_all(&run_dir);
}

#[test]
fn a_run_without_a_checkpoint_is_not_resumed() {
    let done = scratch("done");
    run(tiny(&done, 400));
    let empty = scratch("no-checkpoint");
    fs::create_dir_all(&empty).unwrap();
    fs::copy(done.join("config.json"), empty.join("config.json")).unwrap();
    fs::write(empty.join("metrics.jsonl"), "{\"global_step\":0}\n").unwrap();
    let out = Command::new(BIN)
        .args(["train", "--no-progress", "--resume"])
        .arg(&empty)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("has no checkpoint"), "{stderr}");
    // Nothing was appended.
    assert_eq!(
        fs::read_to_string(empty.join("metrics.jsonl")).unwrap(),
        "{\"global_step\":0}\n"
    );
    for d in [done, empty] {
        let _ = fs::remove_dir_all(d);
    }
}
