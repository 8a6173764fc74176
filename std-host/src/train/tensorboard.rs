//! TensorBoard event files: every number of `metrics.jsonl` as a scalar under the same
//! name (`charts/episodic_return`, `eval/mean_score`, ...) at its `global_step`, so
//! `tensorboard --logdir runs` shows every run as CleanRL's and SB3's runs show.
//!
//! An event file is a sequence of TFRecords, each: the payload length (u64 LE), the
//! masked CRC-32C of those 8 bytes (u32 LE), the payload, the masked CRC-32C of the
//! payload. The mask is `((crc >> 15) | (crc << 17)) + 0xa282ead8`. Payloads are
//! `tensorflow.Event` protocol buffers: `wall_time` (field 1, double), `step` (2, int64),
//! and either `file_version` (3, string, "brain.Event:2" in the first record) or
//! `summary` (5: repeated `Summary.Value` (1) of `tag` (1, string) and `simple_value`
//! (2, float)).
//!
//! The file is a view of `metrics.jsonl`: each session of a run (the first one, or a
//! resume, after `metrics.jsonl` was cut back to the checkpoint) replaces the run's event
//! file by one rebuilt from `metrics.jsonl`, then appends to both.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use super::metrics::name;
use crate::error::{Error, Result};

/// Where event files start their name (TensorBoard finds files containing `tfevents`).
pub const PREFIX: &str = "events.out.tfevents.";

/// Appends scalars to one event file.
pub struct EventWriter {
    out: BufWriter<File>,
    path: PathBuf,
}

impl EventWriter {
    /// Removes the run's old event files and starts a new one in `dir`.
    pub fn create(dir: &Path) -> Result<Self> {
        if let Ok(entries) = fs::read_dir(dir) {
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with(PREFIX) {
                    let _ = fs::remove_file(e.path());
                }
            }
        }
        let now = wall_time();
        let path = dir.join(format!("{PREFIX}{}.std-host", now as u64));
        let file = File::create(&path).map_err(Error::io("create", &path))?;
        let mut w = EventWriter {
            out: BufWriter::new(file),
            path,
        };
        let mut event = Vec::new();
        put_double(&mut event, 1, now);
        put_bytes(&mut event, 3, b"brain.Event:2");
        w.record(&event)?;
        Ok(w)
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes the numbers of one metrics line (booleans as 0/1; `global_step`,
    /// `emulator_frames` and `epoch` are the step, not scalars).
    pub fn line(&mut self, line: &serde_json::Value) -> Result<()> {
        let Some(obj) = line.as_object() else {
            return Ok(());
        };
        let Some(step) = obj.get(name::GLOBAL_STEP).and_then(|s| s.as_i64()) else {
            return Ok(());
        };
        let mut summary = Vec::new();
        for (tag, v) in obj {
            if [name::GLOBAL_STEP, name::EMULATOR_FRAMES, name::EPOCH].contains(&tag.as_str()) {
                continue;
            }
            let x = match v {
                serde_json::Value::Number(n) => n.as_f64(),
                serde_json::Value::Bool(b) => Some(f64::from(u8::from(*b))),
                _ => None,
            };
            if let Some(x) = x {
                let mut value = Vec::new();
                put_bytes(&mut value, 1, tag.as_bytes());
                put_float(&mut value, 2, x as f32);
                put_bytes(&mut summary, 1, &value);
            }
        }
        if summary.is_empty() {
            return Ok(());
        }
        let mut event = Vec::new();
        put_double(&mut event, 1, wall_time());
        put_varint_field(&mut event, 2, step as u64);
        put_bytes(&mut event, 5, &summary);
        self.record(&event)
    }

    /// Makes what was written visible to a reader.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(Error::io("write", &self.path))
    }

    fn record(&mut self, payload: &[u8]) -> Result<()> {
        let len = (payload.len() as u64).to_le_bytes();
        let mut rec = Vec::with_capacity(payload.len() + 16);
        rec.extend_from_slice(&len);
        rec.extend_from_slice(&masked_crc(&len).to_le_bytes());
        rec.extend_from_slice(payload);
        rec.extend_from_slice(&masked_crc(payload).to_le_bytes());
        self.out
            .write_all(&rec)
            .map_err(Error::io("write", &self.path))
    }
}

fn wall_time() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// A protobuf key: field number and wire type (0 varint, 1 64-bit, 2 bytes, 5 32-bit).
fn put_key(out: &mut Vec<u8>, field: u32, wire: u8) {
    put_varint(out, (u64::from(field) << 3) | u64::from(wire));
}

fn put_varint_field(out: &mut Vec<u8>, field: u32, v: u64) {
    put_key(out, field, 0);
    put_varint(out, v);
}

fn put_double(out: &mut Vec<u8>, field: u32, v: f64) {
    put_key(out, field, 1);
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_float(out: &mut Vec<u8>, field: u32, v: f32) {
    put_key(out, field, 5);
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_bytes(out: &mut Vec<u8>, field: u32, b: &[u8]) {
    put_key(out, field, 2);
    put_varint(out, b.len() as u64);
    out.extend_from_slice(b);
}

/// CRC-32C (Castagnoli, reflected polynomial 0x82f63b78), bit by bit: the records are
/// small and few.
pub fn crc32c(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0x82f6_3b78
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

fn masked_crc(data: &[u8]) -> u32 {
    let c = crc32c(data);
    (c.rotate_right(15)).wrapping_add(0xa282_ead8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_check_value() {
        // The CRC catalogue's check value of CRC-32/ISCSI.
        assert_eq!(crc32c(b"123456789"), 0xe306_9283);
        assert_eq!(crc32c(b""), 0);
    }
}
