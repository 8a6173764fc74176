//! What the training loop keeps between agent steps, in one process's part of a run:
//! the metrics file, the progress display, the phase times, the TD-loss means between
//! metric lines, the checkpoints taken and a stop request. Each step's bookkeeping is a
//! method here, so that the loop in [`super::train`] reads as Algorithm 1 does.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use dqn_core::learn::agent::{
    self, Agent, AgentState, Counters, EnvFactory, EpisodeStats, PhaseTimes, QPolicy, UpdateStats,
    seeds,
};
use dqn_core::learn::net::{Arch, Trainer};
use dqn_core::learn::replay::ReplayMemory;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use super::metrics::{Metrics, name};
use super::{Context, EvalLine, RunConfig, RunSummary, resident_memory};
use crate::checkpoint::{self, SaveRequest};
use crate::error::{Error, Result};

/// Resumable checkpoints kept besides the newest.
const KEEP_CHECKPOINTS: usize = 2;
/// The run directory's copy of the network with the best epoch evaluation so far.
pub const BEST: &str = "best";

/// The loop's state besides the agent and the learner.
pub(super) struct Session<'a> {
    ctx: &'a Context,
    metrics: Metrics,
    arch: &'static str,
    game: String,
    /// `config.json`'s contents, copied into every checkpoint.
    config_json: serde_json::Value,
    bar: ProgressBar,
    recent: Recent,
    pub times: PhaseTimes,
    start: Instant,
    start_steps: u64,
    eval_time: Duration,
    /// Sums of the TD loss and mean Q, and the updates summed, since the last line.
    losses: (f64, f64, u64),
    last_status: Instant,
    /// Where the steps-per-second count started (reset every 30 s).
    sps_mark: (Instant, u64),
    /// The agent step from which the next checkpoint is taken (at an episode boundary).
    pub next_checkpoint: u64,
    last_boundary_saved: u64,
    last_checkpoint: Option<PathBuf>,
    last_eval: Option<EvalLine>,
    /// The mean score `best/` got, if there is one.
    best_score: Option<f64>,
    stopping: Option<&'static str>,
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

impl<'a> Session<'a> {
    /// Starts the session at agent step `start_steps` with the run's open metrics file:
    /// the progress bar, the signal handlers and, for a run at step 0, the untrained
    /// network's average max Q on the held-out states.
    pub fn start(
        ctx: &'a Context,
        mut metrics: Metrics,
        arch: &'static str,
        game: &str,
        start_steps: u64,
        policy: &mut impl QPolicy,
        q_states: &[u8],
    ) -> Result<Self> {
        let c = &ctx.config;
        let config_json =
            serde_json::to_value(c).map_err(Error::encode("the run configuration"))?;
        let bar = if ctx.progress {
            let b = ProgressBar::with_draw_target(Some(c.steps), ProgressDrawTarget::stderr());
            b.set_style(
                // Fits 80 columns: the message is cut to the terminal's width.
                ProgressStyle::with_template("{bar:16} {pos}/{len} {wide_msg} ETA {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b.set_position(start_steps);
            b
        } else {
            ProgressBar::hidden()
        };
        crate::signals::install();
        if start_steps == 0 {
            let q = agent::average_max_q(policy, q_states)?;
            metrics.write(0, 0, json!({(name::AVG_MAX_Q): q, (name::EPOCH): 0}))?;
        }
        let best_score = best_score(&ctx.run_dir);
        let now = Instant::now();
        Ok(Session {
            ctx,
            metrics,
            arch,
            game: game.to_string(),
            config_json,
            bar,
            recent: Recent {
                scores: Default::default(),
            },
            times: PhaseTimes::default(),
            start: now,
            start_steps,
            eval_time: Duration::ZERO,
            losses: (0.0, 0.0, 0),
            last_status: now,
            sps_mark: (now, start_steps),
            next_checkpoint: (start_steps / c.checkpoint_every + 1) * c.checkpoint_every,
            last_boundary_saved: start_steps,
            last_checkpoint: ctx.resume_from.clone(),
            last_eval: None,
            best_score,
            stopping: None,
        })
    }

    fn config(&self) -> &'a RunConfig {
        &self.ctx.config
    }

    /// Checks the update for divergence and adds it to the means that every 100th
    /// update of the run writes (at the same steps in a resumed run).
    pub fn log_update<A: Arch, const P: usize, const S: usize>(
        &mut self,
        n: &Counters,
        u: UpdateStats,
        epsilon: f64,
        trainer: &Trainer<A, P, S>,
    ) -> Result<()> {
        // Free: the loss is computed anyway, and a NaN or infinity in the online network
        // reaches it (the ReLUs pass NaN on, as PyTorch's do).
        if !u.td_loss.is_finite() {
            return Err(self.diverged(n, &format!("the TD loss is {}", u.td_loss)));
        }
        self.losses.0 += f64::from(u.td_loss);
        self.losses.1 += f64::from(u.mean_q);
        self.losses.2 += 1;
        if !n.updates.is_multiple_of(100) {
            return Ok(());
        }
        // Every parameter and moment, once per 100 updates (a pass over them is far
        // cheaper than one update): what the loss cannot show.
        if let Some(what) = checkpoint::first_non_finite(trainer) {
            return Err(self.diverged(n, &format!("its {what}")));
        }
        let (dt, ds) = (
            self.sps_mark.0.elapsed().as_secs_f64(),
            n.steps - self.sps_mark.1,
        );
        let sps = ds as f64 / dt.max(1e-9);
        let k = self.losses.2 as f64;
        self.metrics.write(
            n.steps,
            n.frames,
            json!({(name::TD_LOSS): self.losses.0 / k,
                   (name::Q_VALUES): self.losses.1 / k,
                   (name::SPS): sps.round(),
                   (name::EPSILON): epsilon}),
        )?;
        self.losses = (0.0, 0.0, 0);
        Ok(())
    }

    /// Writes the game that ended.
    pub fn log_episode(&mut self, n: &Counters, ep: EpisodeStats, epsilon: f64) -> Result<()> {
        self.recent.push(ep.score);
        self.metrics.write(
            n.steps,
            n.frames,
            json!({(name::EPISODIC_RETURN): ep.score,
                   (name::EPISODIC_LENGTH): ep.steps,
                   (name::EPISODIC_FRAMES): ep.frames,
                   (name::EPSILON): epsilon}),
        )?;
        Ok(())
    }

    /// The end of an epoch: the paper's two evaluation metrics (average score of
    /// epsilon-greedy games, average max Q on the held-out states), the plots, and
    /// where the time went.
    pub fn evaluate(
        &mut self,
        n: &Counters,
        factory: &EnvFactory<'_>,
        policy: &mut impl QPolicy,
        q_states: &[u8],
    ) -> Result<()> {
        let c = self.config();
        let t = Instant::now();
        let epoch = n.steps / c.epoch_steps;
        let e = agent::evaluate(
            factory,
            &c.eval_config(c.eval_epsilon, Some(c.eval_steps), 0),
            policy,
            seeds::derive(c.seed, seeds::EVAL, epoch),
        )?;
        let q = agent::average_max_q(policy, q_states)?;
        self.eval_time += t.elapsed();
        let line = EvalLine {
            step: n.steps,
            mean: e.mean,
            best: e.best,
            games: e.episodes,
            partial: e.partial,
            avg_max_q: q,
        };
        self.say(format!("eval at step {}: {}", n.steps, line.describe()));
        self.last_eval = Some(line);
        self.metrics.write(
            n.steps,
            n.frames,
            json!({(name::MEAN_SCORE): e.mean, (name::STD_SCORE): e.std,
                   (name::BEST_SCORE): e.best, (name::EVAL_EPISODES): e.episodes,
                   (name::PARTIAL_EPISODE): e.partial, (name::AVG_MAX_Q): q,
                   (name::EPOCH): epoch}),
        )?;
        if let Err(e) = crate::plot::plot_run(&self.ctx.run_dir) {
            eprintln!("note: plots not drawn: {}", e.report());
        }
        let t = &self.times;
        let total = t.total().max(1) as f64;
        let (rss, hwm) = resident_memory().unwrap_or((0, 0));
        let train_seconds = self.start.elapsed().as_secs_f64() - self.eval_time.as_secs_f64();
        self.metrics.write(
            n.steps,
            n.frames,
            json!({(name::EMULATE): t.emulate as f64 / total,
                   (name::PHI): t.phi as f64 / total,
                   (name::ACT): t.act as f64 / total,
                   (name::REPLAY): t.replay as f64 / total,
                   (name::LEARN): t.learn as f64 / total,
                   (name::RSS_BYTES): rss, (name::PEAK_RSS_BYTES): hwm,
                   (name::TRAIN_SECONDS): train_seconds}),
        )?;
        Ok(())
    }

    /// After an evaluation in which a game ended: the network goes to `best/` (network,
    /// target and optimizer, not resumable) when it scored above every evaluation of the
    /// run before, the paper's choice of which network to report.
    pub fn keep_best<A: Arch, const P: usize, const S: usize>(
        &mut self,
        n: &Counters,
        trainer: &Trainer<A, P, S>,
    ) -> Result<()> {
        let Some(e) = self
            .last_eval
            .as_ref()
            .filter(|e| e.step == n.steps && !e.partial)
        else {
            return Ok(());
        };
        if self.best_score.is_some_and(|b| e.mean <= b) {
            return Ok(());
        }
        let mean = e.mean;
        let state = AgentState {
            counters: *n,
            rng_key: [0; 16],
        };
        self.save_as(
            &self.ctx.run_dir,
            BEST,
            None,
            trainer,
            false,
            state,
            Some(mean),
        )?;
        self.best_score = Some(mean);
        Ok(())
    }

    /// Takes the due checkpoint if this step ends a game (a checkpoint can only be
    /// resumed from an episode boundary); otherwise it waits for the next one.
    pub fn checkpoint<A: Arch, const P: usize, const S: usize>(
        &mut self,
        agent: &Agent<'_>,
        trainer: &Trainer<A, P, S>,
    ) -> Result<()> {
        let Some(state) = agent.boundary_state() else {
            return Ok(());
        };
        let steps = agent.counters().steps;
        let dir = self.ctx.run_dir.join(checkpoint::DIR);
        let name = format!("step-{steps:010}");
        self.last_checkpoint = Some(self.save(&dir, &name, agent, trainer, true, state)?);
        self.last_boundary_saved = steps;
        let every = self.config().checkpoint_every;
        self.next_checkpoint = (steps / every + 1) * every;
        Ok(())
    }

    /// Every 100 agent steps the progress bar, and without one a status line a minute.
    pub fn show_progress(&mut self, n: &Counters, epsilon: f64) {
        if n.steps.is_multiple_of(100) {
            let sps = (n.steps - self.sps_mark.1) as f64
                / self.sps_mark.0.elapsed().as_secs_f64().max(1e-9);
            let status = format!(
                "{sps:.0} SPS, {} games, recent mean {}, eps {epsilon:.3}",
                n.episodes,
                self.recent
                    .mean()
                    .map_or("-".to_string(), |m| format!("{m:.2}")),
            );
            self.bar.set_position(n.steps);
            if !self.ctx.progress && self.last_status.elapsed() >= Duration::from_secs(60) {
                eprintln!("agent step {}/{} {status}", n.steps, self.config().steps);
                self.last_status = Instant::now();
            }
            self.bar.set_message(status);
        }
        if self.sps_mark.0.elapsed() > Duration::from_secs(30) {
            self.sps_mark = (Instant::now(), n.steps);
        }
    }

    /// Whether a signal asks the run to stop here: at once at an episode boundary,
    /// else at the end of the game (a second signal kills the process).
    pub fn stop_requested(&mut self, agent: &Agent<'_>, n: &Counters) -> bool {
        let Some(signal) = crate::signals::received() else {
            return false;
        };
        let at_boundary = agent.boundary_state().is_some();
        if self.stopping.is_none() {
            self.stopping = Some(signal);
            if !at_boundary {
                let keeping = self
                    .last_checkpoint
                    .as_ref()
                    .map_or("no checkpoint".into(), |p| p.display().to_string());
                self.say(format!(
                    "{signal} at agent step {}: stopping at the end of this game, where a \
                     checkpoint can be resumed (a second signal stops at once, keeping \
                     {keeping})",
                    n.steps
                ));
            }
        }
        at_boundary
    }

    /// The end of the session: a checkpoint of the last step when it ends a game, and
    /// for a run that reached `--steps` the final state in `final/`.
    pub fn finish<A: Arch, const P: usize, const S: usize>(
        mut self,
        agent: &Agent<'_>,
        trainer: &Trainer<A, P, S>,
    ) -> Result<RunSummary> {
        let c = self.config();
        self.bar.finish_and_clear();
        let n = *agent.counters();
        let final_state = agent.boundary_state();
        let resumable = final_state.is_some();
        let state = final_state.unwrap_or(AgentState {
            counters: n,
            rng_key: [0; 16],
        });
        if resumable && self.last_boundary_saved != n.steps {
            self.checkpoint(agent, trainer)?;
        }
        // A signal that came during the last game of the run stops nothing.
        let stopping = self.stopping.filter(|_| n.steps < c.steps);
        let mut summary = RunSummary {
            run_dir: self.ctx.run_dir.clone(),
            steps: n.steps,
            frames: n.frames,
            episodes: n.episodes,
            updates: n.updates,
            seconds: self.start.elapsed().as_secs_f64() - self.eval_time.as_secs_f64(),
            times: self.times,
            eval_seconds: self.eval_time.as_secs_f64(),
            peak_rss: resident_memory().map_or(0, |m| m.1),
            last_eval: self.last_eval.take(),
            start_steps: self.start_steps,
            checkpoint: self.last_checkpoint.take(),
            interrupted: stopping,
        };
        if stopping.is_some() {
            // Stopped early: the checkpoint above is where the run goes on; no final/.
            self.metrics
                .write(n.steps, n.frames, json!({(name::EVENT): "stopped"}))?;
            return Ok(summary);
        }
        let final_dir = self.save(&self.ctx.run_dir, "final", agent, trainer, false, state)?;
        self.metrics.write(
            n.steps,
            n.frames,
            json!({(name::EVENT): "end", (name::FINAL): final_dir.display().to_string(),
                   (name::PEAK_RSS_BYTES): summary.peak_rss}),
        )?;
        summary.checkpoint = Some(final_dir);
        Ok(summary)
    }

    /// Writes the networks, optimizer, agent state (and with `--checkpoint-replay` the
    /// replay memory) as checkpoint `name` in `dir`.
    fn save<A: Arch, const P: usize, const S: usize>(
        &self,
        dir: &Path,
        name: &str,
        agent: &Agent<'_>,
        trainer: &Trainer<A, P, S>,
        resumable: bool,
        state: AgentState,
    ) -> Result<PathBuf> {
        let replay = self.config().checkpoint_replay.then(|| agent.replay());
        self.save_as(dir, name, replay, trainer, resumable, state, None)
    }

    /// [`checkpoint::save`] with this run's request.
    #[allow(clippy::too_many_arguments)]
    fn save_as<A: Arch, const P: usize, const S: usize>(
        &self,
        dir: &Path,
        name: &str,
        replay: Option<&ReplayMemory<'_>>,
        trainer: &Trainer<A, P, S>,
        resumable: bool,
        state: AgentState,
        eval_mean_score: Option<f64>,
    ) -> Result<PathBuf> {
        let c = self.config();
        checkpoint::save(
            dir,
            name,
            trainer,
            replay,
            &SaveRequest {
                arch: self.arch,
                game: &self.game,
                rom_md5: &c.rom_md5,
                state,
                resumable,
                config: self.config_json.clone(),
                eval_mean_score,
            },
            KEEP_CHECKPOINTS,
        )
    }

    /// A line for the person watching, above the progress bar when there is one.
    fn say(&self, line: String) {
        if self.ctx.progress {
            self.bar.println(line);
        } else {
            eprintln!("{line}");
        }
    }

    /// The error a diverged run stops with: where, what was not finite, and the finite
    /// checkpoint it leaves.
    fn diverged(&self, n: &Counters, what: &str) -> Error {
        Error::Diverged(format!(
            "training diverged at agent step {} (update {}): {what}; stopped without writing \
             a checkpoint of it ({}); a lower --lr than {} may help",
            n.steps,
            n.updates,
            match &self.last_checkpoint {
                Some(p) => format!("the newest finite one is {}", p.display()),
                None => "there is no earlier checkpoint".to_string(),
            },
            self.config().lr
        ))
    }
}

/// The score of the run's `best/` network, if it has a readable one (a damaged `best/` is
/// replaced by the next evaluation's network, with a note).
fn best_score(run_dir: &Path) -> Option<f64> {
    let dir = run_dir.join(BEST);
    if !dir.exists() {
        return None;
    }
    match checkpoint::read_manifest(&dir, checkpoint::Needed::Network) {
        Ok(m) if m.eval_mean_score.is_some() => m.eval_mean_score,
        Ok(_) => {
            eprintln!(
                "note: {} records no evaluation score; the next evaluation replaces it",
                dir.display()
            );
            None
        }
        Err(e) => {
            eprintln!("note: {}; the next evaluation replaces it", e.report());
            None
        }
    }
}
