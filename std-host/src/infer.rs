//! `std-host infer`: Q-values of raw states under PyTorch weights.
//!
//! Reads a safetensors `state_dict` (`conv1.weight` ... `out.bias`, PyTorch layouts, F32,
//! F16 or BF16; or a checkpoint or run directory, whose network it takes), raw u8 states
//! `[N, 4, 84, 84]` (as `std-host states` writes them), and writes f32 little-endian
//! `[N, A]`. The architecture is read from the weights' shapes.

use crate::arch::{NetArch, with_arch};
use crate::checkpoint;
use crate::error::{Error, Result, ResultExt};
use crate::files::write_atomically;
use clap::Args;
use dqn_core::ale::Game;
use dqn_core::learn::net::safetensors::SafeTensors;
use dqn_core::learn::net::{Arch, MAX_BATCH, Policy, STATE_LEN};
use dqn_core::util::in_place::boxed;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct InferArgs {
    /// PyTorch state_dict as safetensors (F32, F16 or BF16: conv1.weight, conv1.bias,
    /// ..., fc.weight, fc.bias, out.weight [A, hidden], out.bias), or a checkpoint or run
    /// directory (its newest network, as `eval` picks it).
    #[arg(long)]
    pub weights: PathBuf,
    /// Raw u8 states, [N, 4, 84, 84] (28,224 bytes each), as `std-host states` writes.
    #[arg(long)]
    pub states: PathBuf,
    /// Output file: f32 little-endian Q-values [N, A].
    #[arg(long)]
    pub out: PathBuf,
    /// Network architecture [default: read from the weights' shapes].
    #[arg(long, value_enum)]
    pub arch: Option<NetArch>,
    #[arg(long, value_enum, help = crate::args::PRECISION_HELP)]
    pub precision: Option<crate::args::PrecisionArg>,
}

/// The architecture of safetensors weights, from `conv1.weight`'s output channels.
pub fn detect_arch(bytes: &[u8], path: &Path) -> Result<NetArch> {
    let at = || path.display().to_string();
    let st = SafeTensors::parse(bytes).with_context(at)?;
    let t = st.tensor("conv1.weight").with_context(at)?;
    match t.shape().first() {
        Some(16) => Ok(NetArch::Nips2013),
        Some(32) => Ok(NetArch::Nature2015),
        _ => Err(Error::format(
            path,
            format!("conv1.weight has shape {:?}, neither network's", t.shape()),
        )),
    }
}

pub fn run(args: InferArgs) -> Result<()> {
    let (dir, net_path) = checkpoint::resolve(&args.weights)?;
    let (weights, game) = match &dir {
        Some(d) if net_path.file_name() == Some("network.safetensors".as_ref()) => {
            let m = checkpoint::read_manifest(d, checkpoint::Needed::Network)?;
            (
                checkpoint::read_checked(d, &m, "network.safetensors")?,
                Game::from_name(&m.game),
            )
        }
        _ => (
            std::fs::read(&net_path).map_err(Error::io("read", &net_path))?,
            None,
        ),
    };
    let states = std::fs::read(&args.states).map_err(Error::io("read", &args.states))?;
    let arch = match args.arch {
        Some(a) => a,
        None => detect_arch(&weights, &net_path)?,
    };
    let precision = crate::args::PrecisionArg::or_best(args.precision);
    let (q, a) = with_arch!(
        arch,
        q_values(&weights, &net_path, &states, &args.states, precision)
    )?;
    let bytes: Vec<u8> = q.iter().flat_map(|x| x.to_le_bytes()).collect();
    write_atomically(&args.out, &bytes).map_err(Error::io("write", &args.out))?;
    let n = q.len() / a.max(1);
    let names = match game.filter(|g| g.spec().minimal_actions.len() == a) {
        Some(g) => {
            let names: Vec<&str> = g.spec().minimal_actions.iter().map(|x| x.name()).collect();
            format!("{}'s actions in order: {}", g.name(), names.join(", "))
        }
        None => format!(
            "actions 0..{} of the network (a bare file names no game)",
            a
        ),
    };
    eprintln!(
        "wrote {}: {n} states x {a} actions, f32 little-endian [N, A], {} network {} ({names})",
        args.out.display(),
        arch.name(),
        net_path.display()
    );
    Ok(())
}

/// Q-values `[N, A]` of `states` under `weights`; errors name the file and the problem.
pub fn q_values<A: Arch, const P: usize, const S: usize>(
    weights: &[u8],
    weights_path: &Path,
    states: &[u8],
    states_path: &Path,
    precision: dqn_core::learn::net::Precision,
) -> Result<(Vec<f32>, usize)> {
    if !states.len().is_multiple_of(STATE_LEN) {
        return Err(Error::format(
            states_path,
            format!(
                "{} bytes is not a whole number of [4, 84, 84] u8 states ({STATE_LEN} bytes each)",
                states.len()
            ),
        ));
    }
    let mut policy = boxed::<Policy<A, P, S>>(());
    checkpoint::load_network(weights, weights_path, &mut policy.params)?;
    let a = policy.params.n_actions();
    policy.set_precision(precision)?;
    let n = states.len() / STATE_LEN;
    let mut q = vec![0.0f32; n * a];
    for (chunk, out) in states
        .chunks(MAX_BATCH * STATE_LEN)
        .zip(q.chunks_mut(MAX_BATCH * a))
    {
        policy
            .q_values(chunk, out)
            .with_context(|| states_path.display().to_string())?;
    }
    Ok((q, a))
}

#[cfg(test)]
mod tests {
    use super::*;
    use dqn_core::learn::net::{Nature2015, Nips2013};

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../fixtures/torch")
            .join(name)
    }

    #[test]
    fn infer_matches_pytorch_and_rejects_bad_files() {
        let dir = std::env::temp_dir().join(format!("std-host-infer-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("q.f32");
        run(InferArgs {
            weights: fixture("infer_nips2013.safetensors"),
            states: fixture("infer_states.u8"),
            out: out.clone(),
            arch: None,
            precision: Some(crate::args::PrecisionArg::F32),
        })
        .unwrap();
        let got = std::fs::read(&out).unwrap();
        let want = std::fs::read(fixture("infer_q.f32")).unwrap();
        assert_eq!(got.len(), want.len());
        for (g, w) in got.chunks_exact(4).zip(want.chunks_exact(4)) {
            let g = f32::from_le_bytes(g.try_into().unwrap());
            let w = f32::from_le_bytes(w.try_into().unwrap());
            assert!(
                (g - w).abs() <= 1e-5 || (g - w).abs() <= 1e-4 * w.abs(),
                "{g} vs {w}"
            );
        }

        let weights = std::fs::read(fixture("infer_nips2013.safetensors")).unwrap();
        let states = std::fs::read(fixture("infer_states.u8")).unwrap();
        let (wp, sp) = (Path::new("w.safetensors"), Path::new("s.u8"));
        let nips = q_values::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>;
        let f32 = dqn_core::learn::net::Precision::F32;
        let e = nips(&weights[..1000], wp, &states, sp, f32)
            .unwrap_err()
            .report();
        assert!(
            e.contains("w.safetensors") && e.contains("truncated"),
            "{e}"
        );
        let e = nips(&weights, wp, &states[..STATE_LEN + 5], sp, f32)
            .unwrap_err()
            .report();
        assert!(
            e.contains("s.u8") && e.contains("not a whole number"),
            "{e}"
        );
        let e = q_values::<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>(
            &weights, wp, &states, sp, f32,
        )
        .unwrap_err()
        .report();
        assert!(e.contains("wrong shape") || e.contains("missing"), "{e}");
        let e = run(InferArgs {
            weights: dir.join("absent.safetensors"),
            states: fixture("infer_states.u8"),
            out,
            arch: None,
            precision: Some(crate::args::PrecisionArg::F32),
        })
        .unwrap_err()
        .report();
        assert!(e.contains("absent.safetensors"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
