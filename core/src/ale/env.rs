//! ALE's `StellaEnvironment` and `ALEInterface` for one player: reset protocol, frame
//! skip, sticky actions, terminal and truncation, lives, frame counters.
//!
//! Everything here is driven through [`Machine`]; see the [module docs](super) for the
//! protocol step by step.

use core::fmt;

use crate::emu::event::{EventType, Events};
use crate::util::rng::Mt19937;

use super::action::Action;
use super::games::{Game, Input, Memory, ModeSwitch, Rules, State, Stuck};
use super::machine::{Machine, RAM_SIZE};
use super::screen::{self, SCREEN_PIXELS, SCREEN_RGB_BYTES};

/// No-op frames right after the power-on reset (`noopSteps` in `reset`).
pub const RESET_NOOP_FRAMES: u32 = 60;
/// Frames the RESET switch is held for one soft reset (`m_num_reset_steps`).
pub const SOFT_RESET_FRAMES: u32 = 4;

/// Paddle resistance change per frame while turning (`PADDLE_DELTA`).
pub const PADDLE_DELTA: i32 = 23_000;
/// Lowest paddle resistance (`PADDLE_MIN`).
pub const PADDLE_MIN: i32 = 27_450;
/// Highest paddle resistance (`PADDLE_MAX`).
pub const PADDLE_MAX: i32 = 790_196;
/// Where both paddles are put at every reset: the middle of the range (of the
/// default range; a game with its own `paddle_max` centres on its own range).
pub const PADDLE_CENTRE: i32 = (PADDLE_MIN + PADDLE_MAX) / 2;

/// Upper bound on SELECT presses and `act`s while a game selects its mode. ALE loops
/// until the game shows the mode. Under ale-py 0.12.1 the most any mode needs is a few
/// hundred (Video Cube's cube 50 is 50 RIGHT `act`s after its SELECT presses, Double
/// Dunk's menu some dozens of `act`s), so hitting this bound means the emulation is wrong.
pub const MAX_SELECT_PRESSES: u32 = 4096;

/// ALE's environment settings, with ALE's defaults (`Settings.cxx`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// `frame_skip`: frames per [`Env::act`], the reward summed over them. ALE turns
    /// values below 1 into 1, and so does this environment. Default 1.
    pub frame_skip: u32,
    /// `repeat_action_probability`: each frame, with this probability the previous
    /// frame's action is repeated instead of the new one (sticky actions). Default 0.25.
    /// Kept as `f32`, the type ALE compares with.
    pub repeat_action_probability: f32,
    /// `max_num_frames_per_episode`: truncate once the episode has run this many
    /// frames; 0 means never. Default 0 (ale-py's v5 environments use 108 000).
    pub max_num_frames_per_episode: u32,
    /// `random_seed`: seeds the sticky-action generator (a Mersenne Twister). ALE's
    /// default, -1, seeds from the clock; a `no_std` core has none, so 0 is the default
    /// here. [`ale_py_seed`] gives the value ale-py uses for `reset(seed=...)`.
    pub random_seed: u32,
    /// Game mode for every reset after the first (`setMode`); `None` is the game's
    /// default mode.
    pub mode: Option<u32>,
    /// Difficulty switches (`setDifficulty`): bit 0 sets the left switch to A, bit 1
    /// the right one. `None` is the game's default
    /// ([`GameSpec::default_difficulty`](super::games::GameSpec::default_difficulty):
    /// 0, both B, as ALE's state starts, even for Backgammon, which offers only 3).
    pub difficulty: Option<u32>,
    /// `truncate_on_loss_of_life`: truncate as soon as fewer lives are left than at the
    /// start. Default false.
    pub truncate_on_loss_of_life: bool,
    /// `reward_min`: the reward of one [`Env::act`] is clamped to at least this.
    /// Default `i32::MIN`.
    pub reward_min: i32,
    /// `reward_max`: and to at most this. Default `i32::MAX`.
    pub reward_max: i32,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            frame_skip: 1,
            repeat_action_probability: 0.25,
            max_num_frames_per_episode: 0,
            random_seed: 0,
            mode: None,
            difficulty: None,
            truncate_on_loss_of_life: false,
            reward_min: i32::MIN,
            reward_max: i32::MAX,
        }
    }
}

impl Config {
    /// ale-py 0.12.1's `gymnasium.make("ALE/<Game>-v5")` settings: frame skip 4, sticky
    /// actions 0.25, episodes truncated at 108 000 frames; the seed as ale-py derives it
    /// from `reset(seed=seed)`.
    pub fn ale_py_v5(seed: u64) -> Config {
        Config {
            frame_skip: 4,
            max_num_frames_per_episode: 108_000,
            random_seed: ale_py_seed(seed),
            ..Config::default()
        }
    }
}

/// The `random_seed` ale-py's `AtariEnv.seed_game(seed)` hands ALE: the second word of
/// `numpy.random.SeedSequence(seed).generate_state(2)` (stored as an `int32` and cast
/// back to `uint32` when ALE seeds its generator).
pub fn ale_py_seed(seed: u64) -> u32 {
    seed_sequence_words(seed)[1]
}

/// The first two `uint32` words of numpy's `SeedSequence(seed).generate_state` (pool of
/// four words, no spawn key).
fn seed_sequence_words(seed: u64) -> [u32; 2] {
    const INIT_A: u32 = 0x43b0_d7e5;
    const MULT_A: u32 = 0x931e_8875;
    const INIT_B: u32 = 0x8b51_f9dd;
    const MULT_B: u32 = 0x58f3_8ded;
    const MIX_MULT_L: u32 = 0xca01_f9dd;
    const MIX_MULT_R: u32 = 0x4973_f715;
    const POOL: usize = 4;

    fn hash(value: u32, k: &mut u32) -> u32 {
        let mut v = value ^ *k;
        *k = k.wrapping_mul(MULT_A);
        v = v.wrapping_mul(*k);
        v ^ (v >> 16)
    }
    fn mix(x: u32, y: u32) -> u32 {
        let r = MIX_MULT_L
            .wrapping_mul(x)
            .wrapping_sub(MIX_MULT_R.wrapping_mul(y));
        r ^ (r >> 16)
    }

    // The seed as little-endian 32-bit words; zero is one word.
    let entropy = [seed as u32, (seed >> 32) as u32];
    let n_entropy = if seed >> 32 == 0 { 1 } else { 2 };

    let mut k = INIT_A;
    let mut pool = [0u32; POOL];
    for (i, p) in pool.iter_mut().enumerate() {
        let word = if i < n_entropy { entropy[i] } else { 0 };
        *p = hash(word, &mut k);
    }
    for src in 0..POOL {
        for dst in 0..POOL {
            if src != dst {
                let h = hash(pool[src], &mut k);
                pool[dst] = mix(pool[dst], h);
            }
        }
    }
    // At most two entropy words, so none is left over for a second mixing pass.

    let mut k = INIT_B;
    let mut out = [0u32; 2];
    for (o, &p) in out.iter_mut().zip(pool.iter()) {
        let mut v = p ^ k;
        k = k.wrapping_mul(MULT_B);
        v = v.wrapping_mul(k);
        *o = v ^ (v >> 16);
    }
    out
}

/// Why a configuration or a reset was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum EnvError {
    /// The game has no such mode (ALE: "Invalid game mode requested").
    UnsupportedMode { game: Game, mode: u32 },
    /// The game has no such difficulty (ALE: "Invalid difficulty requested").
    UnsupportedDifficulty { game: Game, difficulty: u32 },
    /// SELECT was pressed [`MAX_SELECT_PRESSES`] times without the game's mode byte
    /// showing the mode (ALE would loop for ever): the emulation is off.
    ModeNotReached { game: Game, mode: u32 },
}

impl fmt::Display for EnvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            EnvError::UnsupportedMode { game, mode } => {
                write!(f, "{game} has no mode {mode}")
            }
            EnvError::UnsupportedDifficulty { game, difficulty } => {
                write!(f, "{game} has no difficulty {difficulty}")
            }
            EnvError::ModeNotReached { game, mode } => write!(
                f,
                "{game}: mode {mode} not reached after {MAX_SELECT_PRESSES} SELECT presses and acts"
            ),
        }
    }
}

impl core::error::Error for EnvError {}

/// One game on one console, as ALE runs it for a single player.
pub struct Env<M: Machine> {
    machine: M,
    game: Game,
    rules: Rules,
    paddles: bool,
    paddle_max: i32,
    frame_skip: u32,
    repeat_action_probability: f32,
    max_num_frames_per_episode: u32,
    truncate_on_loss_of_life: bool,
    reward_min: i32,
    reward_max: i32,
    /// Sticky-action generator (`StellaEnvironment::m_random`).
    rng: Mt19937,
    /// Player A's action applied on the last frame (`m_player_a_action`).
    held: Action,
    left_paddle: i32,
    right_paddle: i32,
    mode: u32,
    difficulty: u32,
    frame_number: u64,
    episode_frame_number: u64,
    /// Lives at construction, for `truncate_on_loss_of_life` (`m_max_lives`).
    max_lives: i32,
    /// SELECT presses and `act`s left in the current mode selection.
    select_budget: u32,
}

impl<M: Machine> Env<M> {
    /// Wraps a freshly built console, as `ALEInterface::loadROM` does once the console
    /// exists: builds the environment, then runs one [`Env::reset`] with the game's
    /// default mode and difficulty 0. Only then are `config.mode` and
    /// `config.difficulty` applied (ale-py's `load_game` calls `setMode` and
    /// `setDifficulty` after `loadROM`), so they take effect from the next reset: call
    /// [`Env::reset`] before the first episode, as ale-py's `AtariEnv.reset()` does.
    pub fn new(machine: M, game: Game, config: Config) -> Result<Self, EnvError> {
        let spec = game.spec();
        if let Some(mode) = config.mode
            && !spec.modes.contains(&mode)
        {
            return Err(EnvError::UnsupportedMode { game, mode });
        }
        if let Some(difficulty) = config.difficulty
            && !spec.difficulties.contains(&difficulty)
        {
            return Err(EnvError::UnsupportedDifficulty { game, difficulty });
        }

        let rules = game.rules();
        let max_lives = rules.lives();
        let mut env = Env {
            machine,
            game,
            rules,
            paddles: spec.uses_paddles(),
            paddle_max: spec.paddle_max,
            frame_skip: config.frame_skip.max(1),
            repeat_action_probability: config.repeat_action_probability,
            max_num_frames_per_episode: config.max_num_frames_per_episode,
            truncate_on_loss_of_life: config.truncate_on_loss_of_life,
            reward_min: config.reward_min,
            reward_max: config.reward_max,
            rng: Mt19937::new(config.random_seed),
            held: Action::Noop,
            left_paddle: PADDLE_CENTRE,
            right_paddle: PADDLE_CENTRE,
            mode: spec.default_mode(),
            difficulty: 0,
            frame_number: 0,
            episode_frame_number: 0,
            max_lives,
            select_budget: 0,
        };
        if env.paddles {
            env.centre_paddles();
        }
        env.reset()?;
        env.mode = config.mode.unwrap_or(env.mode);
        env.difficulty = config.difficulty.unwrap_or(spec.default_difficulty());
        Ok(env)
    }

    /// Starts a new episode (`reset_game`, i.e. `StellaEnvironment::reset`):
    ///
    /// 1. the episode frame counter goes to 0 and both paddles to the centre;
    /// 2. power-on reset of the console ([`Machine::system_reset`]);
    /// 3. [`RESET_NOOP_FRAMES`] frames with nothing pressed;
    /// 4. a soft reset: RESET held for [`SOFT_RESET_FRAMES`] frames;
    /// 5. the game's rules are reset (after the no-ops, so their score is not a reward);
    /// 6. the game's mode selection (for most games SELECT presses, then another soft
    ///    reset; some also `act`);
    /// 7. another soft reset;
    /// 8. the game's starting actions, one frame each.
    ///
    /// None of these frames count in the frame numbers, except the released frame after
    /// each SELECT press and the frames of the selection's `act`s. The held (sticky)
    /// action is NOOP afterwards.
    pub fn reset(&mut self) -> Result<(), EnvError> {
        self.episode_frame_number = 0;
        self.centre_paddles();
        self.machine.system_reset();

        self.emulate(Input::Player(Action::Noop), RESET_NOOP_FRAMES);
        self.soft_reset();
        self.rules.reset();
        self.select_mode()?;
        self.soft_reset();

        for &(input, frames) in self.game.spec().starting_actions {
            for _ in 0..frames {
                self.emulate(input, 1);
            }
        }
        Ok(())
    }

    /// Plays `action` for [`Config::frame_skip`] frames and returns the summed reward,
    /// clamped to `[reward_min, reward_max]` (`ALEInterface::act`). An action the game
    /// refuses (`isLegal`, Lost Luggage's and Skiing's fire actions) is played as NOOP.
    ///
    /// Before every frame two numbers are drawn from the sticky-action generator, one
    /// per player: if player A's draw is at least `repeat_action_probability`, `action`
    /// replaces the held action, otherwise the held action is played again. Player B's
    /// draw is discarded (it is always idle) but keeps the generator in step with ALE.
    /// Once the episode is over (terminal or truncated) frames are no longer emulated and
    /// give 0, though the draws still happen.
    pub fn act(&mut self, action: Action) -> i32 {
        self.act_drawing_last(action, self.frame_skip)
    }

    /// [`Env::act`] for a caller that reads the screen of only the last `drawn` frames
    /// of the frame skip (DQN's phi reads the last one, Nature's max-pool the last two,
    /// a RAM-only agent none): the frames before those are emulated without drawing
    /// their picture, which costs less and changes nothing else (RAM, rewards,
    /// terminals, lives, collisions and the pictures of the drawn frames are ALE's). A
    /// frame that ends the game is always drawn, as it is the last of the `act`. The
    /// screen must not be read after a frame left undrawn (with a frame skip of 1 and
    /// `drawn` 0, until the next drawn frame): it holds no meaningful picture.
    pub fn act_drawing_last(&mut self, action: Action, drawn: u32) -> i32 {
        let p = f64::from(self.repeat_action_probability);
        let mut total: i32 = 0;
        for i in 0..self.frame_skip {
            if self.rng.next_f64() >= p {
                self.held = action;
            }
            let _player_b = self.rng.next_f64();
            let draw = self.frame_skip - i <= drawn;
            total = total.saturating_add(self.step_frame(self.held, draw));
        }
        total.clamp(self.reward_min, self.reward_max.max(self.reward_min))
    }

    /// The game has ended or the episode is truncated (`game_over()`, i.e.
    /// `game_over(with_truncation=True)`).
    pub fn game_over(&self) -> bool {
        self.is_terminal() || self.is_truncated()
    }

    /// The game itself has ended (`game_over(with_truncation=False)`, ale-py's
    /// `terminated`).
    pub fn is_terminal(&self) -> bool {
        self.rules.is_terminal()
    }

    /// The episode is cut short: the frame budget is spent, or (if configured) a life
    /// was lost (`game_truncated()`, ale-py's `truncated`).
    pub fn is_truncated(&self) -> bool {
        let budget = u64::from(self.max_num_frames_per_episode);
        (budget > 0 && self.episode_frame_number >= budget)
            || (self.truncate_on_loss_of_life && self.rules.lives() < self.max_lives)
    }

    /// Lives left (`lives()`).
    pub fn lives(&self) -> i32 {
        self.rules.lives()
    }

    /// Frames played by [`Env::act`] (and SELECT presses) since the environment was
    /// built (`getFrameNumber`).
    pub fn frame_number(&self) -> u64 {
        self.frame_number
    }

    /// Frames played in this episode (`getEpisodeFrameNumber`).
    pub fn episode_frame_number(&self) -> u64 {
        self.episode_frame_number
    }

    /// The game being played.
    pub fn game(&self) -> Game {
        self.game
    }

    /// `getMinimalActionSet`.
    pub fn minimal_action_set(&self) -> &'static [Action] {
        self.game.spec().minimal_actions
    }

    /// `getLegalActionSet`: all 18 actions.
    pub fn legal_action_set(&self) -> &'static [Action] {
        &Action::ALL
    }

    /// The mode the next reset selects (`getMode`).
    pub fn mode(&self) -> u32 {
        self.mode
    }

    /// Chooses the mode for the following resets (`setMode`).
    pub fn set_mode(&mut self, mode: u32) -> Result<(), EnvError> {
        if !self.game.spec().modes.contains(&mode) {
            return Err(EnvError::UnsupportedMode {
                game: self.game,
                mode,
            });
        }
        self.mode = mode;
        Ok(())
    }

    /// The difficulty switches in use (`getDifficulty`).
    pub fn difficulty(&self) -> u32 {
        self.difficulty
    }

    /// Sets the difficulty switches (`setDifficulty`); they move on the next emulated
    /// frame.
    pub fn set_difficulty(&mut self, difficulty: u32) -> Result<(), EnvError> {
        if !self.game.spec().difficulties.contains(&difficulty) {
            return Err(EnvError::UnsupportedDifficulty {
                game: self.game,
                difficulty,
            });
        }
        self.difficulty = difficulty;
        Ok(())
    }

    /// The current screen as palette indices (`getScreen`): `height` rows of 160, the
    /// game's `Display.Height` (210 for most, 250 for PAL ROMs; see
    /// [`Env::screen_height`]).
    pub fn screen(&self) -> &[u8] {
        self.machine.frame_buffer()
    }

    /// Rows of [`Env::screen`] (`getScreenDims` height).
    pub fn screen_height(&self) -> usize {
        self.machine.frame_buffer().len() / screen::SCREEN_WIDTH
    }

    /// The first 210 rows of the screen in grey (`getScreenGrayscale`, cut to NTSC's
    /// height, which is what the preprocessing takes; rows a shorter screen lacks are 0).
    pub fn screen_grayscale(&self, out: &mut [u8; SCREEN_PIXELS]) {
        let rows = self.ntsc_rows();
        screen::grey_into(rows, out);
        out[rows.len()..].fill(screen::grey_of(0));
    }

    /// The first 210 rows of the screen in RGB (`getScreenRGB`, cut as
    /// [`Env::screen_grayscale`]).
    pub fn screen_rgb(&self, out: &mut [u8; SCREEN_RGB_BYTES]) {
        let rows = self.ntsc_rows();
        screen::rgb_into(rows, out);
        for px in out[3 * rows.len()..].chunks_exact_mut(3) {
            px.copy_from_slice(&screen::rgb_of(0));
        }
    }

    /// The frame buffer's palette indices, up to NTSC's 210 rows.
    fn ntsc_rows(&self) -> &[u8] {
        let fb = self.machine.frame_buffer();
        &fb[..fb.len().min(SCREEN_PIXELS)]
    }

    /// The 128 RAM bytes (`getRAM`).
    pub fn ram(&self) -> &[u8; RAM_SIZE] {
        self.machine.ram()
    }

    /// The console.
    pub fn machine(&self) -> &M {
        &self.machine
    }

    /// The console, mutably (for a host that pokes at it; the environment does not
    /// notice).
    pub fn machine_mut(&mut self) -> &mut M {
        &mut self.machine
    }

    /// Gives the console back.
    pub fn into_machine(self) -> M {
        self.machine
    }

    /// One frame of [`Env::act`] (`oneStepAct`): nothing once the episode is over;
    /// refused actions become NOOP.
    fn step_frame(&mut self, action: Action, draw: bool) -> i32 {
        if self.game_over() {
            return 0;
        }
        let action = if self.game.spec().illegal_actions.contains(&action) {
            Action::Noop
        } else {
            action
        };
        if draw {
            self.emulate(Input::Player(action), 1);
        } else {
            self.apply_input(Input::Player(action));
            self.machine.emulate_frame_undrawn();
            self.step_rules();
            if self.game_over() {
                // The frame an `act` ends on is the one whose screen the caller reads.
                self.machine.draw_last_frame();
            }
        }
        self.count_frame();
        self.rules.reward()
    }

    fn count_frame(&mut self) {
        self.frame_number += 1;
        self.episode_frame_number += 1;
    }

    /// `softReset`: RESET held for a few frames; the held action becomes NOOP.
    fn soft_reset(&mut self) {
        self.emulate(Input::ResetSwitch, SOFT_RESET_FRAMES);
        self.held = Action::Noop;
    }

    /// The game's `setMode` for the current mode (see [`ModeSelect`](super::games::ModeSelect)).
    fn select_mode(&mut self) -> Result<(), EnvError> {
        self.select_budget = MAX_SELECT_PRESSES;
        let select = self.game.spec().mode_select;
        let mode = self.mode;
        select
            .run(self, mode)
            .map_err(|Stuck| EnvError::ModeNotReached {
                game: self.game,
                mode,
            })
    }

    fn spend_select_budget(&mut self) -> Result<(), Stuck> {
        self.select_budget = self.select_budget.checked_sub(1).ok_or(Stuck)?;
        Ok(())
    }

    /// `pressSelect(frames)`: SELECT held for `frames` frames (the game's rules are not
    /// stepped on them), then one released frame that is stepped and counted.
    fn press_select(&mut self, frames: u32) {
        let difficulty = self.difficulty;
        let events = self.machine.events_mut();
        release_keys(events, difficulty);
        events.set(EventType::ConsoleSelect, 1);
        for _ in 0..frames {
            self.machine.emulate_frame();
        }
        self.emulate(Input::Player(Action::Noop), 1);
        self.count_frame();
    }

    /// ALE's `emulate`: applies `input` and runs `frames` frames, stepping the game's
    /// rules after each. Joystick games set their events once; paddle games redo them
    /// every frame, since the paddle moves by [`PADDLE_DELTA`] per frame.
    fn emulate(&mut self, input: Input, frames: u32) {
        if self.paddles {
            for _ in 0..frames {
                self.apply_paddles(input);
                self.machine.emulate_frame();
                self.step_rules();
            }
        } else {
            self.apply_joystick(input);
            for _ in 0..frames {
                self.machine.emulate_frame();
                self.step_rules();
            }
        }
    }

    /// The input of one frame of [`Env::emulate`].
    fn apply_input(&mut self, input: Input) {
        if self.paddles {
            self.apply_paddles(input);
        } else {
            self.apply_joystick(input);
        }
    }

    #[inline]
    fn step_rules(&mut self) {
        let memory = Memory::new(self.machine.ram(), self.machine.cart_ram());
        self.rules.step(&memory);
    }

    fn apply_joystick(&mut self, input: Input) {
        let difficulty = self.difficulty;
        let events = self.machine.events_mut();
        release_keys(events, difficulty);
        match input {
            Input::ResetSwitch => events.set(EventType::ConsoleReset, 1),
            Input::Player(a) => {
                let lines = [
                    (a.up(), EventType::JoystickZeroUp),
                    (a.down(), EventType::JoystickZeroDown),
                    (a.left(), EventType::JoystickZeroLeft),
                    (a.right(), EventType::JoystickZeroRight),
                    (a.fire(), EventType::JoystickZeroFire),
                ];
                for (on, line) in lines {
                    if on {
                        events.set(line, 1);
                    }
                }
            }
        }
    }

    /// Player A turns paddle 0: right lowers the resistance, left raises it; fire is
    /// paddle 0's button. Paddle 1 (player B) never moves but is re-clamped and re-sent.
    fn apply_paddles(&mut self, input: Input) {
        let (delta, fire) = match input {
            Input::ResetSwitch => (0, false),
            Input::Player(a) => {
                let delta = if a.right() {
                    -PADDLE_DELTA
                } else if a.left() {
                    PADDLE_DELTA
                } else {
                    0
                };
                (delta, a.fire())
            }
        };
        self.left_paddle = (self.left_paddle + delta).clamp(PADDLE_MIN, self.paddle_max);
        self.right_paddle = self.right_paddle.clamp(PADDLE_MIN, self.paddle_max);

        let difficulty = self.difficulty;
        let (left, right) = (self.left_paddle, self.right_paddle);
        let events = self.machine.events_mut();
        release_keys(events, difficulty);
        events.set(EventType::PaddleZeroResistance, left);
        events.set(EventType::PaddleOneResistance, right);
        if input == Input::ResetSwitch {
            events.set(EventType::ConsoleReset, 1);
        }
        if fire {
            events.set(EventType::PaddleZeroFire, 1);
        }
    }

    /// `resetPaddles`: both paddles to the middle of their range, sent at once.
    fn centre_paddles(&mut self) {
        let centre = (PADDLE_MIN + self.paddle_max) / 2;
        self.left_paddle = centre;
        self.right_paddle = centre;
        let events = self.machine.events_mut();
        events.set(EventType::PaddleZeroResistance, centre);
        events.set(EventType::PaddleOneResistance, centre);
    }
}

/// What a game's mode selection drives (ALE's `StellaEnvironmentWrapper`).
impl<M: Machine> ModeSwitch for Env<M> {
    fn memory(&self) -> Memory<'_> {
        Memory::new(self.machine.ram(), self.machine.cart_ram())
    }

    fn press_select(&mut self, frames: u32) -> Result<(), Stuck> {
        self.spend_select_budget()?;
        Env::press_select(self, frames);
        Ok(())
    }

    fn act(&mut self, action: Action) -> Result<(), Stuck> {
        self.spend_select_budget()?;
        Env::act(self, action);
        Ok(())
    }

    fn soft_reset(&mut self) {
        Env::soft_reset(self);
    }

    fn next_random(&mut self) -> u32 {
        self.rng.next_u32()
    }

    fn state(&mut self) -> &mut State {
        self.rules.state_mut()
    }
}

/// `resetKeys`: releases both joysticks, both paddle buttons, RESET and SELECT, and sets
/// the difficulty switches (which are part of every frame's input).
fn release_keys(events: &mut Events, difficulty: u32) {
    use EventType::*;
    for line in [
        ConsoleReset,
        ConsoleSelect,
        JoystickZeroFire,
        JoystickZeroUp,
        JoystickZeroDown,
        JoystickZeroRight,
        JoystickZeroLeft,
        JoystickOneFire,
        JoystickOneUp,
        JoystickOneDown,
        JoystickOneRight,
        JoystickOneLeft,
        PaddleZeroFire,
        PaddleOneFire,
    ] {
        events.set(line, 0);
    }
    let left_a = (difficulty & 1) as i32;
    let right_a = ((difficulty >> 1) & 1) as i32;
    events.set(ConsoleLeftDifficultyA, left_a);
    events.set(ConsoleLeftDifficultyB, 1 - left_a);
    events.set(ConsoleRightDifficultyA, right_a);
    events.set(ConsoleRightDifficultyB, 1 - right_a);
}
