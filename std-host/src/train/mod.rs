//! `std-host train`: deep Q-learning (Algorithm 1) from the command line, with presets,
//! a run directory, metrics, evaluation, checkpoints and resuming.
//!
//! The run directory holds `config.json` (every setting the run uses), `metrics.jsonl`
//! (CleanRL's metric names, one JSON object per line, each with `global_step` = agent
//! steps and `emulator_frames`), `checkpoints/` (see [`crate::checkpoint`]) and `final/`
//! (the state at the last step).

use std::fs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use dqn_core::ale::Rom;
use dqn_core::learn::agent::{
    self, Agent, AgentState, Clock, EnvFactory, Minibatch, NetLearner, PhaseTimes, seeds,
};
use dqn_core::learn::net::{Arch, Trainer};
use dqn_core::learn::preprocess::STATE_LEN;
use dqn_core::learn::replay::ReplayMemory;
use dqn_core::util::in_place::boxed;
use dqn_core::util::md5::md5;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use crate::arch::with_arch;
use crate::checkpoint::{self, Manifest, SaveRequest};
use crate::files::write_atomically;
use crate::learner::set_up_threads;
use crate::rom;

mod args;
mod config;
mod metrics;
pub mod tensorboard;
pub use args::{TrainArgs, with_preset_defaults};
pub use config::{LossArg, OptimizerKind, PhiArg, Preset, RunConfig, Source};
use metrics::Metrics;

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
            Ok(r) if crate::checkpoint::hex_encode(&md5(&r.bytes)) == config.rom_md5 => {
                return Ok(r);
            }
            Ok(r) => last_err = format!("ROM {} is not the one the run used (MD5 differs)", r.path),
            Err(e) => last_err = e,
        }
    }
    Err(format!(
        "cannot find the run's ROM ({}): {last_err}",
        config.rom_path
    ))
}

/// The environments of a run's settings (its ROM, already checked by
/// [`rom::identify`], mode, difficulty, sticky actions and episode limit).
fn env_factory<'r>(rom: &'r LoadedRom, c: &RunConfig) -> Result<EnvFactory<'r>, String> {
    Rom::identify(&rom.bytes, &rom.stem)
        .and_then(|r| {
            let env = agent::env_config(c.sticky_actions, c.max_episode_frames);
            let variant = crate::args::GameVariant {
                mode: c.mode,
                difficulty: c.difficulty,
            };
            EnvFactory::new(r, variant.apply(env))
        })
        .map_err(|e| format!("ROM {}: {e}", rom.path))
}

/// The memory the kernel could give this process without swapping (MemAvailable, else
/// MemTotal, of /proc/meminfo); `None` where that is not known.
pub fn available_memory() -> Option<u64> {
    let s = fs::read_to_string("/proc/meminfo").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = s.lines().find(|l| l.starts_with(name))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        kb.checked_mul(1024)
    };
    field("MemAvailable:").or_else(|| field("MemTotal:"))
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
    /// The last evaluation of the run.
    pub last_eval: Option<EvalLine>,
    /// Agent steps done before this session (0, or the resumed checkpoint's).
    pub start_steps: u64,
    /// The newest checkpoint written (`final/` when the run finished).
    pub checkpoint: Option<PathBuf>,
    /// The signal that stopped the run before `--steps`, if one did.
    pub interrupted: Option<&'static str>,
}

/// One evaluation: the paper's average score and average max Q.
#[derive(Clone, Debug, Default)]
pub struct EvalLine {
    pub step: u64,
    pub mean: f64,
    pub best: i64,
    pub games: u64,
    /// No game finished: `mean` is the unfinished game's score.
    pub partial: bool,
    pub avg_max_q: f64,
}

impl EvalLine {
    /// "score 12.50 (best 20, 4 games), avg max Q 0.8123".
    pub fn describe(&self) -> String {
        let score = if self.partial {
            format!("{} in a game still going", self.mean)
        } else {
            format!(
                "{:.2} (best {}, {} games)",
                self.mean, self.best, self.games
            )
        };
        format!("score {score}, avg max Q {:.4}", self.avg_max_q)
    }
}

/// Runs `std-host train`: trains, then says what the run made and how to look at it.
/// A run stopped by a signal is an error (non-zero exit) naming its resume command.
pub fn run(args: TrainArgs) -> Result<(), String> {
    let s = train(args)?;
    let total = s.times.total().max(1) as f64;
    let f = |x: u64| 100.0 * x as f64 / total;
    let session = s.steps - s.start_steps;
    eprintln!(
        "{} {session} agent steps this session (to step {}, {} emulator frames), {} \
         episodes, {} updates in {:.0} s: {:.1} agent steps/s; time in emulation {:.1}%, \
         phi {:.1}%, acting {:.1}%, replay {:.1}%, learning {:.1}% (evaluation {:.0} s \
         besides); peak RSS {:.2} GB",
        if s.interrupted.is_some() {
            "stopped:"
        } else {
            "done:"
        },
        s.steps,
        s.frames,
        s.episodes,
        s.updates,
        s.seconds,
        session as f64 / s.seconds.max(1e-9),
        f(s.times.emulate),
        f(s.times.phi),
        f(s.times.act),
        f(s.times.replay),
        f(s.times.learn),
        s.eval_seconds,
        s.peak_rss as f64 / 1e9,
    );
    let dir = s.run_dir.display();
    if let Some(e) = &s.last_eval {
        eprintln!("last evaluation (agent step {}): {}", e.step, e.describe());
    }
    eprintln!("run directory: {dir} (config.json, metrics.jsonl, plots.png)");
    if let Some(c) = &s.checkpoint {
        eprintln!("checkpoint:    {}", c.display());
    }
    if let Some(signal) = s.interrupted {
        return Err(format!(
            "stopped by {signal} at agent step {}; continue with: std-host train --resume {dir}",
            s.steps
        ));
    }
    eprintln!(
        "look at it:    std-host eval --checkpoint {dir}\n               std-host play \
         --checkpoint {dir} --out {dir}/game.gif --values"
    );
    Ok(())
}

/// A fresh run directory: the one asked for (which must not hold a run), or
/// `runs/GAME-PRESET-sSEED` numbered until free.
fn new_run_dir(
    asked: Option<&Path>,
    c: &RunConfig,
) -> Result<(PathBuf, crate::files::RunLock), String> {
    let holds_run = |d: &Path| {
        d.join("config.json").exists()
            || d.join("metrics.jsonl").exists()
            || d.join("checkpoints").exists()
    };
    let dir = match asked {
        Some(d) => {
            // Locked first, so that of two runs started on one directory only one gets it.
            fs::create_dir_all(d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
            let lock = crate::files::lock_run_dir(d)?;
            if holds_run(d) {
                return Err(format!(
                    "run directory {} already holds a run; use --resume {} to continue it, \
                     or another --run-dir",
                    d.display(),
                    d.display()
                ));
            }
            return Ok((d.to_path_buf(), lock));
        }
        None => {
            let base = format!("runs/{}-{}-s{}", c.game, c.preset.name(), c.seed);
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
    let lock = crate::files::lock_run_dir(&dir)?;
    Ok((dir, lock))
}

/// Trains (or resumes) and returns the summary.
pub fn train(args: TrainArgs) -> Result<RunSummary, String> {
    let (config, run_dir, resume_from, rom, _lock) = match &args.resume {
        Some(dir) => {
            // Held until this process ends; a missing directory is reported below.
            let lock = if dir.is_dir() {
                Some(crate::files::lock_run_dir(dir)?)
            } else {
                None
            };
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
            // The file's values as the flags' are checked, then the flags given with
            // --resume.
            config
                .validate(Source::File(&p))
                .map_err(|e| format!("cannot resume: {e}"))?;
            if let Some(s) = args.steps {
                config.steps = s;
            }
            if let Some(t) = args.threads {
                config.threads = t as usize;
            }
            config.validate(Source::Flags)?;
            config.check_memory(Source::File(&p), available_memory())?;
            let rom = reload_rom(&config)?;
            // The ROM with the run's mode and difficulty, checked before config.json is
            // written again.
            rom::identify(&rom.bytes, &rom.stem, &rom.path, config.force_game)?;
            env_factory(&rom, &config)?;
            let Some(ckpt) = checkpoint::latest(dir)? else {
                return Err(format!(
                    "cannot resume: {} has no checkpoint (the run stopped before its first \
                     one); remove the directory and start the run again",
                    dir.display()
                ));
            };
            (config, dir.clone(), Some(ckpt), rom, lock)
        }
        None => {
            let rom = load_rom(args.rom.as_deref())?;
            // Checks the mode and difficulty too, before anything is written.
            let r = rom::identify(&rom.bytes, &rom.stem, &rom.path, args.force_game)?;
            let factory = EnvFactory::new(r, args.variant.apply(agent::env_config(0.0, 0)))
                .map_err(|e| format!("ROM {}: {e}", rom.path))?;
            let mut config = args.config(factory.game());
            config.rom_path = rom.path.clone();
            config.rom_md5 = crate::checkpoint::hex_encode(&md5(&rom.bytes));
            config.validate(Source::Flags)?;
            config.check_memory(Source::Flags, available_memory())?;
            let (dir, lock) = new_run_dir(args.run_dir.as_deref(), &config)?;
            let json = serde_json::to_vec_pretty(&config).map_err(|e| e.to_string())?;
            let p = dir.join("config.json");
            write_atomically(&p, &json)
                .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
            (config, dir, None, rom, Some(lock))
        }
    };
    if args.resume.is_some() {
        let json = serde_json::to_vec_pretty(&config).map_err(|e| e.to_string())?;
        let p = run_dir.join("config.json");
        write_atomically(&p, &json).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    eprintln!(
        "{} {} with the {} preset to agent step {}; run directory {}",
        if resume_from.is_some() {
            "resuming"
        } else {
            "training"
        },
        config.game,
        config.preset.name(),
        config.steps,
        run_dir.display()
    );
    let ctx = Context {
        config,
        run_dir,
        resume_from,
        rom,
        progress: !args.no_progress && std::io::stderr().is_terminal(),
    };
    with_arch!(ctx.config.arch, train_arch(&ctx))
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
    let factory = env_factory(&ctx.rom, c)?;
    let game = factory.game();
    let n_actions = game.spec().minimal_actions.len();

    let mut trainer = boxed::<Trainer<A, P, S>>(c.train_config());
    trainer
        .init(seeds::derive(c.seed, seeds::NETWORK, 0), n_actions)
        .map_err(|e| e.to_string())?;
    set_up_threads(&mut trainer, c.precision.precision(), c.threads)?;

    // The replay storage: zeroed pages from the allocator (mmap), committed as written.
    let mut storage = vec![0u8; ReplayMemory::bytes_for(c.replay_size)];
    let mut minibatch = boxed::<Minibatch>(());

    let metrics_path = ctx.run_dir.join(metrics::FILE);
    let mut metrics = Metrics::open(&ctx.run_dir)?;
    let checkpoints = ctx.run_dir.join("checkpoints");
    let leftovers = checkpoint::remove_leftovers(&checkpoints);
    if leftovers > 0 {
        eprintln!(
            "removed {leftovers} unfinished checkpoint director{} a killed run left in {}",
            if leftovers == 1 { "y" } else { "ies" },
            checkpoints.display()
        );
    }
    let arch_name = A::NAME;
    let game_name = game.name().to_string();

    let (replay, state) = match &ctx.resume_from {
        None => (
            ReplayMemory::new(&mut storage, c.replay_size).map_err(|e| e.to_string())?,
            None,
        ),
        Some(dir) => {
            let m: Manifest = checkpoint::read_manifest(dir, checkpoint::Needed::Everything)?;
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
            // The stopped run's lines after the checkpoint are steps this run redoes.
            drop(metrics);
            let removed = metrics::truncate_after(&metrics_path, state.counters.steps)?;
            if removed > 0 {
                eprintln!(
                    "removed the {removed} lines of {} after agent step {}, which this run redoes",
                    metrics_path.display(),
                    state.counters.steps
                );
            }
            metrics = Metrics::open(&ctx.run_dir)?;
            metrics.write(
                state.counters.steps,
                state.counters.frames,
                json!({"event": "resume", "checkpoint": dir.display().to_string(),
                       "replay_restored": m.replay.is_some_and(|i| i.capacity == c.replay_size)}),
            )?;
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
            // Fits 80 columns: the message is cut to the terminal's width.
            ProgressStyle::with_template("{bar:16} {pos}/{len} {wide_msg} ETA {eta}")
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
    let mut last_checkpoint = ctx.resume_from.clone();
    // A line for the person watching, above the progress bar when there is one.
    let say = |bar: &ProgressBar, line: String| {
        if ctx.progress {
            bar.println(line);
        } else {
            eprintln!("{line}");
        }
    };
    crate::signals::install();
    let mut stopping: Option<&'static str> = None;

    {
        let mut learner = NetLearner {
            trainer: &mut trainer,
        };
        if start_steps == 0 {
            // The untrained network on the held-out states.
            let q = agent::average_max_q(&mut learner, &q_states).map_err(|e| e.to_string())?;
            metrics.write(0, 0, json!({"eval/avg_max_q": q, "epoch": 0}))?;
        }
        while agent.counters().steps < c.steps {
            let r = agent
                .step(&mut learner, &clock)
                .map_err(|e| e.to_string())?;
            times.add(&r.times);
            let n = *agent.counters();
            if let Some(u) = r.update {
                // Free: the loss is computed anyway, and a NaN or infinity in the online
                // network reaches it (the ReLUs pass NaN on, as PyTorch's do).
                if !u.td_loss.is_finite() {
                    return Err(diverged(
                        &n,
                        &format!("the TD loss is {}", u.td_loss),
                        c,
                        &last_checkpoint,
                    ));
                }
                loss_sum.0 += f64::from(u.td_loss);
                loss_sum.1 += f64::from(u.mean_q);
                loss_sum.2 += 1;
                // Every 100th update of the run (so that a resumed run writes its lines
                // at the same steps), the mean over this session's updates since the last.
                if n.updates % 100 == 0 {
                    // Every parameter and moment, once per 100 updates (a pass over them
                    // is far cheaper than one update): what the loss cannot show.
                    if let Some(what) = checkpoint::first_non_finite(learner.trainer) {
                        return Err(diverged(&n, &format!("its {what}"), c, &last_checkpoint));
                    }
                    let (dt, ds) = (sps_mark.0.elapsed().as_secs_f64(), n.steps - sps_mark.1);
                    let sps = ds as f64 / dt.max(1e-9);
                    let k = loss_sum.2 as f64;
                    metrics.write(
                        n.steps,
                        n.frames,
                        json!({"losses/td_loss": loss_sum.0 / k,
                               "losses/q_values": loss_sum.1 / k,
                               "charts/SPS": sps.round(),
                               "charts/epsilon": r.epsilon}),
                    )?;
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
                )?;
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
                let line = EvalLine {
                    step: n.steps,
                    mean: e.mean,
                    best: e.best,
                    games: e.episodes,
                    partial: e.partial,
                    avg_max_q: q,
                };
                say(
                    &bar,
                    format!("eval at step {}: {}", n.steps, line.describe()),
                );
                last_eval = Some(line);
                metrics.write(
                    n.steps,
                    n.frames,
                    json!({"eval/mean_score": e.mean, "eval/std_score": e.std,
                           "eval/best_score": e.best, "eval/episodes": e.episodes,
                           "eval/partial_episode": e.partial, "eval/avg_max_q": q,
                           "epoch": epoch}),
                )?;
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
                )?;
            }
            if n.steps >= next_checkpoint {
                if let Some(state) = agent.boundary_state() {
                    last_checkpoint = Some(save(
                        &agent,
                        learner.trainer,
                        &format!("step-{:010}", n.steps),
                        true,
                        state,
                    )?);
                    last_boundary_saved = n.steps;
                    next_checkpoint = (n.steps / c.checkpoint_every + 1) * c.checkpoint_every;
                }
            }
            let status = || {
                let sps =
                    (n.steps - sps_mark.1) as f64 / sps_mark.0.elapsed().as_secs_f64().max(1e-9);
                format!(
                    "{sps:.0} SPS, {} games, recent mean {}, eps {:.3}",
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
            if let Some(signal) = crate::signals::received() {
                if stopping.is_none() {
                    stopping = Some(signal);
                    if agent.boundary_state().is_none() {
                        say(
                            &bar,
                            format!(
                                "{signal} at agent step {}: stopping at the end of this game, \
                                 where a checkpoint can be resumed (a second signal stops at \
                                 once, keeping {})",
                                n.steps,
                                last_checkpoint
                                    .as_ref()
                                    .map_or("no checkpoint".into(), |p| p.display().to_string())
                            ),
                        );
                    }
                }
                if agent.boundary_state().is_some() {
                    break;
                }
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
        last_checkpoint = Some(save(
            &agent,
            &trainer,
            &format!("step-{:010}", n.steps),
            true,
            state,
        )?);
    }
    // A signal that came during the last game of the run stops nothing.
    let stopping = stopping.filter(|_| n.steps < c.steps);
    let seconds = start.elapsed().as_secs_f64();
    let mut summary = RunSummary {
        run_dir: ctx.run_dir.clone(),
        steps: n.steps,
        frames: n.frames,
        episodes: n.episodes,
        updates: n.updates,
        seconds: seconds - eval_time.as_secs_f64(),
        times,
        eval_seconds: eval_time.as_secs_f64(),
        peak_rss: resident_memory().map_or(0, |m| m.1),
        last_eval,
        start_steps,
        checkpoint: last_checkpoint,
        interrupted: stopping,
    };
    if stopping.is_some() {
        // Stopped early: the checkpoint above is where the run goes on; no final/.
        metrics.write(n.steps, n.frames, json!({"event": "stopped"}))?;
        return Ok(summary);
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
    metrics.write(
        n.steps,
        n.frames,
        json!({"event": "end", "final": final_dir.display().to_string(),
               "perf/peak_rss_bytes": summary.peak_rss}),
    )?;
    summary.checkpoint = Some(final_dir);
    Ok(summary)
}

/// The error a diverged run stops with: where, what was not finite, and the finite
/// checkpoint it leaves.
fn diverged(
    n: &dqn_core::learn::agent::Counters,
    what: &str,
    c: &RunConfig,
    last: &Option<PathBuf>,
) -> String {
    format!(
        "training diverged at agent step {} (update {}): {what}; stopped without writing \
         a checkpoint of it ({}); a lower --lr than {} may help",
        n.steps,
        n.updates,
        match last {
            Some(p) => format!("the newest finite one is {}", p.display()),
            None => "there is no earlier checkpoint".to_string(),
        },
        c.lr
    )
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
