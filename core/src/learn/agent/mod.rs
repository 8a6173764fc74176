//! Deep Q-learning with experience replay (Algorithm 1 of the paper), on the emulator,
//! the preprocessing, the replay memory and a [`QLearner`].
//!
//! One [`Agent::step`] is one agent step (one of the paper's "frames", one transition in
//! the replay memory):
//!
//! 1. if the last episode ended, a new one begins: a fresh environment built for it (see
//!    [`EnvFactory`]), reset, `1..=noop_max` no-op frames, the stack started;
//! 2. the action: uniformly random during the first `learning_starts` steps, then
//!    epsilon-greedy with epsilon annealed linearly from `start` to `end` over the first
//!    `decay_steps` steps;
//! 3. the action repeated for the frame skip, phi of the last screens pushed on the stack;
//! 4. the step stored: the frame acted on, the action, the reward clipped to -1/0/+1, and
//!    *terminal* when the game ended (or, with `terminal_on_life_loss`, a life was lost,
//!    training only: the game goes on and a new stack begins);
//! 5. every `train_every` steps once more than `learning_starts` steps are stored, a
//!    minibatch drawn uniformly and one update; every `target_update_every` steps the
//!    target network copied from the online one.
//!
//! The agent returns what happened ([`StepReport`]); the host logs it.
//!
//! **Determinism and resuming.** Every random choice comes from one `XorShiftRng` seeded
//! with the run's seed. At each episode boundary the generator is re-keyed with 16 bytes
//! drawn from itself, and the next episode's environment is built from a seed derived
//! from the run's seed and the episode index. So at a boundary the whole agent state is
//! the counters and the 16-byte key ([`AgentState`]), plus the replay memory and the
//! network, which the host owns: a run restored there continues bit for bit.

pub mod actor;
pub mod config;
pub mod learner;

use core::fmt;

use rand_core::{RngCore, SeedableRng};
use rand_xorshift::XorShiftRng;

use crate::ale::env::Config;
use crate::ale::load::LoadError;
use crate::learn::net::{Batch, MAX_BATCH, NetError};
use crate::learn::preprocess::{FRAME_LEN, PhiMode, STATE_LEN};
use crate::learn::replay::{BatchBuffers, ReplayError, ReplayMemory, Step, below};

pub use actor::{Actor, EnvFactory, Outcome};
pub use config::{Hyperparameters, Preset};
pub use learner::{NetLearner, QLearner, QPolicy, UpdateStats};

const _: () = assert!(STATE_LEN == crate::learn::net::STATE_LEN);

/// What can stop the agent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum AgentError {
    /// The ROM or the environment.
    Load(LoadError),
    /// The network refused its input.
    Net(NetError),
    /// The replay memory refused.
    Replay(ReplayError),
    /// The network has `network` outputs, the game `game` actions.
    ActionCountMismatch { network: usize, game: usize },
    /// A setting out of range; names it.
    BadConfig(&'static str),
}

impl fmt::Display for AgentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            AgentError::Load(e) => write!(f, "{e}"),
            AgentError::Net(e) => write!(f, "network: {e}"),
            AgentError::Replay(e) => write!(f, "replay memory: {e}"),
            AgentError::ActionCountMismatch { network, game } => write!(
                f,
                "the network has {network} outputs but the game has {game} actions"
            ),
            AgentError::BadConfig(what) => write!(f, "invalid setting: {what}"),
        }
    }
}

// The message already says the inner error, so it is not also a `source()`: a
// chain of causes shows it once.
impl core::error::Error for AgentError {}

impl From<LoadError> for AgentError {
    fn from(e: LoadError) -> Self {
        AgentError::Load(e)
    }
}
impl From<NetError> for AgentError {
    fn from(e: NetError) -> Self {
        AgentError::Net(e)
    }
}
impl From<ReplayError> for AgentError {
    fn from(e: ReplayError) -> Self {
        AgentError::Replay(e)
    }
}

/// Epsilon annealed linearly from `start` to `end` over `decay_steps` agent steps, then
/// held at `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpsilonSchedule {
    pub start: f64,
    pub end: f64,
    pub decay_steps: u64,
}

impl EpsilonSchedule {
    /// Epsilon at agent step `step` (0-based).
    pub fn at(&self, step: u64) -> f64 {
        if step >= self.decay_steps {
            return self.end;
        }
        let frac = step as f64 / self.decay_steps as f64;
        self.start + (self.end - self.start) * frac
    }
}

/// The agent's settings (the network's are in its [`crate::learn::net::TrainConfig`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentConfig {
    pub phi: PhiMode,
    /// Frames each action is repeated for (the paper's k).
    pub frame_skip: u32,
    /// Episodes start with `1..=noop_max` no-op frames; 0: none.
    pub noop_max: u32,
    /// A lost life is a terminal transition (training only).
    pub terminal_on_life_loss: bool,
    /// Rewards stored as their sign, -1/0/+1.
    pub clip_rewards: bool,
    pub epsilon: EpsilonSchedule,
    /// Steps of uniformly random play before the first update (replay start size).
    pub learning_starts: u64,
    /// Agent steps per minibatch update.
    pub train_every: u64,
    /// Agent steps between target-network copies; 0: never.
    pub target_update_every: u64,
    /// Minibatch size, `1..=MAX_BATCH`.
    pub batch_size: usize,
}

impl AgentConfig {
    fn validate(&self, replay_capacity: usize) -> Result<(), AgentError> {
        if self.batch_size == 0 || self.batch_size > MAX_BATCH {
            return Err(AgentError::BadConfig("minibatch size must be in 1..=32"));
        }
        if self.train_every == 0 {
            return Err(AgentError::BadConfig("train_every must be at least 1"));
        }
        if self.frame_skip == 0 {
            return Err(AgentError::BadConfig("frame skip must be at least 1"));
        }
        if !(0.0..=1.0).contains(&self.epsilon.start) || !(0.0..=1.0).contains(&self.epsilon.end) {
            return Err(AgentError::BadConfig("epsilon must be in [0, 1]"));
        }
        if self.learning_starts >= replay_capacity as u64 {
            return Err(AgentError::BadConfig(
                "learning_starts must be below the replay capacity",
            ));
        }
        Ok(())
    }
}

/// Run counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Counters {
    /// Agent steps (transitions stored; the paper's "frames"; CleanRL's `global_step`).
    pub steps: u64,
    /// Emulator frames played, no-op starts included.
    pub frames: u64,
    /// Games finished (game over, not lives).
    pub episodes: u64,
    /// Minibatch updates.
    pub updates: u64,
}

/// The agent's state at an episode boundary: with the network and (optionally) the
/// replay memory, everything a run needs to continue.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AgentState {
    pub counters: Counters,
    /// The generator's state (it was just re-keyed with these bytes).
    pub rng_key: [u8; 16],
}

/// A finished game.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EpisodeStats {
    /// Unclipped score.
    pub score: i64,
    /// Agent steps.
    pub steps: u64,
    /// Emulator frames (no-op starts included).
    pub frames: u64,
}

/// Time spent in each part of a step, in the host clock's units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PhaseTimes {
    /// Emulating frames (the skip, no-op starts, resets, new environments).
    pub emulate: u64,
    /// Greyscale capture, phi, stacking.
    pub phi: u64,
    /// Choosing the action (the greedy forward pass).
    pub act: u64,
    /// Drawing the minibatch from the replay memory, storing the step.
    pub replay: u64,
    /// The update (forward, backward, optimizer step, target copy).
    pub learn: u64,
}

impl PhaseTimes {
    pub fn add(&mut self, o: &PhaseTimes) {
        self.emulate += o.emulate;
        self.phi += o.phi;
        self.act += o.act;
        self.replay += o.replay;
        self.learn += o.learn;
    }
    pub fn total(&self) -> u64 {
        self.emulate + self.phi + self.act + self.replay + self.learn
    }
}

/// A monotonic clock the host provides for [`PhaseTimes`] (nanoseconds, say).
pub trait Clock {
    fn now(&self) -> u64;
}

/// No clock: all times zero.
pub struct NoClock;

impl Clock for NoClock {
    fn now(&self) -> u64 {
        0
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Epsilon the action was chosen with (1 during the random warm-up).
    pub epsilon: f64,
    /// The update, if one ran.
    pub update: Option<UpdateStats>,
    /// The game that ended with this step.
    pub episode: Option<EpisodeStats>,
    pub times: PhaseTimes,
}

/// The minibatch buffers (1.8 MB): caller storage, like the replay memory.
pub struct Minibatch {
    pub states: [u8; MAX_BATCH * STATE_LEN],
    pub next_states: [u8; MAX_BATCH * STATE_LEN],
    pub actions: [u8; MAX_BATCH],
    pub rewards: [f32; MAX_BATCH],
    pub terminals: [bool; MAX_BATCH],
}

// Zero bytes are `Minibatch::zeroed` (`util::in_place`).
crate::zeroable!(impl[] Minibatch { states, next_states, actions, rewards, terminals });

impl Minibatch {
    pub const fn zeroed() -> Self {
        Minibatch {
            states: [0; MAX_BATCH * STATE_LEN],
            next_states: [0; MAX_BATCH * STATE_LEN],
            actions: [0; MAX_BATCH],
            rewards: [0.0; MAX_BATCH],
            terminals: [false; MAX_BATCH],
        }
    }

    /// The first `n` samples as a [`Batch`].
    pub fn batch(&self, n: usize) -> Batch<'_> {
        let n = n.min(MAX_BATCH);
        Batch {
            states: &self.states[..n * STATE_LEN],
            actions: &self.actions[..n],
            rewards: &self.rewards[..n],
            terminals: &self.terminals[..n],
            next_states: &self.next_states[..n * STATE_LEN],
        }
    }

    fn buffers(&mut self, n: usize) -> BatchBuffers<'_> {
        let n = n.min(MAX_BATCH);
        BatchBuffers {
            states: &mut self.states[..n * STATE_LEN],
            actions: &mut self.actions[..n],
            rewards: &mut self.rewards[..n],
            terminals: &mut self.terminals[..n],
            next_states: &mut self.next_states[..n * STATE_LEN],
        }
    }
}

/// Streams of derived seeds.
pub mod seeds {
    /// Training episodes' environments.
    pub const TRAIN_ENV: u64 = 1;
    /// Evaluation runs.
    pub const EVAL: u64 = 2;
    /// The held-out states of the average-max-Q metric.
    pub const Q_STATES: u64 = 3;
    /// Network initialisation.
    pub const NETWORK: u64 = 4;

    /// A seed for item `index` of `stream` of a run seeded with `seed` (SplitMix64).
    pub fn derive(seed: u64, stream: u64, index: u64) -> u64 {
        let mut z = seed;
        for x in [stream, index] {
            z = mix(z ^ mix(x.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        }
        z
    }

    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// A uniform double in [0, 1).
pub fn uniform(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Epsilon-greedy: a uniformly random action with probability `epsilon`, else greedy.
pub fn epsilon_greedy<L: QPolicy>(
    learner: &mut L,
    state: &[u8],
    epsilon: f64,
    rng: &mut impl RngCore,
) -> Result<usize, NetError> {
    let n = learner.n_actions() as u64;
    if uniform(rng) < epsilon {
        Ok(below(rng, n) as usize)
    } else {
        Ok(learner.greedy(state)?.0)
    }
}

/// The deep Q-learning agent: the training environment, the replay memory, the
/// minibatch buffers and the random generator. The network is passed to each step.
pub struct Agent<'r> {
    factory: EnvFactory<'r>,
    actor: Actor<'r>,
    replay: ReplayMemory<'r>,
    minibatch: &'r mut Minibatch,
    config: AgentConfig,
    seed: u64,
    rng: XorShiftRng,
    rng_key: [u8; 16],
    counters: Counters,
    episode: EpisodeStats,
    /// The last game ended; the next step begins a new one.
    at_boundary: bool,
    /// The next stored frame starts an (agent) episode.
    start_flag: bool,
}

impl<'r> Agent<'r> {
    /// A fresh agent at the start of a run.
    pub fn new(
        factory: EnvFactory<'r>,
        replay: ReplayMemory<'r>,
        minibatch: &'r mut Minibatch,
        config: AgentConfig,
        seed: u64,
    ) -> Result<Self, AgentError> {
        let mut rng = XorShiftRng::seed_from_u64(seed);
        let mut key = [0u8; 16];
        rng.fill_bytes(&mut key);
        Self::resume(
            factory,
            replay,
            minibatch,
            config,
            seed,
            AgentState {
                counters: Counters::default(),
                rng_key: key,
            },
        )
    }

    /// An agent continuing a run from an episode boundary.
    pub fn resume(
        factory: EnvFactory<'r>,
        replay: ReplayMemory<'r>,
        minibatch: &'r mut Minibatch,
        config: AgentConfig,
        seed: u64,
        state: AgentState,
    ) -> Result<Self, AgentError> {
        config.validate(replay.capacity())?;
        let env = factory.build(seeds::derive(
            seed,
            seeds::TRAIN_ENV,
            state.counters.episodes,
        ))?;
        let actor = Actor::new(env, config.phi, config.frame_skip);
        Ok(Agent {
            factory,
            actor,
            replay,
            minibatch,
            config,
            seed,
            rng: XorShiftRng::from_seed(state.rng_key),
            rng_key: state.rng_key,
            counters: state.counters,
            episode: EpisodeStats::default(),
            at_boundary: true,
            start_flag: true,
        })
    }

    pub fn config(&self) -> &AgentConfig {
        &self.config
    }

    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    pub fn replay(&self) -> &ReplayMemory<'r> {
        &self.replay
    }

    /// The number of actions of the game.
    pub fn n_actions(&self) -> usize {
        self.actor.actions().len()
    }

    /// The state to checkpoint, when the agent is at an episode boundary.
    pub fn boundary_state(&self) -> Option<AgentState> {
        self.at_boundary.then_some(AgentState {
            counters: self.counters,
            rng_key: self.rng_key,
        })
    }

    /// Epsilon of the next action.
    pub fn epsilon(&self) -> f64 {
        if self.counters.steps < self.config.learning_starts {
            1.0
        } else {
            self.config.epsilon.at(self.counters.steps)
        }
    }

    /// The game's running score and length.
    pub fn current_episode(&self) -> &EpisodeStats {
        &self.episode
    }

    fn begin_episode(&mut self) -> Result<u32, AgentError> {
        let env = self.factory.build(seeds::derive(
            self.seed,
            seeds::TRAIN_ENV,
            self.counters.episodes,
        ))?;
        self.actor.set_env(env);
        let frames = self
            .actor
            .begin_episode(self.config.noop_max, &mut self.rng)?;
        self.counters.frames += u64::from(frames);
        self.episode = EpisodeStats {
            score: 0,
            steps: 0,
            frames: u64::from(frames),
        };
        self.start_flag = true;
        self.at_boundary = false;
        Ok(frames)
    }

    /// One agent step (see the module docs), timed with `clock`.
    pub fn step<L: QLearner, C: Clock>(
        &mut self,
        learner: &mut L,
        clock: &C,
    ) -> Result<StepReport, AgentError> {
        let n_actions = self.n_actions();
        if learner.n_actions() != n_actions {
            return Err(AgentError::ActionCountMismatch {
                network: learner.n_actions(),
                game: n_actions,
            });
        }
        let mut times = PhaseTimes::default();
        let t = clock.now();
        if self.at_boundary {
            self.begin_episode()?;
        }
        let t_act = clock.now();
        times.emulate += t_act - t;

        let epsilon = self.epsilon();
        let action = if self.counters.steps < self.config.learning_starts {
            below(&mut self.rng, n_actions as u64) as usize
        } else {
            epsilon_greedy(learner, self.actor.state(), epsilon, &mut self.rng)?
        };
        let frame: [u8; FRAME_LEN] = *self.actor.frame();
        let t_emu = clock.now();
        times.act += t_emu - t_act;

        let (out, phi_time) = self.actor.act_timed(action, clock);
        let t_store = clock.now();
        times.emulate += t_store - t_emu - phi_time;
        times.phi += phi_time;

        self.counters.steps += 1;
        self.counters.frames += u64::from(out.frames);
        let terminal = out.terminated || (self.config.terminal_on_life_loss && out.life_lost);
        let reward = if self.config.clip_rewards {
            (out.reward.signum()) as f32
        } else {
            out.reward as f32
        };
        self.replay.push(&Step {
            frame: &frame,
            action: action as u8,
            reward,
            terminal,
            start: self.start_flag,
        });
        self.start_flag = false;
        self.episode.score += i64::from(out.reward);
        self.episode.steps += 1;
        self.episode.frames += u64::from(out.frames);

        let mut update = None;
        let steps = self.counters.steps;
        let ls = self.config.learning_starts;
        if steps > ls
            && steps.is_multiple_of(self.config.train_every)
            && self.replay.len() as u64 > ls
        {
            let n = self.config.batch_size;
            self.replay
                .sample(&mut self.rng, self.minibatch.buffers(n))?;
            let t_learn = clock.now();
            times.replay += t_learn - t_store;
            update = Some(learner.update(&self.minibatch.batch(n))?);
            self.counters.updates += 1;
            times.learn += clock.now() - t_learn;
        } else {
            times.replay += clock.now() - t_store;
        }
        if self.config.target_update_every > 0
            && steps.is_multiple_of(self.config.target_update_every)
        {
            let t = clock.now();
            learner.sync_target();
            times.learn += clock.now() - t;
        }

        let mut episode = None;
        if out.game_over {
            episode = Some(self.episode);
            self.counters.episodes += 1;
            self.at_boundary = true;
            self.rng.fill_bytes(&mut self.rng_key);
            self.rng = XorShiftRng::from_seed(self.rng_key);
        } else if terminal {
            self.actor.restart_stack();
            self.start_flag = true;
        }
        Ok(StepReport {
            epsilon,
            update,
            episode,
            times,
        })
    }
}

/// How to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalConfig {
    pub phi: PhiMode,
    pub frame_skip: u32,
    pub noop_max: u32,
    pub epsilon: f64,
    /// Stop after this many agent steps (the last, unfinished game is dropped unless no
    /// game finished); `None`: play `episodes` whole games.
    pub steps: Option<u64>,
    pub episodes: u64,
}

/// The paper's Table 1 statistics over the games of an evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct EvalStats {
    /// Games counted.
    pub episodes: u64,
    pub mean: f64,
    /// Population standard deviation of the scores.
    pub std: f64,
    pub best: i64,
    /// Agent steps and emulator frames played.
    pub steps: u64,
    pub frames: u64,
    /// No game finished in the step budget; the unfinished one is the only score.
    pub partial: bool,
}

/// Plays epsilon-greedy games with `learner` on a fresh environment seeded with `seed`;
/// nothing of the training run is touched. Lives are not terminal.
pub fn evaluate<L: QPolicy>(
    factory: &EnvFactory<'_>,
    config: &EvalConfig,
    learner: &mut L,
    seed: u64,
) -> Result<EvalStats, AgentError> {
    let n_actions = factory.game().spec().minimal_actions.len();
    if learner.n_actions() != n_actions {
        return Err(AgentError::ActionCountMismatch {
            network: learner.n_actions(),
            game: n_actions,
        });
    }
    let mut rng = XorShiftRng::seed_from_u64(seed);
    let mut actor = Actor::new(factory.build(seed)?, config.phi, config.frame_skip);
    let (mut count, mut sum, mut sum_sq, mut best) = (0u64, 0f64, 0f64, i64::MIN);
    let (mut steps, mut frames) = (0u64, 0u64);
    let mut score = 0i64;
    frames += u64::from(actor.begin_episode(config.noop_max, &mut rng)?);
    loop {
        if let Some(limit) = config.steps {
            if steps >= limit {
                break;
            }
        } else if count >= config.episodes {
            break;
        }
        let a = epsilon_greedy(learner, actor.state(), config.epsilon, &mut rng)?;
        let out = actor.act(a);
        steps += 1;
        frames += u64::from(out.frames);
        score += i64::from(out.reward);
        if out.game_over {
            count += 1;
            let s = score as f64;
            sum += s;
            sum_sq += s * s;
            best = best.max(score);
            score = 0;
            frames += u64::from(actor.begin_episode(config.noop_max, &mut rng)?);
        }
    }
    let partial = count == 0;
    if partial {
        count = 1;
        sum = score as f64;
        sum_sq = sum * sum;
        best = score;
    }
    let mean = sum / count as f64;
    let var = (sum_sq / count as f64 - mean * mean).max(0.0);
    Ok(EvalStats {
        episodes: if partial { 0 } else { count },
        mean,
        std: libm::sqrt(var),
        best,
        steps,
        frames,
        partial,
    })
}

/// Fills `out` (`[n, 4, 84, 84]`) with states met by a uniformly random policy on a fresh
/// environment seeded with `seed`, one every `stride` steps (the held-out states of the
/// paper's average-max-Q metric). Returns `n`.
pub fn collect_random_states(
    factory: &EnvFactory<'_>,
    phi: PhiMode,
    frame_skip: u32,
    stride: u32,
    seed: u64,
    out: &mut [u8],
) -> Result<usize, AgentError> {
    let n = out.len() / STATE_LEN;
    let mut rng = XorShiftRng::seed_from_u64(seed);
    let mut actor = Actor::new(factory.build(seed)?, phi, frame_skip);
    actor.begin_episode(0, &mut rng)?;
    let n_actions = actor.actions().len() as u64;
    for state in out.chunks_exact_mut(STATE_LEN) {
        for _ in 0..stride.max(1) {
            let out = actor.act(below(&mut rng, n_actions) as usize);
            if out.game_over {
                actor.begin_episode(0, &mut rng)?;
            }
        }
        state.copy_from_slice(actor.state());
    }
    Ok(n)
}

/// Mean over `states` of `max_a Q(s, a)` (the paper's Figure 2, right).
pub fn average_max_q<L: QPolicy>(learner: &mut L, states: &[u8]) -> Result<f64, NetError> {
    let mut total = 0f64;
    let mut n = 0usize;
    let mut q = [0f32; MAX_BATCH];
    for chunk in states.chunks(MAX_BATCH * STATE_LEN) {
        let m = chunk.len() / STATE_LEN;
        learner.max_q(&chunk[..m * STATE_LEN], &mut q[..m])?;
        total += q[..m].iter().map(|&x| f64::from(x)).sum::<f64>();
        n += m;
    }
    Ok(if n == 0 { 0.0 } else { total / n as f64 })
}

/// The ALE configuration the agent expects: frame skip 1 (the actor repeats), sticky
/// actions with probability `sticky`, episodes truncated at `max_frames` frames.
pub fn env_config(sticky: f32, max_frames: u32) -> Config {
    Config {
        frame_skip: 1,
        repeat_action_probability: sticky,
        max_num_frames_per_episode: max_frames,
        ..Config::default()
    }
}

#[cfg(test)]
mod tests;
