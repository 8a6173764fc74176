//! `dqn-core` compiled to `wasm32-unknown-unknown` for a web page, exported as plain
//! `extern "C"` functions over static buffers: no allocator, no bindings generator, a
//! small hand-written loader (`dqn.js`). Every value crossing the boundary is a number,
//! a pointer into the module's memory or a length, so the loader is a few lines per
//! function; wasm-bindgen would add a second toolchain (its CLI must match the crate
//! version) for what `Uint8Array` views on the memory already do.
//!
//! Two modules are built from this source, by feature:
//!
//! - `play` ([`play`]): the page's. One game (built-in Catch or the user's ROM) for the
//!   keyboard at 60 Hz, the same game seen through phi for a network (the shipped Catch
//!   network or a checkpoint's `network.safetensors`), its Q-values; and the entry points
//!   the browser test drives (frame digests, fixture Q-values).
//! - `train` ([`train`]): the Web Worker's. The paper's agent (nips2013: network, phi,
//!   Lasagne's RMSProp, one update per step) with its replay memory, run a few steps per
//!   call so the worker can report progress between calls.
//!
//! A module instance serves one ROM and one run: the page instantiates the module again
//! for another ROM or a fresh training run, which is what lets every big buffer be a
//! static handed out once ([`glue::Once`]).
#![no_std]

mod glue;
#[cfg(feature = "play")]
pub mod play;
#[cfg(feature = "train")]
pub mod train;

#[cfg(all(feature = "play", feature = "train"))]
compile_error!("build one module at a time: --features play, or --features train");
