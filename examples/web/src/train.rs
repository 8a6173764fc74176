//! The Web Worker's module: deep Q-learning (Algorithm 1) on the page, a few agent steps
//! per call.
//!
//! The settings are `std-host train --preset nips2013` with those of
//! `tests/catch_learns.rs`: the paper's network, phi and frame skip, Lasagne's RMSProp
//! (rho 0.99, eps 4e-6 on the squared error), gamma 0.95, one update per step from the
//! 1,001st step, epsilon 1 to 0.1 over 5,000 steps, a replay memory of 10,000. Two
//! differ, so that Catch learns in minutes in one worker: minibatches of 8 (the caller's
//! choice; the paper's 32 cost four times the multiply-adds) and a learning rate of 1e-3
//! for 2e-4. A run learns reliably in about 20,000 steps (10,000 are too few for every
//! seed); on the desktop, `std-host train` with these settings then reaches greedy
//! means of 87, 64 and 75 with seeds 1 to 3, and the page runs them in a few minutes
//! (`docs/embedded.md` has the runs and the settings tried).

use dqn_core::ale::Rom;
use dqn_core::learn::agent::{
    self, Agent, AgentConfig, EnvFactory, EpsilonSchedule, Minibatch, NetLearner, seeds,
};
use dqn_core::learn::net::safetensors::Stored;
use dqn_core::learn::net::{
    Loss, Nips2013Trainer, Optimizer, STATE_LEN, TargetMode, TdConfig, TrainConfig,
};
use dqn_core::learn::preprocess::PhiMode;
use dqn_core::learn::replay::ReplayMemory;

use crate::glue::{Global, Once, UPLOAD, fail, open_rom};

/// Transitions the replay memory holds (70 MB).
pub const REPLAY_CAPACITY: usize = 10_000;
/// Held-out states of the average-max-Q metric (the paper's Figure 2, right).
pub const Q_STATES: usize = 100;

static TRAINER: Once<Nips2013Trainer> = Once::new(Nips2013Trainer::zeroed(CONFIG));
static REPLAY: Once<[u8; ReplayMemory::bytes_for(REPLAY_CAPACITY)]> =
    Once::new([0; ReplayMemory::bytes_for(REPLAY_CAPACITY)]);
static MINIBATCH: Once<Minibatch> = Once::new(Minibatch::zeroed());
static HELD_OUT: Once<[u8; Q_STATES * STATE_LEN]> = Once::new([0; Q_STATES * STATE_LEN]);

/// The paper's update with the page's learning rate (see `docs/embedded.md`).
const CONFIG: TrainConfig = TrainConfig {
    td: TdConfig {
        gamma: 0.95,
        loss: Loss::Squared,
        target: TargetMode::Online,
    },
    optimizer: Optimizer::LasagneRmsProp {
        lr: 1e-3,
        rho: 0.99,
        eps: 4e-6,
    },
};

fn agent_config(frame_skip: u32, batch_size: usize) -> AgentConfig {
    AgentConfig {
        phi: PhiMode::Nips2013,
        frame_skip,
        noop_max: 0,
        terminal_on_life_loss: false,
        clip_rewards: true,
        epsilon: EpsilonSchedule {
            start: 1.0,
            end: 0.1,
            decay_steps: 5_000,
        },
        learning_starts: 1_000,
        train_every: 1,
        target_update_every: 0,
        batch_size,
    }
}

struct Run {
    agent: Agent<'static>,
    trainer: &'static mut Nips2013Trainer,
    held_out: &'static [u8],
    /// What the last [`train_steps`] call saw, read through [`stats_ptr`].
    stats: Stats,
}

/// Progress, as `f64`s for JS (`Float64Array` over [`stats_ptr`]).
#[repr(C)]
#[derive(Clone, Copy, Default)]
struct Stats {
    steps: f64,
    episodes: f64,
    updates: f64,
    epsilon: f64,
    /// Mean TD loss and mean Q(s, a) of the call's updates.
    td_loss: f64,
    q: f64,
    /// Games finished in the call, and their summed score.
    games: f64,
    score_sum: f64,
    /// Score of the last game finished in the call.
    last_score: f64,
}

static RUN: Global<Option<Run>> = Global::new(None);

/// A training run on this instance's game (Catch when `rom_len` is 0, else the uploaded
/// ROM named by `name_len` bytes at `name_ptr`), seeded with `seed`, with minibatches of
/// `batch_size` (1..=32). Collects the held-out states with a random policy first.
/// Returns the game's action count, or -1.
#[unsafe(no_mangle)]
pub extern "C" fn train_open(rom_len: usize, name_len: usize, seed: u32, batch_size: usize) -> i32 {
    RUN.with(|run| {
        if run.is_some() {
            return fail("this instance already has a run");
        }
        match open(rom_len, name_len, u64::from(seed), batch_size) {
            Ok(r) => {
                let n = r.agent.n_actions() as i32;
                *run = Some(r);
                n
            }
            Err(code) => code,
        }
    })
}

/// The run, or -1 with the error recorded.
fn open(rom_len: usize, name_len: usize, seed: u64, batch_size: usize) -> Result<Run, i32> {
    let rom: Rom<'static> = open_rom(rom_len, name_len).map_err(fail)?;
    let factory = EnvFactory::new(rom, agent::env_config(0.0, 108_000)).map_err(fail)?;
    let game = factory.game();
    let frame_skip = agent::config::paper_frame_skip(game);
    let n_actions = game.spec().minimal_actions.len();
    let (Some(trainer), Some(storage), Some(minibatch), Some(held_out)) = (
        TRAINER.take(),
        REPLAY.take(),
        MINIBATCH.take(),
        HELD_OUT.take(),
    ) else {
        return Err(fail("the training buffers are taken"));
    };
    trainer
        .init(seeds::derive(seed, seeds::NETWORK, 0), n_actions)
        .map_err(fail)?;
    agent::collect_random_states(
        &factory,
        PhiMode::Nips2013,
        frame_skip,
        4,
        seeds::derive(seed, seeds::Q_STATES, 0),
        held_out,
    )
    .map_err(fail)?;
    let replay = ReplayMemory::new(storage, REPLAY_CAPACITY).map_err(fail)?;
    let agent = Agent::new(
        factory,
        replay,
        minibatch,
        agent_config(frame_skip, batch_size),
        seed,
    )
    .map_err(fail)?;
    Ok(Run {
        agent,
        trainer,
        held_out,
        stats: Stats::default(),
    })
}

/// Runs `n` agent steps; the statistics of the call are then at [`stats_ptr`]. Returns
/// 0, or -1.
#[unsafe(no_mangle)]
pub extern "C" fn train_steps(n: u32) -> i32 {
    RUN.with(|run| {
        let Some(run) = run else {
            return fail("no run: call train_open first");
        };
        let mut learner = NetLearner {
            trainer: &mut *run.trainer,
        };
        let mut s = Stats::default();
        let mut updates = 0.0;
        for _ in 0..n {
            let report = match run.agent.step(&mut learner, &agent::NoClock) {
                Ok(r) => r,
                Err(e) => return fail(e),
            };
            if let Some(u) = report.update {
                updates += 1.0;
                s.td_loss += f64::from(u.td_loss);
                s.q += f64::from(u.mean_q);
            }
            if let Some(e) = report.episode {
                s.games += 1.0;
                s.score_sum += e.score as f64;
                s.last_score = e.score as f64;
            }
        }
        if updates > 0.0 {
            s.td_loss /= updates;
            s.q /= updates;
        }
        let c = run.agent.counters();
        s.steps = c.steps as f64;
        s.episodes = c.episodes as f64;
        s.updates = c.updates as f64;
        s.epsilon = run.agent.epsilon();
        run.stats = s;
        0
    })
}

/// The statistics of the last [`train_steps`]: steps, episodes, updates, epsilon, TD
/// loss, Q, games, score sum, last score (`f64` each).
#[unsafe(no_mangle)]
pub extern "C" fn stats_ptr() -> *const f64 {
    RUN.with(|run| {
        run.as_ref()
            .map_or(core::ptr::null(), |r| (&r.stats as *const Stats).cast())
    })
}

/// The average over the held-out states of `max_a Q(s, a)`, or NaN.
#[unsafe(no_mangle)]
pub extern "C" fn average_max_q() -> f64 {
    RUN.with(|run| {
        let Some(run) = run else { return f64::NAN };
        let mut learner = NetLearner {
            trainer: &mut *run.trainer,
        };
        agent::average_max_q(&mut learner, run.held_out).unwrap_or(f64::NAN)
    })
}

/// Writes the online network as safetensors (F32, PyTorch's names and layouts) into the
/// upload buffer, for the page to play with; the length, or -1.
#[unsafe(no_mangle)]
pub extern "C" fn save_network() -> i32 {
    RUN.with(|run| {
        let Some(run) = run else {
            return fail("no run");
        };
        match UPLOAD.with(|u| run.trainer.online.save_safetensors(u, Stored::F32)) {
            Ok(n) => n as i32,
            Err(e) => fail(e),
        }
    })
}
