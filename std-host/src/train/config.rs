//! The settings of a run: the presets (the core's values, with their sources in
//! `dqn_core::learn::agent::config`), the value types of the flags, and [`RunConfig`],
//! every setting as `config.json` holds it.

use std::path::Path;

use crate::arch::NetArch;
use crate::args::{MAX_NOOP, PrecisionArg};
use crate::error::{Error, Result};
use clap::ValueEnum;
use dqn_core::ale::Game;
use dqn_core::learn::agent::{self, AgentConfig, EpsilonSchedule, EvalConfig};
use dqn_core::learn::net::{
    Arch, Loss, MAX_BATCH, Nature2015, Nips2013, Optimizer, TargetMode, TdConfig, TrainConfig,
    Trainer,
};
use dqn_core::learn::preprocess::PhiMode;
use dqn_core::learn::preprocess::STATE_LEN;
use dqn_core::learn::replay::SLOT_LEN;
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

    /// `nips2013` or `nature2015`, as `--phi` and `config.json` spell it.
    pub fn name(self) -> &'static str {
        match self {
            PhiArg::Nips2013 => "nips2013",
            PhiArg::Nature2015 => "nature2015",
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

/// Largest `--replay-size`.
pub const MAX_REPLAY: usize = 100_000_000;
/// Most `--threads`.
pub const MAX_THREADS: usize = 64;
/// Most `--q-states`.
pub const MAX_Q_STATES: usize = 100_000;

/// Where the settings [`RunConfig::validate`] checks came from.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// The command line.
    Flags,
    /// A run's `config.json`, read back on `--resume`.
    File(&'a Path),
}

impl Source<'_> {
    /// How a message names the setting `field`: its flag, or its field in the file.
    pub fn name(self, field: &str) -> String {
        match self {
            Source::Flags => format!("--{}", field.replace('_', "-")),
            Source::File(_) => field.to_string(),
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
    /// `--force-game`: the ROM is not ALE's ROM of `game`, played with its rules anyway.
    #[serde(default)]
    pub force_game: bool,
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
            precision: PrecisionArg::best(),
            // A checkpoint per epoch.
            checkpoint_every: h.epoch_steps,
            checkpoint_replay: false,
            mode: None,
            difficulty: None,
            force_game: false,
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

    /// Checks every value and the relations between them: the one check of a run's
    /// settings, for the flags of a new run and for `config.json` read back on
    /// `--resume` alike. The message names the flag, or the file and its field.
    pub fn validate(&self, source: Source<'_>) -> Result<()> {
        let bad = |field: &str, value: &dyn std::fmt::Display, why: &str| match source {
            Source::Flags => Error::Usage(format!("--{} {value} {why}", field.replace('_', "-"))),
            Source::File(p) => Error::format(
                p,
                format!("{field} {value} {why} (the file was edited or damaged)"),
            ),
        };
        // Whole numbers in `lo..=hi`.
        let range = |field: &str, v: u64, lo: u64, hi: u64| -> Result<()> {
            if (lo..=hi).contains(&v) {
                Ok(())
            } else if hi == u64::MAX {
                Err(bad(field, &v, &format!("must be at least {lo}")))
            } else {
                Err(bad(field, &v, &format!("is not in {lo}..={hi}")))
            }
        };
        range("steps", self.steps, 1, u64::MAX)?;
        range("checkpoint_every", self.checkpoint_every, 1, u64::MAX)?;
        range("epoch_steps", self.epoch_steps, 1, u64::MAX)?;
        range("eval_steps", self.eval_steps, 1, u64::MAX)?;
        range("train_every", self.train_every, 1, u64::MAX)?;
        range("batch_size", self.batch_size as u64, 1, MAX_BATCH as u64)?;
        range("replay_size", self.replay_size as u64, 5, MAX_REPLAY as u64)?;
        range("threads", self.threads as u64, 1, MAX_THREADS as u64)?;
        range("q_states", self.q_states as u64, 1, MAX_Q_STATES as u64)?;
        range("frame_skip", u64::from(self.frame_skip), 1, 64)?;
        range("noop_max", u64::from(self.noop_max), 0, u64::from(MAX_NOOP))?;
        if self.target_network || self.double_dqn {
            range("target_update_every", self.target_update_every, 1, u64::MAX)?;
        }
        let positive = |field: &str, v: f32| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, &v, "must be a positive number"))
            }
        };
        positive("lr", self.lr)?;
        positive("opt_eps", self.opt_eps)?;
        if !(0.0..1.0).contains(&self.opt_decay) {
            return Err(bad("opt_decay", &self.opt_decay, "is not in [0, 1)"));
        }
        let unit = |field: &str, v: f64| -> Result<()> {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(bad(field, &v, "is not in [0, 1]"))
            }
        };
        unit("gamma", f64::from(self.gamma))?;
        unit("sticky_actions", f64::from(self.sticky_actions))?;
        unit("epsilon_start", self.epsilon_start)?;
        unit("epsilon_end", self.epsilon_end)?;
        unit("eval_epsilon", self.eval_epsilon)?;
        // The first minibatch is drawn once more than `learning_starts` transitions are
        // stored; fewer than a minibatch's worth (0 included) leaves nothing to sample.
        if self.learning_starts < self.batch_size as u64 {
            return Err(bad(
                "learning_starts",
                &self.learning_starts,
                &format!(
                    "must be at least {} {} (the first minibatch is drawn from the \
                     transitions stored by then)",
                    source.name("batch_size"),
                    self.batch_size
                ),
            ));
        }
        if self.learning_starts >= self.replay_size as u64 {
            return Err(bad(
                "learning_starts",
                &self.learning_starts,
                &format!(
                    "must be below {} {}",
                    source.name("replay_size"),
                    self.replay_size
                ),
            ));
        }
        Ok(())
    }

    /// Bytes the run holds in memory: (the replay memory, everything else: the trainer
    /// with its networks, optimizer moments and workspace, whose lanes serve every
    /// thread, the minibatch and the held-out states). `None` when a size overflows.
    pub fn memory_needed(&self) -> Option<(u64, u64)> {
        let trainer = match self.arch {
            NetArch::Nips2013 => {
                size_of::<Trainer<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>>()
            }
            NetArch::Nature2015 => {
                size_of::<Trainer<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>>()
            }
        };
        let replay = self.replay_size.checked_mul(SLOT_LEN)?;
        let rest = trainer
            .checked_add(size_of::<dqn_core::learn::agent::Minibatch>())?
            .checked_add(self.q_states.checked_mul(STATE_LEN)?)?;
        Some((u64::try_from(replay).ok()?, u64::try_from(rest).ok()?))
    }

    /// Refuses settings whose memory does not fit in `available` bytes (the machine's
    /// available memory; `None`: unknown, nothing checked), naming the sizes.
    pub fn check_memory(&self, source: Source<'_>, available: Option<u64>) -> Result<()> {
        let Some(available) = available else {
            return Ok(());
        };
        let gb = |b: u64| format!("{:.1} GB", b as f64 / 1e9);
        let refuse = |why: String| match source {
            Source::Flags => Error::Usage(format!("--replay-size {} {why}", self.replay_size)),
            Source::File(p) => Error::format(p, format!("replay_size {} {why}", self.replay_size)),
        };
        let (replay, rest) = self
            .memory_needed()
            .ok_or_else(|| refuse("the memory size overflows".to_string()))?;
        if replay.saturating_add(rest) > available {
            return Err(refuse(format!(
                "needs {} for the replay memory and {} for the networks, the optimizer \
                 and the workspace; this machine has {} available",
                gb(replay),
                gb(rest),
                gb(available)
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `config.json` of a Catch run with `field` set to `value`, read back.
    fn edited(field: &str, value: serde_json::Value) -> RunConfig {
        let mut json = serde_json::to_value(RunConfig::preset(Preset::Catch, Game::Catch)).unwrap();
        json[field] = value;
        serde_json::from_value(json).unwrap()
    }

    #[test]
    fn edited_config_values_are_refused_naming_the_file_and_the_field() {
        let p = Path::new("runs/x/config.json");
        RunConfig::preset(Preset::Catch, Game::Catch)
            .validate(Source::File(p))
            .unwrap();
        for (field, value) in [
            ("replay_size", serde_json::json!(1u64 << 62)),
            ("replay_size", serde_json::json!(2_000_000_000u64)),
            ("threads", serde_json::json!(100_000)),
            ("noop_max", serde_json::json!(4_000_000_000u64)),
            ("lr", serde_json::json!(-1)),
            ("gamma", serde_json::json!(5)),
            ("sticky_actions", serde_json::json!(7)),
            ("batch_size", serde_json::json!(0)),
            ("frame_skip", serde_json::json!(1000)),
            ("epoch_steps", serde_json::json!(0)),
            ("q_states", serde_json::json!(10_000_000)),
        ] {
            let e = edited(field, value.clone())
                .validate(Source::File(p))
                .unwrap_err()
                .report();
            assert!(
                e.starts_with(&format!("runs/x/config.json: {field} {value} ")),
                "{field} {value}: {e}"
            );
        }
    }

    #[test]
    fn a_replay_memory_beyond_the_machines_memory_is_refused_naming_the_sizes() {
        let mut c = RunConfig::preset(Preset::Catch, Game::Catch);
        c.replay_size = 4_000_000;
        c.threads = 2;
        let (replay, rest) = c.memory_needed().unwrap();
        assert_eq!(replay, 4_000_000 * SLOT_LEN as u64);
        assert!(rest > 0 && rest < 200_000_000, "{rest}");
        let e = c
            .check_memory(Source::Flags, Some(23_400_000_000))
            .unwrap_err()
            .report();
        assert!(
            e.starts_with("--replay-size 4000000 needs 28.2 GB for the replay memory and ")
                && e.ends_with("the workspace; this machine has 23.4 GB available"),
            "{e}"
        );
        let p = Path::new("r/config.json");
        let e = c
            .check_memory(Source::File(p), Some(1 << 30))
            .unwrap_err()
            .report();
        assert!(
            e.starts_with("r/config.json: replay_size 4000000 needs"),
            "{e}"
        );
        c.check_memory(Source::Flags, Some(40_000_000_000)).unwrap();
        c.check_memory(Source::Flags, None).unwrap();
        // Sizes that overflow are refused, not wrapped.
        c.replay_size = usize::MAX / 2;
        assert!(c.memory_needed().is_none());
        assert!(c.check_memory(Source::Flags, Some(u64::MAX)).is_err());
    }
}
