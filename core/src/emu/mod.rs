//! The emulator: an Atari 2600 as ALE 0.12.1 (Stella 2.4.2) runs it, and nothing about
//! games, rewards or learning.
//!
//! - [`cpu`]: the 6507 (an NMOS 6502 with 13 address lines); it drives any [`cpu::Bus`].
//! - [`tia`]: the video chip, drawing lines lazily with Stella's write delays.
//! - [`riot`]: the 6532 (RAM, timer, I/O ports).
//! - [`controllers`]: what sits in the two jacks and the console switches.
//! - [`event`]: the input table the controllers and switches read.
//! - [`cart`]: cartridge images and their bankswitching schemes.
//! - [`console`]: the four on one bus, run a frame at a time.
//!
//! The ALE layer sits on top; nothing here imports it (`tests/layers.rs` checks).

pub mod cart;
pub mod console;
pub mod controllers;
pub mod cpu;
pub mod event;
pub mod riot;
pub mod tia;
