//! `dqn-core`: the Deep Q-Network of Mnih et al. (2013), "Playing Atari with Deep
//! Reinforcement Learning", as one `no_std` kernel that never allocates.
//!
//! The crate is organised in three layers, each using only the ones before it:
//!
//! - [`emu`]: an Atari 2600 (6507 CPU, TIA, RIOT, controllers, cartridge bankswitching)
//!   that is bit-exact with the Arcade Learning Environment 0.12.1, itself a fork of
//!   Stella 2.4.2.
//! - [`ale`]: ALE's environment protocol on top of the emulator: loading and identifying
//!   ROMs, the reset sequence, frame skip, minimal action sets, per-game reward, terminal
//!   and lives rules.
//! - [`learn`]: the paper's phi, the replay memory, the Q-network and the DQN agent.
//!
//! [`util`] holds what all of them share (MD5, the Mersenne Twister).
//!
//! Big buffers (replay frames, network parameters) are always handed in by the caller or
//! sized at compile time, so the same code links into firmware, WASM and the std host.
//!
//! Each fallible operation has a small `Copy` error enum with a message (`Display`) that
//! implements `core::error::Error`, so a host can hold it as the source of its own error.
#![cfg_attr(not(test), no_std)]
#![deny(unsafe_code)]

#[cfg(any(feature = "alloc", test))]
extern crate alloc;

pub mod ale;
pub mod emu;
pub mod learn;
pub mod util;

#[cfg(test)]
mod tests {
    /// Every error type of the core can be the `source()` of a host's error.
    #[test]
    fn errors_are_core_errors() {
        fn is_error<E: core::error::Error + Copy + Send + Sync + 'static>() {}
        is_error::<crate::emu::cart::RomError>();
        is_error::<crate::ale::action::ActionError>();
        is_error::<crate::ale::env::EnvError>();
        is_error::<crate::ale::load::LoadError>();
        is_error::<crate::learn::net::NetError>();
        is_error::<crate::learn::net::safetensors::Error>();
        is_error::<crate::learn::agent::AgentError>();
        is_error::<crate::learn::replay::ReplayError>();
    }
}
