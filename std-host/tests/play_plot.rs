//! `std-host play` and `std-host plot`: their outputs decode with the promised sizes and
//! frame counts, and bad input gives an error naming the file, never a panic.

use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::process::Command;

use dqn_core::ale::Game;
use dqn_core::learn::agent::{AgentState, Preset};
use dqn_core::learn::net::{Arch, Nips2013, Trainer};
use dqn_core::util::in_place::boxed;
use dqn_core::util::md5::md5;
use std_host::builtin;
use std_host::checkpoint::{self, SaveRequest};
use std_host::play::{PlayArgs, play};
use std_host::plot::{self, PlotArgs};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("play_plot-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// A checkpoint of a freshly initialised Catch network, as a run writes it.
fn tiny_checkpoint(dir: &Path) -> PathBuf {
    {
        type T = Trainer<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>;
        let config = Preset::Nips2013.for_game(Game::Catch).train;
        let mut t = boxed::<T>(config);
        let n = Game::Catch.spec().minimal_actions.len();
        t.init(7, n).unwrap();
        let md5 = std_host::checkpoint::hex_encode(&md5(builtin::ROM));
        let req = SaveRequest {
            arch: "nips2013",
            game: "catch",
            rom_md5: &md5,
            state: AgentState::default(),
            resumable: false,
            config: serde_json::json!({}),
            eval_mean_score: None,
        };
        checkpoint::save(dir, "final", &t, None, &req, 1).unwrap()
    }
}

fn play_args(checkpoint: &Path, out: &Path) -> PlayArgs {
    PlayArgs {
        checkpoint: checkpoint.to_path_buf(),
        rom: None,
        force_game: false,
        out: out.to_path_buf(),
        epsilon: 0.05,
        seed: 0,
        max_steps: 12,
        values: true,
        precision: Some(std_host::args::PrecisionArg::F32),
        variant: Default::default(),
        scale: 1,
        arch: None,
        phi: None,
        frame_skip: None,
        noop_max: None,
    }
}

/// Frame count, size and delays of a GIF.
fn decode_gif(path: &Path) -> (usize, u16, u16, Vec<u16>) {
    let mut d = gif::DecodeOptions::new()
        .read_info(File::open(path).unwrap())
        .unwrap();
    let (w, h) = (d.width(), d.height());
    let mut delays = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (w, h));
        delays.push(f.delay);
    }
    (delays.len(), w, h, delays)
}

#[test]
fn play_writes_a_gif_of_the_game_at_its_frame_rate() {
    let dir = temp_dir("gif");
    let ck = tiny_checkpoint(&dir);
    let out = dir.join("catch.gif");
    let s = play(&play_args(&ck, &out)).unwrap();
    assert_eq!(s.game, "catch");
    assert_eq!(s.steps, 12, "cut at --max-steps");
    assert!(!s.game_over);
    let (n, w, h, delays) = decode_gif(&out);
    assert_eq!(n, 13, "the first screen and one per agent step");
    assert_eq!((w, h), (160, 210 + 9 + 56));
    assert_eq!((s.width, s.height), (160, 275));
    // Frame skip 4 at 60 Hz: 6.67/100 s a step, rounded on the running total.
    assert_eq!(s.frame_skip, 4);
    assert_eq!(&delays[..6], &[7, 6, 7, 7, 6, 7]);
    assert_eq!(*delays.last().unwrap(), 100);

    // Without the value strip, scaled, from the run directory (with no latest
    // checkpoint it plays `final`), and the built-in game named explicitly.
    let mut a = play_args(&dir, &dir.join("plain.gif"));
    a.values = false;
    a.scale = 2;
    a.max_steps = 3;
    a.rom = Some("catch".into());
    let s = play(&a).unwrap();
    let (n, w, h, _) = decode_gif(&dir.join("plain.gif"));
    assert_eq!((n, w, h), (4, 320, 2 * (210 + 9)));
    assert_eq!(s.gif_frames, 4);
    let leftovers: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn play_shows_the_game_eval_plays_first() {
    let dir = temp_dir("same-game");
    let ck = tiny_checkpoint(&dir);
    let mut a = play_args(&ck, &dir.join("game.gif"));
    a.max_steps = 5000;
    a.values = false;
    a.seed = 3;
    let s = play(&a).unwrap();
    assert!(s.game_over);
    let e = std_host::eval::evaluate(&std_host::eval::EvalArgs {
        checkpoint: ck,
        rom: None,
        force_game: false,
        steps: None,
        episodes: Some(1),
        epsilon: 0.05,
        seed: 3,
        arch: None,
        phi: None,
        frame_skip: None,
        noop_max: None,
        sticky_actions: None,
        precision: Some(std_host::args::PrecisionArg::F32),
        variant: Default::default(),
        json: false,
    })
    .unwrap();
    assert_eq!(e.stats.steps, s.steps);
    assert_eq!(e.stats.best, s.score);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn play_names_a_missing_or_corrupt_checkpoint() {
    let dir = temp_dir("bad-ck");
    let out = dir.join("x.gif");
    let missing = dir.join("nothing-here");
    let e = play(&play_args(&missing, &out)).unwrap_err().report();
    assert!(e.contains("nothing-here"), "{e}");

    let ck = tiny_checkpoint(&dir);
    let net = ck.join("network.safetensors");
    let mut bytes = fs::read(&net).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0xff;
    fs::write(&net, &bytes).unwrap();
    let e = play(&play_args(&ck, &out)).unwrap_err().report();
    assert!(
        e.contains("network.safetensors") && e.contains("corrupt"),
        "{e}"
    );
    fs::write(&net, &bytes[..100]).unwrap();
    let e = play(&play_args(&ck, &out)).unwrap_err().report();
    assert!(e.contains("network.safetensors"), "{e}");
    fs::write(ck.join("state.json"), b"{ not json").unwrap();
    let e = play(&play_args(&ck, &out)).unwrap_err().report();
    assert!(e.contains("state.json"), "{e}");
    assert!(!out.exists());
    let _ = fs::remove_dir_all(&dir);
}

fn synthetic_run(dir: &Path, scale: f64) {
    fs::create_dir_all(dir).unwrap();
    let mut lines = vec![r#"{"global_step":0,"eval/avg_max_q":0.01,"epoch":0}"#.to_string()];
    for i in 1..=60u64 {
        lines.push(format!(
            r#"{{"global_step":{},"charts/episodic_return":{},"charts/epsilon":0.5}}"#,
            i * 100,
            (i % 7) as f64 * scale
        ));
        if i % 10 == 0 {
            lines.push(format!(
                r#"{{"global_step":{},"eval/mean_score":{},"eval/avg_max_q":{},"epoch":{}}}"#,
                i * 100,
                i as f64 / 10.0 * scale,
                0.1 * i as f64,
                i / 10
            ));
        }
    }
    lines.push(r#"{"global_step":6100,"charts/episodic_ret"#.into()); // cut by a crash
    fs::write(dir.join("metrics.jsonl"), lines.join("\n")).unwrap();
}

fn png_size(path: &Path) -> (u32, u32) {
    let r = png::Decoder::new(File::open(path).unwrap())
        .read_info()
        .unwrap();
    let i = r.info();
    (i.width, i.height)
}

#[test]
fn plot_draws_several_runs_into_the_first_run_directory() {
    let dir = temp_dir("plot");
    let (a, b) = (dir.join("seed0"), dir.join("seed1"));
    synthetic_run(&a, 1.0);
    synthetic_run(&b, 2.0);
    let m = plot::read_metrics(&a).unwrap();
    assert_eq!(m.name, "seed0");
    assert_eq!(
        (
            m.episodic_return.len(),
            m.eval_mean_score.len(),
            m.eval_avg_max_q.len()
        ),
        (60, 6, 7)
    );
    let args = PlotArgs {
        run_dirs: vec![a.clone(), b.clone()],
        out: None,
        window: 20,
    };
    let out = plot::plot(&args).unwrap();
    assert_eq!(out, a.join("plots.png"));
    assert_eq!(png_size(&out), (plot::WIDTH, plot::HEIGHT));
    let other = dir.join("cmp.png");
    plot::plot(&PlotArgs {
        run_dirs: vec![b],
        out: Some(other.clone()),
        window: 5,
    })
    .unwrap();
    assert_eq!(png_size(&other), (plot::WIDTH, plot::HEIGHT));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn plot_names_a_run_without_metrics() {
    let dir = temp_dir("plot-bad");
    let e = plot::plot(&PlotArgs {
        run_dirs: vec![dir.clone()],
        out: None,
        window: 20,
    })
    .unwrap_err()
    .report();
    assert!(e.contains("metrics.jsonl"), "{e}");
    let bad = |text: &str| {
        fs::write(dir.join("metrics.jsonl"), text).unwrap();
        plot::plot(&PlotArgs {
            run_dirs: vec![dir.clone()],
            out: None,
            window: 20,
        })
        .unwrap_err()
        .report()
    };
    let e = bad("garbage\n{\"global_step\":1}\n");
    assert!(e.contains("metrics.jsonl: line 1: "), "{e}");
    let e = bad("{\"global_step\":1}\n");
    assert!(e.contains("metrics.jsonl") && e.contains("no "), "{e}");
    assert!(!dir.join("plots.png").exists());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_commands_fail_with_an_error_not_a_panic() {
    let dir = temp_dir("cli");
    let bin = env!("CARGO_BIN_EXE_std-host");
    let missing = dir.join("no-such-checkpoint");
    let out = Command::new(bin)
        .args(["play", "--checkpoint"])
        .arg(&missing)
        .args(["--out"])
        .arg(dir.join("x.gif"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("error:") && err.contains("no-such-checkpoint"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let out = Command::new(bin).arg("plot").arg(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("metrics.jsonl") && !err.contains("panicked"),
        "{err}"
    );
    let _ = fs::remove_dir_all(&dir);
}
