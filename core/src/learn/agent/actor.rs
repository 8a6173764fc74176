//! Playing the game the way the agent sees it: an ALE environment run one frame at a
//! time, the action repeated for the frame skip, the screens of the skip turned into one
//! preprocessed frame, and the stack of the last four.

use crate::ale::Action;
use crate::ale::env::{Config, Env};
use crate::ale::games::Game;
use crate::ale::load::{LoadError, Rom};
use crate::ale::screen::SCREEN_PIXELS;
use crate::emu::console::Console;
use crate::learn::preprocess::{FRAME_LEN, FrameStack, Phi, PhiMode};
use crate::learn::replay::below;
use rand_core::RngCore;

use super::{Clock, NoClock};

/// Builds a fresh environment for every episode, so that an episode start depends only
/// on the ROM, the configuration and a seed (what makes a run resumable from an episode
/// boundary without serialising the emulator). The console's power-on generator and the
/// environment's sticky-action generator are both seeded from the episode's seed.
#[derive(Clone, Copy)]
pub struct EnvFactory<'r> {
    rom: Rom<'r>,
    config: Config,
}

impl<'r> EnvFactory<'r> {
    /// Checks that an environment can be built from the identified ROM.
    /// `config.frame_skip` is forced to 1: the actor repeats actions itself, to see the
    /// last two frames of a skip.
    pub fn new(rom: Rom<'r>, config: Config) -> Result<Self, LoadError> {
        let f = EnvFactory {
            rom,
            config: Config {
                frame_skip: 1,
                ..config
            },
        };
        f.build(0)?;
        Ok(f)
    }

    pub fn game(&self) -> Game {
        self.rom.game()
    }

    pub fn rom(&self) -> &Rom<'r> {
        &self.rom
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// A new console and environment for one episode, seeded with `seed` (the console's
    /// power-on generator with its low word, the sticky-action generator with its high
    /// word), after the load-time reset. Call [`Env::reset`] before playing.
    pub fn build(&self, seed: u64) -> Result<Env<Console<'r>>, LoadError> {
        let mut console = self.rom.console()?;
        console.rng_mut().seed(seed as u32);
        let config = Config {
            random_seed: (seed >> 32) as u32,
            ..self.config
        };
        Env::new(console, self.game(), config).map_err(LoadError::Env)
    }
}

/// What one agent step did to the game.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Outcome {
    /// The summed (unclipped) reward of the skip's frames.
    pub reward: i32,
    /// Frames emulated (the frame skip, fewer when the game ended inside it).
    pub frames: u32,
    /// The game has ended (terminal or truncated).
    pub game_over: bool,
    /// The game itself has ended (ALE's `terminated`; not a truncation).
    pub terminated: bool,
    /// Fewer lives than before the step.
    pub life_lost: bool,
}

/// An environment seen through phi: the frame skip with the action repeated, the last
/// one or two screens of the skip preprocessed, the stack of four.
pub struct Actor<'r> {
    env: Env<Console<'r>>,
    phi: Phi,
    frame_skip: u32,
    stack: FrameStack,
    /// The newest preprocessed frame.
    frame: [u8; FRAME_LEN],
    /// Grey screens of the skip's last two frames: [previous, last].
    grey: [[u8; SCREEN_PIXELS]; 2],
    lives: i32,
}

impl<'r> Actor<'r> {
    /// Wraps an environment (built with frame skip 1, see [`EnvFactory`]).
    pub fn new(env: Env<Console<'r>>, phi: PhiMode, frame_skip: u32) -> Self {
        let lives = env.lives();
        Actor {
            env,
            phi: Phi::new(phi),
            frame_skip: frame_skip.max(1),
            stack: FrameStack::default(),
            frame: [0; FRAME_LEN],
            grey: [[0; SCREEN_PIXELS]; 2],
            lives,
        }
    }

    pub fn env(&self) -> &Env<Console<'r>> {
        &self.env
    }

    /// Replaces the environment (a new episode's) without touching the stack.
    pub fn set_env(&mut self, env: Env<Console<'r>>) {
        self.lives = env.lives();
        self.env = env;
    }

    /// The current state `[4, 84, 84]`, oldest frame first.
    pub fn state(&self) -> &[u8] {
        self.stack.state()
    }

    /// The newest preprocessed frame.
    pub fn frame(&self) -> &[u8; FRAME_LEN] {
        &self.frame
    }

    /// The minimal action set; agent actions are indices into it.
    pub fn actions(&self) -> &'static [Action] {
        self.env.minimal_action_set()
    }

    /// Resets the game, plays `1..=noop_max` no-op frames (none when `noop_max` is 0;
    /// the count drawn from `rng`; a game that ends during them is reset again), and
    /// starts the stack with phi of the screen. Returns the frames played.
    pub fn begin_episode(
        &mut self,
        noop_max: u32,
        rng: &mut impl RngCore,
    ) -> Result<u32, LoadError> {
        self.env.reset().map_err(LoadError::Env)?;
        let mut frames = 0;
        if noop_max > 0 {
            let noops = 1 + below(rng, u64::from(noop_max)) as u32;
            for i in 0..noops {
                // Only the screen after the last no-op is read.
                let read = i + 1 == noops;
                self.env.act_drawing_last(Action::Noop, u32::from(read));
                frames += 1;
                if self.env.game_over() {
                    self.env.reset().map_err(LoadError::Env)?;
                }
            }
        }
        self.env.screen_grayscale(&mut self.grey[1]);
        // One screen only: phi of it with itself (the max of a frame with itself).
        let last = &self.grey[1];
        self.phi.frame(last, last, &mut self.frame);
        self.stack.start(&self.frame);
        self.lives = self.env.lives();
        Ok(frames)
    }

    /// Starts a new stack from the newest frame (an agent episode that begins after a
    /// lost life, the game going on).
    pub fn restart_stack(&mut self) {
        self.stack.start(&self.frame);
    }

    /// Plays the action with index `action` for the frame skip (stopping early when the
    /// game ends), preprocesses the last screens and pushes the frame onto the stack.
    pub fn act(&mut self, action: usize) -> Outcome {
        self.act_timed(action, &NoClock).0
    }

    /// [`Actor::act`], also returning the time spent capturing screens and in phi.
    pub fn act_timed<C: Clock>(&mut self, action: usize, clock: &C) -> (Outcome, u64) {
        let actions = self.env.minimal_action_set();
        let a = actions.get(action).copied().unwrap_or(Action::Noop);
        let k = self.frame_skip;
        let two = self.phi.mode().frames_used() == 2;
        let mut reward = 0i32;
        let mut frames = 0;
        let mut captured_previous = false;
        let mut phi_time = 0;
        for i in 0..k {
            // Only the screens phi reads are drawn (a frame that ends the game always is).
            let read = i + 1 == k || (two && i + 2 == k);
            reward = reward.saturating_add(self.env.act_drawing_last(a, u32::from(read)));
            frames += 1;
            let over = self.env.game_over();
            if i + 1 == k || over {
                break;
            }
            if two && i + 2 == k {
                let t = clock.now();
                self.env.screen_grayscale(&mut self.grey[0]);
                captured_previous = true;
                phi_time += clock.now() - t;
            }
        }
        let t = clock.now();
        self.env.screen_grayscale(&mut self.grey[1]);
        let [previous, last] = &self.grey;
        let previous = if captured_previous { previous } else { last };
        self.phi.frame(previous, last, &mut self.frame);
        self.stack.push(&self.frame);
        phi_time += clock.now() - t;
        let lives = self.env.lives();
        let life_lost = lives < self.lives;
        self.lives = lives;
        let outcome = Outcome {
            reward,
            frames,
            game_over: self.env.game_over(),
            terminated: self.env.is_terminal(),
            life_lost,
        };
        (outcome, phi_time)
    }
}
