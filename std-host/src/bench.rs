//! `std-host bench net`: median time of one training update (minibatch 32: forward on
//! s' for the targets, forward on s, backward, optimizer step) and of one single-state
//! forward (acting), with the TD loss and optimizer of the architecture's preset.
//! `fixtures/torch/bench.py` measures PyTorch the same way.
//!
//! `--threads N` sets the threads up as `train` does ([`crate::learner`]): the N threads
//! share every layer's products and the optimizer step (the same bits for any N).

use crate::arch::{NetArch, with_arch};
use crate::args::PrecisionArg;
use crate::error::{Error, Result};
use crate::learner::set_up_threads;
use clap::Args;
use dqn_core::ale::Game;
use dqn_core::learn::agent::{NetLearner, QLearner};
use dqn_core::learn::net::{Arch, Batch, MAX_BATCH, Precision, STATE_LEN, TrainConfig, Trainer};
use dqn_core::util::in_place::boxed;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct NetBenchArgs {
    /// Network architecture.
    #[arg(long, value_enum, default_value_t = NetArch::Nips2013)]
    arch: NetArch,
    /// Threads sharing each update's minibatch.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=32))]
    threads: u32,
    /// Timed updates; the median is reported.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..))]
    updates: u32,
    /// Timed single-state forwards; the median is reported.
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u32).range(1..))]
    forwards: u32,
    #[arg(long, value_enum, help = crate::args::PRECISION_HELP)]
    precision: Option<PrecisionArg>,
    /// Print one JSON line `{"arch", "threads", "precision", "kernel", "update_ms",
    /// "forward_us"}`.
    #[arg(long)]
    json: bool,
}

pub fn run(args: NetBenchArgs) -> Result<()> {
    let train = args.arch.preset().core().for_game(Game::Pong).train;
    let precision = PrecisionArg::or_best(args.precision);
    let (update_ms, forward_us, kernel) = with_arch!(args.arch, bench(&args, precision, train))?;
    let arch = args.arch.name();
    if args.json {
        let line = serde_json::json!({
            "arch": arch,
            "threads": args.threads,
            "precision": precision.name(),
            "kernel": kernel,
            "update_ms": (update_ms * 1e4).round() / 1e4,
            "forward_us": (forward_us * 1e2).round() / 1e2,
        });
        println!("{line}");
    } else {
        println!(
            "{arch}, {} thread(s), {}, kernel {kernel}: update (batch 32) {update_ms:.3} ms, \
             single-state forward {forward_us:.1} us (medians of {} and {})",
            args.threads,
            precision.name(),
            args.updates,
            args.forwards
        );
    }
    Ok(())
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench<A: Arch, const P: usize, const S: usize>(
    args: &NetBenchArgs,
    precision: Precision,
    config: TrainConfig,
) -> Result<(f64, f64, &'static str)> {
    const N_ACTIONS: usize = 6;
    let n = MAX_BATCH;
    let mut x = 0x2013_u64;
    let mut bytes = |len: usize| -> Vec<u8> {
        (0..len)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 56) as u8
            })
            .collect()
    };
    let states = bytes(n * STATE_LEN);
    let next_states = bytes(n * STATE_LEN);
    let actions: Vec<u8> = (0..n).map(|i| (i % N_ACTIONS) as u8).collect();
    let rewards: Vec<f32> = (0..n).map(|i| [0.0, 1.0, -1.0, 0.0][i % 4]).collect();
    let terminals: Vec<bool> = (0..n).map(|i| i % 10 == 9).collect();
    let batch = Batch {
        states: &states,
        actions: &actions,
        rewards: &rewards,
        terminals: &terminals,
        next_states: &next_states,
    };
    let mut trainer = boxed::<Trainer<A, P, S>>(config);
    trainer.init(1, N_ACTIONS)?;
    // Threads as `train` sets them up, and its learner.
    set_up_threads(&mut trainer, precision, args.threads as usize)?;
    let kernel = trainer.workspace.kernel_name();
    let update = |trainer: &mut Trainer<A, P, S>| -> Result<f32> {
        let mut learner = NetLearner { trainer };
        let stats = learner.update(&batch)?;
        Ok(stats.td_loss)
    };

    for _ in 0..3 {
        update(&mut trainer)?;
    }
    let mut times = Vec::new();
    for _ in 0..args.updates {
        let t = Instant::now();
        let loss = update(&mut trainer)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        if !loss.is_finite() {
            return Err(Error::Diverged(format!("loss diverged: {loss}")));
        }
    }
    let update_ms = median(times);

    let mut times = Vec::new();
    let (online, ws) = (&trainer.online, &mut trainer.workspace);
    for i in 0..args.forwards as usize + 10 {
        let s = &states[(i % n) * STATE_LEN..(i % n + 1) * STATE_LEN];
        let t = Instant::now();
        let a = ws.act(online, s)?;
        let dt = t.elapsed().as_secs_f64() * 1e6;
        std::hint::black_box(a);
        if i >= 10 {
            times.push(dt);
        }
    }
    Ok((update_ms, median(times), kernel))
}
