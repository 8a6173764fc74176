//! `std-host`: the command-line host of `dqn-core`. It loads ROMs, reads and writes files
//! and runs the subcommands; all emulation and learning happens in the core.

use clap::{Parser, Subcommand};

/// Deep Q-learning on the Atari 2600 (Mnih et al., 2013), on a bit-exact ALE emulator.
#[derive(Parser, Debug)]
#[command(name = "std-host", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {}

fn main() {
    let cli = Cli::parse();
    match cli.command {
        None => {
            use clap::CommandFactory;
            Cli::command().print_help().ok();
            println!();
        }
        Some(command) => match command {},
    }
}
