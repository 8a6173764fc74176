//! Shared plumbing of the golden and conformance suites: where their data lives, and
//! what happens when it is missing (under `CI=true` that is a failure, elsewhere a
//! clear notice that the suite did not run).

use std::path::{Path, PathBuf};

/// The workspace root (the parent of this package).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// True when running under CI (`CI` set to anything but empty, `0` or `false`).
pub fn is_ci() -> bool {
    match std::env::var("CI") {
        Ok(v) => !(v.is_empty() || v == "0" || v.eq_ignore_ascii_case("false")),
        Err(_) => false,
    }
}

/// Resolves a suite's data path: `$env_var` if set, else `default` relative to the
/// workspace root. Returns `None` (after printing why) when it does not exist outside
/// CI; panics under CI, since a suite that silently skips proves nothing.
pub fn data_path(suite: &str, env_var: &str, default: &str) -> Option<PathBuf> {
    let path = match std::env::var_os(env_var) {
        Some(p) => PathBuf::from(p),
        None => workspace_root().join(default),
    };
    if path.exists() {
        return Some(path);
    }
    let msg = format!(
        "{suite}: data not found at {} (set {env_var} to point at it)",
        path.display()
    );
    if is_ci() {
        panic!("{msg}; CI=true, so a missing data set is a failure");
    }
    eprintln!("NOTICE: {msg}; the suite did NOT run.");
    None
}

/// The Atari ROM directory (`$ATARI_ROM_DIR`, else the one the build script found, see
/// `tests/build.rs`). `None` (after a notice) when there is none outside CI; under CI a
/// panic. The tests that need it are also marked `#[cfg_attr(no_atari_roms, ignore =
/// ...)]`, so that without ROMs they show as ignored in the summary.
pub fn rom_dir(suite: &str) -> Option<PathBuf> {
    let path = std::env::var_os("ATARI_ROM_DIR")
        .map(PathBuf::from)
        .or_else(|| option_env!("DQN_ATARI_ROM_DIR").map(PathBuf::from));
    if let Some(p) = path.filter(|p| p.is_dir()) {
        return Some(p);
    }
    let msg = format!(
        "{suite}: no Atari ROM directory (set ATARI_ROM_DIR, or pip install ale-py==0.12.1 \
         into .venv)"
    );
    if is_ci() {
        panic!("{msg}; CI=true, so missing ROMs are a failure");
    }
    eprintln!("NOTICE: {msg}; the test did NOT run.");
    None
}

/// A flat 64 KiB RAM bus that counts cycles, for CPU tests.
pub struct FlatBus {
    pub mem: Box<[u8; 0x10000]>,
    pub cycles: u64,
}

impl Default for FlatBus {
    fn default() -> Self {
        FlatBus {
            mem: vec![0u8; 0x10000].into_boxed_slice().try_into().unwrap(),
            cycles: 0,
        }
    }
}

impl dqn_core::emu::cpu::Bus for FlatBus {
    fn read(&mut self, addr: u16) -> u8 {
        self.mem[addr as usize]
    }
    /// Memory without side effects: every instruction below $FFFD is plain code.
    fn plain_code_end(&self, _: u16) -> u16 {
        0xfffd
    }
    fn write(&mut self, addr: u16, value: u8) -> bool {
        self.mem[addr as usize] = value;
        false
    }
    fn tick(&mut self, cycles: u32) {
        self.cycles += u64::from(cycles);
    }
}

/// Asks Linux for the AMX tile state, as `std-host` does, and tells the core the
/// answer; true when the bf16 AMX kernel may run.
pub fn amx_permitted() -> bool {
    std_host::amx::request()
}
