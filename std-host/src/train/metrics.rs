//! `metrics.jsonl`: one JSON object per line, CleanRL's metric names, each line with
//! `global_step` (agent steps) and `emulator_frames`.
//!
//! A resumed run continues from its checkpoint's step, so the lines the stopped run
//! wrote after that step are removed first: the file then reads as one run. Every line
//! also goes to the run's TensorBoard event file ([`super::tensorboard`]).

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::Path;

use serde_json::json;

use super::tensorboard::EventWriter;
use crate::error::{Error, Result};
use crate::files::write_atomically;

/// Appends JSON lines to `metrics.jsonl` and scalars to the TensorBoard event file.
pub struct Metrics {
    file: File,
    path: std::path::PathBuf,
    events: EventWriter,
}

impl Metrics {
    /// Opens `metrics.jsonl` in `run_dir` for appending and rebuilds the event file from
    /// the lines it holds.
    pub fn open(run_dir: &Path) -> Result<Self> {
        let path = run_dir.join(FILE);
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(Error::io("open", &path))?;
        let mut events = EventWriter::create(run_dir)?;
        let text = fs::read_to_string(&path).map_err(Error::io("read", &path))?;
        for line in text.lines() {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(line) {
                events.line(&v)?;
            }
        }
        events.flush()?;
        Ok(Metrics { file, path, events })
    }

    /// Appends one line; a failed write (a full disk) is an error naming the file, so
    /// that no line is dropped silently. The TensorBoard copy only warns.
    pub fn write(&mut self, steps: u64, frames: u64, fields: serde_json::Value) -> Result<()> {
        let mut obj = json!({(name::GLOBAL_STEP): steps, (name::EMULATOR_FRAMES): frames});
        if let (Some(o), serde_json::Value::Object(f)) = (obj.as_object_mut(), fields) {
            o.extend(f);
        }
        writeln!(self.file, "{obj}").map_err(Error::io("write", &self.path))?;
        if let Err(e) = self.events.line(&obj).and_then(|()| self.events.flush()) {
            eprintln!("note: {}", e.report());
        }
        Ok(())
    }
}

/// The metric names: CleanRL's where it has the metric, the paper's evaluation under
/// `eval/`, where the time and memory went under `perf/`, and run events.
pub mod name {
    /// On every line: agent steps so far.
    pub const GLOBAL_STEP: &str = "global_step";
    /// On every line: emulator frames so far.
    pub const EMULATOR_FRAMES: &str = "emulator_frames";
    /// Unclipped score of a game that ended.
    pub const EPISODIC_RETURN: &str = "charts/episodic_return";
    /// Agent steps of that game.
    pub const EPISODIC_LENGTH: &str = "charts/episodic_length";
    /// Emulator frames of that game.
    pub const EPISODIC_FRAMES: &str = "charts/episodic_frames";
    pub const EPSILON: &str = "charts/epsilon";
    /// Agent steps per second.
    pub const SPS: &str = "charts/SPS";
    /// Mean TD loss of the updates since the last such line.
    pub const TD_LOSS: &str = "losses/td_loss";
    /// Mean `Q(s, a)` of those updates' minibatches.
    pub const Q_VALUES: &str = "losses/q_values";
    /// The paper's average score per episode (epsilon-greedy evaluation games).
    pub const MEAN_SCORE: &str = "eval/mean_score";
    pub const STD_SCORE: &str = "eval/std_score";
    pub const BEST_SCORE: &str = "eval/best_score";
    /// Evaluation games that finished.
    pub const EVAL_EPISODES: &str = "eval/episodes";
    /// No evaluation game finished: the score is the unfinished game's.
    pub const PARTIAL_EPISODE: &str = "eval/partial_episode";
    /// The paper's average max Q over the held-out states.
    pub const AVG_MAX_Q: &str = "eval/avg_max_q";
    pub const EPOCH: &str = "epoch";
    /// Shares of the training time per phase.
    pub const EMULATE: &str = "perf/emulate";
    pub const PHI: &str = "perf/phi";
    pub const ACT: &str = "perf/act";
    pub const REPLAY: &str = "perf/replay";
    pub const LEARN: &str = "perf/learn";
    pub const RSS_BYTES: &str = "perf/rss_bytes";
    pub const PEAK_RSS_BYTES: &str = "perf/peak_rss_bytes";
    /// Seconds of training (evaluation excluded) in this process.
    pub const TRAIN_SECONDS: &str = "perf/train_seconds";
    /// `resume`, `stopped` or `end`.
    pub const EVENT: &str = "event";
    /// With `resume`: the checkpoint resumed from, and whether its replay memory was.
    pub const CHECKPOINT: &str = "checkpoint";
    pub const REPLAY_RESTORED: &str = "replay_restored";
    /// With `end`: the final state's directory.
    pub const FINAL: &str = "final";
}

/// The metrics file's name in a run directory.
pub const FILE: &str = "metrics.jsonl";

/// Removes the lines after agent step `step` (and any line that is not a whole JSON
/// object, as a killed run can leave at the end); returns how many were removed.
pub fn truncate_after(path: &Path, step: u64) -> Result<usize> {
    let text = match fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(Error::io("read", path)(e)),
    };
    let mut kept = String::with_capacity(text.len());
    let mut removed = 0;
    for line in text.lines() {
        let at = serde_json::from_str::<serde_json::Value>(line)
            .ok()
            .and_then(|v| v.get(name::GLOBAL_STEP).and_then(|s| s.as_u64()));
        match at {
            Some(s) if s <= step => {
                kept.push_str(line);
                kept.push('\n');
            }
            _ => removed += 1,
        }
    }
    if removed > 0 {
        write_atomically(path, kept.as_bytes()).map_err(Error::io("write", path))?;
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncation_keeps_the_lines_up_to_the_step() {
        let dir = std::env::temp_dir().join(format!("dqn-metrics-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("metrics.jsonl");
        fs::write(
            &p,
            "{\"global_step\":0,\"a\":1}\n{\"global_step\":100,\"a\":2}\n\
             {\"global_step\":101,\"a\":3}\n{\"global_step\":90,\"a\":4}\n{\"global_st",
        )
        .unwrap();
        assert_eq!(truncate_after(&p, 100).unwrap(), 2);
        assert_eq!(
            fs::read_to_string(&p).unwrap(),
            "{\"global_step\":0,\"a\":1}\n{\"global_step\":100,\"a\":2}\n\
             {\"global_step\":90,\"a\":4}\n"
        );
        assert_eq!(truncate_after(&p, 100).unwrap(), 0);
        let _ = fs::remove_dir_all(&dir);
    }

    /// A full disk (Linux's `/dev/full` fails every write with ENOSPC) is an error that
    /// names the file, not a dropped line.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_failed_write_is_an_error() {
        let dir = std::env::temp_dir().join(format!("dqn-metrics-full-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let full = std::path::PathBuf::from("/dev/full");
        let mut m = Metrics {
            file: OpenOptions::new().write(true).open(&full).unwrap(),
            path: full,
            events: EventWriter::create(&dir).unwrap(),
        };
        let e = m.write(1, 4, json!({"a": 1})).unwrap_err().report();
        assert!(e.starts_with("cannot write /dev/full"), "{e}");
        let _ = fs::remove_dir_all(&dir);
    }
}
