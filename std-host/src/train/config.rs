//! The settings of a run: the presets (the core's values, with their sources in
//! `dqn_core::learn::agent::config`), the value types of the flags, and [`RunConfig`],
//! every setting as `config.json` holds it.

use crate::args::PrecisionArg;
use clap::ValueEnum;
use dqn_core::ale::Game;
use dqn_core::learn::agent::{self, AgentConfig, EpsilonSchedule, EvalConfig};
use dqn_core::learn::net::{ArchKind, Loss, Optimizer, TargetMode, TdConfig, TrainConfig};
use dqn_core::learn::preprocess::PhiMode;
use serde::{Deserialize, Serialize};

/// Hyperparameter presets (the core's, `dqn_core::learn::agent::Preset`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The paper's agent sized for Catch, the built-in game: 10,000 steps, replay 10,000,
    /// epsilon 1 -> 0.1 over 5,000; learns it in a few minutes (the default on Catch).
    Catch,
    /// The recipe that learned Pong in about 5 hours on 2 cores (docs/results.md): the
    /// paper's network, Nature's phi, Adam 1e-4, Huber loss, target network every 1,000
    /// steps, replay 100,000, epsilon 1 -> 0.01 over 100,000, 3M steps (the default on
    /// every other game).
    Fast,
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
            Preset::Catch => agent::Preset::Catch,
            Preset::Fast => agent::Preset::Fast,
        }
    }

    /// The preset used on `game` when `--preset` is not given.
    pub fn default_for(game: Game) -> Preset {
        match agent::Preset::default_for(game) {
            agent::Preset::Catch => Preset::Catch,
            agent::Preset::Fast => Preset::Fast,
            agent::Preset::Nips2013 => Preset::Nips2013,
            agent::Preset::Nature2015 => Preset::Nature2015,
        }
    }

    /// `catch`, `fast`, `nips2013` or `nature2015`.
    pub fn name(self) -> &'static str {
        self.core().name()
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
    /// ALE's game mode; `None` is the game's default (runs from before it existed).
    #[serde(default)]
    pub mode: Option<u32>,
    /// ALE's difficulty switches; `None` is the game's default.
    #[serde(default)]
    pub difficulty: Option<u32>,
}

impl RunConfig {
    /// The preset's values for `game` (the core's
    /// [`Hyperparameters`](dqn_core::learn::agent::config::Hyperparameters)).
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
            mode: None,
            difficulty: None,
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
        // The first minibatch is drawn once more than `learning_starts` transitions are
        // stored; fewer than a minibatch's worth (0 included) leaves nothing to sample.
        if self.learning_starts < self.batch_size as u64 {
            return Err(format!(
                "--learning-starts {} must be at least --batch-size {} (the first minibatch is \
                 drawn from the transitions stored by then)",
                self.learning_starts, self.batch_size
            ));
        }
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
