//! The models shipped in `models/` (see the README, "Exporting a model"): every entry of
//! `models/manifest.json` names a file that is there, of its size and MD5, that loads as
//! a network of its game; and played again with the settings the entry records, it
//! scores what the entry says. On the kernel that recorded it (`"kernel"`) the games
//! are replayed exactly; another kernel may add in another order and so play other
//! games, and then the two means must lie within three standard errors of their
//! difference (each mean's standard error taken from the recorded std).
//!
//! Needs the Atari ROMs for the games (reported ignored without them; under `CI=true`
//! missing ROMs fail it). A missing `models/manifest.json` always fails.

use std_host::eval::{EvalArgs, evaluate};
use std_host::export::{MANIFEST, kernel_name, read_manifest};

#[test]
#[cfg_attr(
    no_atari_roms,
    ignore = "needs the Atari ROMs: set ATARI_ROM_DIR or pip install ale-py==0.12.1 into .venv"
)]
fn shipped_models_play_as_their_manifest_says() {
    let models = dqn_tests::workspace_root().join("models");
    let manifest = read_manifest(&models.join(MANIFEST))
        .unwrap()
        .unwrap_or_else(|| panic!("{}: no manifest", models.join(MANIFEST).display()));
    assert!(!manifest.models.is_empty(), "the manifest lists no model");
    let Some(roms) = dqn_tests::rom_dir("models") else {
        return;
    };
    for m in &manifest.models {
        let path = models.join(&m.file);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(bytes.len() as u64, m.bytes, "{}: size", m.file);
        let md5 = std_host::checkpoint::hex_encode(&dqn_core::util::md5::md5(&bytes));
        assert_eq!(md5, m.md5, "{}: MD5", m.file);
        let e = &m.eval;
        let precision = match e.precision.as_str() {
            "bf16" => std_host::args::PrecisionArg::Bf16,
            _ => std_host::args::PrecisionArg::F32,
        };
        // An Atari game's ROM from the ROM directory; the built-in game by its name.
        let rom = roms.join(format!("{}.bin", m.game));
        let rom = if rom.is_file() {
            rom.display().to_string()
        } else {
            m.game.clone()
        };
        let r = evaluate(&EvalArgs {
            rom: Some(rom),
            episodes: Some(e.episodes),
            epsilon: e.epsilon,
            seed: e.seed,
            precision: Some(precision),
            ..EvalArgs::of(path.clone())
        })
        .unwrap_or_else(|err| panic!("{}: {}", m.file, err.report()));
        let s = &r.stats;
        println!(
            "{}: {} games, mean {:.2} (recorded {:.2}), best {} (recorded {})",
            m.file, s.episodes, s.mean, e.mean, s.best, e.best
        );
        assert_eq!(s.episodes, e.episodes, "{}", m.file);
        if kernel_name(precision.precision()) == e.kernel {
            assert_eq!(
                (s.mean, s.best, s.steps),
                (e.mean, e.best, e.agent_steps),
                "{}",
                m.file
            );
        } else {
            let se = (2.0 * e.std * e.std / e.episodes as f64).sqrt();
            assert!(
                (s.mean - e.mean).abs() <= 3.0 * se,
                "{}: mean {} against the recorded {} (standard error of the difference {se})",
                m.file,
                s.mean,
                e.mean
            );
        }
    }
}
