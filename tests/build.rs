//! Decides, when the suites are built, whether the Atari ROMs are there, so that a suite
//! that needs them is reported as `ignored, needs the Atari ROMs ...` in the test summary
//! instead of passing without running. Under `CI=true` the tests are never ignored: a
//! missing ROM directory then fails them.
//!
//! The ROM directory is `$ATARI_ROM_DIR`, else the `roms` folder of an ale-py installed in
//! the workspace's `.venv` or for `python3`. Found, it is handed to the tests as
//! `DQN_ATARI_ROM_DIR`; not found, the `no_atari_roms` cfg is set, and the build script
//! runs again on the next build (so ROMs installed later are seen).
//!
//! The same for the `tensorboard` Python package, which `tensorboard_events` reads the
//! event files back with: `$TENSORBOARD_PYTHON`, else the workspace's `.venv/bin/python`,
//! else `python3`, if it imports `tensorboard` (`DQN_TENSORBOARD_PYTHON`; else the
//! `no_tensorboard` cfg outside CI).

use std::path::{Path, PathBuf};
use std::process::Command;

fn ale_py_roms(python: &str) -> Option<PathBuf> {
    const PROBE: &str =
        "import ale_py, os; print(os.path.join(os.path.dirname(ale_py.__file__), 'roms'))";
    let out = Command::new(python).args(["-c", PROBE]).output().ok()?;
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    (out.status.success() && dir.is_dir()).then_some(dir)
}

fn is_ci() -> bool {
    match std::env::var("CI") {
        Ok(v) => !(v.is_empty() || v == "0" || v.eq_ignore_ascii_case("false")),
        Err(_) => false,
    }
}

fn imports_tensorboard(python: &str) -> bool {
    Command::new(python)
        .args(["-c", "import tensorboard"])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn main() {
    println!("cargo::rustc-check-cfg=cfg(no_atari_roms)");
    println!("cargo::rustc-check-cfg=cfg(no_tensorboard)");
    println!("cargo::rerun-if-env-changed=ATARI_ROM_DIR");
    println!("cargo::rerun-if-env-changed=TENSORBOARD_PYTHON");
    println!("cargo::rerun-if-env-changed=CI");
    println!("cargo::rerun-if-changed=build.rs");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let venv = root.join(".venv/bin/python");
    let pythons: Vec<String> = std::env::var("TENSORBOARD_PYTHON")
        .into_iter()
        .chain([venv.display().to_string(), "python3".to_string()])
        .collect();
    match pythons.iter().find(|p| imports_tensorboard(p)) {
        Some(p) => {
            println!("cargo::rustc-env=DQN_TENSORBOARD_PYTHON={p}");
            if Path::new(p).is_file() {
                println!("cargo::rerun-if-changed={p}");
            }
        }
        None => {
            println!(
                "cargo::rerun-if-changed={}",
                root.join(".venv/tensorboard-not-found").display()
            );
            if !is_ci() {
                println!("cargo::rustc-cfg=no_tensorboard");
            }
        }
    }
    let found = match std::env::var_os("ATARI_ROM_DIR") {
        Some(d) => Some(PathBuf::from(d)).filter(|d| d.is_dir()),
        None => ale_py_roms(&venv.display().to_string()).or_else(|| ale_py_roms("python3")),
    };
    match found {
        Some(dir) => {
            println!("cargo::rerun-if-changed={}", dir.display());
            println!("cargo::rustc-env=DQN_ATARI_ROM_DIR={}", dir.display());
        }
        None => {
            // A path that does not exist makes cargo run this script on every build.
            println!(
                "cargo::rerun-if-changed={}",
                root.join(".venv/roms-not-found").display()
            );
            if !is_ci() {
                println!("cargo::rustc-cfg=no_atari_roms");
            }
        }
    }
}
