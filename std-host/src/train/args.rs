//! `std-host train`'s flags: every one unset takes the preset's value.

use crate::args::PrecisionArg;
use std::path::PathBuf;

use clap::Args;
use dqn_core::ale::Game;

use super::config::{LossArg, OptimizerKind, PhiArg, Preset, RunConfig};
use crate::arch::NetArch;

/// `std-host train`. Unset flags take the preset's value ([`with_preset_defaults`] adds
/// each preset's to the help). The values are checked by [`RunConfig::validate`], as
/// `config.json`'s are on `--resume`.
#[derive(Args, Debug, Clone, Default)]
pub struct TrainArgs {
    /// ROM file, or a game name (pong, breakout, ...) looked up in $ATARI_ROM_DIR, then in
    /// an installed ale-py's ROMs [default: catch, the game built into std-host].
    #[arg(long)]
    pub rom: Option<String>,
    /// Play a ROM named after a game whose MD5 it does not have (not ALE's ROM of that
    /// game) with that game's rules; without it such a ROM is refused.
    #[arg(long)]
    pub force_game: bool,
    /// Hyperparameter preset; every value can be overridden by its flag (docs/presets.md)
    /// [default: catch on the built-in game, fast on every other].
    #[arg(long, value_enum)]
    pub preset: Option<Preset>,
    /// Agent steps to train for: the paper's "frames", one transition each; emulator
    /// frames are frame-skip times more.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Seed of everything random: network init, exploration, replay sampling, no-op
    /// starts, sticky actions [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run directory, which must not hold a run [default: runs/GAME-PRESET-sSEED,
    /// numbered if taken].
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
    /// Agent steps between checkpoints (taken at the next episode end); the preset's
    /// epoch.
    #[arg(long)]
    pub checkpoint_every: Option<u64>,
    /// Threads sharing every layer of each update (f32 uses at most 2); any count gives
    /// the same bits [default: the machine's cores].
    #[arg(long)]
    pub threads: Option<u64>,
    #[arg(long, value_enum, help = crate::args::PRECISION_HELP)]
    pub precision: Option<PrecisionArg>,
    /// Network architecture.
    #[arg(long, value_enum)]
    pub arch: Option<NetArch>,
    /// Preprocessing phi.
    #[arg(long, value_enum)]
    pub phi: Option<PhiArg>,
    /// Optimizer.
    #[arg(long, value_enum)]
    pub optimizer: Option<OptimizerKind>,
    /// Learning rate.
    #[arg(long)]
    pub lr: Option<f32>,
    /// RMSProp decay, or Adam's beta2.
    #[arg(long)]
    pub opt_decay: Option<f32>,
    /// Optimizer epsilon (scaled for the mean loss, see docs/presets.md).
    #[arg(long)]
    pub opt_eps: Option<f32>,
    /// TD loss.
    #[arg(long, value_enum)]
    pub loss: Option<LossArg>,
    /// Discount factor gamma.
    #[arg(long)]
    pub gamma: Option<f32>,
    /// Use a separate target network.
    #[arg(long)]
    pub target_network: Option<bool>,
    /// Double DQN: the online network picks a', the target network values it.
    #[arg(long)]
    pub double_dqn: Option<bool>,
    /// Agent steps between target-network copies.
    #[arg(long)]
    pub target_update_every: Option<u64>,
    /// Minibatch size.
    #[arg(long)]
    pub batch_size: Option<u64>,
    /// Replay memory capacity in transitions.
    #[arg(long)]
    pub replay_size: Option<u64>,
    /// Random steps before learning starts (replay start size).
    #[arg(long)]
    pub learning_starts: Option<u64>,
    /// Agent steps per minibatch update.
    #[arg(long)]
    pub train_every: Option<u64>,
    /// Initial epsilon.
    #[arg(long)]
    pub epsilon_start: Option<f64>,
    /// Final epsilon.
    #[arg(long)]
    pub epsilon_end: Option<f64>,
    /// Agent steps over which epsilon is annealed.
    #[arg(long)]
    pub epsilon_decay_steps: Option<u64>,
    /// Frames per agent step, the action repeated (nips2013: 3 on Space Invaders).
    #[arg(long)]
    pub frame_skip: Option<u32>,
    /// Sticky-action probability (ALE's repeat_action_probability).
    #[arg(long)]
    pub sticky_actions: Option<f32>,
    #[command(flatten)]
    pub variant: crate::args::GameVariant,
    /// Episodes start with 1..=N no-op frames; 0: none.
    #[arg(long)]
    pub noop_max: Option<u32>,
    /// A lost life is terminal for learning.
    #[arg(long)]
    pub terminal_on_life_loss: Option<bool>,
    /// Clip rewards to -1/0/+1.
    #[arg(long)]
    pub clip_rewards: Option<bool>,
    /// Episodes are truncated after this many emulator frames; 0: never.
    #[arg(long)]
    pub max_episode_frames: Option<u32>,
    /// Agent steps per epoch (an evaluation after each).
    #[arg(long)]
    pub epoch_steps: Option<u64>,
    /// Agent steps of each evaluation.
    #[arg(long)]
    pub eval_steps: Option<u64>,
    /// Epsilon of the evaluation policy.
    #[arg(long)]
    pub eval_epsilon: Option<f64>,
    /// Held-out states (random policy, before training) for the average max Q.
    #[arg(long)]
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
        if self.force_game {
            v.push("--force-game");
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
        c.force_game = self.force_game;
        if self.target_update_every.is_some() && self.target_network.is_none() {
            c.target_network = true;
        }
        c.checkpoint_replay = self.checkpoint_replay;
        c.mode = self.variant.mode;
        c.difficulty = self.variant.difficulty;
        c
    }
}

/// A value as the help shows it: integers with thousands separators.
fn shown(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) if n.is_u64() => {
            let digits = n.to_string();
            let mut out = String::new();
            for (i, c) in digits.chars().enumerate() {
                if i > 0 && (digits.len() - i) % 3 == 0 {
                    out.push(',');
                }
                out.push(c);
            }
            out
        }
        // The f32 settings reach JSON widened to f64; their shortest f32 form is the
        // value as written in the preset (every setting here is exact in f32's digits).
        serde_json::Value::Number(n) => {
            n.as_f64().map_or(n.to_string(), |x| (x as f32).to_string())
        }
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The flags whose default is the preset's: (flag id, field of `config.json`).
const PRESET_FLAGS: &[&str] = &[
    "steps",
    "checkpoint_every",
    "arch",
    "phi",
    "optimizer",
    "lr",
    "opt_decay",
    "opt_eps",
    "loss",
    "gamma",
    "target_network",
    "double_dqn",
    "target_update_every",
    "batch_size",
    "replay_size",
    "learning_starts",
    "train_every",
    "epsilon_start",
    "epsilon_end",
    "epsilon_decay_steps",
    "frame_skip",
    "sticky_actions",
    "noop_max",
    "terminal_on_life_loss",
    "clip_rewards",
    "max_episode_frames",
    "epoch_steps",
    "eval_steps",
    "eval_epsilon",
    "q_states",
];

/// Appends to the help of every preset-dependent flag of `train` its value in each
/// preset, read from the presets themselves: `[default: 32]` when they agree, else
/// `[default: catch 10,000, fast 3,000,000, nips2013 10,000,000, nature2015 50,000,000]`.
pub fn with_preset_defaults(mut cmd: clap::Command) -> clap::Command {
    let configs: Vec<(Preset, serde_json::Value)> = [
        Preset::Catch,
        Preset::Fast,
        Preset::Nips2013,
        Preset::Nature2015,
    ]
    .into_iter()
    .map(|p| {
        let game = if p == Preset::Catch {
            Game::Catch
        } else {
            Game::Pong
        };
        (
            p,
            serde_json::to_value(RunConfig::preset(p, game)).unwrap_or_default(),
        )
    })
    .collect();
    for &flag in PRESET_FLAGS {
        let values: Vec<(Preset, String)> = configs
            .iter()
            .map(|(p, c)| (*p, c.get(flag).map_or("-".into(), shown)))
            .collect();
        let default = if values.iter().all(|v| v.1 == values[0].1) {
            values[0].1.clone()
        } else {
            let each: Vec<String> = values
                .iter()
                .map(|(p, v)| format!("{} {v}", p.name()))
                .collect();
            each.join(", ")
        };
        cmd = cmd.mut_arg(flag, |a| {
            let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
            a.help(format!("{help} [default: {default}]"))
        });
    }
    cmd
}

#[cfg(test)]
mod tests {
    use super::super::config::Source;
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

    /// The error a run with these flags stops with before anything is written: the
    /// parser's, or [`RunConfig::validate`]'s.
    fn refusal(flags: &[&str]) -> Option<String> {
        match parse(flags) {
            Err(e) => Some(e),
            Ok(a) => a
                .config(Game::Catch)
                .validate(Source::Flags)
                .err()
                .map(|e| e.report()),
        }
    }

    #[test]
    fn invalid_flag_values_are_refused_naming_the_flag() {
        for (bad, named) in [
            (&["--gamma", "1.5"][..], "--gamma 1.5 is not in [0, 1]"),
            (
                &["--epsilon-end=-0.1"],
                "--epsilon-end -0.1 is not in [0, 1]",
            ),
            (&["--epsilon-start", "nan"], "--epsilon-start NaN"),
            (&["--batch-size", "33"], "--batch-size 33 is not in 1..=32"),
            (&["--batch-size", "0"], "--batch-size 0"),
            (&["--lr", "0"], "--lr 0 must be a positive number"),
            (&["--lr", "inf"], "--lr inf"),
            (&["--lr=-1"], "--lr -1 must be a positive number"),
            (&["--opt-decay", "1"], "--opt-decay 1 is not in [0, 1)"),
            (&["--threads", "0"], "--threads 0 is not in 1..=64"),
            (&["--threads", "100000"], "--threads 100000"),
            (&["--steps", "0"], "--steps 0 must be at least 1"),
            (
                &["--replay-size", "4"],
                "--replay-size 4 is not in 5..=100000000",
            ),
            (&["--train-every", "0"], "--train-every 0"),
            (&["--frame-skip", "0"], "--frame-skip 0"),
            (&["--sticky-actions", "2"], "--sticky-actions 2"),
            (
                &["--noop-max", "4000000000"],
                "--noop-max 4000000000 is not in 0..=10000",
            ),
            (&["--q-states", "0"], "--q-states 0"),
            (&["--preset", "nature"], "nature"),
            (&["--arch", "resnet"], "resnet"),
            (&["--target-network", "maybe"], "maybe"),
        ] {
            let e = refusal(bad).unwrap_or_else(|| panic!("{bad:?} was accepted"));
            assert!(e.contains(named), "{bad:?}: {e}");
        }
        let ok = parse(&["--rom", "pong", "--preset", "nature2015", "--lr", "1e-4"]).unwrap();
        assert_eq!(ok.preset, Some(Preset::Nature2015));
        assert_eq!(ok.lr, Some(1e-4));
        ok.config(Game::Pong).validate(Source::Flags).unwrap();
    }

    #[test]
    fn learning_starts_below_a_minibatch_is_refused_before_the_run() {
        let check = |v: &str| {
            parse(&["--learning-starts", v, "--batch-size", "32"])
                .unwrap()
                .config(Game::Catch)
                .validate(Source::Flags)
        };
        for bad in ["0", "31"] {
            let e = check(bad).unwrap_err().report();
            assert!(
                e.contains("--learning-starts") && e.contains("--batch-size 32"),
                "{e}"
            );
        }
        check("32").unwrap();
    }

    #[test]
    fn the_help_shows_each_presets_default() {
        let cmd = with_preset_defaults(<Cli as clap::CommandFactory>::command());
        let help = |id: &str| {
            cmd.get_arguments()
                .find(|a| a.get_id() == id)
                .and_then(|a| a.get_help())
                .map(|h| h.to_string())
                .unwrap()
        };
        assert!(
            help("steps").ends_with(
                "[default: catch 10,000, fast 3,000,000, nips2013 10,000,000, nature2015 50,000,000]"
            ),
            "{}",
            help("steps")
        );
        assert!(help("batch_size").ends_with("[default: 32]"));
        assert!(
            help("optimizer").contains("fast adam"),
            "{}",
            help("optimizer")
        );
        assert!(help("lr").contains("nips2013 0.0002"), "{}", help("lr"));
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
