//! Finding and loading ROMs.
//!
//! `--rom` takes a file path, or a game name such as `pong` that is looked up as
//! `NAME.bin` in `$ATARI_ROM_DIR`, then in the ROM directory of an installed ale-py
//! (the `roms` folder next to its `__init__.py`, found by asking `python3`). The name
//! `catch` is the game built into the binary ([`crate::builtin`]).
//!
//! Names are matched against the core's game list ignoring case, `_`, `-` and spaces
//! (`Pong`, `SpaceInvaders` and `space-invaders` are `pong` and `space_invaders`, the
//! names of ale-py's ROM files); a name that is neither a known game nor a ROM file
//! there is refused with the nearest known names.
//!
//! A game is identified as ALE does, by the ROM's MD5, else by its file name
//! ([`identify`]); one identified by its name alone (a ROM whose MD5 is not the one ALE
//! supports for that game, such as Seaquest saved as `enduro.bin`) would be played with
//! the named game's rules, so it is refused unless `--force-game` is given (ALE only
//! warns).

use crate::builtin;
use crate::checkpoint::hex_encode;
use crate::error::{Error, Result, ResultExt};
use dqn_core::ale::{self, Game};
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
pub fn load(spec: &str) -> Result<Rom> {
    if !Path::new(spec).is_file() && known_game(spec) == Some(builtin::NAME) {
        return Ok(built_in());
    }
    let path = resolve(spec)?;
    // The size from the file's metadata, before reading: a huge (or sparse) file is
    // refused without being read into memory.
    let meta = std::fs::metadata(&path).map_err(Error::io("read ROM", &path))?;
    if !meta.is_file() {
        return Err(Error::Usage(format!(
            "ROM {} is not a regular file",
            path.display()
        )));
    }
    let too_large = |len: u64| {
        Error::format(
            &path,
            format!(
                "the ROM image has {len} bytes, more than the {MAX_ROM_BYTES} any supported \
                 cartridge has"
            ),
        )
    };
    if meta.len() > MAX_ROM_BYTES as u64 {
        return Err(too_large(meta.len()));
    }
    let bytes = std::fs::read(&path).map_err(Error::io("read ROM", &path))?;
    if bytes.is_empty() {
        return Err(Error::format(&path, "the ROM image is empty"));
    }
    if bytes.len() > MAX_ROM_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(Rom { path, bytes })
}

/// The game of a ROM's `bytes`, as ALE identifies it (by MD5, else by the file name's
/// `stem`), refusing one named after a game whose MD5 it does not have unless
/// `force_game` (then a note says so). `path` names the ROM in messages.
pub fn identify<'r>(
    bytes: &'r [u8],
    stem: &str,
    path: &str,
    force_game: bool,
) -> Result<ale::Rom<'r>> {
    let rom = ale::Rom::identify(bytes, stem).with_context(|| format!("ROM {path}"))?;
    if rom.md5_matches() {
        return Ok(rom);
    }
    let game = rom.game();
    let (theirs, ale_md5) = (hex_encode(rom.md5()), hex_encode(&game.spec().md5()));
    if force_game {
        eprintln!(
            "note: ROM {path} (MD5 {theirs}) is not ALE's {game} ROM (MD5 {ale_md5}); \
             playing it with {game}'s rules as --force-game asks"
        );
        return Ok(rom);
    }
    Err(Error::Usage(format!(
        "ROM {path} is {game} only by its file name: its MD5 {theirs} is not that of ALE's \
         {game} ROM ({ale_md5}), so it may be another game, which {game}'s rules (score, \
         lives, game over) would read wrongly; give --force-game to play it as {game} anyway"
    )))
}

/// The built-in game, under a path whose stem is its name (the path is only shown).
pub fn built_in() -> Rom {
    Rom {
        path: PathBuf::from(format!("(built-in)/{}.bin", builtin::NAME)),
        bytes: builtin::ROM.to_vec(),
    }
}

fn resolve(spec: &str) -> Result<PathBuf> {
    let direct = Path::new(spec);
    if direct.is_file() {
        return Ok(direct.to_path_buf());
    }
    if direct.is_dir() {
        return Err(Error::Usage(format!(
            "ROM {spec} is a directory, not a ROM file"
        )));
    }
    if direct.exists() {
        return Err(Error::Usage(format!(
            "ROM {spec} is not a regular file (a device or a pipe?)"
        )));
    }
    // A Gymnasium id (`ALE/Pong-v5`, `PongNoFrameskip-v4`) or a name in any case.
    let known = Game::from_name(spec)
        .map(|g| g.name())
        .or_else(|| known_game(spec));
    let looks_like_name =
        !spec.is_empty() && !spec.contains(['/', '\\']) && direct.extension().is_none();
    if known.is_none() && !looks_like_name {
        return Err(Error::Usage(format!("ROM file {spec} does not exist")));
    }
    let name = known.map_or_else(|| spec.to_string(), str::to_string);
    let file = format!("{name}.bin");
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
    if known.is_none() {
        let near = nearest_games(spec);
        let guess = if near.is_empty() {
            String::new()
        } else {
            format!("; did you mean {}?", near.join(" or "))
        };
        return Err(Error::Usage(format!(
            "no ROM named {spec}, and {spec} is not a game this build knows{guess} ({hint})"
        )));
    }
    Err(Error::Usage(format!("no ROM named {name}: {hint}")))
}

/// A name's letters and digits, lower-cased: `Space-Invaders` -> `spaceinvaders`.
fn squash(name: &str) -> String {
    name.chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .map(|c| c.to_ascii_lowercase())
        .collect()
}

/// Every game name the core knows (ALE's, then ours).
fn game_names() -> impl Iterator<Item = &'static str> {
    Game::ALL.iter().chain(Game::OURS).map(|g| g.name())
}

/// The core's name of the game `spec` names, ignoring case and separators.
pub fn known_game(spec: &str) -> Option<&'static str> {
    let s = squash(spec);
    game_names().find(|g| squash(g) == s)
}

/// The known names closest to `spec` (edit distance of the squashed names, at most a
/// third of the name's length, and at least 2), nearest first.
pub fn nearest_games(spec: &str) -> Vec<&'static str> {
    let s = squash(spec);
    let limit = (s.len() / 3).max(2);
    let mut scored: Vec<(usize, &'static str)> = game_names()
        .map(|g| (edit_distance(&s, &squash(g)), g))
        .filter(|&(d, g)| d <= limit || (s.len() >= 3 && squash(g).starts_with(&s)))
        .collect();
    scored.sort();
    scored.into_iter().take(3).map(|(_, g)| g).collect()
}

/// Levenshtein distance (insertions, deletions and substitutions cost 1).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = (up + 1).min(row[j] + 1).min(diag + usize::from(ca != cb));
            diag = up;
        }
    }
    row[b.len()]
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

    #[test]
    fn a_huge_file_is_refused_by_its_size_without_being_read() {
        let p = std::env::temp_dir().join(format!("std-host-huge-{}.bin", std::process::id()));
        let f = std::fs::File::create(&p).unwrap();
        // 64 GiB, sparse: more than the machine's memory, so reading it would abort the
        // process; its metadata says the size.
        f.set_len(64 << 30).unwrap();
        drop(f);
        let e = load(p.to_str().unwrap()).err().unwrap().report();
        let _ = std::fs::remove_file(&p);
        assert!(e.contains("68719476736 bytes, more than the 524288"), "{e}");
    }

    #[test]
    fn a_directory_or_a_device_is_named_as_such() {
        let dir = std::env::temp_dir();
        let e = load(dir.to_str().unwrap()).err().unwrap().report();
        assert!(e.contains("is a directory"), "{e}");
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            // Only where /dev/null is the device (some machines here have had a file).
            let dev = std::fs::metadata("/dev/null").map(|m| m.file_type().is_char_device());
            if dev.unwrap_or(false) {
                let e = load("/dev/null").err().unwrap().report();
                assert!(e.contains("not a regular file"), "{e}");
            }
        }
    }

    #[test]
    fn a_rom_named_after_a_game_whose_md5_it_lacks_needs_force_game() {
        // Catch's bytes with one changed, as pong.bin: no game's MD5, Pong's name.
        let mut bytes = builtin::ROM.to_vec();
        bytes[100] ^= 1;
        let e = identify(&bytes, "pong", "x/pong.bin", false)
            .unwrap_err()
            .report();
        assert!(
            e.starts_with("ROM x/pong.bin is pong only by its file name: its MD5 ")
                && e.contains("--force-game"),
            "{e}"
        );
        assert_eq!(
            identify(&bytes, "pong", "x/pong.bin", true).unwrap().game(),
            Game::Pong
        );
        // The MD5 decides under any other name; neither known, no game.
        assert_eq!(
            identify(builtin::ROM, "my-rom", "x/my-rom.bin", false)
                .unwrap()
                .game(),
            Game::Catch
        );
        let e = identify(&bytes, "notagame", "x/notagame.bin", true)
            .unwrap_err()
            .report();
        assert!(e.starts_with("ROM x/notagame.bin: unknown game"), "{e}");
    }

    #[test]
    fn names_ignore_case_and_separators() {
        assert_eq!(known_game("Pong"), Some("pong"));
        assert_eq!(known_game("SpaceInvaders"), Some("space_invaders"));
        assert_eq!(known_game("space-invaders"), Some("space_invaders"));
        assert_eq!(known_game("BEAM_RIDER"), Some("beam_rider"));
        assert_eq!(known_game("tetris"), Some("tetris"));
        assert_eq!(known_game("minecraft"), None);
    }

    #[test]
    fn unknown_names_get_a_suggestion() {
        assert_eq!(nearest_games("spaceinvader")[0], "space_invaders");
        assert_eq!(nearest_games("brekout")[0], "breakout");
        assert_eq!(nearest_games("seaquet")[0], "seaquest");
        assert!(nearest_games("zzzzzzzzzzzz").is_empty());
        let e = load("brekout").err().unwrap().report();
        assert!(e.contains("did you mean breakout?"), "{e}");
    }
}
