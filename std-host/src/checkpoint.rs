//! Checkpoints: one directory per checkpoint under `RUN/checkpoints/`, made complete in
//! a temporary directory and renamed into place, so a crash at any moment leaves the
//! last good checkpoint where it was.
//!
//! ```text
//! checkpoints/step-000250000/
//!   network.safetensors    the online network (PyTorch names and layouts)
//!   target.safetensors     the target network
//!   optimizer.safetensors  the optimizer moments, `m.<tensor>` and `v.<tensor>`
//!   replay.bin             with --checkpoint-replay: the stored frames, then metadata
//!   state.json             format, game, ROM MD5, architecture, action count,
//!                          counters, the agent's RNG key, the run config, and the
//!                          size and digest of every file above
//!   state.digest           written last: the digest of state.json
//! checkpoints/latest       name of the newest resumable checkpoint
//! ```
//!
//! Loading checks everything before anything is used: every file present with the size
//! and digest `state.json` gives (a truncated or corrupted file is named), the
//! architecture, the action count and the game.

use std::fs::{self, File};
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use dqn_core::learn::agent::{AgentState, Counters};
use dqn_core::learn::net::safetensors::{self, F32Tensor, SafeTensors, Stored};
use dqn_core::learn::net::{Arch, Params, Trainer, tensor_specs};
use dqn_core::learn::preprocess::FRAME_LEN;
use dqn_core::learn::replay::{META_LEN, ReplayMemory};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, ResultExt};
use crate::files::write_atomically;

/// Version of the checkpoint layout. Format 2 added `state.digest`; format 1
/// checkpoints (identical otherwise) still load, with a note that their `state.json`
/// is not covered by a digest.
pub const FORMAT: u32 = 2;
/// The last format written without `state.digest`.
const FORMAT_WITHOUT_DIGEST: u32 = 1;
/// Name of the pointer file to the newest resumable checkpoint.
pub const LATEST: &str = "latest";

/// The file holding `state.json`'s digest.
const STATE_DIGEST: &str = "state.digest";

/// A file of a checkpoint, as `state.json` records it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct FileEntry {
    pub name: String,
    pub bytes: u64,
    /// [`digest`] as 16 hex digits.
    pub digest: String,
}

/// The replay memory's counters.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct ReplayInfo {
    pub capacity: usize,
    pub cursor: usize,
    pub len: usize,
}

/// `state.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    pub format: u32,
    /// `nips2013` or `nature2015`.
    pub arch: String,
    pub n_actions: usize,
    /// ALE ROM name of the game.
    pub game: String,
    pub rom_md5: String,
    /// Agent steps (`global_step`).
    pub steps: u64,
    pub emulator_frames: u64,
    pub episodes: u64,
    pub updates: u64,
    /// The agent's generator state (32 hex digits).
    pub rng_key: String,
    pub optimizer_steps: u32,
    /// Taken at an episode boundary: a run can continue from it bit for bit.
    pub resumable: bool,
    pub replay: Option<ReplayInfo>,
    pub files: Vec<FileEntry>,
    /// The run's configuration.
    pub config: serde_json::Value,
    /// In a run's `best/`: the mean score of the epoch evaluation this network got.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval_mean_score: Option<f64>,
}

impl Manifest {
    pub fn agent_state(&self) -> Result<AgentState> {
        let key = hex_decode(&self.rng_key)
            .filter(|k| k.len() == 16)
            .ok_or_else(|| {
                Error::format(Path::new("state.json"), "rng_key is not 32 hex digits")
            })?;
        let mut rng_key = [0u8; 16];
        rng_key.copy_from_slice(&key);
        Ok(AgentState {
            counters: Counters {
                steps: self.steps,
                frames: self.emulator_frames,
                episodes: self.episodes,
                updates: self.updates,
            },
            rng_key,
        })
    }
}

/// A 64-bit digest (FNV-1a over little-endian 8-byte words, then the tail bytes):
/// catches truncation and corruption, not tampering.
#[derive(Clone, Copy)]
pub struct Digest(u64);

impl Default for Digest {
    fn default() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
}

impl Digest {
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// Feed `bytes`; chunks must be fed in multiples of 8 bytes except the last.
    pub fn update(&mut self, bytes: &[u8]) {
        let mut words = bytes.chunks_exact(8);
        for w in &mut words {
            let v = u64::from_le_bytes([w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7]]);
            self.0 = (self.0 ^ v).wrapping_mul(Self::PRIME);
        }
        for &b in words.remainder() {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(Self::PRIME);
        }
    }

    pub fn hex(&self) -> String {
        hex_encode(&self.0.to_be_bytes())
    }
}

/// [`Digest`] of a whole buffer.
pub fn digest(bytes: &[u8]) -> String {
    let mut d = Digest::default();
    d.update(bytes);
    d.hex()
}

/// `b` as lowercase hex digits (the core's codec).
pub fn hex_encode(b: &[u8]) -> String {
    let mut text = vec![0u8; 2 * b.len()];
    dqn_core::util::hex::encode_into(b, &mut text);
    text.into_iter().map(char::from).collect()
}

/// The bytes of an even number of hex digits (either case), or `None`.
pub fn hex_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = vec![0u8; s.len() / 2];
    dqn_core::util::hex::decode_into(s.as_bytes(), &mut out).then_some(out)
}

/// The safetensors bytes of a network, its elements stored as `stored`.
pub fn network_bytes<A: Arch, const P: usize>(params: &Params<A, P>, stored: Stored) -> Vec<u8> {
    let mut out = vec![0u8; params.safetensors_len(stored)];
    let n = params
        .save_safetensors(&mut out, stored)
        .expect("the buffer has safetensors_len bytes");
    out.truncate(n);
    out
}

fn moment_bytes<A: Arch, const P: usize, const S: usize>(t: &Trainer<A, P, S>) -> Vec<u8> {
    let specs = tensor_specs::<A>(t.online.n_actions());
    let names: Vec<(String, String)> = specs
        .iter()
        .map(|s| (format!("m.{}", s.name), format!("v.{}", s.name)))
        .collect();
    let mut tensors = Vec::new();
    for (s, (m, v)) in specs.iter().zip(&names) {
        for (name, flat) in [(m, &t.m), (v, &t.v)] {
            tensors.push(F32Tensor {
                name,
                shape: s.shape,
                rank: s.rank,
                data: s.of(&flat[..]),
            });
        }
    }
    let mut out = vec![0u8; safetensors::encoded_len(&tensors, Stored::F32)];
    let n = safetensors::write(&mut out, &tensors, Stored::F32).expect("sized by encoded_len");
    out.truncate(n);
    out
}

/// The first NaN or infinity among what a checkpoint of `trainer` holds (the online
/// and target networks, the optimizer moments), named by file, tensor and element.
pub fn first_non_finite<A: Arch, const P: usize, const S: usize>(
    trainer: &Trainer<A, P, S>,
) -> Option<String> {
    let specs = tensor_specs::<A>(trainer.online.n_actions());
    let parts: [(&str, &str, &[f32]); 4] = [
        ("network.safetensors", "", trainer.online.flat()),
        ("target.safetensors", "", trainer.target.flat()),
        ("optimizer.safetensors", "m.", &trainer.m[..]),
        ("optimizer.safetensors", "v.", &trainer.v[..]),
    ];
    for (file, prefix, flat) in parts {
        for s in &specs {
            let values = s.of(flat);
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Some(format!(
                    "{file} tensor `{prefix}{}` element {i} is {}",
                    s.name, values[i]
                ));
            }
        }
    }
    None
}

/// Everything a checkpoint records besides the network.
pub struct SaveRequest<'a> {
    pub arch: &'static str,
    pub game: &'a str,
    pub rom_md5: &'a str,
    pub state: AgentState,
    pub resumable: bool,
    pub config: serde_json::Value,
    /// The epoch evaluation's mean score, for a run's `best/`.
    pub eval_mean_score: Option<f64>,
}

/// Writes a checkpoint named `name` into `checkpoints` (created if needed), with the
/// replay memory when `replay` is given. When it is resumable, `latest` is pointed at
/// it and older resumable checkpoints beyond the newest `keep` are removed. A trainer
/// holding a NaN or an infinity is refused before anything is written (so the finite
/// checkpoints before it are neither replaced nor pruned).
pub fn save<A: Arch, const P: usize, const S: usize>(
    checkpoints: &Path,
    name: &str,
    trainer: &Trainer<A, P, S>,
    replay: Option<&ReplayMemory<'_>>,
    req: &SaveRequest<'_>,
    keep: usize,
) -> Result<PathBuf> {
    if let Some(what) = first_non_finite(trainer) {
        return Err(Error::Diverged(format!(
            "not writing checkpoint {}: its {what} (the training diverged)",
            checkpoints.join(name).display()
        )));
    }
    fs::create_dir_all(checkpoints).map_err(Error::io("create", checkpoints))?;
    let tmp = checkpoints.join(format!(".{name}.tmp-{}", std::process::id()));
    if tmp.exists() {
        fs::remove_dir_all(&tmp).map_err(Error::io("remove", &tmp))?;
    }
    fs::create_dir(&tmp).map_err(Error::io("create", &tmp))?;
    let result = (|| {
        let mut files = Vec::new();
        let mut put = |file: &str, bytes: &[u8]| -> Result<()> {
            let p = tmp.join(file);
            let mut f = File::create(&p).map_err(Error::io("create", &p))?;
            f.write_all(bytes)
                .and_then(|()| f.sync_all())
                .map_err(Error::io("write", &p))?;
            files.push(FileEntry {
                name: file.to_string(),
                bytes: bytes.len() as u64,
                digest: digest(bytes),
            });
            Ok(())
        };
        put(
            "network.safetensors",
            &network_bytes(&trainer.online, Stored::F32),
        )?;
        put(
            "target.safetensors",
            &network_bytes(&trainer.target, Stored::F32),
        )?;
        put("optimizer.safetensors", &moment_bytes(trainer))?;
        let replay_info = match replay {
            None => None,
            Some(r) => {
                let p = tmp.join("replay.bin");
                let (frames, meta) = r.storage();
                let f = File::create(&p).map_err(Error::io("create", &p))?;
                let mut w = BufWriter::with_capacity(1 << 22, f);
                let mut d = Digest::default();
                for chunk in frames.chunks(1 << 22).chain(meta.chunks(1 << 22)) {
                    d.update(chunk);
                    w.write_all(chunk).map_err(Error::io("write", &p))?;
                }
                let f = w
                    .into_inner()
                    .map_err(|e| Error::io("write", &p)(e.into_error()))?;
                f.sync_all().map_err(Error::io("write", &p))?;
                files.push(FileEntry {
                    name: "replay.bin".into(),
                    bytes: (frames.len() + meta.len()) as u64,
                    digest: d.hex(),
                });
                Some(ReplayInfo {
                    capacity: r.capacity(),
                    cursor: r.cursor(),
                    len: r.len(),
                })
            }
        };
        let c = req.state.counters;
        let manifest = Manifest {
            format: FORMAT,
            arch: req.arch.to_string(),
            n_actions: trainer.online.n_actions(),
            game: req.game.to_string(),
            rom_md5: req.rom_md5.to_string(),
            steps: c.steps,
            emulator_frames: c.frames,
            episodes: c.episodes,
            updates: c.updates,
            rng_key: hex_encode(&req.state.rng_key),
            optimizer_steps: trainer.steps,
            resumable: req.resumable,
            replay: replay_info,
            files,
            config: req.config.clone(),
            eval_mean_score: req.eval_mean_score,
        };
        let json = serde_json::to_vec_pretty(&manifest).map_err(Error::encode("state.json"))?;
        // state.json, then its own digest: an edited counter is caught like a damaged file.
        let state_digest = digest(&json);
        for (name, bytes) in [
            ("state.json", &json[..]),
            (STATE_DIGEST, state_digest.as_bytes()),
        ] {
            let p = tmp.join(name);
            let mut f = File::create(&p).map_err(Error::io("create", &p))?;
            f.write_all(bytes)
                .and_then(|()| f.sync_all())
                .map_err(Error::io("write", &p))?;
        }
        Ok::<(), Error>(())
    })();
    if let Err(e) = result {
        let _ = fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let dst = checkpoints.join(name);
    if dst.exists() {
        // Same name (the same step): replace it only once the new one is complete.
        let old = checkpoints.join(format!(".{name}.old-{}", std::process::id()));
        fs::rename(&dst, &old).map_err(Error::io("move aside", &dst))?;
        fs::rename(&tmp, &dst).map_err(Error::io("rename the new checkpoint to", &dst))?;
        let _ = fs::remove_dir_all(&old);
    } else {
        fs::rename(&tmp, &dst).map_err(Error::io("rename the new checkpoint to", &dst))?;
    }
    if let Ok(d) = File::open(checkpoints) {
        let _ = d.sync_all();
    }
    if req.resumable {
        let latest = checkpoints.join(LATEST);
        write_atomically(&latest, name.as_bytes()).map_err(Error::io("write", &latest))?;
        prune(checkpoints, name, keep);
    }
    Ok(dst)
}

/// Removes what a run killed while writing a checkpoint left in `checkpoints`: its
/// `.NAME.tmp-PID` and `.NAME.old-PID` directories (each can hold a replay memory of
/// gigabytes). Returns how many were removed.
pub fn remove_leftovers(checkpoints: &Path) -> usize {
    let Ok(entries) = fs::read_dir(checkpoints) else {
        return 0;
    };
    let mine = std::process::id().to_string();
    let mut removed = 0;
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix('.') else {
            continue;
        };
        let pid = rest
            .rsplit_once(".tmp-")
            .or_else(|| rest.rsplit_once(".old-"));
        if let Some((_, pid)) = pid
            && pid != mine
            && fs::remove_dir_all(e.path()).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

/// Removes resumable `step-*` checkpoints older than the newest `keep` (never `current`).
fn prune(checkpoints: &Path, current: &str, keep: usize) {
    let Ok(entries) = fs::read_dir(checkpoints) else {
        return;
    };
    let mut steps: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("step-"))
        .collect();
    steps.sort();
    let n = steps.len();
    for name in steps.into_iter().take(n.saturating_sub(keep.max(1))) {
        if name != current {
            let _ = fs::remove_dir_all(checkpoints.join(name));
        }
    }
}

/// The folder of a run directory that holds its checkpoints.
pub const DIR: &str = "checkpoints";

/// The newest resumable checkpoint of a run directory, if any: the one `latest` names,
/// or, when `latest` is missing or names a directory that is gone (removed by hand),
/// the newest `step-*` checkpoint that is complete, with a note.
pub fn latest(run_dir: &Path) -> Result<Option<PathBuf>> {
    let checkpoints = run_dir.join(DIR);
    let p = checkpoints.join(LATEST);
    let named = match fs::read_to_string(&p) {
        Ok(name) => {
            let name = name.trim();
            if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
                return Err(Error::format(
                    &p,
                    format!("not a checkpoint name: {name:?}"),
                ));
            }
            let dir = checkpoints.join(name);
            // A checkpoint that is there but damaged is loaded, so that its problem is
            // named; only a missing one is passed over.
            if dir.exists() {
                return Ok(Some(dir));
            }
            Some(dir)
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(Error::io("read", &p)(e)),
    };
    let mut steps: Vec<PathBuf> = fs::read_dir(&checkpoints)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("step-"))
        .map(|e| e.path())
        .collect();
    steps.sort();
    let older = steps
        .into_iter()
        .rev()
        .find(|d| read_manifest(d, Needed::Everything).is_ok_and(|m| m.resumable));
    match (named, older) {
        (None, None) => Ok(None),
        (Some(gone), None) => Err(Error::format(
            &p,
            format!(
                "names {}, which does not exist, and no other checkpoint there is complete",
                gone.display()
            ),
        )),
        (gone, Some(dir)) => {
            let why = match gone {
                Some(g) => format!("names {}, which does not exist", g.display()),
                None => "is missing".to_string(),
            };
            eprintln!(
                "note: {} {why}; using {}, the newest complete checkpoint",
                p.display(),
                dir.display()
            );
            Ok(Some(dir))
        }
    }
}

/// Which files of a checkpoint a caller reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Needed {
    /// Every file `state.json` lists (resuming a run).
    Everything,
    /// Only `network.safetensors` (eval, play, infer act with the online network).
    Network,
}

/// Reads and checks `state.json` and the sizes of the `needed` files it lists (their
/// digests are checked as they are read).
pub fn read_manifest(dir: &Path, needed: Needed) -> Result<Manifest> {
    let p = dir.join("state.json");
    let text = fs::read(&p).map_err(Error::io("read", &p))?;
    let dp = dir.join(STATE_DIGEST);
    let want = match fs::read_to_string(&dp) {
        Ok(w) => Some(w),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(Error::io("read", &dp)(e)),
    };
    if want.as_ref().is_some_and(|w| digest(&text) != w.trim()) {
        return Err(Error::format(
            &p,
            format!("corrupt or edited (its digest is not the one in {STATE_DIGEST})"),
        ));
    }
    let m: Manifest =
        serde_json::from_slice(&text).map_err(|e| Error::format(&p, format!("corrupt: {e}")))?;
    match (m.format, want.is_some()) {
        (FORMAT, true) => {}
        (FORMAT_WITHOUT_DIGEST, false) => eprintln!(
            "note: checkpoint {} has format {FORMAT_WITHOUT_DIGEST}, written before {STATE_DIGEST} \
             existed: its state.json is not covered by a digest",
            dir.display()
        ),
        (FORMAT, false) => {
            return Err(Error::format(
                dir,
                format!(
                    "{STATE_DIGEST} is missing (format {FORMAT} writes it last, so the \
                     checkpoint is incomplete)"
                ),
            ));
        }
        (f, _) => {
            return Err(Error::format(
                &p,
                format!(
                    "format {f} is not one this build reads ({FORMAT_WITHOUT_DIGEST} or {FORMAT})"
                ),
            ));
        }
    }
    for f in &m.files {
        if f.name.contains(['/', '\\']) || f.name.starts_with('.') {
            return Err(Error::format(&p, format!("bad file name {:?}", f.name)));
        }
        if needed == Needed::Network && f.name != "network.safetensors" {
            continue;
        }
        let fp = dir.join(&f.name);
        let len = fs::metadata(&fp).map_err(Error::io("read", &fp))?.len();
        if len != f.bytes {
            return Err(Error::format(
                &fp,
                format!("truncated or damaged: {len} bytes, {} expected", f.bytes),
            ));
        }
    }
    Ok(m)
}

/// The bytes of a checkpoint file, checked against its entry in the manifest.
pub fn read_checked(dir: &Path, m: &Manifest, name: &str) -> Result<Vec<u8>> {
    let entry = m
        .files
        .iter()
        .find(|f| f.name == name)
        .ok_or_else(|| Error::format(&dir.join("state.json"), format!("lists no {name}")))?;
    let p = dir.join(name);
    let bytes = fs::read(&p).map_err(Error::io("read", &p))?;
    if bytes.len() as u64 != entry.bytes {
        return Err(Error::format(
            &p,
            format!("truncated: {} bytes, {} expected", bytes.len(), entry.bytes),
        ));
    }
    if digest(&bytes) != entry.digest {
        return Err(Error::format(
            &p,
            "corrupt: its digest does not match state.json",
        ));
    }
    Ok(bytes)
}

/// Loads a safetensors network, naming the file in errors.
pub fn load_network<A: Arch, const P: usize>(
    bytes: &[u8],
    path: &Path,
    params: &mut Params<A, P>,
) -> Result<()> {
    params
        .load_safetensors(bytes)
        .with_context(|| format!("cannot load {} as a {} network", path.display(), A::NAME))
}

/// Restores the trainer's networks and optimizer moments from a checked checkpoint.
pub fn load_trainer<A: Arch, const P: usize, const S: usize>(
    dir: &Path,
    m: &Manifest,
    trainer: &mut Trainer<A, P, S>,
) -> Result<()> {
    if m.arch != A::NAME {
        return Err(Error::Usage(format!(
            "checkpoint {} holds a {} network, not {}",
            dir.display(),
            m.arch,
            A::NAME
        )));
    }
    for (file, which) in [("network.safetensors", 0), ("target.safetensors", 1)] {
        let bytes = read_checked(dir, m, file)?;
        let params = if which == 0 {
            &mut trainer.online
        } else {
            &mut trainer.target
        };
        load_network(&bytes, &dir.join(file), params)?;
        if params.n_actions() != m.n_actions {
            return Err(Error::format(
                &dir.join(file),
                format!(
                    "{} actions, state.json says {}",
                    params.n_actions(),
                    m.n_actions
                ),
            ));
        }
    }
    let file = "optimizer.safetensors";
    let p = dir.join(file);
    let bytes = read_checked(dir, m, file)?;
    let at = || p.display().to_string();
    let st = SafeTensors::parse(&bytes).with_context(at)?;
    trainer.m.fill(0.0);
    trainer.v.fill(0.0);
    for s in &tensor_specs::<A>(m.n_actions) {
        for (prefix, flat) in [("m.", &mut trainer.m), ("v.", &mut trainer.v)] {
            let name = format!("{prefix}{}", s.name);
            let t = st
                .find(&name)
                .with_context(at)?
                .ok_or_else(|| Error::format(&p, format!("tensor `{name}` is missing")))?;
            if t.shape() != s.dims() {
                return Err(Error::format(
                    &p,
                    format!("tensor `{name}` has the wrong shape"),
                ));
            }
            t.read_f32(s.of_mut(&mut flat[..])).with_context(at)?;
            if let Some(i) = s.of(&flat[..]).iter().position(|x| !x.is_finite()) {
                return Err(Error::format(
                    &p,
                    format!(
                        "tensor `{name}` holds a non-finite value (NaN or infinity) at element {i}"
                    ),
                ));
            }
        }
    }
    trainer.steps = m.optimizer_steps;
    Ok(())
}

/// Fills a restored replay memory from `replay.bin`, checking its digest.
pub fn load_replay(dir: &Path, m: &Manifest, replay: &mut ReplayMemory<'_>) -> Result<()> {
    let p = dir.join("replay.bin");
    let entry = m
        .files
        .iter()
        .find(|f| f.name == "replay.bin")
        .ok_or_else(|| Error::format(&dir.join("state.json"), "lists no replay.bin"))?;
    let (frames, meta) = replay.storage_mut();
    let want = (frames.len() + meta.len()) as u64;
    if want != entry.bytes || frames.len() != meta.len() / META_LEN * FRAME_LEN {
        return Err(Error::format(
            &p,
            format!("{} bytes do not describe the replay counters", entry.bytes),
        ));
    }
    let f = File::open(&p).map_err(Error::io("open", &p))?;
    let mut r = BufReader::with_capacity(1 << 22, f);
    let mut d = Digest::default();
    for region in [frames, meta] {
        for chunk in region.chunks_mut(1 << 22) {
            r.read_exact(chunk).map_err(|e| {
                if e.kind() == std::io::ErrorKind::UnexpectedEof {
                    Error::format(&p, format!("truncated: fewer than {} bytes", entry.bytes))
                } else {
                    Error::io("read", &p)(e)
                }
            })?;
            d.update(chunk);
        }
    }
    if d.hex() != entry.digest {
        return Err(Error::format(
            &p,
            "corrupt: its digest does not match state.json",
        ));
    }
    Ok(())
}

/// Where a `--checkpoint` argument points: a checkpoint directory, a file in one, or a
/// run directory (the newest of its latest checkpoint and `final/`, by agent step;
/// `final/` on a tie). Returns the directory when there is one, and the network file.
pub fn resolve(arg: &Path) -> Result<(Option<PathBuf>, PathBuf)> {
    if arg.is_dir() {
        if arg.join("state.json").is_file() {
            return Ok((Some(arg.to_path_buf()), arg.join("network.safetensors")));
        }
        let fin = arg.join("final");
        let candidates = [
            latest(arg)?,
            Some(fin).filter(|d| d.join("state.json").is_file()),
        ];
        // A candidate whose state.json cannot be read counts as step 0 here; loading it
        // then names the problem.
        let step = |d: &Path| read_manifest(d, Needed::Network).map_or(0, |m| m.steps);
        let newest = candidates
            .into_iter()
            .flatten()
            .max_by_key(|d| (step(d), d.ends_with("final")));
        if let Some(dir) = newest {
            return Ok((Some(dir.clone()), dir.join("network.safetensors")));
        }
        return Err(Error::Usage(format!(
            "{} is neither a checkpoint nor a run directory with checkpoints",
            arg.display()
        )));
    }
    if !arg.is_file() {
        return Err(Error::Usage(format!(
            "checkpoint {} does not exist",
            arg.display()
        )));
    }
    let dir = arg
        .parent()
        .filter(|d| d.join("state.json").is_file())
        .map(Path::to_path_buf);
    Ok((dir, arg.to_path_buf()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_killed_writers_temporary_directories_are_removed_and_nothing_else() {
        let d = std::env::temp_dir().join(format!("std-host-leftovers-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        let mine = format!(".step-0000000300.tmp-{}", std::process::id());
        for name in [
            "step-0000000100",
            ".step-0000000200.tmp-999999",
            ".step-0000000200.old-999998",
            mine.as_str(),
            ".hidden",
        ] {
            fs::create_dir_all(d.join(name).join("x")).unwrap();
        }
        assert_eq!(remove_leftovers(&d), 2);
        let mut left: Vec<String> = fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        let mut want = vec![".hidden".to_string(), mine, "step-0000000100".to_string()];
        want.sort();
        assert_eq!(left, want);
        let _ = fs::remove_dir_all(&d);
    }
}
