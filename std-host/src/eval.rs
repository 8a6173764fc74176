//! `std-host eval`: plays epsilon-greedy games with a trained network and reports the
//! mean, standard deviation and best score (the paper's Table 1).

use crate::args::{PrecisionArg, parse_unit, parse_unit_f32};
use std::path::{Path, PathBuf};

use clap::Args;
use dqn_core::ale::Rom;
use dqn_core::learn::agent::{self, EnvFactory};
use dqn_core::learn::net::{Arch, Nature2015, Nips2013, Policy, Precision};
use dqn_core::util::in_place::boxed;
use dqn_core::util::md5::md5;

use crate::arch::{NetArch, with_arch};
use crate::checkpoint;
use crate::error::{Error, Result, ResultExt};
use crate::train::{PhiArg, RunConfig, Source, check_manifest};

#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// A checkpoint: its directory, its network.safetensors, a run directory (the newest
    /// of its latest checkpoint and final/), or any PyTorch safetensors state_dict of
    /// either network (a model `export` wrote plays with the game and the settings its
    /// entry in the manifest.json beside it records).
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// ROM file or game name [default: the one the checkpoint was trained on, or the
    /// game a models manifest.json beside a safetensors file names].
    #[arg(long)]
    pub rom: Option<String>,
    /// Play a ROM named after a game whose MD5 it does not have with that game's rules
    /// (as `train --force-game`; a checkpoint trained so on this ROM needs no flag).
    #[arg(long)]
    pub force_game: bool,
    /// Play this many agent steps (the unfinished last game is not counted).
    #[arg(long, conflicts_with = "episodes", value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Play this many whole games [default: 30].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub episodes: Option<u64>,
    /// Epsilon of the epsilon-greedy policy.
    #[arg(long, default_value_t = 0.05, value_parser = parse_unit)]
    pub epsilon: f64,
    /// Seed of the evaluation (exploration, no-op starts, sticky actions).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Network architecture, for a bare safetensors file [default: from the file's shapes].
    #[arg(long, value_enum)]
    pub arch: Option<NetArch>,
    /// Preprocessing [default: the checkpoint's, else the architecture's].
    #[arg(long, value_enum)]
    pub phi: Option<PhiArg>,
    /// Frames per agent step [default: the checkpoint's, else the preset's].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub frame_skip: Option<u32>,
    /// No-op starts 1..=N, N at most 10,000 [default: the checkpoint's, else the preset's].
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=crate::args::MAX_NOOP as i64))]
    pub noop_max: Option<u32>,
    /// Sticky-action probability [default: the checkpoint's, else 0].
    #[arg(long, value_parser = parse_unit_f32)]
    pub sticky_actions: Option<f32>,
    #[arg(long, value_enum, help = crate::args::PRECISION_HELP)]
    pub precision: Option<PrecisionArg>,
    /// Mode and difficulty [default: the checkpoint's, else the game's].
    #[command(flatten)]
    pub variant: crate::args::GameVariant,
    /// Print one JSON object instead of a sentence.
    #[arg(long)]
    pub json: bool,
}

impl EvalArgs {
    /// `eval --checkpoint checkpoint` with every other flag at its default.
    pub fn of(checkpoint: PathBuf) -> Self {
        EvalArgs {
            checkpoint,
            rom: None,
            force_game: false,
            steps: None,
            episodes: None,
            epsilon: 0.05,
            seed: 0,
            arch: None,
            phi: None,
            frame_skip: None,
            noop_max: None,
            sticky_actions: None,
            precision: None,
            variant: Default::default(),
            json: false,
        }
    }
}

/// The architecture of a safetensors network (see [`crate::infer::detect_arch`]).
fn infer_arch(bytes: &[u8], path: &Path) -> Result<NetArch> {
    crate::infer::detect_arch(bytes, path)
}

/// The result of an evaluation.
#[derive(Clone, Debug)]
pub struct EvalReport {
    pub game: String,
    pub stats: agent::EvalStats,
    pub epsilon: f64,
}

pub fn run(args: EvalArgs) -> Result<()> {
    let r = evaluate(&args)?;
    let s = &r.stats;
    if args.json {
        println!(
            "{}",
            serde_json::json!({"game": r.game, "episodes": s.episodes, "mean": s.mean,
                "std": s.std, "best": s.best, "epsilon": r.epsilon, "agent_steps": s.steps,
                "emulator_frames": s.frames, "partial_episode": s.partial})
        );
    } else if s.partial {
        println!(
            "{}: no game finished in {} agent steps; the unfinished one scored {} (epsilon {})",
            r.game, s.steps, s.mean, r.epsilon
        );
    } else {
        println!(
            "{}: {} games, mean {:.2}, std {:.2}, best {} (epsilon {}, {} agent steps, {} emulator frames)",
            r.game, s.episodes, s.mean, s.std, s.best, r.epsilon, s.steps, s.frames
        );
    }
    Ok(())
}

/// A checkpoint loaded and checked against its ROM, with the settings to play it with:
/// what `eval` and `play` share.
pub struct Loaded {
    pub rom: crate::rom::Rom,
    pub net_bytes: Vec<u8>,
    pub net_path: PathBuf,
    pub arch: NetArch,
    pub game: dqn_core::ale::Game,
    pub phi: PhiArg,
    pub frame_skip: u32,
    pub noop_max: u32,
    pub sticky: f32,
    pub max_episode_frames: u32,
    pub precision: Precision,
    pub variant: crate::args::GameVariant,
    /// The checkpoint's `state.json`, unless a bare safetensors file was given.
    pub manifest: Option<checkpoint::Manifest>,
    /// The preset of the run configuration the checkpoint records, if any.
    pub preset: Option<crate::train::Preset>,
}

impl Loaded {
    /// The evaluation of `epsilon`-greedy play for `steps` agent steps, else `episodes`
    /// whole games, with the loaded settings.
    pub fn eval_config(
        &self,
        epsilon: f64,
        steps: Option<u64>,
        episodes: u64,
    ) -> agent::EvalConfig {
        agent::EvalConfig {
            phi: self.phi.mode(),
            frame_skip: self.frame_skip,
            noop_max: self.noop_max,
            epsilon,
            steps,
            episodes,
        }
    }

    /// The environment factory of the evaluation settings (the ROM checked by [`load`]).
    pub fn factory(&self) -> Result<EnvFactory<'_>> {
        Rom::identify(&self.rom.bytes, &self.rom.stem())
            .and_then(|r| {
                let c = agent::env_config(self.sticky, self.max_episode_frames);
                EnvFactory::new(r, self.variant.apply(c))
            })
            .with_context(|| format!("ROM {}", self.rom.path.display()))
    }
}

/// Loads the checkpoint, checks it against the ROM and plays.
pub fn evaluate(args: &EvalArgs) -> Result<EvalReport> {
    let l = load(args)?;
    let factory = l.factory()?;
    let config = l.eval_config(args.epsilon, args.steps, args.episodes.unwrap_or(30));
    let (bytes, path) = (&l.net_bytes, &l.net_path);
    let stats = with_arch!(
        l.arch,
        play(bytes, path, l.precision, &factory, &config, args.seed)
    )?;
    Ok(EvalReport {
        game: l.game.name().to_string(),
        stats,
        epsilon: args.epsilon,
    })
}

/// Resolves and checks the checkpoint of `args` (its network, architecture, game and
/// ROM) and the settings to play with (the arguments, else the checkpoint's run
/// configuration, else the architecture's preset).
pub fn load(args: &EvalArgs) -> Result<Loaded> {
    let (dir, net_path) = checkpoint::resolve(&args.checkpoint)?;
    let manifest = match &dir {
        Some(d) => Some(checkpoint::read_manifest(d, checkpoint::Needed::Network)?),
        None => None,
    };
    // A bare file that `export` wrote plays with the settings its entry records.
    let model = match &dir {
        Some(_) => None,
        None => crate::export::entry_of(&net_path)?,
    };
    // A run configuration that is there but does not parse is an error: falling back to
    // the preset's settings would play with settings the run never had. (A checkpoint
    // written outside `train` may hold none: null or `{}`.)
    let holds_config = |c: &serde_json::Value| !c.is_null() && c != &serde_json::json!({});
    let run_config: Option<RunConfig> = match (&manifest, &dir) {
        (Some(m), Some(d)) if holds_config(&m.config) => {
            Some(serde_json::from_value(m.config.clone()).map_err(|e| {
                Error::format(
                    &d.join("state.json"),
                    format!("the run configuration it holds is not one: {e}"),
                )
            })?)
        }
        _ => None,
    };
    if let (Some(c), Some(d)) = (&run_config, &dir) {
        // The settings eval plays with are read back from disk: checked as train's flags
        // are (a noop_max of 4e9 would run for hours, ignoring --steps).
        c.validate(Source::File(&d.join("state.json")))?;
    }
    let rom_spec = match (&args.rom, &manifest) {
        (Some(r), _) => r.clone(),
        (None, Some(m)) => run_config
            .as_ref()
            .map(|c| c.rom_path.clone())
            .filter(|p| Path::new(p).is_file())
            .unwrap_or_else(|| m.game.clone()),
        (None, None) => match &model {
            Some(e) => e.game.clone(),
            None => {
                return Err(Error::Usage(
                    "--rom is required with a bare safetensors file that no manifest.json \
                     beside it lists"
                        .into(),
                ));
            }
        },
    };
    let rom = crate::rom::load(&rom_spec)?;
    let net_bytes = match (&dir, &manifest) {
        (Some(d), Some(m)) if net_path.file_name() == Some("network.safetensors".as_ref()) => {
            checkpoint::read_checked(d, m, "network.safetensors")?
        }
        _ => std::fs::read(&net_path).map_err(Error::io("read", &net_path))?,
    };
    if let Some(e) = &model {
        crate::export::check_entry(e, &net_bytes, &net_path)?;
    }
    let arch_name = manifest.as_ref().map(|m| m.arch.as_str());
    let arch = match (
        args.arch,
        arch_name.or(model.as_ref().map(|e| e.arch.as_str())),
    ) {
        (Some(a), _) => a,
        (None, Some(Nature2015::NAME)) => NetArch::Nature2015,
        (None, Some(Nips2013::NAME)) => NetArch::Nips2013,
        _ => infer_arch(&net_bytes, &net_path)?,
    };
    let md5 = checkpoint::hex_encode(&md5(&rom.bytes));
    // A run trained with --force-game on this very ROM chose it then.
    let forced = run_config
        .as_ref()
        .is_some_and(|c| c.force_game && c.rom_md5 == md5);
    let path = rom.path.display().to_string();
    let r = crate::rom::identify(&rom.bytes, &rom.stem(), &path, args.force_game || forced)?;
    let probe =
        EnvFactory::new(r, agent::env_config(0.0, 0)).with_context(|| format!("ROM {path}"))?;
    let game = probe.game();
    if let (Some(m), Some(d)) = (&manifest, &dir) {
        check_manifest(
            m,
            d,
            arch.name(),
            game.name(),
            game.spec().minimal_actions.len(),
            "",
        )?;
        if m.rom_md5 != md5 {
            eprintln!(
                "note: ROM {} differs from the one the checkpoint was trained with (MD5)",
                rom.path.display()
            );
        }
    }
    if let Some(e) = model.as_ref().filter(|e| e.rom_md5 != md5) {
        eprintln!(
            "note: ROM {} differs from the one the model's manifest entry was evaluated on \
             (MD5 {})",
            rom.path.display(),
            e.rom_md5
        );
    }
    match (&manifest, &model) {
        (Some(m), _) => eprintln!(
            "loaded {} ({} network, {}, agent step {})",
            net_path.display(),
            arch.name(),
            m.game,
            m.steps
        ),
        (None, Some(e)) => eprintln!(
            "loaded {} ({} network, {}, agent step {}; settings from its manifest entry)",
            net_path.display(),
            arch.name(),
            e.game,
            e.agent_steps
        ),
        (None, None) => eprintln!("loaded {} ({} network)", net_path.display(), arch.name()),
    }
    let preset = run_config.as_ref().map(|c| c.preset);
    let mut base = run_config.unwrap_or_else(|| RunConfig::preset(arch.preset(), game));
    if let Some(e) = &model {
        e.eval.settings_into(&mut base);
        // Read from a file, so checked as train's flags are.
        base.validate(Source::File(&crate::export::manifest_path(&net_path)))?;
    }
    let phi = args.phi.unwrap_or(base.phi);
    let frame_skip = args.frame_skip.unwrap_or(base.frame_skip);
    let noop_max = args.noop_max.unwrap_or(base.noop_max);
    let sticky = args.sticky_actions.unwrap_or(base.sticky_actions);
    Ok(Loaded {
        rom,
        net_bytes,
        net_path,
        arch,
        game,
        phi,
        frame_skip,
        noop_max,
        sticky,
        max_episode_frames: base.max_episode_frames,
        precision: PrecisionArg::or_best(args.precision),
        variant: crate::args::GameVariant {
            mode: args.variant.mode.or(base.mode),
            difficulty: args.variant.difficulty.or(base.difficulty),
        },
        manifest,
        preset,
    })
}

/// A network for `game` from safetensors bytes (its action count checked), to act with.
pub fn load_net<A: Arch, const P: usize, const S: usize>(
    bytes: &[u8],
    path: &Path,
    game: dqn_core::ale::Game,
    precision: Precision,
) -> Result<Box<Policy<A, P, S>>> {
    let mut policy = boxed::<Policy<A, P, S>>(());
    policy.set_precision(precision)?;
    checkpoint::load_network(bytes, path, &mut policy.params)?;
    let want = game.spec().minimal_actions.len();
    if policy.params.n_actions() != want {
        return Err(Error::Usage(format!(
            "{}: the network has {} actions, but {} has {want}",
            path.display(),
            policy.params.n_actions(),
            game.name()
        )));
    }
    Ok(policy)
}

/// Plays the evaluation of `config` with the network of safetensors `bytes`.
pub fn play<A: Arch, const P: usize, const S: usize>(
    bytes: &[u8],
    path: &Path,
    precision: Precision,
    factory: &EnvFactory<'_>,
    config: &agent::EvalConfig,
    seed: u64,
) -> Result<agent::EvalStats> {
    let mut policy = load_net::<A, P, S>(bytes, path, factory.game(), precision)?;
    Ok(agent::evaluate(factory, config, &mut *policy, seed)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: EvalArgs,
    }

    #[test]
    fn of_gives_the_flags_defaults() {
        let parsed = Cli::try_parse_from(["eval", "--checkpoint", "x"])
            .unwrap()
            .args;
        assert_eq!(
            format!("{parsed:?}"),
            format!("{:?}", EvalArgs::of("x".into()))
        );
    }

    #[test]
    fn a_noop_max_beyond_the_bound_is_refused() {
        let parse = |n: &str| Cli::try_parse_from(["eval", "--checkpoint", "x", "--noop-max", n]);
        assert!(parse("4000000000").is_err());
        assert!(parse("10001").is_err());
        assert_eq!(parse("30").unwrap().args.noop_max, Some(30));
    }
}
