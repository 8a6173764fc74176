//! `std-host export`: a trained network as a model to ship. The file is a safetensors
//! state_dict with PyTorch's names, its tensors stored as bf16 (half the bytes of f32,
//! the same range); its entry in the `manifest.json` beside it names the game, the ROM
//! (MD5), the preset, the agent steps it was trained for, and the score of the paper's
//! protocol (30 games at epsilon 0.05 unless told otherwise) played by the exported
//! weights themselves, so that the number shipped is the number of the file shipped.

use std::path::{Path, PathBuf};

use clap::Args;
use dqn_core::learn::net::bf16::Bf16Kernel;
use dqn_core::learn::net::gemm::Kernel;
use dqn_core::learn::net::safetensors::Stored;
use dqn_core::learn::net::{Arch, Params, Precision};
use dqn_core::util::in_place::boxed;
use dqn_core::util::md5::md5;
use serde::{Deserialize, Serialize};

use crate::args::{PrecisionArg, parse_unit};
use crate::checkpoint;
use crate::error::{Error, Result};
use crate::eval::{self, EvalArgs, play};
use crate::train::{PhiArg, RunConfig};

/// The name of the manifest next to exported models.
pub const MANIFEST: &str = "manifest.json";
/// The manifest format this version writes.
const FORMAT: u32 = 1;

#[derive(Args, Debug, Clone)]
pub struct ExportArgs {
    /// The checkpoint to ship: a checkpoint directory (a run's `best/`, one of its
    /// `checkpoints/`) or a run directory, as `eval --checkpoint`. Its `state.json`
    /// names the game, the run's settings and the agent steps.
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// The model file to write (e.g. `models/breakout.safetensors`); its entry goes
    /// into `manifest.json` in the same folder, replacing one for the same file name.
    #[arg(long)]
    pub out: PathBuf,
    /// ROM file or game name to evaluate on [default: the one the checkpoint was
    /// trained on].
    #[arg(long)]
    pub rom: Option<String>,
    /// Whole games of the evaluation the manifest records.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u64).range(1..))]
    pub episodes: u64,
    /// Epsilon of the evaluation's epsilon-greedy policy.
    #[arg(long, default_value_t = 0.05, value_parser = parse_unit)]
    pub epsilon: f64,
    /// Seed of the evaluation (exploration, no-op starts).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[arg(long, value_enum, help = crate::args::PRECISION_HELP)]
    pub precision: Option<PrecisionArg>,
}

/// `manifest.json`: the models of a folder.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    pub format: u32,
    pub models: Vec<Model>,
}

/// One exported model.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Model {
    /// The file's name, in the manifest's folder.
    pub file: String,
    /// ALE ROM name of the game.
    pub game: String,
    /// MD5 of the ROM the evaluation played.
    pub rom_md5: String,
    /// `nips2013` or `nature2015`.
    pub arch: String,
    /// The training run's preset, when the checkpoint records its run configuration.
    pub preset: Option<String>,
    /// Agent steps the network was trained for.
    pub agent_steps: u64,
    /// The safetensors dtype of every tensor.
    pub dtype: String,
    pub bytes: u64,
    /// MD5 of the file.
    pub md5: String,
    /// The mean score of the training run's epoch evaluation that made this its best
    /// network, when it came from `best/`.
    pub training_eval_mean_score: Option<f64>,
    /// The evaluation of the exported file.
    pub eval: ModelEval,
}

/// The evaluation an exported model's manifest entry records.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ModelEval {
    pub episodes: u64,
    pub mean: f64,
    pub std: f64,
    pub best: i64,
    pub epsilon: f64,
    pub seed: u64,
    /// `f32` or `bf16`: the precision the network computed in.
    pub precision: String,
    /// The matrix kernel it computed with (`bench net --json`'s `"kernel"`): another
    /// kernel may add in another order, so its games may part ways with these.
    pub kernel: String,
    pub phi: PhiArg,
    pub frame_skip: u32,
    pub noop_max: u32,
    pub sticky_actions: f32,
    pub max_episode_frames: u32,
    pub mode: Option<u32>,
    pub difficulty: Option<u32>,
    pub agent_steps: u64,
}

impl ModelEval {
    /// `config` with the settings this evaluation played with: what `eval` and `play`
    /// use for a model file its manifest lists, unless a flag says otherwise.
    pub fn settings_into(&self, config: &mut RunConfig) {
        config.phi = self.phi;
        config.frame_skip = self.frame_skip;
        config.noop_max = self.noop_max;
        config.sticky_actions = self.sticky_actions;
        config.max_episode_frames = self.max_episode_frames;
        config.mode = self.mode;
        config.difficulty = self.difficulty;
    }
}

pub fn run(args: ExportArgs) -> Result<()> {
    let m = export(&args)?;
    let e = &m.eval;
    println!(
        "{}: {} ({} {}, agent step {}, {} bytes); {} games, mean {:.2}, std {:.2}, best {} \
         (epsilon {}, {} precision); entry in {}",
        args.out.display(),
        m.game,
        m.arch,
        m.dtype,
        m.agent_steps,
        m.bytes,
        e.episodes,
        e.mean,
        e.std,
        e.best,
        e.epsilon,
        e.precision,
        manifest_path(&args.out).display()
    );
    Ok(())
}

/// The manifest next to model file `out`.
pub fn manifest_path(out: &Path) -> PathBuf {
    out.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .join(MANIFEST)
}

/// Reads a models manifest; `None` when there is none yet.
pub fn read_manifest(path: &Path) -> Result<Option<Manifest>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io("read", path)(e)),
    };
    let m: Manifest = serde_json::from_str(&text)
        .map_err(|e| Error::format(path, format!("not a models manifest: {e}")))?;
    if m.format != FORMAT {
        return Err(Error::format(
            path,
            format!("format {} (this version reads {FORMAT})", m.format),
        ));
    }
    Ok(Some(m))
}

/// The entry of the models manifest beside `file` that lists it, if any.
pub fn entry_of(file: &Path) -> Result<Option<Model>> {
    let Some(name) = file.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Ok(None);
    };
    let Some(m) = read_manifest(&manifest_path(file))? else {
        return Ok(None);
    };
    Ok(m.models.into_iter().find(|e| e.file == name))
}

/// Errors unless `bytes`, read from `path`, are the file entry `e` describes.
pub fn check_entry(e: &Model, bytes: &[u8], path: &Path) -> Result<()> {
    let got = checkpoint::hex_encode(&md5(bytes));
    if got != e.md5 {
        return Err(Error::format(
            path,
            format!(
                "its MD5 is {got}, but its entry in {} says {}: the file was replaced after \
                 `std-host export` wrote it; export it again",
                manifest_path(path).display(),
                e.md5
            ),
        ));
    }
    Ok(())
}

/// Exports, evaluates and records the model; returns its manifest entry. Nothing but
/// the folder is written unless every step before it succeeded: the existing manifest
/// is read first, the model is evaluated from its bytes in memory, then the file and the
/// manifest are each replaced whole.
pub fn export(args: &ExportArgs) -> Result<Model> {
    let file = args
        .out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| n != MANIFEST)
        .ok_or_else(|| {
            Error::Usage(format!(
                "--out {}: give a model file name, e.g. models/breakout.safetensors",
                args.out.display()
            ))
        })?;
    let manifest_path = manifest_path(&args.out);
    let folder = manifest_path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(folder).map_err(Error::io("create", folder))?;
    let mut manifest = read_manifest(&manifest_path)?.unwrap_or(Manifest {
        format: FORMAT,
        models: Vec::new(),
    });
    let eval_args = EvalArgs {
        rom: args.rom.clone(),
        episodes: Some(args.episodes),
        epsilon: args.epsilon,
        seed: args.seed,
        precision: args.precision,
        ..EvalArgs::of(args.checkpoint.clone())
    };
    let l = eval::load(&eval_args)?;
    let Some(state) = &l.manifest else {
        return Err(Error::Usage(format!(
            "--checkpoint {}: export needs a checkpoint directory, whose state.json names the \
             game and the agent steps, not a bare safetensors file",
            args.checkpoint.display()
        )));
    };
    let bytes = crate::arch::with_arch!(l.arch, bf16_model(&l.net_bytes, &l.net_path))?;
    let factory = l.factory()?;
    let config = l.eval_config(args.epsilon, None, args.episodes);
    let stats = crate::arch::with_arch!(
        l.arch,
        play(&bytes, &args.out, l.precision, &factory, &config, args.seed)
    )?;
    let model = Model {
        file: file.clone(),
        game: l.game.name().to_string(),
        rom_md5: checkpoint::hex_encode(&md5(&l.rom.bytes)),
        arch: l.arch.name().to_string(),
        preset: l.preset.map(|p| p.name().to_string()),
        agent_steps: state.steps,
        dtype: Stored::Bf16.dtype().to_string(),
        bytes: bytes.len() as u64,
        md5: checkpoint::hex_encode(&md5(&bytes)),
        training_eval_mean_score: state.eval_mean_score,
        eval: ModelEval {
            episodes: stats.episodes,
            mean: stats.mean,
            std: stats.std,
            best: stats.best,
            epsilon: args.epsilon,
            seed: args.seed,
            precision: match l.precision {
                Precision::F32 => "f32",
                Precision::Bf16 => "bf16",
            }
            .to_string(),
            kernel: kernel_name(l.precision).to_string(),
            phi: l.phi,
            frame_skip: l.frame_skip,
            noop_max: l.noop_max,
            sticky_actions: l.sticky,
            max_episode_frames: l.max_episode_frames,
            mode: l.variant.mode,
            difficulty: l.variant.difficulty,
            agent_steps: stats.steps,
        },
    };
    manifest.models.retain(|m| m.file != file);
    manifest.models.push(model.clone());
    manifest.models.sort_by(|a, b| a.file.cmp(&b.file));
    let json = serde_json::to_string_pretty(&manifest).expect("a manifest serialises") + "\n";
    crate::files::write_atomically(&args.out, &bytes).map_err(Error::io("write", &args.out))?;
    crate::files::write_atomically(&manifest_path, json.as_bytes())
        .map_err(Error::io("write", &manifest_path))?;
    Ok(model)
}

/// The kernel a network computing in `precision` runs on here.
pub fn kernel_name(precision: Precision) -> &'static str {
    match precision {
        Precision::F32 => Kernel::detect().name(),
        Precision::Bf16 => Bf16Kernel::detect_permitted().name(),
    }
}

/// The network of safetensors `bytes` (checked as every load is), stored as bf16.
fn bf16_model<A: Arch, const P: usize, const S: usize>(
    bytes: &[u8],
    path: &Path,
) -> Result<Vec<u8>> {
    let mut params = boxed::<Params<A, P>>(());
    checkpoint::load_network(bytes, path, &mut params)?;
    Ok(checkpoint::network_bytes(&params, Stored::Bf16))
}
