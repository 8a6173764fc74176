//! `std-host`: the command-line host of `dqn-core`. It loads ROMs, reads and writes files
//! and runs the subcommands; all emulation and learning happens in the core.

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use std_host::{bench, bench_emu, eval, export, infer, play, plot, record, states, train};

mod games;

/// Deep Q-learning on the Atari 2600 (Mnih et al., 2013), on a bit-exact ALE emulator.
#[derive(Parser, Debug)]
#[command(name = "std-host", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Play ALE action ids on a ROM and write an "ALE trace v1" (screens, RAM, rewards).
    Record(record::RecordArgs),
    /// Q-values of raw u8 states [N, 4, 84, 84] under PyTorch safetensors weights or a
    /// checkpoint.
    Infer(infer::InferArgs),
    /// The u8 states [N, 4, 84, 84] `infer` reads, from a ROM and a list of actions.
    States(states::StatesArgs),
    /// Deep Q-learning (Algorithm 1): trains on a ROM, with presets, metrics, evaluation
    /// and checkpoints in a run directory.
    Train(Box<train::TrainArgs>),
    /// Plays epsilon-greedy games with a trained network: mean, std and best score.
    Eval(eval::EvalArgs),
    /// A trained network as a model to ship: bf16 safetensors with PyTorch's names, and
    /// its entry (game, ROM MD5, preset, steps, its own evaluation) in the manifest.json
    /// beside it.
    Export(export::ExportArgs),
    /// An animated GIF of one game of a trained network, with its score and, with
    /// --values, its predicted value over time (the paper's Figure 3).
    Play(play::PlayArgs),
    /// PNG plots of runs' average reward per episode and average max Q against agent
    /// steps (the paper's Figure 2), one line per run directory.
    Plot(plot::PlotArgs),
    /// Every supported game: ROM name, Gymnasium id, action count, controller, modes
    /// and difficulties.
    Games(games::GamesArgs),
    /// Benchmarks (medians of several runs).
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
}

#[derive(Subcommand, Debug)]
enum BenchCommand {
    /// Emulated frames per second under random held actions, frame skip 1.
    Emu(bench_emu::EmuBenchArgs),
    /// Q-network training update (batch 32) and single-state forward times.
    Net(bench::NetBenchArgs),
}

fn main() -> ExitCode {
    use clap::{CommandFactory, FromArgMatches};
    let cmd = Cli::command().mut_subcommand("train", train::with_preset_defaults);
    let cli = match Cli::from_arg_matches(&cmd.get_matches()) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    // Before any network work: the bf16 kernels may use AMX only once Linux allows it.
    std_host::amx::request();
    let result = match cli.command {
        None => {
            Cli::command().print_help().ok();
            println!();
            Ok(())
        }
        Some(Command::Record(args)) => record::run(args),
        Some(Command::Infer(args)) => infer::run(args),
        Some(Command::States(args)) => states::run(args),
        Some(Command::Train(args)) => train::run(*args),
        Some(Command::Eval(args)) => eval::run(args),
        Some(Command::Export(args)) => export::run(args),
        Some(Command::Play(args)) => play::run(args),
        Some(Command::Plot(args)) => plot::run(args),
        Some(Command::Games(args)) => games::run(args),
        Some(Command::Bench {
            what: BenchCommand::Net(args),
        }) => bench::run(args),
        Some(Command::Bench {
            what: BenchCommand::Emu(args),
        }) => bench_emu::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // The error and its causes on one line: `error: context: cause`.
            eprintln!("error: {}", e.report());
            ExitCode::FAILURE
        }
    }
}
