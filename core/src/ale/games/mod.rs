//! Every single-player game of ALE 0.12.1 that ale-py 0.12.1 ships (104 ROMs), with ALE's
//! rules for each, and Catch, a game of our own that ALE does not know ([`catch`]).
//!
//! A game is data plus its quirks. Each file holds one [`GameSpec`]:
//!
//! - **facts** ALE and Stella hold about the ROM: ALE's ROM name and MD5, the minimal
//!   action set (`getMinimalActionSet`), actions ALE refuses (`isLegal`), the inputs
//!   played after every reset (`getStartingActions`), the modes and difficulties, and the
//!   cartridge properties from Stella's table that the console needs (controllers, port
//!   and paddle swaps, difficulty switches, first displayed line and height, HMOVE
//!   blanks);
//! - **rules**: the [`State`] a fresh episode starts from (`RomSettings::reset`) and a
//!   `step` function that reads the RAM after every emulated frame and updates score,
//!   reward, terminal flag and lives, as ALE's `RomSettings::step` does. Most games only
//!   read a BCD score at a few addresses ([`Memory::bcd3`] and friends) and hand it to
//!   [`State::score_to`], which makes the reward the score difference;
//! - **mode selection** ([`ModeSelect`]): nothing (mode 0 only), the common "press
//!   SELECT until a RAM byte shows the mode, then RESET" ([`ModeSelect::ram`]), or a
//!   game's own procedure written against [`ModeSwitch`].
//!
//! Adding a game: a file `name.rs` with `pub const SPEC: GameSpec = GameSpec { ...,
//! ..GameSpec::BASE }` and its `step`; one line `name => Variant` in the `games!` list
//! below (in ALE's table order, `games/Roms.cpp`, which decides identification); golden
//! fixtures with `fixtures/ale/make_fixtures.py --games name` and a test line in
//! `tests/ale_parity.rs`. The facts come from ALE's `src/ale/games/supported/*.cpp` and
//! Stella's property table; the code is ours.

use core::fmt;

use super::action::Action;
use super::machine::RAM_SIZE;
use crate::emu::controllers::ControllerKind;

/// What a game's rules see: the 128 RAM bytes (index 0 is address 0x80).
pub type Ram = [u8; RAM_SIZE];

/// The memory a game's rules read after a frame: RIOT RAM and, for cartridges with
/// extra RAM (Superchip), that RAM's read port.
#[derive(Clone, Copy)]
pub struct Memory<'a> {
    ram: &'a Ram,
    cart_ram: Option<&'a [u8; 128]>,
}

impl<'a> Memory<'a> {
    pub fn new(ram: &'a Ram, cart_ram: Option<&'a [u8; 128]>) -> Self {
        Memory { ram, cart_ram }
    }

    /// A RAM byte as ALE's `readRam` reads it: the address is taken modulo 128, so both
    /// 0x00..0x7F and the CPU's view 0x80..0xFF work.
    #[inline]
    pub fn byte(&self, addr: u8) -> u8 {
        self.ram[usize::from(addr & 0x7F)]
    }

    /// [`Memory::byte`] widened.
    #[inline]
    pub fn int(&self, addr: u8) -> i32 {
        i32::from(self.byte(addr))
    }

    /// ALE's `readMappedRam` for the cartridge RAM's read port ($x080-$x0FF): the byte
    /// of the cartridge RAM at `addr & 0x7F`; 0 when the cartridge has none (or `addr`
    /// is elsewhere).
    pub fn cart(&self, addr: u16) -> i32 {
        match self.cart_ram {
            Some(r) if addr & 0x1F80 == 0x1080 => i32::from(r[usize::from(addr & 0x7F)]),
            _ => 0,
        }
    }

    /// Two decimal digits packed in one byte (high nibble tens, low nibble units), as
    /// ALE's one-byte `getDecimalScore`. Nibbles above 9 are not rejected: they count as
    /// 10..15, exactly as in ALE.
    #[inline]
    pub fn bcd(&self, addr: u8) -> i32 {
        let v = self.byte(addr);
        i32::from(v >> 4) * 10 + i32::from(v & 0x0F)
    }

    /// Four digits in two bytes, `lo` holding the two lowest (two-index `getDecimalScore`).
    #[inline]
    pub fn bcd2(&self, lo: u8, hi: u8) -> i32 {
        self.bcd(lo) + 100 * self.bcd(hi)
    }

    /// Six digits in three bytes, lowest first (three-index `getDecimalScore`).
    #[inline]
    pub fn bcd3(&self, lo: u8, mid: u8, hi: u8) -> i32 {
        self.bcd2(lo, mid) + 10_000 * self.bcd(hi)
    }

    /// A score kept one digit per byte in the low nibble, lowest digit first, where the
    /// value 0xA is a blank shown for a leading zero (Defender, Road Runner, Star Gunner).
    pub fn blank_digits(&self, first: u8, count: u8, step: u8) -> i32 {
        let mut score = 0;
        let mut scale = 1;
        for k in 0..count {
            let d = self.byte(first.wrapping_add(k * step)) & 0x0F;
            score += scale * if d == 0x0A { 0 } else { i32::from(d) };
            scale *= 10;
        }
        score
    }
}

/// The per-episode state of a game's rules. `score`, `reward`, `terminal` and `lives`
/// mean what they mean in ALE; `started` and `memo` are scratch a game's `step` keeps
/// between frames (each game names its slots).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct State {
    pub score: i32,
    pub reward: i32,
    pub terminal: bool,
    pub lives: i32,
    pub started: bool,
    pub memo: [i32; 6],
}

impl State {
    /// Everything zero, as most games' `reset` leaves it.
    pub const ZERO: State = State {
        score: 0,
        reward: 0,
        terminal: false,
        lives: 0,
        started: false,
        memo: [0; 6],
    };

    /// A fresh episode with `lives` lives.
    pub const fn lives(lives: i32) -> State {
        State {
            lives,
            ..State::ZERO
        }
    }

    /// The score is now `score`: the reward is the difference to the previous one.
    #[inline]
    pub fn score_to(&mut self, score: i32) {
        self.reward = score - self.score;
        self.score = score;
    }
}

/// What [`Rules::lives`] reports once the game has ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LivesAtEnd {
    /// 0 (`isTerminal() ? 0 : m_lives`, and ALE's default `lives()`).
    Zero,
    /// Whatever the rules last counted (`return m_lives`).
    Kept,
}

/// One input of a game's starting actions: a player-A action, or ALE's `RESET`
/// pseudo-action (the console's RESET switch).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    Player(Action),
    ResetSwitch,
}

/// The mode switch gave up: the game never showed the requested mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stuck;

/// What a game's `setMode` may do to the environment (ALE's `StellaEnvironmentWrapper`).
/// Every call counts towards a bound, past which it returns [`Stuck`] (ALE would loop
/// for ever), so a selection loop always ends.
pub trait ModeSwitch {
    /// The memory as the rules see it.
    fn memory(&self) -> Memory<'_>;
    /// `pressSelect(frames)`: SELECT held `frames` frames, then one released frame
    /// (stepped and counted).
    fn press_select(&mut self, frames: u32) -> Result<(), Stuck>;
    /// `act(action)`: a full `act` with the environment's frame skip and sticky actions.
    fn act(&mut self, action: Action) -> Result<(), Stuck>;
    /// `softReset`: RESET held 4 frames.
    fn soft_reset(&mut self);
    /// The next number of the environment's generator (`getEnvironmentRNG().next()`).
    fn next_random(&mut self) -> u32;
    /// The rules' state (some games set lives or flags while selecting).
    fn state(&mut self) -> &mut State;
}

/// A game's own mode selection: `(environment, mode)`.
pub type SelectFn = fn(&mut dyn ModeSwitch, u32) -> Result<(), Stuck>;

/// How a game's mode is chosen (ALE's per-game `setMode`).
#[derive(Clone, Copy, Debug)]
pub enum ModeSelect {
    /// Mode 0 only; nothing is pressed (ALE's base `setMode`).
    None,
    /// Press SELECT (`frames` held per press) until the RAM byte at `addr` equals
    /// `scale * mode + offset`, then soft-reset (also when no press was needed).
    Ram {
        addr: u8,
        frames: u32,
        scale: u32,
        offset: u32,
    },
    /// The game's own procedure.
    Custom(SelectFn),
}

impl ModeSelect {
    /// The common case: the byte at `addr` holds the mode number itself.
    pub const fn ram(addr: u8, frames: u32) -> ModeSelect {
        ModeSelect::Ram {
            addr,
            frames,
            scale: 1,
            offset: 0,
        }
    }

    /// Runs the selection of `mode`.
    pub fn run(self, env: &mut dyn ModeSwitch, mode: u32) -> Result<(), Stuck> {
        match self {
            ModeSelect::None => Ok(()),
            ModeSelect::Ram {
                addr,
                frames,
                scale,
                offset,
            } => {
                press_until(env, frames, |m| {
                    u32::from(m.byte(addr)) == scale * mode + offset
                })?;
                env.soft_reset();
                Ok(())
            }
            ModeSelect::Custom(f) => f(env, mode),
        }
    }
}

/// Presses SELECT (`frames` held each time) until `done` holds; checks first.
pub fn press_until(
    env: &mut dyn ModeSwitch,
    frames: u32,
    done: impl Fn(&Memory) -> bool,
) -> Result<(), Stuck> {
    while !done(&env.memory()) {
        env.press_select(frames)?;
    }
    Ok(())
}

/// One game's static facts and rules.
#[derive(Clone, Copy, Debug)]
pub struct GameSpec {
    /// ALE's ROM name (`RomSettings::rom`), also the ROM file's stem.
    pub name: &'static str,
    /// MD5 of the supported ROM (`RomSettings::md5`), lowercase hex.
    pub md5_hex: &'static str,
    /// `getMinimalActionSet`: ascending ids, as ALE scans 0..17.
    pub minimal_actions: &'static [Action],
    /// Actions `isLegal` refuses: played as NOOP by `act`.
    pub illegal_actions: &'static [Action],
    /// `getStartingActions`, run-length coded: each input for that many frames, after
    /// the last soft reset.
    pub starting_actions: &'static [(Input, u32)],
    /// `getAvailableModes`; the first is the default (`getDefaultMode`).
    pub modes: &'static [u32],
    /// `getAvailableDifficulties`.
    pub difficulties: &'static [u32],
    /// How a mode is selected.
    pub mode_select: ModeSelect,
    /// Stella property `Controller.Left`.
    pub left_controller: ControllerKind,
    /// Stella property `Controller.Right`.
    pub right_controller: ControllerKind,
    /// Stella property `Controller.SwapPaddles`.
    pub swap_paddles: bool,
    /// Stella property `Console.SwapPorts`.
    pub swap_ports: bool,
    /// Stella properties `Console.LeftDifficulty` / `RightDifficulty` = A (the switches'
    /// position until the environment first sets them).
    pub left_difficulty_a: bool,
    pub right_difficulty_a: bool,
    /// Stella property `Display.YStart`: the first scanline in the frame buffer.
    pub y_start: u32,
    /// Stella property `Display.Height`: lines in the frame buffer (250 replaces 210
    /// when the console detects a PAL ROM, as Stella does).
    pub height: u32,
    /// Stella property `Emulation.HmoveBlanks`.
    pub hmove_blanks: bool,
    /// The paddles' highest resistance (ALE's `paddle_max`, which two games change in
    /// `modifyEnvironmentSettings`).
    pub paddle_max: i32,
    /// The state `RomSettings::reset` leaves.
    pub initial: State,
    /// `RomSettings::step`.
    pub step: fn(&mut State, &Memory),
    /// What `lives()` says after the end.
    pub lives_at_end: LivesAtEnd,
}

fn no_rules(_: &mut State, _: &Memory) {}

impl GameSpec {
    /// Stella's and ALE's defaults; a game's SPEC overrides what differs.
    pub const BASE: GameSpec = GameSpec {
        name: "",
        md5_hex: "00000000000000000000000000000000",
        minimal_actions: &[],
        illegal_actions: &[],
        starting_actions: &[],
        modes: &[0],
        difficulties: &[0],
        mode_select: ModeSelect::None,
        left_controller: ControllerKind::Joystick,
        right_controller: ControllerKind::Joystick,
        swap_paddles: false,
        swap_ports: false,
        left_difficulty_a: false,
        right_difficulty_a: false,
        y_start: DEFAULT_Y_START,
        height: DEFAULT_HEIGHT,
        hmove_blanks: true,
        paddle_max: crate::ale::env::PADDLE_MAX,
        initial: State::lives(1),
        step: no_rules,
        lives_at_end: LivesAtEnd::Zero,
    };

    /// The supported ROM's MD5 as bytes.
    pub const fn md5(&self) -> [u8; 16] {
        md5_from_hex(self.md5_hex)
    }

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

    /// The default difficulty: ALE's state starts at 0 whatever the game offers (only
    /// Backgammon, whose one difficulty is 3, offers no 0).
    pub const fn default_difficulty(&self) -> u32 {
        0
    }

    /// Frames of starting actions.
    pub fn starting_frames(&self) -> u32 {
        self.starting_actions.iter().map(|&(_, n)| n).sum()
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

/// The actions with these ids (for the SPEC tables; an id above 17 fails the build).
pub const fn actions<const N: usize>(ids: [u8; N]) -> [Action; N] {
    let mut out = [Action::Noop; N];
    let mut i = 0;
    while i < N {
        out[i] = Action::ALL[ids[i] as usize];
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
    /// Lives as `lives()` reports them.
    pub lives: i32,
}

/// What the game modules share.
mod prelude {
    pub use super::{
        GameSpec, Input, LivesAtEnd, Memory, ModeSelect, ModeSwitch, State, Stuck, actions,
        press_until,
    };
    pub use crate::ale::action::Action;
    pub use crate::emu::controllers::ControllerKind;
}

/// The game list: module and `Game` variant, in ALE's table order, then ours.
macro_rules! games {
    ($($module:ident => $variant:ident,)* ; $($own:ident => $own_variant:ident,)*) => {
        $(pub mod $module;)*
        $(pub mod $own;)*

        /// One of the supported ALE games, in ALE's table order (`games/Roms.cpp`), or one
        /// of our own.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[cfg_attr(feature = "defmt", derive(defmt::Format))]
        pub enum Game {
            $($variant,)*
            $($own_variant,)*
        }

        impl Game {
            /// Every ALE game, in ALE's table order.
            pub const ALL: &'static [Game] = &[$(Game::$variant,)*];

            /// Our own games, which ALE does not know; identified after ALE's.
            pub const OURS: &'static [Game] = &[$(Game::$own_variant,)*];

            /// The game's facts and rules.
            pub const fn spec(self) -> &'static GameSpec {
                match self {
                    $(Game::$variant => &$module::SPEC,)*
                    $(Game::$own_variant => &$own::SPEC,)*
                }
            }
        }
    };
}

games! {
    adventure => Adventure,
    air_raid => AirRaid,
    alien => Alien,
    amidar => Amidar,
    assault => Assault,
    asterix => Asterix,
    asteroids => Asteroids,
    atlantis => Atlantis,
    atlantis2 => Atlantis2,
    backgammon => Backgammon,
    bank_heist => BankHeist,
    basic_math => BasicMath,
    battle_zone => BattleZone,
    beam_rider => BeamRider,
    berzerk => Berzerk,
    blackjack => Blackjack,
    bowling => Bowling,
    boxing => Boxing,
    breakout => Breakout,
    carnival => Carnival,
    casino => Casino,
    centipede => Centipede,
    chopper_command => ChopperCommand,
    crazy_climber => CrazyClimber,
    crossbow => Crossbow,
    darkchambers => Darkchambers,
    defender => Defender,
    demon_attack => DemonAttack,
    donkey_kong => DonkeyKong,
    double_dunk => DoubleDunk,
    earthworld => Earthworld,
    elevator_action => ElevatorAction,
    enduro => Enduro,
    entombed => Entombed,
    et => Et,
    fishing_derby => FishingDerby,
    flag_capture => FlagCapture,
    freeway => Freeway,
    frogger => Frogger,
    frostbite => Frostbite,
    galaxian => Galaxian,
    gopher => Gopher,
    gravitar => Gravitar,
    hangman => Hangman,
    haunted_house => HauntedHouse,
    hero => Hero,
    human_cannonball => HumanCannonball,
    ice_hockey => IceHockey,
    jamesbond => Jamesbond,
    journey_escape => JourneyEscape,
    kaboom => Kaboom,
    kangaroo => Kangaroo,
    keystone_kapers => KeystoneKapers,
    king_kong => KingKong,
    klax => Klax,
    koolaid => Koolaid,
    krull => Krull,
    kung_fu_master => KungFuMaster,
    laser_gates => LaserGates,
    lost_luggage => LostLuggage,
    mario_bros => MarioBros,
    miniature_golf => MiniatureGolf,
    montezuma_revenge => MontezumaRevenge,
    mr_do => MrDo,
    ms_pacman => MsPacman,
    name_this_game => NameThisGame,
    othello => Othello,
    pacman => Pacman,
    phoenix => Phoenix,
    pitfall => Pitfall,
    pitfall2 => Pitfall2,
    pong => Pong,
    pooyan => Pooyan,
    private_eye => PrivateEye,
    qbert => Qbert,
    riverraid => Riverraid,
    road_runner => RoadRunner,
    robotank => Robotank,
    seaquest => Seaquest,
    sir_lancelot => SirLancelot,
    skiing => Skiing,
    solaris => Solaris,
    space_invaders => SpaceInvaders,
    space_war => SpaceWar,
    star_gunner => StarGunner,
    superman => Superman,
    surround => Surround,
    tennis => Tennis,
    tetris => Tetris,
    tic_tac_toe_3d => TicTacToe3d,
    time_pilot => TimePilot,
    trondead => Trondead,
    turmoil => Turmoil,
    tutankham => Tutankham,
    up_n_down => UpNDown,
    venture => Venture,
    video_checkers => VideoCheckers,
    video_chess => VideoChess,
    video_cube => VideoCube,
    video_pinball => VideoPinball,
    wizard_of_wor => WizardOfWor,
    word_zapper => WordZapper,
    yars_revenge => YarsRevenge,
    zaxxon => Zaxxon,
    ;
    catch => Catch,
}

/// ROMs ale-py ships that ALE only plays with two or more players (ale-py's
/// `MultiAgentEnv`): they are not single-player games, so they are not here.
pub const MULTI_AGENT_ONLY: [&str; 4] = ["combat", "joust", "maze_craze", "warlords"];

/// A ROM matched to a game (see [`Game::identify`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Identified {
    pub game: Game,
    /// False when only the file name matched: ALE then warns "possibly unsupported ROM:
    /// mismatched MD5" and carries on.
    pub md5_matches: bool,
}

impl Game {
    /// ALE's ROM name: `"beam_rider"`, `"space_invaders"`, ...
    pub const fn name(self) -> &'static str {
        self.spec().name
    }

    /// Every game this crate runs: ALE's, then ours.
    pub fn every() -> impl Iterator<Item = Game> {
        Game::ALL.iter().chain(Game::OURS).copied()
    }

    /// The game a name stands for, ASCII case ignored: ale-py's ROM name
    /// (`montezuma_revenge`, or ours, `catch`) or a Gymnasium id
    /// (`ALE/MontezumaRevenge-v5`, `PongNoFrameskip-v4`, `SpaceInvaders-ram-v4`,
    /// `BreakoutDeterministic-v4`): the id's `ALE/` prefix, `-vN` version, `-ram`
    /// observation and `NoFrameskip`/`Deterministic` suffix are dropped and what is
    /// left is compared with the ROM name without its underscores.
    pub fn from_name(name: &str) -> Option<Game> {
        if let Some(g) = Game::every().find(|g| g.name().eq_ignore_ascii_case(name)) {
            return Some(g);
        }
        let id = match name.get(..4) {
            Some(p) if p.eq_ignore_ascii_case("ALE/") => &name[4..],
            _ => name,
        };
        let id = match id.rfind("-v") {
            Some(at) if at + 2 < id.len() && id[at + 2..].bytes().all(|b| b.is_ascii_digit()) => {
                &id[..at]
            }
            _ => id,
        };
        let id = id.strip_suffix("-ram").unwrap_or(id);
        let id = strip_suffix_ignore_case(id, "NoFrameskip")
            .or_else(|| strip_suffix_ignore_case(id, "Deterministic"))
            .unwrap_or(id);
        if id.is_empty() || id.contains('_') {
            return None;
        }
        Game::every().find(|g| {
            let mut stem = g.name().bytes().filter(|&b| b != b'_');
            let mut other = id.bytes();
            loop {
                match (stem.next(), other.next()) {
                    (None, None) => return true,
                    (Some(a), Some(b)) if a.eq_ignore_ascii_case(&b) => {}
                    _ => return false,
                }
            }
        })
    }

    /// Which game a ROM is, as ale-py 0.12.1 decides (`buildRomRLWrapper`): ALE walks its
    /// table in order and takes the first game whose MD5 equals the ROM's *or* whose name
    /// equals the lower-cased stem of the ROM's file name (the name without its last
    /// extension: `"Pong"` for `Pong.bin`). The MD5 is then compared once more to decide
    /// whether to warn. Our own games come after ALE's table: under an ALE game's name
    /// their ROM is that game, as in ALE.
    pub fn identify(file_stem: &str, md5: &[u8; 16]) -> Option<Identified> {
        Game::every()
            .find(|g| g.spec().md5() == *md5 || g.name().eq_ignore_ascii_case(file_stem))
            .map(|game| Identified {
                game,
                md5_matches: game.spec().md5() == *md5,
            })
    }

    /// Fresh per-episode state for this game (as ALE's constructor leaves it).
    pub fn rules(self) -> Rules {
        Rules {
            game: self,
            state: self.spec().initial,
        }
    }
}

fn strip_suffix_ignore_case<'a>(s: &'a str, suffix: &str) -> Option<&'a str> {
    let cut = s.len().checked_sub(suffix.len())?;
    (s.is_char_boundary(cut) && s[cut..].eq_ignore_ascii_case(suffix)).then(|| &s[..cut])
}

impl fmt::Display for Game {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The per-episode state of whichever game is loaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rules {
    game: Game,
    state: State,
}

impl Rules {
    /// Which game these rules are for.
    pub fn game(&self) -> Game {
        self.game
    }

    /// Back to the start of an episode (`RomSettings::reset`).
    pub fn reset(&mut self) {
        self.state = self.game.spec().initial;
    }

    /// Reads the memory after one emulated frame (`RomSettings::step`).
    #[inline]
    pub fn step(&mut self, memory: &Memory) {
        (self.game.spec().step)(&mut self.state, memory);
    }

    /// [`Rules::step`] on RAM alone.
    pub fn step_ram(&mut self, ram: &Ram) {
        self.step(&Memory::new(ram, None));
    }

    /// The state, for a game's mode selection.
    pub fn state_mut(&mut self) -> &mut State {
        &mut self.state
    }

    /// The reward of the last stepped frame (`getReward`).
    pub fn reward(&self) -> i32 {
        self.state.reward
    }

    /// Whether the game has ended (`isTerminal`).
    pub fn is_terminal(&self) -> bool {
        self.state.terminal
    }

    /// Lives left (`lives()`).
    pub fn lives(&self) -> i32 {
        match self.game.spec().lives_at_end {
            LivesAtEnd::Zero if self.state.terminal => 0,
            _ => self.state.lives,
        }
    }

    /// Reward, end and lives together.
    pub fn outcome(&self) -> Outcome {
        Outcome {
            reward: self.reward(),
            terminal: self.is_terminal(),
            lives: self.lives(),
        }
    }
}

#[cfg(test)]
mod tests;
