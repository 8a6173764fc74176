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
use std::time::Instant;

use dqn_core::learn::agent::{
    self, Agent, AgentState, Clock, EnvFactory, Minibatch, NetLearner, PhaseTimes, seeds,
};
use dqn_core::learn::net::{Arch, Trainer};
use dqn_core::learn::preprocess::STATE_LEN;
use dqn_core::learn::replay::ReplayMemory;
use dqn_core::util::in_place::boxed;
use dqn_core::util::md5::md5;
use serde_json::json;

use crate::arch::with_arch;
use crate::checkpoint::{self, Manifest};
use crate::error::{Error, Result, ResultExt};
use crate::files::write_atomically;
use crate::learner::set_up_threads;
use crate::rom;

mod args;
mod config;
pub mod metrics;
mod session;
pub mod tensorboard;
pub use args::{TrainArgs, with_preset_defaults};
pub use config::{LossArg, OptimizerKind, PhiArg, Preset, RunConfig, Source};
use metrics::Metrics;
use session::Session;

/// The ROM of a run being resumed: its recorded path, else its game's name (the
/// built-in game's, or one in the ROM directory), and in both cases the recorded MD5.
fn reload_rom(config: &RunConfig) -> Result<rom::Rom> {
    let mut last_err = None;
    for spec in [config.rom_path.as_str(), config.game.as_str()] {
        match rom::load(spec) {
            Ok(r) if crate::checkpoint::hex_encode(&md5(&r.bytes)) == config.rom_md5 => {
                return Ok(r);
            }
            Ok(r) => {
                last_err = Some(Error::format(
                    &r.path,
                    "not the ROM the run used (its MD5 differs)",
                ));
            }
            Err(e) => last_err = Some(e),
        }
    }
    let e = last_err.unwrap_or_else(|| Error::Usage("the run names no ROM".into()));
    Err(e).with_context(|| format!("cannot find the run's ROM ({})", config.rom_path))
}

/// The environments of a run's settings (its ROM, already checked by
/// [`rom::identify`], mode, difficulty, sticky actions and episode limit).
fn env_factory<'r>(rom: &'r rom::Rom, c: &RunConfig) -> Result<EnvFactory<'r>> {
    dqn_core::ale::Rom::identify(&rom.bytes, &rom.stem())
        .and_then(|r| {
            let env = agent::env_config(c.sticky_actions, c.max_episode_frames);
            let variant = crate::args::GameVariant {
                mode: c.mode,
                difficulty: c.difficulty,
            };
            EnvFactory::new(r, variant.apply(env))
        })
        .with_context(|| format!("ROM {}", rom.path.display()))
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
pub fn run(args: TrainArgs) -> Result<()> {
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
    let best = s.run_dir.join(session::BEST);
    if let Ok(m) = checkpoint::read_manifest(&best, checkpoint::Needed::Network)
        && let Some(score) = m.eval_mean_score
    {
        eprintln!(
            "best network:  {} (evaluation score {score:.2} at agent step {})",
            best.display(),
            m.steps
        );
    }
    if let Some(signal) = s.interrupted {
        return Err(Error::Interrupted {
            signal,
            step: s.steps,
            run_dir: s.run_dir.clone(),
        });
    }
    eprintln!(
        "look at it:    std-host eval --checkpoint {dir}\n               std-host play \
         --checkpoint {dir} --out {dir}/game.gif --values"
    );
    Ok(())
}

/// A fresh run directory: the one asked for (which must not hold a run), or
/// `runs/GAME-PRESET-sSEED` numbered until free.
fn new_run_dir(asked: Option<&Path>, c: &RunConfig) -> Result<(PathBuf, crate::files::RunLock)> {
    let holds_run = |d: &Path| {
        d.join("config.json").exists()
            || d.join("metrics.jsonl").exists()
            || d.join(checkpoint::DIR).exists()
    };
    let dir = match asked {
        Some(d) => {
            // Locked first, so that of two runs started on one directory only one gets it.
            fs::create_dir_all(d).map_err(Error::io("create", d))?;
            let lock = crate::files::lock_run_dir(d)?;
            if holds_run(d) {
                return Err(Error::Usage(format!(
                    "run directory {} already holds a run; use --resume {} to continue it, \
                     or another --run-dir",
                    d.display(),
                    d.display()
                )));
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
    fs::create_dir_all(&dir).map_err(Error::io("create", &dir))?;
    let lock = crate::files::lock_run_dir(&dir)?;
    Ok((dir, lock))
}

/// Trains (or resumes) and returns the summary.
pub fn train(args: TrainArgs) -> Result<RunSummary> {
    let progress = !args.no_progress && std::io::stderr().is_terminal();
    let ctx = match &args.resume {
        Some(dir) => resumed(&args, dir, progress)?,
        None => fresh(&args, progress)?,
    };
    eprintln!(
        "{} {} with the {} preset to agent step {}; run directory {}",
        if ctx.resume_from.is_some() {
            "resuming"
        } else {
            "training"
        },
        ctx.config.game,
        ctx.config.preset.name(),
        ctx.config.steps,
        ctx.run_dir.display()
    );
    with_arch!(ctx.config.arch, train_arch(&ctx))
}

/// A new run: the ROM and settings checked, a run directory made and `config.json`
/// written.
fn fresh(args: &TrainArgs, progress: bool) -> Result<Context> {
    // Without --rom, the built-in game.
    let rom = rom::load(args.rom.as_deref().unwrap_or(crate::builtin::NAME))?;
    let path = rom.path.display().to_string();
    // Checks the mode and difficulty too, before anything is written.
    let r = rom::identify(&rom.bytes, &rom.stem(), &path, args.force_game)?;
    let factory = EnvFactory::new(r, args.variant.apply(agent::env_config(0.0, 0)))
        .with_context(|| format!("ROM {path}"))?;
    let mut config = args.config(factory.game());
    config.rom_path = path;
    config.rom_md5 = crate::checkpoint::hex_encode(&md5(&rom.bytes));
    config.validate(Source::Flags)?;
    config.check_memory(Source::Flags, available_memory())?;
    let (run_dir, lock) = new_run_dir(args.run_dir.as_deref(), &config)?;
    write_config(&run_dir, &config)?;
    Ok(Context {
        config,
        run_dir,
        resume_from: None,
        rom,
        progress,
        _lock: Some(lock),
    })
}

/// A run continued from its latest checkpoint with its own settings (only `--steps`
/// and `--threads` may change), its ROM found again and checked.
fn resumed(args: &TrainArgs, dir: &Path, progress: bool) -> Result<Context> {
    // Held until this process ends; a missing directory is reported below.
    let lock = if dir.is_dir() {
        Some(crate::files::lock_run_dir(dir)?)
    } else {
        None
    };
    let given = args.settings_given();
    if !given.is_empty() {
        return Err(Error::Usage(format!(
            "--resume continues a run with its own settings; drop {}",
            given.join(", ")
        )));
    }
    let p = dir.join("config.json");
    let text = fs::read(&p)
        .map_err(Error::io("read", &p))
        .context("cannot resume")?;
    let mut config: RunConfig = serde_json::from_slice(&text)
        .map_err(|e| Error::format(&p, format!("corrupt: {e}")))
        .context("cannot resume")?;
    // The file's values as the flags' are checked, then the flags given with --resume.
    config.validate(Source::File(&p)).context("cannot resume")?;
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
    let path = rom.path.display().to_string();
    rom::identify(&rom.bytes, &rom.stem(), &path, config.force_game)?;
    env_factory(&rom, &config)?;
    let Some(ckpt) = checkpoint::latest(dir)? else {
        return Err(Error::Usage(format!(
            "cannot resume: {} has no checkpoint (the run stopped before its first \
             one); remove the directory and start the run again",
            dir.display()
        )));
    };
    write_config(dir, &config)?;
    Ok(Context {
        config,
        run_dir: dir.to_path_buf(),
        resume_from: Some(ckpt),
        rom,
        progress,
        _lock: lock,
    })
}

fn write_config(run_dir: &Path, config: &RunConfig) -> Result<()> {
    let json = serde_json::to_vec_pretty(config).map_err(Error::encode("config.json"))?;
    let p = run_dir.join("config.json");
    write_atomically(&p, &json).map_err(Error::io("write", &p))
}

/// A run about to train: its settings, directory, ROM and the checkpoint it resumes.
struct Context {
    config: RunConfig,
    run_dir: PathBuf,
    resume_from: Option<PathBuf>,
    rom: rom::Rom,
    progress: bool,
    /// The run directory's lock, held until the process ends.
    _lock: Option<crate::files::RunLock>,
}

/// Algorithm 1 ("deep Q-learning with experience replay") on network `A`: set-up, the
/// loop over agent steps, finish.
fn train_arch<A: Arch, const P: usize, const S: usize>(ctx: &Context) -> Result<RunSummary> {
    let c = &ctx.config;
    // Set-up: the environments, the networks and their threads, the replay memory
    // ("initialize replay memory D to capacity N"), the agent and the metrics, fresh
    // or as the checkpoint left them.
    let factory = env_factory(&ctx.rom, c)?;
    let game = factory.game();
    let n_actions = game.spec().minimal_actions.len();
    let mut trainer = boxed::<Trainer<A, P, S>>(c.train_config());
    trainer.init(seeds::derive(c.seed, seeds::NETWORK, 0), n_actions)?;
    set_up_threads(&mut trainer, c.precision.precision(), c.threads)?;
    // The replay storage: zeroed pages from the allocator (mmap), committed as written.
    let mut storage = vec![0u8; ReplayMemory::bytes_for(c.replay_size)];
    let mut minibatch = boxed::<Minibatch>(());
    remove_leftovers(&ctx.run_dir);
    let (replay, state, metrics) = match &ctx.resume_from {
        None => (
            ReplayMemory::new(&mut storage, c.replay_size)?,
            None,
            Metrics::open(&ctx.run_dir)?,
        ),
        Some(dir) => {
            let (replay, state, replay_restored) =
                restore(dir, c, A::NAME, game.name(), &mut trainer, &mut storage)?;
            let metrics = reopen_metrics(ctx, dir, &state, replay_restored)?;
            (replay, Some(state), metrics)
        }
    };
    let q_states = held_out_states(&factory, c)?;
    let agent_config = c.agent_config();
    let mut agent = match state {
        None => Agent::new(factory, replay, &mut minibatch, agent_config, c.seed),
        Some(s) => Agent::resume(factory, replay, &mut minibatch, agent_config, c.seed, s),
    }?;
    let mut learner = NetLearner {
        trainer: &mut trainer,
    };
    let start_steps = agent.counters().steps;
    let mut session = Session::start(
        ctx,
        metrics,
        A::NAME,
        game.name(),
        start_steps,
        &mut learner,
        &q_states,
    )?;
    let clock = HostClock(Instant::now());

    // The loop: act epsilon-greedily, store the transition, learn from a minibatch
    // (all in `Agent::step`); then log, evaluate at the end of an epoch, checkpoint.
    while agent.counters().steps < c.steps {
        let r = agent.step(&mut learner, &clock)?;
        let n = *agent.counters();
        session.times.add(&r.times);
        if let Some(u) = r.update {
            session.log_update(&n, u, r.epsilon, learner.trainer)?;
        }
        if let Some(ep) = r.episode {
            session.log_episode(&n, ep, r.epsilon)?;
        }
        if n.steps % c.epoch_steps == 0 {
            session.evaluate(&n, &factory, &mut learner, &q_states)?;
            session.keep_best(&n, learner.trainer)?;
        }
        if n.steps >= session.next_checkpoint {
            session.checkpoint(&agent, learner.trainer)?;
        }
        session.show_progress(&n, r.epsilon);
        if session.stop_requested(&agent, &n) {
            break;
        }
    }

    // Finish: the last checkpoint and, at `--steps`, the final state.
    session.finish(&agent, learner.trainer)
}

/// Removes the unfinished checkpoint directories a killed run left.
fn remove_leftovers(run_dir: &Path) {
    let checkpoints = run_dir.join(checkpoint::DIR);
    let leftovers = checkpoint::remove_leftovers(&checkpoints);
    if leftovers > 0 {
        eprintln!(
            "removed {leftovers} unfinished checkpoint director{} a killed run left in {}",
            if leftovers == 1 { "y" } else { "ies" },
            checkpoints.display()
        );
    }
}

/// Loads checkpoint `dir` into `trainer` and, when it has one of the run's capacity,
/// its replay memory into `storage` (else the memory starts empty); returns the
/// memory, the agent's state and whether the memory was restored.
fn restore<'s, A: Arch, const P: usize, const S: usize>(
    dir: &Path,
    c: &RunConfig,
    arch: &str,
    game: &str,
    trainer: &mut Trainer<A, P, S>,
    storage: &'s mut [u8],
) -> Result<(ReplayMemory<'s>, AgentState, bool)> {
    let m: Manifest = checkpoint::read_manifest(dir, checkpoint::Needed::Everything)?;
    let n_actions = trainer.online.n_actions();
    check_manifest(&m, dir, arch, game, n_actions, &c.rom_md5)?;
    if !m.resumable {
        return Err(Error::format(
            dir,
            "not taken at an episode boundary, so it cannot be resumed",
        ));
    }
    checkpoint::load_trainer(dir, &m, trainer)?;
    let state: AgentState = m.agent_state()?;
    match m.replay {
        Some(info) if info.capacity == c.replay_size => {
            let mut r = ReplayMemory::restore(storage, info.capacity, info.cursor, info.len)
                .with_context(|| format!("checkpoint {}", dir.display()))?;
            checkpoint::load_replay(dir, &m, &mut r)?;
            eprintln!(
                "resuming from {} at agent step {} with its replay memory ({} transitions)",
                dir.display(),
                state.counters.steps,
                info.len
            );
            Ok((r, state, true))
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
            let r = ReplayMemory::new(storage, c.replay_size)?;
            Ok((r, state, false))
        }
    }
}

/// The metrics of a resumed run: the stopped run's lines after the checkpoint are
/// steps this run redoes, so they are removed first; then a `resume` event.
fn reopen_metrics(
    ctx: &Context,
    checkpoint: &Path,
    state: &AgentState,
    replay_restored: bool,
) -> Result<Metrics> {
    let path = ctx.run_dir.join(metrics::FILE);
    let at = state.counters;
    let removed = metrics::truncate_after(&path, at.steps)?;
    if removed > 0 {
        eprintln!(
            "removed the {removed} lines of {} after agent step {}, which this run redoes",
            path.display(),
            at.steps
        );
    }
    let mut m = Metrics::open(&ctx.run_dir)?;
    m.write(
        at.steps,
        at.frames,
        json!({(metrics::name::EVENT): "resume",
               (metrics::name::CHECKPOINT): checkpoint.display().to_string(),
               (metrics::name::REPLAY_RESTORED): replay_restored}),
    )?;
    Ok(m)
}

/// The fixed held-out states the average max Q is measured on: random play, before
/// any training, the same for every session of a run.
fn held_out_states(factory: &EnvFactory<'_>, c: &RunConfig) -> Result<Vec<u8>> {
    let mut q_states = vec![0u8; c.q_states * STATE_LEN];
    agent::collect_random_states(
        factory,
        c.phi.mode(),
        c.frame_skip,
        4,
        seeds::derive(c.seed, seeds::Q_STATES, 0),
        &mut q_states,
    )?;
    Ok(q_states)
}

/// Refuses a checkpoint made for another network, game or ROM.
pub fn check_manifest(
    m: &Manifest,
    dir: &Path,
    arch: &str,
    game: &str,
    n_actions: usize,
    rom_md5: &str,
) -> Result<()> {
    if m.arch != arch {
        return Err(Error::Usage(format!(
            "checkpoint {} holds a {} network, but this run uses {arch}",
            dir.display(),
            m.arch
        )));
    }
    if m.game != game {
        return Err(Error::Usage(format!(
            "checkpoint {} was trained on {}, not {game}",
            dir.display(),
            m.game
        )));
    }
    if m.n_actions != n_actions {
        return Err(Error::Usage(format!(
            "checkpoint {} has {} actions, but {game} has {n_actions}",
            dir.display(),
            m.n_actions
        )));
    }
    if !rom_md5.is_empty() && m.rom_md5 != rom_md5 {
        return Err(Error::Usage(format!(
            "checkpoint {} was made with another {game} ROM (MD5 {} vs {rom_md5})",
            dir.display(),
            m.rom_md5
        )));
    }
    Ok(())
}
