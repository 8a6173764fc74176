//! Finding and loading ROMs.
//!
//! `--rom` takes a file path, or a game name such as `pong` that is looked up as
//! `NAME.bin` in `$ATARI_ROM_DIR`, then in the ROM directory of an installed ale-py
//! (the `roms` folder next to its `__init__.py`, found by asking `python3`). The name
//! `catch` is the game built into the binary ([`crate::builtin`]).

use crate::builtin;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Largest cartridge image accepted (Stella 2.4.2's biggest schemes are 512 KiB).
pub const MAX_ROM_BYTES: usize = 512 * 1024;

/// A ROM read from disk, with where it came from.
pub struct Rom {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
}

impl Rom {
    /// The file name without extension, as ALE names games (`space_invaders`).
    pub fn stem(&self) -> String {
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
}

/// Resolves `spec` (a path or a game name) and reads the ROM, refusing files that cannot
/// be a cartridge.
pub fn load(spec: &str) -> Result<Rom, String> {
    if spec.eq_ignore_ascii_case(builtin::NAME) && !Path::new(spec).is_file() {
        return Ok(built_in());
    }
    let path = resolve(spec)?;
    let bytes =
        std::fs::read(&path).map_err(|e| format!("cannot read ROM {}: {e}", path.display()))?;
    if bytes.is_empty() {
        return Err(format!("ROM {} is empty", path.display()));
    }
    if bytes.len() > MAX_ROM_BYTES {
        return Err(format!(
            "ROM {} is {} bytes, more than the {MAX_ROM_BYTES} any supported cartridge has",
            path.display(),
            bytes.len()
        ));
    }
    Ok(Rom { path, bytes })
}

/// The built-in game, under a path whose stem is its name (the path is only shown).
pub fn built_in() -> Rom {
    Rom {
        path: PathBuf::from(format!("(built-in)/{}.bin", builtin::NAME)),
        bytes: builtin::ROM.to_vec(),
    }
}

fn resolve(spec: &str) -> Result<PathBuf, String> {
    let direct = Path::new(spec);
    if direct.is_file() {
        return Ok(direct.to_path_buf());
    }
    let looks_like_name =
        !spec.is_empty() && !spec.contains(['/', '\\']) && direct.extension().is_none();
    if !looks_like_name {
        return Err(format!("ROM file {spec} does not exist"));
    }
    let file = format!("{spec}.bin");
    let mut tried = Vec::new();
    if let Some(dir) = std::env::var_os("ATARI_ROM_DIR") {
        let p = PathBuf::from(dir).join(&file);
        if p.is_file() {
            return Ok(p);
        }
        tried.push(p.display().to_string());
    }
    if let Some(dir) = ale_py_rom_dir() {
        let p = dir.join(&file);
        if p.is_file() {
            return Ok(p);
        }
        tried.push(p.display().to_string());
    }
    let hint = if tried.is_empty() {
        "set ATARI_ROM_DIR or `pip install ale-py` (its wheel ships the ROMs)".to_string()
    } else {
        format!("looked in {}", tried.join(", "))
    };
    Err(format!("no ROM named {spec}: {hint}"))
}

/// The `roms` directory of an installed ale-py, if a Python on PATH (or `.venv`) has one.
pub fn ale_py_rom_dir() -> Option<PathBuf> {
    const PROBE: &str =
        "import ale_py, os; print(os.path.join(os.path.dirname(ale_py.__file__), 'roms'))";
    for python in [".venv/bin/python", "python3", "python"] {
        let Ok(out) = Command::new(python).args(["-c", PROBE]).output() else {
            continue;
        };
        if out.status.success() {
            let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
            if dir.is_dir() {
                return Some(dir);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catch_is_built_in() {
        let rom = load("catch").unwrap();
        assert_eq!(rom.stem(), "catch");
        assert_eq!(rom.bytes, builtin::ROM);
        assert_eq!(load("CATCH").unwrap().stem(), "catch");
    }
}
