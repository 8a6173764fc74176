//! `dqn-core`: the Deep Q-Network of Mnih et al. (2013), "Playing Atari with Deep
//! Reinforcement Learning", as one `no_std` kernel that never allocates.
//!
//! The crate is organised in layers, each usable on its own:
//!
//! - **emulator**: an Atari 2600 (6507 CPU, TIA, RIOT, cartridge bankswitching) that is
//!   bit-exact with the Arcade Learning Environment 0.12.1, itself a fork of Stella 2.4.2.
//!   The CPU lives in [`cpu`]; it drives any [`cpu::Bus`].
//! - **ALE layer**: ALE's environment protocol on top of the emulator (reset sequence,
//!   frame skip, minimal action sets, per-game reward, terminal and lives rules).
//! - **preprocessing**: the paper's phi (greyscale, down-sample, crop, stack of 4).
//! - **replay**: a fixed-capacity replay memory over storage the caller provides.
//! - **network**: a statically sized f32 Q-network with forward, backward and optimizers.
//! - **agent**: epsilon-greedy deep Q-learning tying the layers together.
//!
//! Big buffers (replay frames, network parameters) are always handed in by the caller or
//! sized at compile time, so the same code links into firmware, WASM and the std host.
#![cfg_attr(not(test), no_std)]
#![deny(unsafe_code)]

pub mod agent;
pub mod ale;
pub mod cart;
pub mod console;
pub mod cpu;
pub mod event;
pub mod md5;
pub mod net;
pub mod preprocess;
pub mod replay;
pub mod riot;
pub mod rng;
pub mod tia;
