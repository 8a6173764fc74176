//! `std-host train`'s flags: every one unset takes the preset's value.

use crate::args::{PrecisionArg, parse_unit, parse_unit_f32};
use std::path::PathBuf;

use clap::Args;
use dqn_core::ale::Game;

use super::config::{LossArg, NetArch, OptimizerKind, PhiArg, Preset, RunConfig};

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

/// `std-host train`. Unset flags take the preset's value (see `--preset`).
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
    /// they share every layer and give the same bits for any count [1].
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
    pub(super) fn settings_given(&self) -> Vec<&'static str> {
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
    pub(super) fn config(&self, game: Game) -> RunConfig {
        let mut c = RunConfig::preset(self.preset.unwrap_or(Preset::default_for(game)), game);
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use dqn_core::learn::net::{Optimizer, TargetMode};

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
    fn the_default_preset_is_catch_on_catch_and_fast_elsewhere() {
        let none = parse(&[]).unwrap();
        assert_eq!(none.config(Game::Catch).preset, Preset::Catch);
        assert_eq!(none.config(Game::Pong).preset, Preset::Fast);
        let c = none.config(Game::Catch);
        assert_eq!(
            (c.steps, c.replay_size, c.learning_starts),
            (10_000, 10_000, 1_000)
        );
        let f = none.config(Game::Pong);
        assert_eq!(
            (f.steps, f.replay_size, f.target_update_every),
            (3_000_000, 100_000, 1_000)
        );
        assert_eq!(
            (f.arch, f.phi, f.optimizer),
            (NetArch::Nips2013, PhiArg::Nature2015, OptimizerKind::Adam)
        );
        let paper = parse(&["--preset", "nips2013"])
            .unwrap()
            .config(Game::Catch);
        assert_eq!((paper.preset, paper.steps), (Preset::Nips2013, 10_000_000));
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
