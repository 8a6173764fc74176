//! The Arcade Learning Environment layer: ALE 0.12.1's environment protocol on top of any
//! console implementing [`Machine`].
//!
//! - [`load`]: a ROM identified once ([`Rom`]) and turned into an environment.
//! - [`machine`]: the console primitives ALE's environment uses (the console
//!   implements them here).
//! - [`action`]: the 18 actions with ALE's ids.
//! - [`games`]: per-game facts and rules for ALE's 104 single-player games and Catch.
//! - [`env`](mod@env): [`Env`], ALE's `StellaEnvironment` + `ALEInterface` for one player.
//! - [`screen`]: ALE's NTSC palette and the greyscale / RGB conversions.
//!
//! # The protocol (ALE `environment/stella_environment.cpp`, `ale_state.cpp`)
//!
//! **Loading** (`ALEInterface::loadROM`, after the console is built): the environment
//! seeds its own Mersenne Twister with `random_seed`, centres the paddles (paddle
//! games), and runs one reset in the game's default mode with difficulty 0. ale-py then
//! applies the requested mode and difficulty, and `AtariEnv.reset()` resets once more.
//! `AtariEnv.reset(seed=s)` rebuilds everything: a new console (so the console's own
//! power-on generator restarts too) and a new environment seeded with
//! [`env::ale_py_seed`]`(s)`, then a reset.
//!
//! **Reset** (`reset_game`): episode frame counter to 0; paddles centred; power-on
//! reset of the console; 60 frames with nothing pressed; RESET held 4 frames; the game's
//! rules reset; the game's mode selection (for most games with modes: SELECT pressed
//! until a RAM byte shows the mode, each press some held frames plus one released frame
//! that is counted, then RESET held 4 frames, even when no press was needed; a few games
//! also `act` through a menu, see [`games::ModeSelect`]); RESET held 4 frames; the game's
//! starting actions (Beam Rider: RIGHT, Enduro: FIRE, Keystone Kapers: the RESET switch,
//! ...), one frame each.
//! After every emulated frame the game's rules read RAM, so score changes during the
//! reset are absorbed without becoming rewards.
//!
//! **Act** (`act`): for each of `frame_skip` frames, two draws from the environment's
//! generator (`next / 2^32`): if player A's is `>= repeat_action_probability` the new
//! action is taken, otherwise the previous frame's action repeats; player B's draw is
//! discarded. Then, unless the episode is over, one frame is emulated, the frame
//! counters advance, and the game's reward for that frame is added.
//!
//! **Input** (`applyActionJoysticks` / `applyActionPaddles`): every application first
//! releases all keys and sets the difficulty switches. Joystick games then set player
//! 0's direction lines and fire button once for all frames of the application. Paddle
//! games redo the events every frame: an action with RIGHT lowers paddle 0's resistance
//! by [`env::PADDLE_DELTA`], LEFT raises it, clamped to
//! [`env::PADDLE_MIN`]..=[`env::PADDLE_MAX`]; FIRE presses paddle 0's button; the
//! vertical component is ignored.
//!
//! **Game over**: the game's terminal rule, or truncation (frame budget
//! `max_num_frames_per_episode` reached, or optionally a life lost).

pub mod action;
pub mod env;
pub mod games;
pub mod load;
pub mod machine;
pub mod screen;

pub use action::{Action, ActionError};
pub use env::{Config, Env, EnvError};
pub use games::{Game, GameSpec, Rules};
pub use load::{LoadError, Rom};
pub use machine::{Machine, RAM_SIZE};
pub use screen::{SCREEN_HEIGHT, SCREEN_PIXELS, SCREEN_WIDTH};

#[cfg(test)]
mod tests;
