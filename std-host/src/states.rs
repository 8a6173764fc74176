//! `std-host states`: the network's input for a game played with given actions, the u8
//! states `[N, 4, 84, 84]` that `std-host infer` reads.
//!
//! The game is reset (ALE's reset, no no-op frames), and each ALE action id of the file
//! is played for the frame skip as the agent plays it, through phi (`--phi`) and the
//! stack of four. The states written are the one after the reset and the one after each
//! action: N = actions + 1 (the first is three frames of zeros and the reset screen's,
//! as an episode's first state is). A game that ends is reset and its stack starts
//! again, as the agent's episodes do.

use crate::error::{Error, Result, ResultExt};
use crate::files::write_atomically;
use crate::record::read_actions;
use crate::rom;
use crate::train::PhiArg;
use clap::Args;
use dqn_core::learn::agent::{self, Actor, EnvFactory};
use dqn_core::learn::preprocess::STATE_LEN;
use rand_core::SeedableRng;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct StatesArgs {
    /// ROM file or game name (`catch` is built in).
    #[arg(long)]
    pub rom: String,
    /// Play a ROM named after a game whose MD5 it does not have with that game's rules.
    #[arg(long)]
    pub force_game: bool,
    /// Text file of whitespace-separated ALE action ids, each in the game's minimal set.
    #[arg(long)]
    pub actions: PathBuf,
    /// Output file: u8 states [N, 4, 84, 84], N = actions + 1.
    #[arg(long)]
    pub out: PathBuf,
    /// Preprocessing phi (nips2013 for a nips2013 network of the paper's preset).
    #[arg(long, value_enum, default_value_t = PhiArg::Nips2013)]
    pub phi: PhiArg,
    /// Emulator frames per action.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub frame_skip: u32,
    /// Seed of the console's power-on state.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

pub fn run(args: StatesArgs) -> Result<()> {
    let rom = rom::load(&args.rom)?;
    let actions = read_actions(&args.actions)?;
    let path = rom.path.display().to_string();
    let r = rom::identify(&rom.bytes, &rom.stem(), &path, args.force_game)?;
    let factory =
        EnvFactory::new(r, agent::env_config(0.0, 0)).with_context(|| format!("ROM {path}"))?;
    let env = factory
        .build(args.seed)
        .with_context(|| format!("ROM {path}"))?;
    let mut actor = Actor::new(env, args.phi.mode(), args.frame_skip);
    let minimal = actor.actions();
    // Index of each action in the minimal set, refusing the others by position.
    let indices = actions
        .iter()
        .enumerate()
        .map(|(i, a)| {
            minimal.iter().position(|m| m == a).ok_or_else(|| {
                let names: Vec<String> = minimal
                    .iter()
                    .map(|m| format!("{} {}", m.id(), m.name()))
                    .collect();
                Error::format(
                    &args.actions,
                    format!(
                        "action {} ({} {}) is not one of {}'s: {}",
                        i + 1,
                        a.id(),
                        a.name(),
                        factory.game().name(),
                        names.join(", ")
                    ),
                )
            })
        })
        .collect::<Result<Vec<usize>>>()?;
    // No no-op frames are drawn, so the generator is never used.
    let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(args.seed);
    actor.begin_episode(0, &mut rng)?;
    let mut out = Vec::with_capacity((indices.len() + 1) * STATE_LEN);
    out.extend_from_slice(actor.state());
    let mut games = 1;
    for &a in &indices {
        if actor.act(a).game_over {
            actor.begin_episode(0, &mut rng)?;
            games += 1;
        }
        out.extend_from_slice(actor.state());
    }
    write_atomically(&args.out, &out).map_err(Error::io("write", &args.out))?;
    eprintln!(
        "wrote {}: {} states [4, 84, 84] u8 of {} ({} phi, frame skip {}, {games} game(s))",
        args.out.display(),
        indices.len() + 1,
        factory.game().name(),
        args.phi.mode().name(),
        args.frame_skip
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_of_catch_feed_infer() {
        let dir = std::env::temp_dir().join(format!("std-host-states-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let actions = dir.join("actions.txt");
        // NOOP, RIGHT, LEFT: Catch's minimal set.
        std::fs::write(&actions, "0 3 3 4 0 4 3").unwrap();
        let out = dir.join("states.u8");
        run(StatesArgs {
            rom: "catch".into(),
            force_game: false,
            actions: actions.clone(),
            out: out.clone(),
            phi: PhiArg::Nips2013,
            frame_skip: 4,
            seed: 0,
        })
        .unwrap();
        let s = std::fs::read(&out).unwrap();
        assert_eq!(s.len(), 8 * STATE_LEN);
        // The first state is zeros, then the reset screen; the last ends in a newer frame.
        let f = STATE_LEN / 4;
        assert!(s[..3 * f].iter().all(|&b| b == 0));
        assert!(s[3 * f..STATE_LEN].iter().any(|&b| b != 0));
        assert_ne!(s[7 * STATE_LEN + 3 * f..8 * STATE_LEN], s[3 * f..STATE_LEN]);
        // FIRE is not one of Catch's actions: refused, by position.
        std::fs::write(&actions, "0 1").unwrap();
        let e = run(StatesArgs {
            rom: "catch".into(),
            force_game: false,
            actions,
            out: dir.join("bad.u8"),
            phi: PhiArg::Nips2013,
            frame_skip: 4,
            seed: 0,
        })
        .unwrap_err()
        .report();
        assert!(
            e.contains("action 2 (1 FIRE)") && e.contains("catch"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
