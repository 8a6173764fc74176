//! `std-host train`: deep Q-learning (Algorithm 1) from the command line, with presets,
//! a run directory, metrics, evaluation, checkpoints and resuming.
//!
//! The run directory holds `config.json` (every setting the run uses), `metrics.jsonl`
//! (CleanRL's metric names, one JSON object per line, each with `global_step` = agent
//! steps and `emulator_frames`), `checkpoints/` (see [`crate::checkpoint`]) and `final/`
//! (the state at the last step).

use crate::args::{PrecisionArg, parse_unit, parse_unit_f32};
use std::fs::{self, File, OpenOptions};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::{Args, ValueEnum};
use dqn_core::ale::Game;
use dqn_core::ale::Rom;
use dqn_core::learn::agent::{
    self, Agent, AgentConfig, AgentState, Clock, EnvFactory, EpsilonSchedule, EvalConfig,
    Minibatch, PhaseTimes, seeds,
};
use dqn_core::learn::net::{
    Arch, ArchKind, Loss, Nature2015, Nips2013, Optimizer, Precision, TargetMode, TdConfig,
    TrainConfig, Trainer,
};
use dqn_core::learn::preprocess::{PhiMode, STATE_LEN};
use dqn_core::learn::replay::ReplayMemory;
use dqn_core::util::md5::md5;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::checkpoint::{self, Manifest, SaveRequest};
use crate::files::write_atomically;
use crate::infer::on_big_stack;
use crate::learner::{ThreadedLearner, extra_workspaces};
use crate::rom;

/// Hyperparameter presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The paper (Mnih et al. 2013): RMSProp, squared error, no target network, one update
    /// per step, epsilon 1 -> 0.1 over 1M steps, replay 1M, 10M steps; unstated values
    /// from deep_q_rl's run_nips.py.
    Nips2013,
    /// Nature 2015 (Mnih et al.): DeepMind's RMSProp, Huber loss, target network every
    /// 10,000 steps, an update every 4 steps, 50,000 warm-up steps, 50M steps.
    Nature2015,
}

impl Preset {
    /// The core's preset.
    pub fn core(self) -> agent::Preset {
        match self {
            Preset::Nips2013 => agent::Preset::Nips2013,
            Preset::Nature2015 => agent::Preset::Nature2015,
        }
    }
}

/// The network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NetArch {
    /// conv 16x8x8/4, conv 32x4x4/2, fc 256.
    Nips2013,
    /// conv 32x8x8/4, conv 64x4x4/2, conv 64x3x3/1, fc 512.
    Nature2015,
}

impl NetArch {
    pub fn name(self) -> &'static str {
        ArchKind::from(self).name()
    }
}

impl From<NetArch> for ArchKind {
    fn from(a: NetArch) -> ArchKind {
        match a {
            NetArch::Nips2013 => ArchKind::Nips2013,
            NetArch::Nature2015 => ArchKind::Nature2015,
        }
    }
}

impl From<ArchKind> for NetArch {
    fn from(a: ArchKind) -> NetArch {
        match a {
            ArchKind::Nips2013 => NetArch::Nips2013,
            ArchKind::Nature2015 => NetArch::Nature2015,
        }
    }
}

/// The preprocessing phi.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PhiArg {
    /// Grey, area-resized to 110x84, rows 18..102.
    Nips2013,
    /// Max of the skip's last two grey frames, area-resized to 84x84.
    Nature2015,
}

impl PhiArg {
    pub fn mode(self) -> PhiMode {
        match self {
            PhiArg::Nips2013 => PhiMode::Nips2013,
            PhiArg::Nature2015 => PhiMode::Nature2015,
        }
    }
}

impl From<PhiMode> for PhiArg {
    fn from(m: PhiMode) -> PhiArg {
        match m {
            PhiMode::Nips2013 => PhiArg::Nips2013,
            PhiMode::Nature2015 => PhiArg::Nature2015,
        }
    }
}

/// The optimizer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OptimizerKind {
    /// deep_q_rl's (Lasagne's) RMSProp: p -= lr g / sqrt(v + eps).
    RmspropLasagne,
    /// DeepMind's centered RMSProp: p -= lr g / sqrt(v - m^2 + eps).
    RmspropDeepmind,
    /// PyTorch's RMSprop: p -= lr g / (sqrt(v) + eps).
    Rmsprop,
    /// Adam (decay = beta2, beta1 = 0.9).
    Adam,
}

impl OptimizerKind {
    /// The kind, learning rate, decay and epsilon of a core optimizer (Adam's beta1 is
    /// always 0.9, PyTorch's RMSprop never centered, as the flags build them).
    fn of(o: Optimizer) -> (OptimizerKind, f32, f32, f32) {
        match o {
            Optimizer::LasagneRmsProp { lr, rho, eps } => {
                (OptimizerKind::RmspropLasagne, lr, rho, eps)
            }
            Optimizer::DeepMindRmsProp { lr, decay, eps } => {
                (OptimizerKind::RmspropDeepmind, lr, decay, eps)
            }
            Optimizer::RmsProp { lr, alpha, eps, .. } => (OptimizerKind::Rmsprop, lr, alpha, eps),
            Optimizer::Adam { lr, beta2, eps, .. } => (OptimizerKind::Adam, lr, beta2, eps),
        }
    }
}

/// The TD loss.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LossArg {
    /// (Q - y)^2.
    Squared,
    /// Huber (error clipped to [-1, 1] in the gradient).
    Huber,
}

impl From<Loss> for LossArg {
    fn from(l: Loss) -> LossArg {
        match l {
            Loss::Squared => LossArg::Squared,
            Loss::Huber => LossArg::Huber,
        }
    }
}

/// Every setting of a run (`config.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    pub preset: Preset,
    pub game: String,
    pub rom_path: String,
    pub rom_md5: String,
    pub seed: u64,
    /// Agent steps to train for.
    pub steps: u64,
    pub arch: NetArch,
    pub phi: PhiArg,
    pub optimizer: OptimizerKind,
    pub lr: f32,
    /// RMSProp's decay (rho / alpha) or Adam's beta2.
    pub opt_decay: f32,
    pub opt_eps: f32,
    pub loss: LossArg,
    pub gamma: f32,
    /// A separate target network.
    pub target_network: bool,
    pub double_dqn: bool,
    /// Agent steps between target copies.
    pub target_update_every: u64,
    pub batch_size: usize,
    pub replay_size: usize,
    pub learning_starts: u64,
    pub train_every: u64,
    pub epsilon_start: f64,
    pub epsilon_end: f64,
    pub epsilon_decay_steps: u64,
    pub frame_skip: u32,
    pub sticky_actions: f32,
    pub noop_max: u32,
    pub terminal_on_life_loss: bool,
    pub clip_rewards: bool,
    pub max_episode_frames: u32,
    pub epoch_steps: u64,
    pub eval_steps: u64,
    pub eval_epsilon: f64,
    pub q_states: usize,
    pub threads: usize,
    /// Arithmetic of the network's matrix products (runs from before it existed are f32).
    #[serde(default)]
    pub precision: PrecisionArg,
    pub checkpoint_every: u64,
    pub checkpoint_replay: bool,
}

impl RunConfig {
    /// The preset's values for `game` (the core's [`Hyperparameters`]).
    pub fn preset(preset: Preset, game: Game) -> RunConfig {
        let h = preset.core().for_game(game);
        let (a, td) = (&h.agent, &h.train.td);
        let (optimizer, lr, opt_decay, opt_eps) = OptimizerKind::of(h.train.optimizer);
        RunConfig {
            preset,
            game: game.name().to_string(),
            rom_path: String::new(),
            rom_md5: String::new(),
            seed: 0,
            steps: h.steps,
            arch: h.arch.into(),
            phi: a.phi.into(),
            optimizer,
            lr,
            opt_decay,
            opt_eps,
            loss: td.loss.into(),
            gamma: td.gamma,
            target_network: td.target != TargetMode::Online,
            double_dqn: td.target == TargetMode::Double,
            target_update_every: a.target_update_every,
            batch_size: a.batch_size,
            replay_size: h.replay_size,
            learning_starts: a.learning_starts,
            train_every: a.train_every,
            epsilon_start: a.epsilon.start,
            epsilon_end: a.epsilon.end,
            epsilon_decay_steps: a.epsilon.decay_steps,
            frame_skip: a.frame_skip,
            sticky_actions: h.sticky_actions,
            noop_max: a.noop_max,
            terminal_on_life_loss: a.terminal_on_life_loss,
            clip_rewards: a.clip_rewards,
            max_episode_frames: h.max_episode_frames,
            epoch_steps: h.epoch_steps,
            eval_steps: h.eval_steps,
            eval_epsilon: h.eval_epsilon,
            q_states: h.q_states,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get().min(64)),
            precision: PrecisionArg::F32,
            // A checkpoint per epoch.
            checkpoint_every: h.epoch_steps,
            checkpoint_replay: false,
        }
    }

    pub fn optimizer(&self) -> Optimizer {
        let (lr, d, eps) = (self.lr, self.opt_decay, self.opt_eps);
        match self.optimizer {
            OptimizerKind::RmspropLasagne => Optimizer::LasagneRmsProp { lr, rho: d, eps },
            OptimizerKind::RmspropDeepmind => Optimizer::DeepMindRmsProp { lr, decay: d, eps },
            OptimizerKind::Rmsprop => Optimizer::RmsProp {
                lr,
                alpha: d,
                eps,
                centered: false,
            },
            OptimizerKind::Adam => Optimizer::Adam {
                lr,
                beta1: 0.9,
                beta2: d,
                eps,
            },
        }
    }

    pub fn train_config(&self) -> TrainConfig {
        TrainConfig {
            td: TdConfig {
                gamma: self.gamma,
                loss: match self.loss {
                    LossArg::Squared => Loss::Squared,
                    LossArg::Huber => Loss::Huber,
                },
                target: match (self.target_network, self.double_dqn) {
                    (_, true) => TargetMode::Double,
                    (true, false) => TargetMode::Separate,
                    (false, false) => TargetMode::Online,
                },
            },
            optimizer: self.optimizer(),
        }
    }

    pub fn agent_config(&self) -> AgentConfig {
        AgentConfig {
            phi: self.phi.mode(),
            frame_skip: self.frame_skip,
            noop_max: self.noop_max,
            terminal_on_life_loss: self.terminal_on_life_loss,
            clip_rewards: self.clip_rewards,
            epsilon: EpsilonSchedule {
                start: self.epsilon_start,
                end: self.epsilon_end,
                decay_steps: self.epsilon_decay_steps,
            },
            learning_starts: self.learning_starts,
            train_every: self.train_every,
            target_update_every: if self.target_network || self.double_dqn {
                self.target_update_every
            } else {
                0
            },
            batch_size: self.batch_size,
        }
    }

    pub fn eval_config(&self, epsilon: f64, steps: Option<u64>, episodes: u64) -> EvalConfig {
        EvalConfig {
            phi: self.phi.mode(),
            frame_skip: self.frame_skip,
            noop_max: self.noop_max,
            epsilon,
            steps,
            episodes,
        }
    }

    /// Checks what the parser cannot (relations between values).
    pub fn validate(&self) -> Result<(), String> {
        if self.learning_starts >= self.replay_size as u64 {
            return Err(format!(
                "--learning-starts {} must be below --replay-size {}",
                self.learning_starts, self.replay_size
            ));
        }
        if (self.target_network || self.double_dqn) && self.target_update_every == 0 {
            return Err("a target network needs --target-update-every >= 1".into());
        }
        if self.epoch_steps == 0 || self.checkpoint_every == 0 {
            return Err("--epoch-steps and --checkpoint-every must be at least 1".into());
        }
        Ok(())
    }
}

fn parse_positive_f32(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} must be a positive number"))
    }
}

fn parse_decay(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if (0.0..1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is not in [0, 1)"))
    }
}

/// `std-host train`. Unset flags take the preset's value (in brackets: nips2013 /
/// nature2015).
#[derive(Args, Debug, Clone, Default)]
pub struct TrainArgs {
    /// ROM file, or a game name (pong, breakout, ...) looked up in $ATARI_ROM_DIR, then in
    /// an installed ale-py's ROMs [catch, the game built into std-host].
    #[arg(long)]
    pub rom: Option<String>,
    /// Hyperparameter preset; every value can be overridden by its flag.
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Agent steps to train for: the paper's "frames", one transition each; emulator
    /// frames are frame-skip times more [10M / 50M].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Seed of everything random: network init, exploration, replay sampling, no-op
    /// starts, sticky actions [0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run directory [runs/GAME-PRESET-sSEED, numbered if taken]; must not hold a run.
    #[arg(long)]
    pub run_dir: Option<PathBuf>,
    /// Continue the run in this directory from its latest checkpoint, with its settings
    /// (only --steps, --threads and --no-progress may be given).
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Save the replay memory with each checkpoint (up to 7.06 GB for 1M), so that a
    /// resumed run continues bit for bit.
    #[arg(long)]
    pub checkpoint_replay: bool,
    /// Agent steps between checkpoints (taken at the next episode end) [50,000 / 250,000].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub checkpoint_every: Option<u64>,
    /// Threads sharing each minibatch; in f32 the result depends on the count, in bf16
    /// they share every layer and give the same bits for any count [the machine's cores].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=64))]
    pub threads: Option<u64>,
    /// Arithmetic of the network's matrix products: f32, or bf16 operands with f32 sums
    /// and f32 weights, gradients and optimizer state [f32].
    #[arg(long, value_enum)]
    pub precision: Option<PrecisionArg>,
    /// Network architecture [nips2013 / nature2015].
    #[arg(long, value_enum)]
    pub arch: Option<NetArch>,
    /// Preprocessing phi [nips2013 / nature2015].
    #[arg(long, value_enum)]
    pub phi: Option<PhiArg>,
    /// Optimizer [rmsprop-lasagne / rmsprop-deepmind].
    #[arg(long, value_enum)]
    pub optimizer: Option<OptimizerKind>,
    /// Learning rate [0.0002 / 0.00025].
    #[arg(long, value_parser = parse_positive_f32)]
    pub lr: Option<f32>,
    /// RMSProp decay, or Adam's beta2 [0.99 / 0.95].
    #[arg(long, value_parser = parse_decay)]
    pub opt_decay: Option<f32>,
    /// Optimizer epsilon [4e-6 / 9.765625e-6, see the README].
    #[arg(long, value_parser = parse_positive_f32)]
    pub opt_eps: Option<f32>,
    /// TD loss [squared / huber].
    #[arg(long, value_enum)]
    pub loss: Option<LossArg>,
    /// Discount factor gamma [0.95 / 0.99].
    #[arg(long, value_parser = parse_unit_f32)]
    pub gamma: Option<f32>,
    /// Use a separate target network [false / true].
    #[arg(long)]
    pub target_network: Option<bool>,
    /// Double DQN: the online network picks a', the target network values it [false].
    #[arg(long)]
    pub double_dqn: Option<bool>,
    /// Agent steps between target-network copies [- / 10,000].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub target_update_every: Option<u64>,
    /// Minibatch size [32].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=32))]
    pub batch_size: Option<u64>,
    /// Replay memory capacity in transitions [1,000,000].
    #[arg(long, value_parser = clap::value_parser!(u64).range(5..=100_000_000))]
    pub replay_size: Option<u64>,
    /// Random steps before learning starts (replay start size) [100 / 50,000].
    #[arg(long)]
    pub learning_starts: Option<u64>,
    /// Agent steps per minibatch update [1 / 4].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub train_every: Option<u64>,
    /// Initial epsilon [1.0].
    #[arg(long, value_parser = parse_unit)]
    pub epsilon_start: Option<f64>,
    /// Final epsilon [0.1].
    #[arg(long, value_parser = parse_unit)]
    pub epsilon_end: Option<f64>,
    /// Agent steps over which epsilon is annealed [1,000,000].
    #[arg(long)]
    pub epsilon_decay_steps: Option<u64>,
    /// Frames per agent step, the action repeated [4, Space Invaders 3 / 4].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub frame_skip: Option<u32>,
    /// Sticky-action probability (ALE's repeat_action_probability) [0].
    #[arg(long, value_parser = parse_unit_f32)]
    pub sticky_actions: Option<f32>,
    /// Episodes start with 1..=N no-op frames; 0: none [0 / 30].
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=10_000))]
    pub noop_max: Option<u32>,
    /// A lost life is terminal for learning [false / true].
    #[arg(long)]
    pub terminal_on_life_loss: Option<bool>,
    /// Clip rewards to -1/0/+1 [true].
    #[arg(long)]
    pub clip_rewards: Option<bool>,
    /// Episodes are truncated after this many emulator frames; 0: never [108,000].
    #[arg(long)]
    pub max_episode_frames: Option<u32>,
    /// Agent steps per epoch (an evaluation after each) [50,000 / 250,000].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub epoch_steps: Option<u64>,
    /// Agent steps of each evaluation [10,000 / 125,000].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub eval_steps: Option<u64>,
    /// Epsilon of the evaluation policy [0.05].
    #[arg(long, value_parser = parse_unit)]
    pub eval_epsilon: Option<f64>,
    /// Held-out states (random policy, before training) for the average max Q [500].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub q_states: Option<u64>,
    /// No progress bar (a status line every 60 s instead).
    #[arg(long)]
    pub no_progress: bool,
}

impl TrainArgs {
    /// Names of the setting flags given (refused together with --resume).
    fn settings_given(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        macro_rules! given {
            ($($f:ident => $n:literal),* $(,)?) => { $( if self.$f.is_some() { v.push($n); } )* };
        }
        given!(rom => "--rom", preset => "--preset", seed => "--seed", run_dir => "--run-dir",
            checkpoint_every => "--checkpoint-every", arch => "--arch", phi => "--phi",
            optimizer => "--optimizer", lr => "--lr", opt_decay => "--opt-decay",
            opt_eps => "--opt-eps", loss => "--loss", gamma => "--gamma",
            target_network => "--target-network", double_dqn => "--double-dqn",
            target_update_every => "--target-update-every", batch_size => "--batch-size",
            replay_size => "--replay-size", learning_starts => "--learning-starts",
            train_every => "--train-every", epsilon_start => "--epsilon-start",
            epsilon_end => "--epsilon-end", epsilon_decay_steps => "--epsilon-decay-steps",
            frame_skip => "--frame-skip", sticky_actions => "--sticky-actions",
            noop_max => "--noop-max", terminal_on_life_loss => "--terminal-on-life-loss",
            clip_rewards => "--clip-rewards", max_episode_frames => "--max-episode-frames",
            epoch_steps => "--epoch-steps", eval_steps => "--eval-steps",
            eval_epsilon => "--eval-epsilon", q_states => "--q-states");
        if self.checkpoint_replay {
            v.push("--checkpoint-replay");
        }
        v
    }

    /// The preset with the flags given applied.
    fn config(&self, game: Game) -> RunConfig {
        let mut c = RunConfig::preset(self.preset.unwrap_or(Preset::Nips2013), game);
        macro_rules! set {
            ($($f:ident),*) => { $( if let Some(v) = self.$f { c.$f = v.into(); } )* };
        }
        set!(
            steps,
            seed,
            checkpoint_every,
            arch,
            phi,
            optimizer,
            lr,
            opt_decay,
            opt_eps,
            loss,
            gamma,
            target_network,
            double_dqn,
            target_update_every,
            learning_starts,
            train_every,
            epsilon_start,
            epsilon_end,
            epsilon_decay_steps,
            frame_skip,
            sticky_actions,
            noop_max,
            terminal_on_life_loss,
            clip_rewards,
            max_episode_frames,
            epoch_steps,
            eval_steps,
            eval_epsilon
        );
        if let Some(v) = self.batch_size {
            c.batch_size = v as usize;
        }
        if let Some(v) = self.replay_size {
            c.replay_size = v as usize;
        }
        if let Some(v) = self.q_states {
            c.q_states = v as usize;
        }
        if let Some(v) = self.threads {
            c.threads = v as usize;
        }
        if let Some(v) = self.precision {
            c.precision = v;
        }
        if self.target_update_every.is_some() && self.target_network.is_none() {
            c.target_network = true;
        }
        c.checkpoint_replay = self.checkpoint_replay;
        c
    }
}

/// The ROM `std-host train` uses without `--rom`: the built-in game, Catch (bytes and
/// file stem); `None` would make `--rom` required.
pub fn default_rom() -> Option<(Vec<u8>, String)> {
    Some((
        crate::builtin::ROM.to_vec(),
        crate::builtin::NAME.to_string(),
    ))
}

/// A ROM in memory with where it came from.
pub struct LoadedRom {
    pub bytes: Vec<u8>,
    pub stem: String,
    pub path: String,
}

fn load_rom(spec: Option<&str>) -> Result<LoadedRom, String> {
    match spec {
        Some(s) => {
            let r = rom::load(s)?;
            Ok(LoadedRom {
                stem: r.stem(),
                path: r.path.display().to_string(),
                bytes: r.bytes,
            })
        }
        None => match default_rom() {
            Some((bytes, stem)) => Ok(LoadedRom {
                path: format!("builtin:{stem}"),
                bytes,
                stem,
            }),
            None => Err("--rom is required: give a ROM file or a game name such as pong".into()),
        },
    }
}

/// The ROM of a run being resumed: its recorded path, else its game's name, and in
/// both cases the recorded MD5.
fn reload_rom(config: &RunConfig) -> Result<LoadedRom, String> {
    let candidates = [config.rom_path.as_str(), config.game.as_str()];
    let mut last_err = String::new();
    for spec in candidates {
        let r = if let Some(stem) = spec.strip_prefix("builtin:") {
            match default_rom() {
                Some((bytes, s)) if s == stem => Ok(LoadedRom {
                    bytes,
                    stem: s,
                    path: spec.to_string(),
                }),
                _ => Err(format!("this build has no built-in ROM {stem}")),
            }
        } else {
            load_rom(Some(spec))
        };
        match r {
            Ok(r) if hex(&md5(&r.bytes)) == config.rom_md5 => return Ok(r),
            Ok(r) => last_err = format!("ROM {} is not the one the run used (MD5 differs)", r.path),
            Err(e) => last_err = e,
        }
    }
    Err(format!(
        "cannot find the run's ROM ({}): {last_err}",
        config.rom_path
    ))
}

pub fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

/// Monotonic nanoseconds.
struct HostClock(Instant);

impl Clock for HostClock {
    fn now(&self) -> u64 {
        self.0.elapsed().as_nanos() as u64
    }
}

/// Resident and peak resident memory (VmRSS, VmHWM) in bytes, from /proc/self/status.
pub fn resident_memory() -> Option<(u64, u64)> {
    let s = fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = s.lines().find(|l| l.starts_with(name))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// Appends JSON lines to `metrics.jsonl`.
pub struct Metrics {
    file: File,
}

impl Metrics {
    fn open(path: &Path) -> Result<Self, String> {
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| format!("cannot open {}: {e}", path.display()))?;
        Ok(Metrics { file })
    }

    fn write(&mut self, steps: u64, frames: u64, fields: serde_json::Value) {
        let mut obj = json!({"global_step": steps, "emulator_frames": frames});
        if let (Some(o), serde_json::Value::Object(f)) = (obj.as_object_mut(), fields) {
            o.extend(f);
        }
        let _ = writeln!(self.file, "{obj}");
    }
}

/// What a finished run reports (for tests and the caller).
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    pub run_dir: PathBuf,
    pub steps: u64,
    pub frames: u64,
    pub episodes: u64,
    pub updates: u64,
    pub seconds: f64,
    pub times: PhaseTimes,
    pub eval_seconds: f64,
    pub peak_rss: u64,
    pub last_eval: Option<f64>,
}

/// Runs `std-host train`.
pub fn run(args: TrainArgs) -> Result<(), String> {
    let summary = train(args)?;
    let total = summary.times.total().max(1) as f64;
    let f = |x: u64| 100.0 * x as f64 / total;
    eprintln!(
        "done: {} agent steps ({} emulator frames), {} episodes, {} updates in {:.0} s: \
         {:.1} agent steps/s; time in emulation {:.1}%, phi {:.1}%, acting {:.1}%, replay \
         {:.1}%, learning {:.1}% (evaluation {:.0} s besides); peak RSS {:.2} GB; run in {}",
        summary.steps,
        summary.frames,
        summary.episodes,
        summary.updates,
        summary.seconds,
        summary.steps as f64 / summary.seconds.max(1e-9),
        f(summary.times.emulate),
        f(summary.times.phi),
        f(summary.times.act),
        f(summary.times.replay),
        f(summary.times.learn),
        summary.eval_seconds,
        summary.peak_rss as f64 / 1e9,
        summary.run_dir.display()
    );
    Ok(())
}

/// A fresh run directory: the one asked for (which must not hold a run), or
/// `runs/GAME-PRESET-sSEED` numbered until free.
fn new_run_dir(asked: Option<&Path>, c: &RunConfig) -> Result<PathBuf, String> {
    let holds_run = |d: &Path| {
        d.join("config.json").exists()
            || d.join("metrics.jsonl").exists()
            || d.join("checkpoints").exists()
    };
    let dir = match asked {
        Some(d) => {
            if holds_run(d) {
                return Err(format!(
                    "run directory {} already holds a run; use --resume {} to continue it, \
                     or another --run-dir",
                    d.display(),
                    d.display()
                ));
            }
            d.to_path_buf()
        }
        None => {
            let preset = match c.preset {
                Preset::Nips2013 => "nips2013",
                Preset::Nature2015 => "nature2015",
            };
            let base = format!("runs/{}-{preset}-s{}", c.game, c.seed);
            let mut d = PathBuf::from(&base);
            let mut i = 2;
            while d.exists() {
                d = PathBuf::from(format!("{base}-{i}"));
                i += 1;
            }
            d
        }
    };
    fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

/// Trains (or resumes) and returns the summary.
pub fn train(args: TrainArgs) -> Result<RunSummary, String> {
    let (config, run_dir, resume_from, rom) = match &args.resume {
        Some(dir) => {
            let given = args.settings_given();
            if !given.is_empty() {
                return Err(format!(
                    "--resume continues a run with its own settings; drop {}",
                    given.join(", ")
                ));
            }
            let p = dir.join("config.json");
            let text = fs::read(&p).map_err(|e| format!("cannot resume: {}: {e}", p.display()))?;
            let mut config: RunConfig = serde_json::from_slice(&text)
                .map_err(|e| format!("cannot resume: {} is corrupt: {e}", p.display()))?;
            if let Some(s) = args.steps {
                config.steps = s;
            }
            if let Some(t) = args.threads {
                config.threads = t as usize;
            }
            config.validate()?;
            let rom = reload_rom(&config)?;
            let ckpt = checkpoint::latest(dir)?;
            if ckpt.is_none() {
                eprintln!(
                    "{} has no checkpoint yet: the run starts again from its first step",
                    dir.display()
                );
            }
            (config, dir.clone(), ckpt, rom)
        }
        None => {
            let rom = load_rom(args.rom.as_deref())?;
            let factory = Rom::identify(&rom.bytes, &rom.stem)
                .and_then(|r| EnvFactory::new(r, agent::env_config(0.0, 0)))
                .map_err(|e| format!("ROM {}: {e}", rom.path))?;
            let mut config = args.config(factory.game());
            config.rom_path = rom.path.clone();
            config.rom_md5 = hex(&md5(&rom.bytes));
            config.validate()?;
            let dir = new_run_dir(args.run_dir.as_deref(), &config)?;
            let json = serde_json::to_vec_pretty(&config).map_err(|e| e.to_string())?;
            let p = dir.join("config.json");
            write_atomically(&p, &json)
                .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
            (config, dir, None, rom)
        }
    };
    if args.resume.is_some() {
        let json = serde_json::to_vec_pretty(&config).map_err(|e| e.to_string())?;
        let p = run_dir.join("config.json");
        write_atomically(&p, &json).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    let ctx = Context {
        config,
        run_dir,
        resume_from,
        rom,
        progress: !args.no_progress && std::io::stderr().is_terminal(),
    };
    on_big_stack(|| match ctx.config.arch {
        NetArch::Nips2013 => {
            train_arch::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>(&ctx)
        }
        NetArch::Nature2015 => {
            train_arch::<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>(&ctx)
        }
    })
}

struct Context {
    config: RunConfig,
    run_dir: PathBuf,
    resume_from: Option<PathBuf>,
    rom: LoadedRom,
    progress: bool,
}

/// Recent episode scores for the progress display.
struct Recent {
    scores: std::collections::VecDeque<i64>,
}

impl Recent {
    fn push(&mut self, s: i64) {
        if self.scores.len() == 100 {
            self.scores.pop_front();
        }
        self.scores.push_back(s);
    }
    fn mean(&self) -> Option<f64> {
        (!self.scores.is_empty())
            .then(|| self.scores.iter().sum::<i64>() as f64 / self.scores.len() as f64)
    }
}

fn train_arch<A: Arch, const P: usize, const S: usize>(
    ctx: &Context,
) -> Result<RunSummary, String> {
    let c = &ctx.config;
    let rom = &ctx.rom;
    let factory = Rom::identify(&rom.bytes, &rom.stem)
        .and_then(|r| EnvFactory::new(r, agent::env_config(c.sticky_actions, c.max_episode_frames)))
        .map_err(|e| format!("ROM {}: {e}", rom.path))?;
    let game = factory.game();
    let n_actions = game.spec().minimal_actions.len();

    let mut trainer: Box<Trainer<A, P, S>> = Box::new(Trainer::zeroed(c.train_config()));
    trainer
        .init(seeds::derive(c.seed, seeds::NETWORK, 0), n_actions)
        .map_err(|e| e.to_string())?;
    let precision = c.precision.precision();
    trainer
        .workspace
        .set_precision(precision)
        .map_err(|e| e.to_string())?;
    // bf16 shares each layer over a persistent pool; f32 splits the minibatch over
    // workspaces, one per thread.
    let in_layer = precision == Precision::Bf16 && c.threads > 1;
    if in_layer {
        trainer
            .workspace
            .set_parallel(crate::pool::pool(c.threads)?);
    }
    let mut extra = extra_workspaces::<A, P, S>(if in_layer { 1 } else { c.threads });

    // The replay storage: zeroed pages from the allocator (mmap), committed as written.
    let mut storage = vec![0u8; ReplayMemory::bytes_for(c.replay_size)];
    let mut minibatch: Box<Minibatch> = Box::new(Minibatch::zeroed());

    let mut metrics = Metrics::open(&ctx.run_dir.join("metrics.jsonl"))?;
    let checkpoints = ctx.run_dir.join("checkpoints");
    let arch_name = A::NAME;
    let game_name = game.name().to_string();

    let (replay, state) = match &ctx.resume_from {
        None => (
            ReplayMemory::new(&mut storage, c.replay_size).map_err(|e| e.to_string())?,
            None,
        ),
        Some(dir) => {
            let m: Manifest = checkpoint::read_manifest(dir)?;
            check_manifest(&m, dir, arch_name, &game_name, n_actions, &c.rom_md5)?;
            if !m.resumable {
                return Err(format!(
                    "checkpoint {} was not taken at an episode boundary and cannot be resumed",
                    dir.display()
                ));
            }
            checkpoint::load_trainer(dir, &m, &mut trainer)?;
            let state: AgentState = m.agent_state()?;
            let replay = match m.replay {
                Some(info) if info.capacity == c.replay_size => {
                    let mut r =
                        ReplayMemory::restore(&mut storage, info.capacity, info.cursor, info.len)
                            .map_err(|e| format!("checkpoint {}: {e}", dir.display()))?;
                    checkpoint::load_replay(dir, &m, &mut r)?;
                    eprintln!(
                        "resuming from {} at agent step {} with its replay memory ({} transitions)",
                        dir.display(),
                        state.counters.steps,
                        info.len
                    );
                    r
                }
                other => {
                    if other.is_some() {
                        eprintln!("the checkpoint's replay memory has another capacity; not used");
                    }
                    eprintln!(
                        "resuming from {} at agent step {} with an EMPTY replay memory (the \
                         checkpoint has none; run with --checkpoint-replay to save it): learning \
                         pauses until {} transitions are stored again, and the run will not be \
                         bit-identical to an uninterrupted one",
                        dir.display(),
                        state.counters.steps,
                        c.learning_starts + 1
                    );
                    ReplayMemory::new(&mut storage, c.replay_size).map_err(|e| e.to_string())?
                }
            };
            metrics.write(
                state.counters.steps,
                state.counters.frames,
                json!({"event": "resume", "checkpoint": dir.display().to_string(),
                       "replay_restored": m.replay.is_some_and(|i| i.capacity == c.replay_size)}),
            );
            (replay, Some(state))
        }
    };

    // The fixed held-out states (random policy, before training).
    let mut q_states = vec![0u8; c.q_states * STATE_LEN];
    agent::collect_random_states(
        &factory,
        c.phi.mode(),
        c.frame_skip,
        4,
        seeds::derive(c.seed, seeds::Q_STATES, 0),
        &mut q_states,
    )
    .map_err(|e| e.to_string())?;

    let agent_config = c.agent_config();
    let mut agent = match state {
        None => Agent::new(factory, replay, &mut minibatch, agent_config, c.seed),
        Some(s) => Agent::resume(factory, replay, &mut minibatch, agent_config, c.seed, s),
    }
    .map_err(|e| e.to_string())?;

    let config_json = serde_json::to_value(c).map_err(|e| e.to_string())?;
    let save = |agent: &Agent<'_>,
                trainer: &Trainer<A, P, S>,
                name: &str,
                resumable: bool,
                state: AgentState|
     -> Result<PathBuf, String> {
        let replay = c.checkpoint_replay.then(|| agent.replay());
        checkpoint::save(
            &checkpoints,
            name,
            trainer,
            replay,
            &SaveRequest {
                arch: arch_name,
                game: &game_name,
                rom_md5: &c.rom_md5,
                state,
                resumable,
                config: config_json.clone(),
            },
            2,
        )
    };

    let clock = HostClock(Instant::now());
    let start = Instant::now();
    let start_steps = agent.counters().steps;
    let bar = if ctx.progress {
        let b = ProgressBar::with_draw_target(Some(c.steps), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template(
                "{bar:30} {pos}/{len} agent steps {msg} [{elapsed_precise} < {eta}]",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.set_position(start_steps);
        b
    } else {
        ProgressBar::hidden()
    };
    let mut recent = Recent {
        scores: Default::default(),
    };
    let mut times = PhaseTimes::default();
    let mut eval_time = Duration::ZERO;
    let mut loss_sum = (0f64, 0f64, 0u64);
    let mut last_status = Instant::now();
    let mut sps_mark = (Instant::now(), start_steps);
    let mut next_checkpoint = (start_steps / c.checkpoint_every + 1) * c.checkpoint_every;
    let mut last_eval = None;
    let mut last_boundary_saved = start_steps;

    {
        let mut learner = ThreadedLearner {
            trainer: &mut trainer,
            extra: &mut extra,
        };
        if start_steps == 0 {
            // The untrained network on the held-out states.
            let q = agent::average_max_q(&mut learner, &q_states).map_err(|e| e.to_string())?;
            metrics.write(0, 0, json!({"eval/avg_max_q": q, "epoch": 0}));
        }
        while agent.counters().steps < c.steps {
            let r = agent
                .step(&mut learner, &clock)
                .map_err(|e| e.to_string())?;
            times.add(&r.times);
            let n = *agent.counters();
            if let Some(u) = r.update {
                loss_sum.0 += f64::from(u.td_loss);
                loss_sum.1 += f64::from(u.mean_q);
                loss_sum.2 += 1;
                if loss_sum.2 == 100 {
                    let (dt, ds) = (sps_mark.0.elapsed().as_secs_f64(), n.steps - sps_mark.1);
                    let sps = ds as f64 / dt.max(1e-9);
                    metrics.write(
                        n.steps,
                        n.frames,
                        json!({"losses/td_loss": loss_sum.0 / 100.0,
                               "losses/q_values": loss_sum.1 / 100.0,
                               "charts/SPS": sps.round(),
                               "charts/epsilon": r.epsilon}),
                    );
                    loss_sum = (0.0, 0.0, 0);
                }
            }
            if let Some(ep) = r.episode {
                recent.push(ep.score);
                metrics.write(
                    n.steps,
                    n.frames,
                    json!({"charts/episodic_return": ep.score,
                           "charts/episodic_length": ep.steps,
                           "charts/episodic_frames": ep.frames,
                           "charts/epsilon": r.epsilon}),
                );
            }
            if n.steps % c.epoch_steps == 0 {
                let t = Instant::now();
                let epoch = n.steps / c.epoch_steps;
                let e = agent::evaluate(
                    &factory,
                    &c.eval_config(c.eval_epsilon, Some(c.eval_steps), 0),
                    &mut learner,
                    seeds::derive(c.seed, seeds::EVAL, epoch),
                )
                .map_err(|e| e.to_string())?;
                let q = agent::average_max_q(&mut learner, &q_states).map_err(|e| e.to_string())?;
                eval_time += t.elapsed();
                last_eval = Some(e.mean);
                metrics.write(
                    n.steps,
                    n.frames,
                    json!({"eval/mean_score": e.mean, "eval/std_score": e.std,
                           "eval/best_score": e.best, "eval/episodes": e.episodes,
                           "eval/partial_episode": e.partial, "eval/avg_max_q": q,
                           "epoch": epoch}),
                );
                if let Err(e) = crate::plot::plot_run(&ctx.run_dir) {
                    eprintln!("note: plots not drawn: {e}");
                }
                let total = times.total().max(1) as f64;
                let (rss, hwm) = resident_memory().unwrap_or((0, 0));
                metrics.write(
                    n.steps,
                    n.frames,
                    json!({"perf/emulate": times.emulate as f64 / total,
                           "perf/phi": times.phi as f64 / total,
                           "perf/act": times.act as f64 / total,
                           "perf/replay": times.replay as f64 / total,
                           "perf/learn": times.learn as f64 / total,
                           "perf/rss_bytes": rss, "perf/peak_rss_bytes": hwm,
                           "perf/train_seconds": start.elapsed().as_secs_f64() - eval_time.as_secs_f64()}),
                );
                if !ctx.progress {
                    eprintln!(
                        "epoch {epoch}: agent step {} (emulator frame {}): eval mean {:.2} \
                         (std {:.2}, best {}, {} games), avg max Q {q:.4}",
                        n.steps, n.frames, e.mean, e.std, e.best, e.episodes
                    );
                }
            }
            if n.steps >= next_checkpoint {
                if let Some(state) = agent.boundary_state() {
                    save(
                        &agent,
                        learner.trainer,
                        &format!("step-{:010}", n.steps),
                        true,
                        state,
                    )?;
                    last_boundary_saved = n.steps;
                    next_checkpoint = (n.steps / c.checkpoint_every + 1) * c.checkpoint_every;
                }
            }
            let status = || {
                let sps =
                    (n.steps - sps_mark.1) as f64 / sps_mark.0.elapsed().as_secs_f64().max(1e-9);
                format!(
                    "| {sps:.0} SPS | {} emulator frames | {} episodes | recent mean {} | eps {:.3}",
                    n.frames,
                    n.episodes,
                    recent.mean().map_or("-".to_string(), |m| format!("{m:.2}")),
                    r.epsilon
                )
            };
            if n.steps % 100 == 0 {
                bar.set_position(n.steps);
                bar.set_message(status());
                if !ctx.progress && last_status.elapsed() >= Duration::from_secs(60) {
                    eprintln!("agent step {}/{} {}", n.steps, c.steps, status());
                    last_status = Instant::now();
                }
            }
            if sps_mark.0.elapsed() > Duration::from_secs(30) {
                sps_mark = (Instant::now(), n.steps);
            }
        }
    }
    bar.finish_and_clear();
    let n = *agent.counters();
    // The final state: resumable when the run ended at an episode boundary.
    let final_state = agent.boundary_state();
    let resumable = final_state.is_some();
    let state = final_state.unwrap_or(AgentState {
        counters: n,
        rng_key: [0; 16],
    });
    if resumable && last_boundary_saved != n.steps {
        save(
            &agent,
            &trainer,
            &format!("step-{:010}", n.steps),
            true,
            state,
        )?;
    }
    let final_dir = checkpoint::save(
        &ctx.run_dir,
        "final",
        &trainer,
        c.checkpoint_replay.then(|| agent.replay()),
        &SaveRequest {
            arch: arch_name,
            game: &game_name,
            rom_md5: &c.rom_md5,
            state,
            resumable: false,
            config: config_json.clone(),
        },
        2,
    )?;
    let seconds = start.elapsed().as_secs_f64();
    let (_, peak_rss) = resident_memory().unwrap_or((0, 0));
    metrics.write(
        n.steps,
        n.frames,
        json!({"event": "end", "final": final_dir.display().to_string(),
               "perf/peak_rss_bytes": peak_rss}),
    );
    Ok(RunSummary {
        run_dir: ctx.run_dir.clone(),
        steps: n.steps,
        frames: n.frames,
        episodes: n.episodes,
        updates: n.updates,
        seconds: seconds - eval_time.as_secs_f64(),
        times,
        eval_seconds: eval_time.as_secs_f64(),
        peak_rss,
        last_eval,
    })
}

/// Refuses a checkpoint made for another network, game or ROM.
pub fn check_manifest(
    m: &Manifest,
    dir: &Path,
    arch: &str,
    game: &str,
    n_actions: usize,
    rom_md5: &str,
) -> Result<(), String> {
    if m.arch != arch {
        return Err(format!(
            "checkpoint {} holds a {} network, but this run uses {arch}",
            dir.display(),
            m.arch
        ));
    }
    if m.game != game {
        return Err(format!(
            "checkpoint {} was trained on {}, not {game}",
            dir.display(),
            m.game
        ));
    }
    if m.n_actions != n_actions {
        return Err(format!(
            "checkpoint {} has {} actions, but {game} has {n_actions}",
            dir.display(),
            m.n_actions
        ));
    }
    if !rom_md5.is_empty() && m.rom_md5 != rom_md5 {
        return Err(format!(
            "checkpoint {} was made with another {game} ROM (MD5 {} vs {rom_md5})",
            dir.display(),
            m.rom_md5
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: TrainArgs,
    }

    fn parse(flags: &[&str]) -> Result<TrainArgs, String> {
        let argv = std::iter::once("train").chain(flags.iter().copied());
        Cli::try_parse_from(argv)
            .map(|c| c.args)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn invalid_flag_values_are_refused_by_the_parser() {
        for bad in [
            &["--gamma", "1.5"][..],
            &["--epsilon-end", "-0.1"],
            &["--epsilon-start", "nan"],
            &["--batch-size", "33"],
            &["--batch-size", "0"],
            &["--lr", "0"],
            &["--lr", "inf"],
            &["--opt-decay", "1"],
            &["--threads", "0"],
            &["--steps", "0"],
            &["--replay-size", "4"],
            &["--train-every", "0"],
            &["--frame-skip", "0"],
            &["--sticky-actions", "2"],
            &["--preset", "nature"],
            &["--arch", "resnet"],
            &["--target-network", "maybe"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?} was accepted");
        }
        let ok = parse(&["--rom", "pong", "--preset", "nature2015", "--lr", "1e-4"]).unwrap();
        assert_eq!(ok.preset, Some(Preset::Nature2015));
        assert_eq!(ok.lr, Some(1e-4));
    }

    #[test]
    fn presets_follow_the_papers_and_flags_override_them() {
        let nips = RunConfig::preset(Preset::Nips2013, Game::Pong);
        assert_eq!(
            (
                nips.gamma,
                nips.lr,
                nips.opt_decay,
                nips.learning_starts,
                nips.train_every
            ),
            (0.95, 2e-4, 0.99, 100, 1)
        );
        assert_eq!(
            (nips.replay_size, nips.steps, nips.batch_size),
            (1_000_000, 10_000_000, 32)
        );
        assert!(!nips.target_network && nips.loss == LossArg::Squared);
        assert_eq!(
            (
                nips.epsilon_start,
                nips.epsilon_end,
                nips.epsilon_decay_steps
            ),
            (1.0, 0.1, 1_000_000)
        );
        assert_eq!(
            RunConfig::preset(Preset::Nips2013, Game::SpaceInvaders).frame_skip,
            3
        );
        let nature = RunConfig::preset(Preset::Nature2015, Game::SpaceInvaders);
        assert_eq!(nature.frame_skip, 4);
        assert_eq!(
            (
                nature.target_update_every,
                nature.train_every,
                nature.learning_starts,
                nature.noop_max
            ),
            (10_000, 4, 50_000, 30)
        );
        assert!(
            nature.target_network && nature.loss == LossArg::Huber && nature.terminal_on_life_loss
        );
        assert_eq!(
            nature.train_config().optimizer,
            Optimizer::DeepMindRmsProp {
                lr: 2.5e-4,
                decay: 0.95,
                eps: 0.01 / 1024.0
            }
        );
        let args = parse(&[
            "--preset",
            "nature2015",
            "--gamma",
            "0.9",
            "--double-dqn",
            "true",
        ])
        .unwrap();
        let c = args.config(Game::Pong);
        assert_eq!(c.gamma, 0.9);
        assert_eq!(c.train_config().td.target, TargetMode::Double);
        assert_eq!(c.lr, 2.5e-4);
    }
}
