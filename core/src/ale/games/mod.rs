//! The seven games of Mnih et al. (2013), with ALE 0.12.1's rules for each, and Catch,
//! a game of our own that ALE does not know ([`catch`]).
//!
//! A game has two halves:
//!
//! - **static facts** ([`GameSpec`], via [`Game::spec`]): ALE's ROM name and MD5, the
//!   minimal action set, the actions pressed after every reset, the modes and
//!   difficulties and how a mode is selected, and the cartridge properties from Stella's
//!   property table that the console needs (controllers, first displayed line);
//! - **per-episode state** ([`Rules`], via [`Game::rules`]): the score, reward, terminal
//!   flag and lives, updated from RAM after every emulated frame, as ALE's
//!   `RomSettings::step` does. The reward of a frame is the score difference since the
//!   previous frame.
//!
//! Adding a game: one file with a `SPEC` and a state type implementing [`GameRules`], a
//! variant in [`Game`] and [`Rules`] (in ALE's table order), and its minimal-set test.

pub mod beam_rider;
pub mod breakout;
pub mod catch;
pub mod enduro;
pub mod pong;
pub mod qbert;
pub mod seaquest;
pub mod space_invaders;

use core::fmt;

use super::action::Action;
use super::machine::RAM_SIZE;
use crate::emu::controllers::ControllerKind;

/// What a game's rules see: the 128 RAM bytes (index 0 is address 0x80).
pub type Ram = [u8; RAM_SIZE];

/// A RAM byte as ALE's `readRam` reads it: the address is taken modulo 128, so both
/// 0x00..0x7F and the CPU's view 0x80..0xFF work.
#[inline]
pub fn read_ram(ram: &Ram, addr: u8) -> u8 {
    ram[usize::from(addr & 0x7F)]
}

/// Two decimal digits packed in one byte (high nibble tens, low nibble units), as ALE's
/// one-byte `getDecimalScore`. Nibbles above 9 are not rejected: they count as 10..15,
/// exactly as in ALE.
#[inline]
pub fn decimal_byte(ram: &Ram, addr: u8) -> i32 {
    let v = read_ram(ram, addr);
    i32::from(v >> 4) * 10 + i32::from(v & 0x0F)
}

/// Four digits in two bytes, `lo` holding the two lowest (ALE's two-index
/// `getDecimalScore`).
#[inline]
pub fn decimal_2(ram: &Ram, lo: u8, hi: u8) -> i32 {
    decimal_byte(ram, lo) + 100 * decimal_byte(ram, hi)
}

/// Six digits in three bytes, lowest first (ALE's three-index `getDecimalScore`).
#[inline]
pub fn decimal_3(ram: &Ram, lo: u8, mid: u8, hi: u8) -> i32 {
    decimal_2(ram, lo, mid) + 10_000 * decimal_byte(ram, hi)
}

/// How a game's mode is chosen: press SELECT until a RAM byte shows the mode, then
/// press RESET (ALE's per-game `setMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ModeSelect {
    /// RAM address holding the current mode.
    pub ram_addr: u8,
    /// Frames SELECT is held per press (`pressSelect(n)`); one released frame follows.
    pub frames_per_press: u32,
}

/// The static facts ALE and Stella hold about one game.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GameSpec {
    /// ALE's ROM name (`RomSettings::rom`), also the ROM file's stem.
    pub name: &'static str,
    /// MD5 of the supported ROM (`RomSettings::md5`), lowercase hex.
    pub md5_hex: &'static str,
    /// The same digest as bytes.
    pub md5: [u8; 16],
    /// `getMinimalActionSet`: ascending ids, as ALE scans 0..17.
    pub minimal_actions: &'static [Action],
    /// `getStartingActions`: one frame each, after the last soft reset.
    pub starting_actions: &'static [Action],
    /// `getAvailableModes`; the first is the default (`getDefaultMode`).
    pub modes: &'static [u32],
    /// `getAvailableDifficulties`.
    pub difficulties: &'static [u32],
    /// How a mode is selected; `None` when the game has mode 0 only (ALE's base
    /// `setMode`, which does nothing for mode 0).
    pub mode_select: Option<ModeSelect>,
    /// Stella property `Controller.Left`.
    pub left_controller: ControllerKind,
    /// Stella property `Controller.Right`.
    pub right_controller: ControllerKind,
    /// Stella property `Controller.SwapPaddles`.
    pub swap_paddles: bool,
    /// Stella property `Display.YStart`: the first scanline in the frame buffer.
    pub y_start: u32,
    /// Stella property `Display.Height`: lines in the frame buffer.
    pub height: u32,
}

impl GameSpec {
    /// ALE drives a game with paddles when either port holds paddles.
    pub const fn uses_paddles(&self) -> bool {
        matches!(self.left_controller, ControllerKind::Paddles)
            || matches!(self.right_controller, ControllerKind::Paddles)
    }

    /// The default mode (ALE: the first available one).
    pub const fn default_mode(&self) -> u32 {
        match self.modes.first() {
            Some(m) => *m,
            None => 0,
        }
    }
}

/// Parses 32 hex digits at compile time (a malformed constant fails the build).
pub(crate) const fn md5_from_hex(hex: &str) -> [u8; 16] {
    const fn nibble(c: u8) -> u8 {
        match c {
            b'0'..=b'9' => c - b'0',
            b'a'..=b'f' => c - b'a' + 10,
            _ => panic!("md5 constant must be lowercase hex"),
        }
    }
    let b = hex.as_bytes();
    assert!(b.len() == 32, "md5 constant must have 32 digits");
    let mut out = [0u8; 16];
    let mut i = 0;
    while i < 16 {
        out[i] = (nibble(b[2 * i]) << 4) | nibble(b[2 * i + 1]);
        i += 1;
    }
    out
}

/// Default Stella display properties (`Display.YStart`, `Display.Height`).
pub(crate) const DEFAULT_Y_START: u32 = 34;
pub(crate) const DEFAULT_HEIGHT: u32 = 210;

/// What a game's rules made of the last stepped frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Outcome {
    pub reward: i32,
    pub terminal: bool,
    /// Lives shown by the game (0 for games ALE reports no lives for).
    pub lives: i32,
}

/// The per-frame rules every game implements (ALE's `RomSettings` virtuals).
pub trait GameRules {
    /// Back to the start of an episode (`RomSettings::reset`).
    fn reset(&mut self);
    /// Reads the RAM after one emulated frame (`RomSettings::step`).
    fn step(&mut self, ram: &Ram);
    /// The reward, end and lives the last step found.
    fn outcome(&self) -> Outcome;
    /// The reward of the last stepped frame (`getReward`).
    fn reward(&self) -> i32 {
        self.outcome().reward
    }
    /// Whether the game has ended (`isTerminal`).
    fn is_terminal(&self) -> bool {
        self.outcome().terminal
    }
    /// Lives left (`lives`): none once the game has ended.
    fn lives(&self) -> i32 {
        let o = self.outcome();
        if o.terminal { 0 } else { o.lives }
    }
}

/// One of the seven supported ALE games, in ALE's table order (`games/Roms.cpp`), or
/// one of our own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Game {
    BeamRider,
    Breakout,
    Enduro,
    Pong,
    Qbert,
    Seaquest,
    SpaceInvaders,
    /// Our own game (`fixtures/roms/catch.asm`); not in ALE's table.
    Catch,
}

/// A ROM matched to a game (see [`Game::identify`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Identified {
    pub game: Game,
    /// False when only the file name matched: ALE then warns "possibly unsupported ROM:
    /// mismatched MD5" and carries on.
    pub md5_matches: bool,
}

impl Game {
    /// Every ALE game, in ALE's table order.
    pub const ALL: [Game; 7] = [
        Game::BeamRider,
        Game::Breakout,
        Game::Enduro,
        Game::Pong,
        Game::Qbert,
        Game::Seaquest,
        Game::SpaceInvaders,
    ];

    /// Our own games, which ALE does not know; identified after ALE's.
    pub const OURS: [Game; 1] = [Game::Catch];

    /// The game's static facts.
    pub const fn spec(self) -> &'static GameSpec {
        match self {
            Game::BeamRider => &beam_rider::SPEC,
            Game::Breakout => &breakout::SPEC,
            Game::Enduro => &enduro::SPEC,
            Game::Pong => &pong::SPEC,
            Game::Qbert => &qbert::SPEC,
            Game::Seaquest => &seaquest::SPEC,
            Game::SpaceInvaders => &space_invaders::SPEC,
            Game::Catch => &catch::SPEC,
        }
    }

    /// ALE's ROM name: `"beam_rider"`, `"space_invaders"`, ...
    pub const fn name(self) -> &'static str {
        self.spec().name
    }

    /// The game with ALE ROM name (or, for ours, name) `name` (ASCII case ignored).
    pub fn from_name(name: &str) -> Option<Game> {
        Game::ALL
            .into_iter()
            .chain(Game::OURS)
            .find(|g| g.name().eq_ignore_ascii_case(name))
    }

    /// Which game a ROM is, as ale-py 0.12.1 decides (`buildRomRLWrapper`): ALE walks its
    /// table in order and takes the first game whose MD5 equals the ROM's *or* whose name
    /// equals the lower-cased stem of the ROM's file name (the name without its last
    /// extension: `"Pong"` for `Pong.bin`). The MD5 is then compared once more to decide
    /// whether to warn.
    ///
    /// Only these seven games are known here, so a ROM that ALE would match to an earlier
    /// entry of its full table (another game's MD5 under one of these names) is matched
    /// by name instead. Our own games come after ALE's table: under an ALE game's name
    /// their ROM is that game, as in ALE.
    pub fn identify(file_stem: &str, md5: &[u8; 16]) -> Option<Identified> {
        Game::ALL
            .into_iter()
            .chain(Game::OURS)
            .find(|g| g.spec().md5 == *md5 || g.name().eq_ignore_ascii_case(file_stem))
            .map(|game| Identified {
                game,
                md5_matches: game.spec().md5 == *md5,
            })
    }

    /// Fresh per-episode state for this game (as ALE's constructor leaves it).
    pub fn rules(self) -> Rules {
        match self {
            Game::BeamRider => Rules::BeamRider(beam_rider::BeamRider::new()),
            Game::Breakout => Rules::Breakout(breakout::Breakout::new()),
            Game::Enduro => Rules::Enduro(enduro::Enduro::new()),
            Game::Pong => Rules::Pong(pong::Pong::new()),
            Game::Qbert => Rules::Qbert(qbert::Qbert::new()),
            Game::Seaquest => Rules::Seaquest(seaquest::Seaquest::new()),
            Game::SpaceInvaders => Rules::SpaceInvaders(space_invaders::SpaceInvaders::new()),
            Game::Catch => Rules::Catch(catch::Catch::new()),
        }
    }
}

impl fmt::Display for Game {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The per-episode state of whichever game is loaded (static dispatch over the games).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Rules {
    BeamRider(beam_rider::BeamRider),
    Breakout(breakout::Breakout),
    Enduro(enduro::Enduro),
    Pong(pong::Pong),
    Qbert(qbert::Qbert),
    Seaquest(seaquest::Seaquest),
    SpaceInvaders(space_invaders::SpaceInvaders),
    Catch(catch::Catch),
}

macro_rules! each_rules {
    ($self:expr, $r:ident => $body:expr) => {
        match $self {
            Rules::BeamRider($r) => $body,
            Rules::Breakout($r) => $body,
            Rules::Enduro($r) => $body,
            Rules::Pong($r) => $body,
            Rules::Qbert($r) => $body,
            Rules::Seaquest($r) => $body,
            Rules::SpaceInvaders($r) => $body,
            Rules::Catch($r) => $body,
        }
    };
}

impl Rules {
    /// Which game these rules are for.
    pub fn game(&self) -> Game {
        match self {
            Rules::BeamRider(_) => Game::BeamRider,
            Rules::Breakout(_) => Game::Breakout,
            Rules::Enduro(_) => Game::Enduro,
            Rules::Pong(_) => Game::Pong,
            Rules::Qbert(_) => Game::Qbert,
            Rules::Seaquest(_) => Game::Seaquest,
            Rules::SpaceInvaders(_) => Game::SpaceInvaders,
            Rules::Catch(_) => Game::Catch,
        }
    }
}

impl GameRules for Rules {
    fn reset(&mut self) {
        each_rules!(self, r => r.reset())
    }
    fn step(&mut self, ram: &Ram) {
        each_rules!(self, r => r.step(ram))
    }
    fn outcome(&self) -> Outcome {
        each_rules!(self, r => r.outcome())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(actions: &[Action]) -> Vec<u8> {
        actions.iter().map(|a| a.id()).collect()
    }

    #[test]
    fn minimal_action_sets_match_ale_py() {
        // `[a.value for a in ALEInterface.getMinimalActionSet()]` after loadROM, ale-py
        // 0.12.1 with the ROMs it ships.
        let expected: [(Game, &[u8]); 7] = [
            (Game::BeamRider, &[0, 1, 2, 3, 4, 6, 7, 11, 12]),
            (Game::Breakout, &[0, 1, 3, 4]),
            (Game::Enduro, &[0, 1, 3, 4, 5, 8, 9, 11, 12]),
            (Game::Pong, &[0, 1, 3, 4, 11, 12]),
            (Game::Qbert, &[0, 1, 2, 3, 4, 5]),
            (
                Game::Seaquest,
                &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
            ),
            (Game::SpaceInvaders, &[0, 1, 3, 4, 11, 12]),
        ];
        for (game, set) in expected {
            assert_eq!(ids(game.spec().minimal_actions), set, "{game}");
        }
    }

    #[test]
    fn modes_difficulties_and_lives_match_ale_py() {
        // getAvailableModes / getAvailableDifficulties / lives() right after loadROM,
        // ale-py 0.12.1.
        let expected: [(Game, &[u32], &[u32], i32); 7] = [
            (Game::BeamRider, &[0], &[0, 1], 3),
            (
                Game::Breakout,
                &[0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44],
                &[0, 1],
                5,
            ),
            (Game::Enduro, &[0], &[0], 0),
            (Game::Pong, &[0, 1], &[0, 1, 2, 3], 0),
            (Game::Qbert, &[0], &[0, 1], 4),
            (Game::Seaquest, &[0], &[0, 1], 4),
            (
                Game::SpaceInvaders,
                &(0..16).collect::<Vec<_>>(),
                &[0, 1],
                3,
            ),
        ];
        for (game, modes, diffs, lives) in expected {
            let spec = game.spec();
            assert_eq!(spec.modes, modes, "{game}");
            assert_eq!(spec.difficulties, diffs, "{game}");
            assert_eq!(spec.default_mode(), 0, "{game}");
            // Fresh rules report ALE's initial lives (before any frame is stepped).
            assert_eq!(game.rules().lives(), lives, "{game}");
        }
    }

    #[test]
    fn md5s_are_those_of_ale_py_roms() {
        // hashlib.md5 of ale_py/roms/<name>.bin, ale-py 0.12.1.
        let expected = [
            (Game::BeamRider, "79ab4123a83dc11d468fb2108ea09e2e"),
            (Game::Breakout, "f34f08e5eb96e500e851a80be3277a56"),
            (Game::Enduro, "94b92a882f6dbaa6993a46e2dcc58402"),
            (Game::Pong, "60e0ea3cbe0913d39803477945e9e5ec"),
            (Game::Qbert, "484b0076816a104875e00467d431c2d2"),
            (Game::Seaquest, "240bfbac5163af4df5ae713985386f92"),
            (Game::SpaceInvaders, "72ffbef6504b75e69ee1045af9075f66"),
        ];
        for (game, hex) in expected {
            assert_eq!(game.spec().md5_hex, hex);
            assert_eq!(game.spec().md5, md5_from_hex(hex));
        }
        assert_eq!(Game::Pong.spec().md5[0], 0x60);
        assert_eq!(Game::Pong.spec().md5[15], 0xec);
    }

    #[test]
    fn identification_follows_build_rom_rl_wrapper() {
        let pong = Game::Pong.spec().md5;
        let unknown = [0u8; 16];
        assert_eq!(
            Game::identify("whatever", &pong),
            Some(Identified {
                game: Game::Pong,
                md5_matches: true
            })
        );
        assert_eq!(
            Game::identify("Space_Invaders", &unknown),
            Some(Identified {
                game: Game::SpaceInvaders,
                md5_matches: false
            })
        );
        // Table order decides: Breakout's MD5 under Pong's name is Breakout.
        let breakout = Game::Breakout.spec().md5;
        assert_eq!(
            Game::identify("pong", &breakout).map(|i| i.game),
            Some(Game::Breakout)
        );
        assert_eq!(Game::identify("tetris", &unknown), None);
        assert_eq!(Game::from_name("QBERT"), Some(Game::Qbert));
        assert_eq!(Game::from_name("q*bert"), None);
    }

    #[test]
    fn controllers_and_display_properties() {
        for game in Game::ALL {
            let spec = game.spec();
            let paddles = matches!(game, Game::Breakout | Game::Pong);
            assert_eq!(spec.uses_paddles(), paddles, "{game}");
            assert_eq!(spec.height, 210);
            let y = if game == Game::Qbert { 40 } else { 34 };
            assert_eq!(spec.y_start, y, "{game}");
        }
        assert!(Game::Pong.spec().swap_paddles);
        assert_eq!(Game::Pong.spec().right_controller, ControllerKind::Paddles);
        assert_eq!(
            Game::Breakout.spec().right_controller,
            ControllerKind::Joystick
        );
    }

    #[test]
    fn decimal_helpers() {
        let mut ram = [0u8; RAM_SIZE];
        ram[0x3A] = 0x56; // address 0xBA
        ram[0x39] = 0x34; // 0xB9
        ram[0x38] = 0x12; // 0xB8
        assert_eq!(decimal_byte(&ram, 0xBA), 56);
        assert_eq!(decimal_byte(&ram, 0x3A), 56);
        assert_eq!(decimal_2(&ram, 0xBA, 0xB9), 3456);
        assert_eq!(decimal_3(&ram, 0xBA, 0xB9, 0xB8), 123_456);
        // Non-decimal nibbles count as 10..15, as in ALE.
        ram[0] = 0xFA;
        assert_eq!(decimal_byte(&ram, 0x80), 160);
    }
}
