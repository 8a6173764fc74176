//! `std-host record`: plays a list of ALE action ids and writes an "ALE trace v1", the
//! same file `fixtures/ale/record.py` writes with ale-py.
//!
//! Format (little-endian): `b"ALETRACE"`, u32 version = 1, u32 steps, u32 width = 160,
//! u32 height (210, or the game's own: 250 for PAL ROMs); then per step the screen (`getScreen`, height*width bytes), the 128
//! RAM bytes, i32 reward, u8 game_over, i32 lives, u32 episode frame number. After a step
//! that ends the game, the game is reset before the next action.

use crate::error::{Error, Result, ResultExt};
use crate::files::write_atomically;
use crate::rom;
use clap::Args;
use dqn_core::ale::action::Action;
use dqn_core::ale::env::Config;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct RecordArgs {
    /// ROM file, or a game name looked up in $ATARI_ROM_DIR and ale-py's ROMs.
    #[arg(long)]
    pub rom: String,
    /// Play a ROM named after a game whose MD5 it does not have with that game's rules
    /// (ale-py only warns).
    #[arg(long)]
    pub force_game: bool,
    /// Text file of whitespace-separated ALE action ids (0..17), one `act` each.
    #[arg(long)]
    pub actions: PathBuf,
    /// Trace file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Emulator frames per action (ALE's frame_skip).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub frame_skip: u32,
    #[command(flatten)]
    pub variant: crate::args::GameVariant,
}

/// Reads whitespace-separated action ids, naming the position of a bad one.
pub fn read_actions(path: &Path) -> Result<Vec<Action>> {
    let text = std::fs::read_to_string(path).map_err(Error::io("read actions file", path))?;
    text.split_whitespace()
        .enumerate()
        .map(|(i, tok)| {
            let bad = || {
                Error::format(
                    path,
                    format!(
                        "action {} (position {i}): {tok:?} is not an ALE action id (0..17)",
                        i + 1
                    ),
                )
            };
            let id: u8 = tok.parse().map_err(|_| bad())?;
            Action::from_id(id).map_err(|_| bad())
        })
        .collect()
}

pub fn run(args: RecordArgs) -> Result<()> {
    let rom = rom::load(&args.rom)?;
    let actions = read_actions(&args.actions)?;
    let config = args.variant.apply(Config {
        frame_skip: args.frame_skip,
        repeat_action_probability: 0.0,
        ..Config::default()
    });
    let path = rom.path.display().to_string();
    let mut env = rom::identify(&rom.bytes, &rom.stem(), &path, args.force_game)?
        .env(config)
        .with_context(|| format!("ROM {path}"))?;
    if args.variant != crate::args::GameVariant::default() {
        // As ale-py: setMode / setDifficulty after loading take effect at one reset_game.
        env.reset().with_context(|| format!("ROM {path}"))?;
    }
    let trace = record(&mut env, &actions);
    write_atomically(&args.out, &trace).map_err(Error::io("write", &args.out))?;
    let overs = trace_game_overs(&trace, actions.len());
    println!(
        "{}: {} steps, game over at steps {:?}",
        args.out.display(),
        actions.len(),
        overs
    );
    Ok(())
}

pub const WIDTH: usize = 160;
/// Bytes before the first step.
pub const HEADER_BYTES: usize = 8 + 16;

/// Bytes of one step of a screen `height` lines tall: screen, RAM, reward, game_over,
/// lives, frame number.
pub const fn step_bytes(height: usize) -> usize {
    WIDTH * height + 128 + 4 + 1 + 4 + 4
}

/// The screen height a trace's header gives (210, or the game's own: 250 for PAL).
fn trace_height(trace: &[u8]) -> usize {
    trace
        .get(20..24)
        .map_or(210, |b| {
            u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize
        })
        .max(1)
}

/// Where two traces first differ, named as step, field and pixel or byte; `None` if
/// they are identical.
pub fn first_difference(ours: &[u8], theirs: &[u8]) -> Option<String> {
    let at = match ours.iter().zip(theirs).position(|(a, b)| a != b) {
        Some(at) => at,
        None if ours.len() == theirs.len() => return None,
        None => {
            return Some(format!(
                "lengths differ: {} vs {} bytes",
                ours.len(),
                theirs.len()
            ));
        }
    };
    if at < HEADER_BYTES {
        return Some(format!("header byte {at}"));
    }
    let height = trace_height(ours);
    let step = (at - HEADER_BYTES) / step_bytes(height);
    let k = (at - HEADER_BYTES) % step_bytes(height);
    let (a, b) = (ours[at], theirs[at]);
    let field = if k < WIDTH * height {
        format!(
            "screen pixel (row {}, column {}): {a} vs {b}",
            k / WIDTH,
            k % WIDTH
        )
    } else if k < WIDTH * height + 128 {
        let i = k - WIDTH * height;
        format!("RAM byte {i} (${:02X}): {a} vs {b}", 0x80 + i)
    } else {
        let name = match k - WIDTH * height - 128 {
            0..=3 => "reward",
            4 => "game_over",
            5..=8 => "lives",
            _ => "episode frame number",
        };
        format!("{name} (byte {a} vs {b})")
    };
    Some(format!("step {step}: {field}"))
}

/// Runs the actions and returns the trace bytes.
pub fn record<M: dqn_core::ale::machine::Machine>(
    env: &mut dqn_core::ale::env::Env<M>,
    actions: &[Action],
) -> Vec<u8> {
    let height = env.screen_height();
    let mut out = Vec::with_capacity(HEADER_BYTES + step_bytes(height) * actions.len());
    out.extend_from_slice(b"ALETRACE");
    for v in [1u32, actions.len() as u32, WIDTH as u32, height as u32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for &action in actions {
        let reward = env.act(action);
        out.extend_from_slice(env.screen());
        out.extend_from_slice(env.ram());
        out.extend_from_slice(&reward.to_le_bytes());
        let over = env.game_over();
        out.push(u8::from(over));
        out.extend_from_slice(&env.lives().to_le_bytes());
        out.extend_from_slice(&(env.episode_frame_number() as u32).to_le_bytes());
        if over {
            // The environment only fails to reset on a mode it already reached once.
            let _ = env.reset();
        }
    }
    out
}

fn trace_game_overs(trace: &[u8], steps: usize) -> Vec<usize> {
    let h = trace_height(trace);
    (0..steps)
        .filter(|i| trace.get(HEADER_BYTES + i * step_bytes(h) + WIDTH * h + 128 + 4) == Some(&1))
        .collect()
}
