//! From cartridge bytes to an environment, as ALE's `loadROM` does: identify the game
//! once (by MD5, else by the file name's stem), give the console the cartridge
//! properties from Stella's table for that game, and wrap it in the environment.
//!
//! [`Rom`] is that identification, made once per ROM: its MD5 is computed when it is
//! built and reused by every console built from it (a training run builds one per
//! episode).

use core::fmt;

use crate::emu::cart::RomError;
use crate::emu::console::{Console, Properties};
use crate::emu::controllers::{Ports, Switches};
use crate::emu::tia::Display;
use crate::util::md5::md5;

use super::env::{Config, Env, EnvError};
use super::games::{Game, GameSpec, MULTI_AGENT_ONLY};

/// Why a ROM could not be turned into an environment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LoadError {
    /// The cartridge image is unusable.
    Rom(RomError),
    /// Neither the MD5 nor the file name is one of the supported games.
    UnknownGame,
    /// The file name is one of ALE's multi-agent-only ROMs.
    MultiAgentOnly(&'static str),
    /// The environment refused the configuration or could not reset.
    Env(EnvError),
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Rom(e) => write!(f, "{e}"),
            LoadError::UnknownGame => f.write_str(
                "unknown game: the ROM's MD5 and file name match none of ALE's 104 \
                 single-player games or catch (`std-host games` lists them)",
            ),
            LoadError::MultiAgentOnly(name) => write!(
                f,
                "{name} is one of ALE's multi-agent-only ROMs (combat, joust, maze_craze, \
                 warlords): ALE plays it only with two or more players, and this \
                 environment is single-player"
            ),
            LoadError::Env(e) => write!(f, "{e}"),
        }
    }
}

// The message already says the inner error, so it is not also a `source()`: a
// chain of causes shows it once.
impl core::error::Error for LoadError {}

/// The properties ALE's database gives a game's ROM.
pub fn properties(spec: &GameSpec) -> Properties {
    Properties {
        display: Display {
            ystart: spec.y_start,
            height: spec.height,
            hmove_blanks: spec.hmove_blanks,
            ..Display::default()
        },
        ports: Ports::new(
            spec.left_controller,
            spec.right_controller,
            spec.swap_ports,
            spec.swap_paddles,
        ),
        switches: Switches::new(spec.left_difficulty_a, spec.right_difficulty_a, true),
    }
}

/// A cartridge image borrowed from the caller, with its MD5 and the game it was
/// identified as.
#[derive(Clone, Copy, Debug)]
pub struct Rom<'rom> {
    bytes: &'rom [u8],
    md5: [u8; 16],
    game: Game,
}

impl<'rom> Rom<'rom> {
    /// Identifies the game: by MD5, else by `file_stem` (ALE's ROM name, any case).
    pub fn identify(bytes: &'rom [u8], file_stem: &str) -> Result<Self, LoadError> {
        let md5 = md5(bytes);
        let Some(found) = Game::identify(file_stem, &md5) else {
            return Err(MULTI_AGENT_ONLY
                .iter()
                .find(|n| n.eq_ignore_ascii_case(file_stem))
                .map_or(LoadError::UnknownGame, |&n| LoadError::MultiAgentOnly(n)));
        };
        let game = found.game;
        Ok(Rom { bytes, md5, game })
    }

    pub fn bytes(&self) -> &'rom [u8] {
        self.bytes
    }

    pub fn md5(&self) -> &[u8; 16] {
        &self.md5
    }

    pub fn game(&self) -> Game {
        self.game
    }

    /// Whether the MD5 is the one ALE supports for the game (not only its file name).
    pub fn md5_matches(&self) -> bool {
        self.game.spec().md5() == self.md5
    }

    /// A powered-on console with the game's properties.
    pub fn console(&self) -> Result<Console<'rom>, LoadError> {
        Console::new(self.bytes, &self.md5, properties(self.game.spec())).map_err(LoadError::Rom)
    }

    /// ALE's `loadROM`: a console wrapped in the environment, which runs its first reset.
    pub fn env(&self, config: Config) -> Result<Env<Console<'rom>>, LoadError> {
        Env::new(self.console()?, self.game, config).map_err(LoadError::Env)
    }
}
