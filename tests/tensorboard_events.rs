//! `std-host train`'s TensorBoard event files, read back with the `tensorboard` Python
//! package (its `EventAccumulator`, what TensorBoard itself loads runs with): every
//! number of `metrics.jsonl` is a scalar of the same name at the same step, with the
//! same value (as f32), also after a stopped run is resumed.
//!
//! Needs a Python with `tensorboard` (`TENSORBOARD_PYTHON`, else the workspace's
//! `.venv`, which `.ci/run` sets up); without one the test is reported ignored, and under
//! `CI=true` it fails.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::process::Command;

use std_host::train::{TrainArgs, train};

const READ_BACK: &str = r#"
import json, sys
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
acc = EventAccumulator(sys.argv[1], size_guidance={"scalars": 0})
acc.Reload()
print(json.dumps({t: [[e.step, e.value] for e in acc.Scalars(t)] for t in acc.Tags()["scalars"]}))
"#;

type Scalars = BTreeMap<String, Vec<(i64, f32)>>;

fn python() -> Option<String> {
    let p = std::env::var("TENSORBOARD_PYTHON")
        .ok()
        .or_else(|| option_env!("DQN_TENSORBOARD_PYTHON").map(String::from));
    if p.is_none() {
        let msg = "tensorboard_events: no Python with the tensorboard package \
                   (set TENSORBOARD_PYTHON, or pip install tensorboard into .venv)";
        if dqn_tests::is_ci() {
            panic!("{msg}; CI=true, so this is a failure");
        }
        eprintln!("NOTICE: {msg}; the test did NOT run.");
    }
    p
}

fn read_back(python: &str, run: &Path) -> Scalars {
    let out = Command::new(python)
        .args(["-c", READ_BACK])
        .arg(run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{python}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: BTreeMap<String, Vec<(i64, f64)>> = serde_json::from_slice(&out.stdout).unwrap();
    v.into_iter()
        .map(|(k, s)| (k, s.into_iter().map(|(t, x)| (t, x as f32)).collect()))
        .collect()
}

/// What the event file should hold: the numbers of `metrics.jsonl`, by name.
fn from_metrics(run: &Path) -> Scalars {
    let mut want = Scalars::new();
    for line in fs::read_to_string(run.join("metrics.jsonl"))
        .unwrap()
        .lines()
    {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let o = v.as_object().unwrap();
        let step = o["global_step"].as_i64().unwrap();
        for (k, x) in o {
            if matches!(k.as_str(), "global_step" | "emulator_frames" | "epoch") {
                continue;
            }
            let x = match x {
                serde_json::Value::Number(n) => n.as_f64().unwrap(),
                serde_json::Value::Bool(b) => f64::from(u8::from(*b)),
                _ => continue,
            };
            want.entry(k.clone()).or_default().push((step, x as f32));
        }
    }
    want
}

fn event_files(run: &Path) -> usize {
    fs::read_dir(run)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("tfevents")
        })
        .count()
}

fn tiny(run: &Path, steps: u64) -> TrainArgs {
    TrainArgs {
        steps: Some(steps),
        seed: Some(5),
        run_dir: Some(run.to_path_buf()),
        replay_size: Some(2_000),
        learning_starts: Some(200),
        batch_size: Some(8),
        train_every: Some(2),
        epoch_steps: Some(500),
        eval_steps: Some(200),
        q_states: Some(8),
        checkpoint_every: Some(300),
        no_progress: true,
        ..TrainArgs::default()
    }
}

#[test]
#[cfg_attr(
    no_tensorboard,
    ignore = "needs a Python with tensorboard: set TENSORBOARD_PYTHON or pip install tensorboard into .venv"
)]
fn event_files_hold_the_metrics_under_their_names() {
    let Some(python) = python() else { return };
    let run = std::env::temp_dir().join(format!("dqn-tensorboard-{}", std::process::id()));
    let _ = fs::remove_dir_all(&run);
    train(tiny(&run, 1_000)).unwrap();
    let (got, want) = (read_back(&python, &run), from_metrics(&run));
    for tag in [
        "charts/episodic_return",
        "charts/episodic_length",
        "charts/epsilon",
        "losses/td_loss",
        "eval/mean_score",
        "eval/avg_max_q",
        "charts/SPS",
    ] {
        assert!(got.contains_key(tag), "no {tag} in {:?}", got.keys());
    }
    assert_eq!(got, want);
    println!(
        "{} tags, {} scalars read back by tensorboard",
        got.len(),
        got.values().map(Vec::len).sum::<usize>()
    );

    // Resumed to a later step: still one event file, matching metrics.jsonl line for
    // line (the rows after the checkpoint were removed from both).
    train(TrainArgs {
        resume: Some(run.clone()),
        steps: Some(1_600),
        no_progress: true,
        ..TrainArgs::default()
    })
    .unwrap();
    assert_eq!(event_files(&run), 1);
    let (got, want) = (read_back(&python, &run), from_metrics(&run));
    assert_eq!(got, want);
    let steps: Vec<i64> = got["eval/mean_score"].iter().map(|p| p.0).collect();
    assert_eq!(steps, [500, 1000, 1500]);
    let _ = fs::remove_dir_all(&run);
}
