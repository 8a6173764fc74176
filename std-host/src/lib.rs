//! The library half of `std-host`: each subcommand's arguments and implementation, and
//! the file handling they share. The binary (`main.rs`) only parses and dispatches; the
//! golden suites in `dqn-tests` call the same code.

pub mod amx;
pub mod arch;
pub mod args;
pub mod bench;
pub mod bench_emu;
pub mod builtin;
pub mod checkpoint;
pub mod error;
pub mod eval;
pub mod export;
pub mod files;
pub mod font;
pub mod infer;
pub mod learner;
pub mod play;
pub mod plot;
pub mod pool;
pub mod record;
pub mod rom;
pub mod signals;
pub mod states;
pub mod train;
