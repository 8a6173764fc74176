//! Protocol tests against a mock console that logs what the environment does.
//!
//! The expected sequences are read off ALE 0.12.1's `StellaEnvironment::reset`,
//! `softReset`, `pressSelect`, `emulate`, `act` and `oneStepAct`
//! (`environment/stella_environment.cpp`) and `ALEState::applyActionJoysticks`,
//! `applyActionPaddles`, `resetKeys`, `resetPaddles` (`environment/ale_state.cpp`).

use super::env::{
    Config, Env, EnvError, PADDLE_CENTRE, PADDLE_DELTA, PADDLE_MAX, PADDLE_MIN, ale_py_seed,
};
use super::{Action, Game, Machine, RAM_SIZE, SCREEN_PIXELS};
use crate::emu::event::{EventType, Events};
use crate::util::rng::Mt19937;

/// What the console saw on one frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Seen {
    reset: bool,
    select: bool,
    up: bool,
    down: bool,
    left: bool,
    right: bool,
    fire: bool,
    paddle0: i32,
    paddle1: i32,
    paddle0_fire: bool,
    /// Left A, left B, right A, right B.
    switches: [i32; 4],
}

impl Seen {
    fn of(e: &Events) -> Seen {
        use EventType::*;
        let on = |t| e.get(t) != 0;
        Seen {
            reset: on(ConsoleReset),
            select: on(ConsoleSelect),
            up: on(JoystickZeroUp),
            down: on(JoystickZeroDown),
            left: on(JoystickZeroLeft),
            right: on(JoystickZeroRight),
            fire: on(JoystickZeroFire),
            paddle0: e.get(PaddleZeroResistance),
            paddle1: e.get(PaddleOneResistance),
            paddle0_fire: on(PaddleZeroFire),
            switches: [
                e.get(ConsoleLeftDifficultyA),
                e.get(ConsoleLeftDifficultyB),
                e.get(ConsoleRightDifficultyA),
                e.get(ConsoleRightDifficultyB),
            ],
        }
    }

    /// Nothing pressed, switches on B, paddles wherever `p0` says.
    fn idle(p0: i32) -> Seen {
        Seen {
            reset: false,
            select: false,
            up: false,
            down: false,
            left: false,
            right: false,
            fire: false,
            paddle0: p0,
            paddle1: PADDLE_CENTRE,
            paddle0_fire: false,
            switches: [0, 1, 0, 1],
        }
    }

    fn joystick_idle() -> Seen {
        Seen::idle(PADDLE_CENTRE)
    }

    fn with(mut self, f: impl FnOnce(&mut Seen)) -> Seen {
        f(&mut self);
        self
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Log {
    PowerOn,
    Frame(Seen),
}

/// A console that runs no program: it logs, and a hook plays the game's part on RAM.
struct Mock {
    events: Events,
    ram: [u8; RAM_SIZE],
    screen: Box<[u8; SCREEN_PIXELS]>,
    log: Vec<Log>,
    hook: fn(&mut [u8; RAM_SIZE], &Seen, Option<&Seen>),
    last: Option<Seen>,
}

impl Mock {
    fn new(hook: fn(&mut [u8; RAM_SIZE], &Seen, Option<&Seen>)) -> Mock {
        Mock {
            events: Events::new(),
            ram: [0; RAM_SIZE],
            screen: Box::new([0; SCREEN_PIXELS]),
            log: Vec::new(),
            hook,
            last: None,
        }
    }

    fn plain() -> Mock {
        Mock::new(|_, _, _| {})
    }

    fn frames(&self) -> usize {
        self.log
            .iter()
            .filter(|l| matches!(l, Log::Frame(_)))
            .count()
    }
}

impl Machine for Mock {
    fn system_reset(&mut self) {
        self.ram = [0; RAM_SIZE];
        self.last = None;
        self.log.push(Log::PowerOn);
    }
    fn events_mut(&mut self) -> &mut Events {
        &mut self.events
    }
    fn emulate_frame(&mut self) {
        let seen = Seen::of(&self.events);
        (self.hook)(&mut self.ram, &seen, self.last.as_ref());
        self.last = Some(seen);
        self.log.push(Log::Frame(seen));
    }
    fn ram(&self) -> &[u8; RAM_SIZE] {
        &self.ram
    }
    fn frame_buffer(&self) -> &[u8] {
        &self.screen[..]
    }
}

fn frames(n: usize, s: Seen) -> Vec<Log> {
    vec![Log::Frame(s); n]
}

/// The log of one reset of a game without a mode switch: power-on, 60 idle frames, two
/// soft resets of 4 frames, then the starting actions.
fn plain_reset(start: &[Seen]) -> Vec<Log> {
    let idle = Seen::joystick_idle();
    let reset = idle.with(|s| s.reset = true);
    let mut log = vec![Log::PowerOn];
    log.extend(frames(60, idle));
    log.extend(frames(8, reset));
    log.extend(start.iter().map(|s| Log::Frame(*s)));
    log
}

fn no_sticky() -> Config {
    Config {
        repeat_action_probability: 0.0,
        ..Config::default()
    }
}

#[test]
fn joystick_reset_sequence() {
    let env = Env::new(Mock::plain(), Game::Seaquest, Config::default()).unwrap();
    assert_eq!(env.machine().log, plain_reset(&[]));
    assert_eq!((env.frame_number(), env.episode_frame_number()), (0, 0));
    assert_eq!(env.lives(), 1); // RAM all zero: 0xBB + 1
}

#[test]
fn starting_actions_follow_the_soft_resets() {
    let right = Seen::joystick_idle().with(|s| s.right = true);
    let fire = Seen::joystick_idle().with(|s| s.fire = true);
    let env = Env::new(Mock::plain(), Game::BeamRider, Config::default()).unwrap();
    assert_eq!(env.machine().log, plain_reset(&[right]));
    let env = Env::new(Mock::plain(), Game::Enduro, Config::default()).unwrap();
    assert_eq!(env.machine().log, plain_reset(&[fire]));
}

#[test]
fn reset_again_repeats_the_sequence() {
    let mut env = Env::new(Mock::plain(), Game::Qbert, no_sticky()).unwrap();
    env.act(Action::Up);
    env.act(Action::Up);
    assert_eq!(env.episode_frame_number(), 2);
    env.machine_mut().log.clear();
    env.reset().unwrap();
    assert_eq!(env.machine().log, plain_reset(&[]));
    assert_eq!((env.frame_number(), env.episode_frame_number()), (2, 0));
}

#[test]
fn paddle_reset_sequence_has_the_mode_soft_reset() {
    // Breakout selects mode 0, already showing in RAM: no SELECT press, but the extra
    // soft reset of its setMode still happens: 60 + 4 + 4 + 4 frames.
    let env = Env::new(Mock::plain(), Game::Breakout, Config::default()).unwrap();
    let idle = Seen::idle(PADDLE_CENTRE);
    let reset = idle.with(|s| s.reset = true);
    let mut expected = vec![Log::PowerOn];
    expected.extend(frames(60, idle));
    expected.extend(frames(12, reset));
    assert_eq!(env.machine().log, expected);
}

/// Cycles Space Invaders' mode byte (0xDC) on each new SELECT press, 16 modes.
fn space_invaders_select(ram: &mut [u8; RAM_SIZE], now: &Seen, before: Option<&Seen>) {
    if now.select && !before.is_some_and(|b| b.select) {
        ram[0xDC & 0x7F] = (ram[0xDC & 0x7F] + 1) % 16;
    }
}

#[test]
fn mode_selection_presses_select() {
    let config = Config {
        mode: Some(2),
        ..Config::default()
    };
    let mut env = Env::new(
        Mock::new(space_invaders_select),
        Game::SpaceInvaders,
        config,
    )
    .unwrap();
    // The load-time reset used the default mode 0.
    assert_eq!(env.machine().frames(), 72);
    assert_eq!(env.mode(), 2);
    env.machine_mut().log.clear();
    env.reset().unwrap();

    let idle = Seen::joystick_idle();
    let reset = idle.with(|s| s.reset = true);
    let select = idle.with(|s| s.select = true);
    let mut expected = vec![Log::PowerOn];
    expected.extend(frames(60, idle));
    expected.extend(frames(4, reset));
    for _ in 0..2 {
        // pressSelect(2): two held frames, one released.
        expected.extend(frames(2, select));
        expected.push(Log::Frame(idle));
    }
    expected.extend(frames(8, reset));
    assert_eq!(env.machine().log, expected);
    assert_eq!(env.ram()[0xDC & 0x7F], 2);
    // The released frame of each press is counted.
    assert_eq!((env.frame_number(), env.episode_frame_number()), (2, 2));
}

/// Berzerk's mode byte (0x80) counts up once per SELECT press.
fn berzerk_select(ram: &mut [u8; RAM_SIZE], seen: &Seen, last: Option<&Seen>) {
    if seen.select && !last.is_some_and(|l| l.select) {
        ram[0] = ram[0].wrapping_add(1);
    }
}

#[test]
fn a_mode_selection_that_acts_counts_its_frames() {
    // Berzerk: 20 NOOP `act`s (frame skip 2 here: 40 frames, counted), then SELECT
    // (2 frames held, one released) until 0x80 shows the mode.
    let config = Config {
        mode: Some(3),
        frame_skip: 2,
        ..no_sticky()
    };
    let mut env = Env::new(Mock::new(berzerk_select), Game::Berzerk, config).unwrap();
    env.machine_mut().log.clear();
    env.reset().unwrap();
    let idle = Seen::joystick_idle();
    let reset = idle.with(|s| s.reset = true);
    let select = idle.with(|s| s.select = true);
    let mut expected = vec![Log::PowerOn];
    expected.extend(frames(60, idle));
    expected.extend(frames(4, reset));
    expected.extend(frames(40, idle));
    for _ in 0..3 {
        expected.extend(frames(2, select));
        expected.push(Log::Frame(idle));
    }
    expected.extend(frames(8, reset));
    assert_eq!(env.machine().log, expected);
    assert_eq!(env.episode_frame_number(), 43);
}

#[test]
fn backgammon_keeps_ales_difficulty_0_and_its_wide_paddle_range() {
    // Backgammon offers only difficulty 3, yet ALE starts at 0 (its state's default);
    // it asks for paddle_max 1,000,000, so the paddles centre higher.
    // (Its mode 0 is reached when 0xDC reads 3.)
    let board = || Mock::new(|ram, _, _| ram[0xDC & 0x7F] = 3);
    let env = Env::new(board(), Game::Backgammon, Config::default()).unwrap();
    assert_eq!(env.difficulty(), 0);
    let centre = (PADDLE_MIN + 1_000_000) / 2;
    assert_eq!(
        env.machine().events.get(EventType::PaddleZeroResistance),
        centre
    );
    let three = Config {
        difficulty: Some(3),
        ..Config::default()
    };
    assert_eq!(
        Env::new(board(), Game::Backgammon, three)
            .unwrap()
            .difficulty(),
        3
    );
}

#[test]
fn a_mode_that_never_shows_is_an_error() {
    let config = Config {
        mode: Some(3),
        ..Config::default()
    };
    let mut env = Env::new(Mock::plain(), Game::SpaceInvaders, config).unwrap();
    assert_eq!(
        env.reset(),
        Err(EnvError::ModeNotReached {
            game: Game::SpaceInvaders,
            mode: 3
        })
    );
}

#[test]
fn bad_modes_and_difficulties_are_refused() {
    let mode = Config {
        mode: Some(1),
        ..Config::default()
    };
    assert!(matches!(
        Env::new(Mock::plain(), Game::Breakout, mode),
        Err(EnvError::UnsupportedMode { mode: 1, .. })
    ));
    let difficulty = Config {
        difficulty: Some(1),
        ..Config::default()
    };
    assert!(matches!(
        Env::new(Mock::plain(), Game::Enduro, difficulty),
        Err(EnvError::UnsupportedDifficulty { difficulty: 1, .. })
    ));
    let mut env = Env::new(Mock::plain(), Game::Pong, Config::default()).unwrap();
    assert!(env.set_mode(2).is_err());
    assert!(env.set_difficulty(3).is_ok());
    assert!(env.set_difficulty(4).is_err());
    let e = EnvError::UnsupportedMode {
        game: Game::Pong,
        mode: 2,
    };
    assert_eq!(e.to_string(), "pong has no mode 2");
}

#[test]
fn joystick_events_for_every_action() {
    let mut env = Env::new(Mock::plain(), Game::Seaquest, no_sticky()).unwrap();
    for action in Action::ALL {
        env.act(action);
        let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
            panic!("no frame");
        };
        let expected = Seen::joystick_idle().with(|s| {
            s.up = action.up();
            s.down = action.down();
            s.left = action.left();
            s.right = action.right();
            s.fire = action.fire();
        });
        assert_eq!(seen, expected, "{action}");
    }
    assert_eq!(env.frame_number(), 18);
}

#[test]
fn paddles_move_by_delta_and_clamp() {
    let mut env = Env::new(Mock::plain(), Game::Breakout, no_sticky()).unwrap();
    let mut expected = PADDLE_CENTRE;
    for _ in 0..20 {
        env.act(Action::LeftFire);
        expected = (expected + PADDLE_DELTA).min(PADDLE_MAX);
        let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
            panic!("no frame");
        };
        assert_eq!(seen, Seen::idle(expected).with(|s| s.paddle0_fire = true));
    }
    assert_eq!(expected, PADDLE_MAX);
    // Up and down do not turn a paddle; neither is fire.
    env.act(Action::UpRight);
    env.act(Action::Down);
    let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
        panic!("no frame");
    };
    assert_eq!(seen, Seen::idle(PADDLE_MAX - PADDLE_DELTA));
    for _ in 0..40 {
        env.act(Action::Right);
    }
    let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
        panic!("no frame");
    };
    assert_eq!(seen.paddle0, PADDLE_MIN);
    // A reset puts the paddle back in the middle before the power-on reset.
    env.reset().unwrap();
    assert_eq!(
        env.machine().events.get(EventType::PaddleZeroResistance),
        PADDLE_CENTRE
    );
}

#[test]
fn difficulty_switches_move_on_the_next_frame() {
    let mut env = Env::new(Mock::plain(), Game::Pong, no_sticky()).unwrap();
    env.set_difficulty(1).unwrap();
    env.act(Action::Noop);
    let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
        panic!("no frame");
    };
    assert_eq!(seen.switches, [1, 0, 0, 1]);
    env.set_difficulty(2).unwrap();
    env.act(Action::Noop);
    let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
        panic!("no frame");
    };
    assert_eq!(seen.switches, [0, 1, 1, 0]);
}

#[test]
fn sticky_actions_draw_twice_per_frame() {
    // ale-py 0.12.1 agrees on the count: with random_seed 12345, three act() calls
    // leave the serialized generator at position 6 of 624, seeded with 12345 itself.
    let seed = 12_345;
    let p = 0.5f32;
    let config = Config {
        repeat_action_probability: p,
        random_seed: seed,
        ..Config::default()
    };
    let mut env = Env::new(Mock::plain(), Game::Seaquest, config).unwrap();
    let mut draws = Mt19937::new(seed);
    let mut held = Action::Noop;
    for i in 0..200 {
        let action = if i % 2 == 0 { Action::Fire } else { Action::Up };
        if draws.next_f64() >= f64::from(p) {
            held = action;
        }
        draws.next_f64(); // player B
        env.act(action);
        let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
            panic!("no frame");
        };
        assert_eq!((seen.fire, seen.up), (held.fire(), held.up()), "frame {i}");
    }
}

#[test]
fn always_sticky_keeps_noop_after_reset() {
    let config = Config {
        repeat_action_probability: 1.0,
        ..Config::default()
    };
    let mut env = Env::new(Mock::plain(), Game::Seaquest, config).unwrap();
    for _ in 0..10 {
        env.act(Action::Fire);
    }
    let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
        panic!("no frame");
    };
    assert_eq!(seen, Seen::joystick_idle());
}

/// One Pong point for the player on every frame paddle 0's button is pressed.
fn point_on_fire(ram: &mut [u8; RAM_SIZE], now: &Seen, _: Option<&Seen>) {
    if now.paddle0_fire {
        ram[0x0E] += 1;
    }
}

#[test]
fn frame_skip_sums_rewards_and_stops_at_the_end() {
    let config = Config {
        frame_skip: 4,
        ..no_sticky()
    };
    let mut env = Env::new(Mock::new(point_on_fire), Game::Pong, config).unwrap();
    let before = env.machine().frames();
    for _ in 0..5 {
        assert_eq!(env.act(Action::Fire), 4);
    }
    assert!(!env.game_over());
    // The 21st point ends the game on the first frame of this act; the other three
    // frames are not emulated.
    assert_eq!(env.act(Action::Fire), 1);
    assert!(env.game_over() && env.is_terminal() && !env.is_truncated());
    assert_eq!(env.machine().frames() - before, 21);
    assert_eq!(env.frame_number(), 21);
    assert_eq!(env.act(Action::Fire), 0);
    assert_eq!(env.machine().frames() - before, 21);
}

#[test]
fn rewards_are_clamped_per_act() {
    let config = Config {
        frame_skip: 4,
        reward_max: 1,
        ..no_sticky()
    };
    let mut env = Env::new(Mock::new(point_on_fire), Game::Pong, config).unwrap();
    assert_eq!(env.act(Action::Fire), 1);
}

#[test]
fn frame_budget_truncates() {
    let config = Config {
        max_num_frames_per_episode: 10,
        ..no_sticky()
    };
    let mut env = Env::new(Mock::plain(), Game::Seaquest, config).unwrap();
    let before = env.machine().frames();
    for _ in 0..15 {
        env.act(Action::Fire);
    }
    assert!(env.game_over() && env.is_truncated() && !env.is_terminal());
    assert_eq!(env.machine().frames() - before, 10);
    assert_eq!(env.episode_frame_number(), 10);
    env.reset().unwrap();
    assert!(!env.game_over());
}

#[test]
fn loss_of_life_truncation() {
    // Seaquest: lives = byte 0xBB + 1, starting from 4 at construction.
    fn lose_on_down(ram: &mut [u8; RAM_SIZE], now: &Seen, _: Option<&Seen>) {
        ram[0x3B] = if now.down { 2 } else { 3 };
    }
    let config = Config {
        truncate_on_loss_of_life: true,
        ..no_sticky()
    };
    let mut env = Env::new(Mock::new(lose_on_down), Game::Seaquest, config).unwrap();
    env.act(Action::Up);
    assert_eq!(env.lives(), 4);
    assert!(!env.game_over());
    env.act(Action::Down);
    assert_eq!(env.lives(), 3);
    assert!(env.is_truncated());
}

#[test]
fn frame_skip_zero_means_one() {
    let config = Config {
        frame_skip: 0,
        ..no_sticky()
    };
    let mut env = Env::new(Mock::plain(), Game::Seaquest, config).unwrap();
    env.act(Action::Fire);
    assert_eq!(env.frame_number(), 1);
}

#[test]
fn ale_py_seeds() {
    // numpy 2.4.6: SeedSequence(s).generate_state(n_words=2)[1], which ale-py 0.12.1's
    // AtariEnv.seed_game passes to ALE as random_seed (through np.int32; ALE casts it
    // back to uint32).
    let expected: [(u64, u32); 6] = [
        (0, 3_677_149_159),
        (1, 1_731_038_949),
        (42, 2_669_555_309),
        (12_345, 3_048_105_090),
        ((1 << 32) + 7, 1_544_939_151),
        ((1 << 40) + 3, 1_410_910_647),
    ];
    for (seed, ale) in expected {
        assert_eq!(ale_py_seed(seed), ale, "seed {seed}");
    }
    let v5 = Config::ale_py_v5(42);
    assert_eq!(
        (v5.frame_skip, v5.max_num_frames_per_episode, v5.random_seed),
        (4, 108_000, 2_669_555_309)
    );
}

#[test]
fn screen_passes_the_frame_buffer_through() {
    let mut mock = Mock::plain();
    mock.screen[5] = 20;
    let env = Env::new(mock, Game::Seaquest, Config::default()).unwrap();
    assert_eq!(env.screen()[5], 20);
    let mut grey = [0u8; SCREEN_PIXELS];
    env.screen_grayscale(&mut grey);
    assert_eq!(grey[5], 122);
    let mut rgb = vec![0u8; SCREEN_PIXELS * 3];
    env.screen_rgb(rgb.as_mut_slice().try_into().unwrap());
    assert_eq!(&rgb[15..18], &[134, 134, 29]);
}

#[test]
fn draws_continue_after_the_episode_ends_and_across_resets() {
    // ale-py 0.12.1, random_seed 7, max_num_frames_per_episode 5: after 8 act() calls
    // the frame number is 5 and the serialized generator (cloneState(include_rng=True))
    // has consumed 16 numbers; reset_game consumes none.
    let seed = 7;
    let p = 0.5f32;
    let config = Config {
        repeat_action_probability: p,
        random_seed: seed,
        max_num_frames_per_episode: 5,
        ..Config::default()
    };
    let mut env = Env::new(Mock::plain(), Game::Seaquest, config).unwrap();
    for _ in 0..8 {
        env.act(Action::Fire);
    }
    assert_eq!(env.frame_number(), 5);
    env.reset().unwrap();

    let mut draws = Mt19937::new(seed);
    for _ in 0..16 {
        draws.next_f64();
    }
    let mut held = Action::Noop;
    for i in 0..5 {
        if draws.next_f64() >= f64::from(p) {
            held = Action::Fire;
        }
        draws.next_f64();
        env.act(Action::Fire);
        let Some(Log::Frame(seen)) = env.machine().log.last().copied() else {
            panic!("no frame");
        };
        assert_eq!(seen.fire, held.fire(), "frame {i}");
    }
}

#[test]
fn multi_agent_roms_are_refused_by_name_with_the_reason() {
    use super::load::{LoadError, Rom};
    let rom = [0u8; 2048];
    let err = Rom::identify(&rom, "Warlords").unwrap_err();
    assert_eq!(err, LoadError::MultiAgentOnly("warlords"));
    assert!(err.to_string().contains("two or more players"), "{err}");
    assert_eq!(
        Rom::identify(&rom, "tetris2").unwrap_err(),
        LoadError::UnknownGame
    );
}
