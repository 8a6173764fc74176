//! `std-host bench emu`: emulated frames per second, the workload `fixtures/ale/bench.py`
//! gives ale-py: actions of the game's minimal set, each held for 1..=16 frames, frame
//! skip 1, no sticky actions, a reset whenever a game ends. Prints the median of several
//! runs; the frames counted are the episode frames `act` emulated.

use crate::rom;
use clap::Args;
use dqn_core::ale::env::Config;
use rand_core::{RngCore, SeedableRng};
use rand_xorshift::XorShiftRng;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct EmuBenchArgs {
    /// ROM file, or a game name looked up in $ATARI_ROM_DIR and ale-py's ROMs.
    #[arg(long)]
    rom: String,
    /// Play a ROM named after a game whose MD5 it does not have with that game's rules.
    #[arg(long)]
    force_game: bool,
    /// Frames per run.
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..))]
    frames: u64,
    /// Runs; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    runs: u32,
    /// Print one JSON line `{"rom": ..., "frames": ..., "fps": ...}`.
    #[arg(long)]
    json: bool,
}

pub fn run(args: EmuBenchArgs) -> Result<(), String> {
    let rom = rom::load(&args.rom)?;
    let config = Config {
        repeat_action_probability: 0.0,
        ..Config::default()
    };
    let path = rom.path.display().to_string();
    let mut env = rom::identify(&rom.bytes, &rom.stem(), &path, args.force_game)?
        .env(config)
        .map_err(|e| format!("{path}: {e}"))?;
    let minimal = env.minimal_action_set();
    let mut rng = XorShiftRng::seed_from_u64(0x2600);
    let mut fps = Vec::new();
    for _ in 0..args.runs {
        let start = Instant::now();
        let mut frames = 0u64;
        while frames < args.frames {
            let action = minimal[rng.next_u32() as usize % minimal.len()];
            let hold = 1 + u64::from(rng.next_u32() % 16);
            for _ in 0..hold.min(args.frames - frames) {
                env.act(action);
                frames += 1;
                if env.game_over() {
                    env.reset().map_err(|e| e.to_string())?;
                }
            }
        }
        fps.push(frames as f64 / start.elapsed().as_secs_f64());
    }
    fps.sort_by(f64::total_cmp);
    let median = fps[fps.len() / 2];
    if args.json {
        println!(
            "{{\"rom\": \"{}\", \"frames\": {}, \"fps\": {median:.1}}}",
            rom.stem(),
            args.frames
        );
    } else {
        println!(
            "{}: {median:.0} frames/s (median of {} runs of {} frames)",
            rom.stem(),
            args.runs,
            args.frames
        );
    }
    Ok(())
}
