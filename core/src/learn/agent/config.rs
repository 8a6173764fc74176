//! The hyperparameter presets, the one home of every value a run starts from, each with
//! its source.
//!
//! - [`Preset::Nips2013`]: the paper (Mnih et al. 2013, "Playing Atari with Deep
//!   Reinforcement Learning"), its values unstated there taken from `deep_q_rl`'s
//!   `run_nips.py` (Nathan Sprague's reimplementation, the code the paper's numbers were
//!   reproduced with), whose optimizer is Lasagne's `rmsprop`.
//! - [`Preset::Nature2015`]: Mnih et al. 2015, "Human-level control through deep
//!   reinforcement learning" (Extended Data Table 1), with DeepMind's released code
//!   (`NeuralQLearner.lua`) for what the table leaves open, and Dopamine's evaluation
//!   schedule.
//! - [`Preset::Catch`]: the paper's agent sized for Catch, the small game of our own
//!   (`fixtures/roms/catch.asm`): 10,000 agent steps, a replay memory of all of them,
//!   epsilon annealed over the first half; learns it in a few minutes on two cores
//!   (`tests/catch_learns.rs` checks that it does).
//! - [`Preset::Fast`]: the recipe that learned Pong to +15.5 in about five hours on two
//!   cores (`docs/results.md`): CleanRL's `dqn_atari.py` optimizer, target period and
//!   final epsilon on the paper's network with Nature's phi, a 100k replay memory and a
//!   100k-step exploration schedule.
//!
//! Two values are rescaled for our loss, which is the mean over the minibatch of
//! `(Q - y)²` (or its Huber form), so that the optimizer takes the same steps as the
//! original code:
//!
//! - `nips2013` RMSProp epsilon `4e-6`: `deep_q_rl` uses `1e-6` on the gradient of
//!   `½ (Q - y)²`; ours is twice as large, and an epsilon inside the square root 4x as
//!   large gives identical steps.
//! - `nature2015` RMSProp epsilon `0.01 / 32²`: DeepMind's `0.01` applies to the gradient
//!   *summed* over the minibatch of 32; on the mean (32x smaller) the same steps need
//!   `0.01 / 32²`.

use crate::ale::Game;
use crate::learn::net::{ArchKind, Loss, Optimizer, TargetMode, TdConfig, TrainConfig};
use crate::learn::preprocess::PhiMode;

use super::{AgentConfig, EpsilonSchedule};

/// A named preset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// The paper: RMSProp, squared error, no target network, one update per step.
    Nips2013,
    /// Nature 2015: DeepMind's RMSProp, Huber loss, a target network, an update every 4
    /// steps.
    Nature2015,
    /// The paper's agent sized to learn Catch in minutes.
    Catch,
    /// Adam, a target network, a 100k replay memory and 3M steps: learns Pong in hours.
    Fast,
}

/// Every value a preset sets: the network, the agent, the optimizer and the schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hyperparameters {
    /// The Q-network.
    pub arch: ArchKind,
    /// Preprocessing, frame skip, exploration, replay start, update and target periods,
    /// minibatch size.
    pub agent: AgentConfig,
    /// TD target, loss and optimizer.
    pub train: TrainConfig,
    /// Replay memory capacity in transitions.
    pub replay_size: usize,
    /// ALE's `repeat_action_probability`.
    pub sticky_actions: f32,
    /// Episodes truncated after this many emulator frames.
    pub max_episode_frames: u32,
    /// Agent steps to train for.
    pub steps: u64,
    /// Agent steps per epoch; an evaluation after each.
    pub epoch_steps: u64,
    /// Agent steps of each evaluation.
    pub eval_steps: u64,
    /// Epsilon of the evaluation policy.
    pub eval_epsilon: f64,
    /// Held-out states of the average-max-Q metric.
    pub q_states: usize,
}

impl Preset {
    /// Every preset, the default ones first.
    pub const ALL: [Preset; 4] = [
        Preset::Catch,
        Preset::Fast,
        Preset::Nips2013,
        Preset::Nature2015,
    ];

    /// `nips2013`, `nature2015`, `catch` or `fast`.
    pub const fn name(self) -> &'static str {
        match self {
            Preset::Nips2013 => "nips2013",
            Preset::Nature2015 => "nature2015",
            Preset::Catch => "catch",
            Preset::Fast => "fast",
        }
    }

    /// The preset a run on `game` starts from when none is named: `catch` on Catch,
    /// `fast` on every other game (the papers' presets take days on a desktop).
    pub fn default_for(game: Game) -> Preset {
        match game {
            Game::Catch => Preset::Catch,
            _ => Preset::Fast,
        }
    }

    /// The preset's values for `game` (the paper's frame skip depends on the game).
    pub fn for_game(self, game: Game) -> Hyperparameters {
        match self {
            Preset::Nips2013 => nips2013(game),
            Preset::Nature2015 => NATURE2015,
            Preset::Catch => catch(game),
            Preset::Fast => FAST,
        }
    }
}

/// The paper's frame skip: 4, and 3 for Space Invaders (whose lasers blink with period
/// 4 and vanish at k = 4).
pub fn paper_frame_skip(game: Game) -> u32 {
    match game {
        Game::SpaceInvaders => 3,
        _ => 4,
    }
}

/// The paper's preset for `game`.
pub fn nips2013(game: Game) -> Hyperparameters {
    Hyperparameters {
        // paper
        arch: ArchKind::Nips2013,
        agent: AgentConfig {
            // paper: grey, 110x84, rows 18..102
            phi: PhiMode::Nips2013,
            // paper: k = 4, Space Invaders 3
            frame_skip: paper_frame_skip(game),
            // deep_q_rl: no no-op starts, lives not terminal
            noop_max: 0,
            terminal_on_life_loss: false,
            // paper: rewards clipped to -1/0/+1
            clip_rewards: true,
            // paper: 1 -> 0.1 over the first million steps, then 0.1
            epsilon: EpsilonSchedule {
                start: 1.0,
                end: 0.1,
                decay_steps: 1_000_000,
            },
            // deep_q_rl: replay start size 100
            learning_starts: 100,
            // paper: one minibatch of 32 per step, no target network
            train_every: 1,
            target_update_every: 0,
            batch_size: 32,
        },
        train: TrainConfig {
            td: TdConfig {
                // deep_q_rl: discount 0.95
                gamma: 0.95,
                // paper: squared error, targets from the network being trained
                loss: Loss::Squared,
                target: TargetMode::Online,
            },
            // deep_q_rl: Lasagne's rmsprop, lr 0.0002, rho 0.99, epsilon 1e-6 for its
            // loss ½ (Q - y)² (4e-6 for ours, see the module doc)
            optimizer: Optimizer::LasagneRmsProp {
                lr: 2e-4,
                rho: 0.99,
                eps: 4e-6,
            },
        },
        // paper: the most recent million frames
        replay_size: 1_000_000,
        // paper: deterministic ALE
        sticky_actions: 0.0,
        // ale-py v5: 108,000 frames (30 minutes)
        max_episode_frames: 108_000,
        // paper: 10 million frames
        steps: 10_000_000,
        // paper: epochs of 50,000 minibatch updates, evaluated for 10,000 steps at
        // epsilon 0.05
        epoch_steps: 50_000,
        eval_steps: 10_000,
        eval_epsilon: 0.05,
        // paper (Figure 2): a fixed set of states from a random policy before training
        q_states: 500,
    }
}

/// The Nature 2015 preset.
pub const NATURE2015: Hyperparameters = Hyperparameters {
    // Nature: conv 32x8x8/4, conv 64x4x4/2, conv 64x3x3/1, fc 512
    arch: ArchKind::Nature2015,
    agent: AgentConfig {
        // Nature: the maximum of the skip's last two frames, 84x84
        phi: PhiMode::Nature2015,
        // Nature: k = 4 for every game
        frame_skip: 4,
        // Nature: up to 30 no-op actions at the start of an episode
        noop_max: 30,
        // DeepMind's code: a lost life is terminal for learning
        terminal_on_life_loss: true,
        clip_rewards: true,
        // Nature: 1 -> 0.1 over the first million frames
        epsilon: EpsilonSchedule {
            start: 1.0,
            end: 0.1,
            decay_steps: 1_000_000,
        },
        // Nature: replay start size 50,000, update frequency 4, target network update
        // frequency 10,000, minibatch 32
        learning_starts: 50_000,
        train_every: 4,
        target_update_every: 10_000,
        batch_size: 32,
    },
    train: TrainConfig {
        td: TdConfig {
            // Nature: discount 0.99
            gamma: 0.99,
            // Nature: the error term clipped to [-1, 1]
            loss: Loss::Huber,
            target: TargetMode::Separate,
        },
        // Nature / NeuralQLearner.lua: centered RMSProp, lr 0.00025, decay 0.95,
        // epsilon 0.01 on the summed gradient (0.01 / 32² on our mean, see the module doc)
        optimizer: Optimizer::DeepMindRmsProp {
            lr: 2.5e-4,
            decay: 0.95,
            eps: 0.01 / (32.0 * 32.0),
        },
    },
    // Nature: replay memory size 1,000,000
    replay_size: 1_000_000,
    sticky_actions: 0.0,
    // ale-py v5
    max_episode_frames: 108_000,
    // Nature: 50 million frames
    steps: 50_000_000,
    // Dopamine: iterations of 250,000 training and 125,000 evaluation steps; Nature's
    // evaluation epsilon 0.05
    epoch_steps: 250_000,
    eval_steps: 125_000,
    eval_epsilon: 0.05,
    q_states: 500,
};

/// The `catch` preset: `nips2013` for `game`, resized to learn Catch in minutes.
pub fn catch(game: Game) -> Hyperparameters {
    let paper = nips2013(game);
    Hyperparameters {
        agent: AgentConfig {
            // a Catch game lasts a few hundred steps: 1,000 random steps fill the replay
            // memory with a few games, and epsilon reaches 0.1 halfway through the run
            epsilon: EpsilonSchedule {
                decay_steps: 5_000,
                ..paper.agent.epsilon
            },
            learning_starts: 1_000,
            ..paper.agent
        },
        // every transition of the run
        replay_size: 10_000,
        steps: 10_000,
        // five evaluations of 2,000 steps (a dozen random games, or one or two good
        // ones), so that learning shows while the run goes
        epoch_steps: 2_000,
        eval_steps: 2_000,
        q_states: 100,
        ..paper
    }
}

/// The `fast` preset: the run of `docs/results.md` (Pong to +15.5 in 3M steps).
pub const FAST: Hyperparameters = Hyperparameters {
    // the paper's network (its update costs a third of Nature's)
    arch: ArchKind::Nips2013,
    agent: AgentConfig {
        // Nature: the maximum of the skip's last two frames, 84x84, k = 4, up to 30
        // no-ops, a lost life terminal for learning
        epsilon: EpsilonSchedule {
            start: 1.0,
            // CleanRL dqn_atari.py: end_e 0.01; annealed over 100k steps (CleanRL: 10%
            // of its 10M steps), as in the docs/results.md run
            end: 0.01,
            decay_steps: 100_000,
        },
        // the docs/results.md run: 10k random steps first
        learning_starts: 10_000,
        // CleanRL: train_frequency 4, target_network_frequency 1000, batch 32
        train_every: 4,
        target_update_every: 1_000,
        batch_size: 32,
        ..NATURE2015.agent
    },
    train: TrainConfig {
        // Nature: discount 0.99, Huber loss, a target network
        td: NATURE2015.train.td,
        // CleanRL: Adam lr 1e-4 (PyTorch's betas 0.9, 0.999); epsilon 1.5e-4 as the
        // Rainbow paper's Adam
        optimizer: Optimizer::Adam {
            lr: 1e-4,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1.5e-4,
        },
    },
    // the docs/results.md run: 100k transitions (706 MB of frames)
    replay_size: 100_000,
    sticky_actions: 0.0,
    max_episode_frames: 108_000,
    // docs/results.md: +15 on Pong reached at 1.8-2.3M steps
    steps: 3_000_000,
    // epochs of 25,000 steps evaluated for 8,000 (one to three Pong games) at 0.05
    epoch_steps: 25_000,
    eval_steps: 8_000,
    eval_epsilon: 0.05,
    q_states: 500,
};
