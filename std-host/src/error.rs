//! The host's error: what went wrong, with the file, the step or the core error behind it.
//!
//! A message is built from a chain: each [`Error`] says its own part (`Display`) and
//! hands on its cause (`source()`); [`Error::report`] joins them on one line, as
//! `std-host` prints them: `error: cannot resume: runs/x/config.json: corrupt: ...`.
//! [`ResultExt::context`] puts the step or file a caller knows in front of an error.

use std::path::{Path, PathBuf};

use dqn_core::ale::{EnvError, LoadError};
use dqn_core::learn::agent::AgentError;
use dqn_core::learn::net::{NetError, safetensors};
use dqn_core::learn::replay::ReplayError;

/// Everything a subcommand of `std-host` can stop with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system refused a file operation. `action` completes "cannot ...":
    /// `read`, `write`, `create`, or with what the file is, `read ROM`.
    #[error("cannot {action} {}", path.display())]
    Io {
        path: PathBuf,
        action: &'static str,
        source: std::io::Error,
    },
    /// A file whose contents are bad or unusable here: truncated, corrupt, edited, not
    /// what it should hold, or a setting this machine or run cannot take.
    #[error("{}: {detail}", path.display())]
    Format { path: PathBuf, detail: String },
    /// The arguments ask for what cannot be done: flags that do not go together, a name
    /// that is not known, a checkpoint of another game or network, a run directory in
    /// use. The message says what to change.
    #[error("{0}")]
    Usage(String),
    /// The training produced a NaN or an infinity; says where, and what is left.
    #[error("{0}")]
    Diverged(String),
    /// A signal stopped the run at an episode boundary, after its checkpoint.
    #[error(
        "stopped by {signal} at agent step {step}; continue with: std-host train --resume {}",
        run_dir.display()
    )]
    Interrupted {
        signal: &'static str,
        step: u64,
        run_dir: PathBuf,
    },
    /// The worker threads could not be started.
    #[error("cannot start {threads} worker threads")]
    Threads {
        threads: usize,
        source: std::io::Error,
    },
    /// An encoder refused what it was given (`what`: the GIF, the PNG, state.json).
    #[error("cannot encode {what}")]
    Encode {
        what: &'static str,
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The ROM could not be made an environment.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// The environment refused a mode, a difficulty or a reset.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The network refused its input.
    #[error(transparent)]
    Net(#[from] NetError),
    /// The replay memory refused its storage or restored counters.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// The agent stopped.
    #[error(transparent)]
    Agent(#[from] AgentError),
    /// A safetensors file is malformed or holds other tensors.
    #[error(transparent)]
    Safetensors(#[from] safetensors::Error),
    /// `source` happened while doing `context` (a step, a file).
    #[error("{context}")]
    Context { context: String, source: Box<Error> },
}

/// The result of the host's operations.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// `Error::Io` of `path` for `map_err`: `fs::read(&p).map_err(Error::io("read", &p))`.
    pub fn io<'p>(
        action: &'static str,
        path: &'p Path,
    ) -> impl FnOnce(std::io::Error) -> Error + Copy + 'p {
        move |source| Error::Io {
            path: path.to_path_buf(),
            action,
            source,
        }
    }

    /// `Error::Format` of `path`.
    pub fn format(path: &Path, detail: impl Into<String>) -> Error {
        Error::Format {
            path: path.to_path_buf(),
            detail: detail.into(),
        }
    }

    /// `Error::Encode` of `what` for `map_err`.
    pub fn encode<E: std::error::Error + Send + Sync + 'static>(
        what: &'static str,
    ) -> impl FnOnce(E) -> Error + Copy {
        move |e| Error::Encode {
            what,
            source: Box::new(e),
        }
    }

    /// This error and its causes on one line, outermost first, joined by `: `.
    pub fn report(&self) -> String {
        let mut line = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(c) = cause {
            line.push_str(": ");
            line.push_str(&c.to_string());
            cause = c.source();
        }
        line
    }
}

/// Says what a failed step was doing: `rom::load(s).context("cannot resume")`. Any
/// error that converts into [`Error`] takes it; an `std::io::Error` has none, so that
/// its path is given with [`Error::io`].
pub trait ResultExt<T> {
    /// The error behind `context`.
    fn context(self, context: impl Into<String>) -> Result<T>;
    /// [`ResultExt::context`] with the context built only on failure.
    fn with_context<C: Into<String>>(self, context: impl FnOnce() -> C) -> Result<T>;
}

impl<T, E: Into<Error>> ResultExt<T> for std::result::Result<T, E> {
    fn context(self, context: impl Into<String>) -> Result<T> {
        self.with_context(|| context)
    }

    fn with_context<C: Into<String>>(self, context: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| Error::Context {
            context: context().into(),
            source: Box::new(e.into()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_is_the_chain_on_one_line() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file");
        let e = Err::<(), _>(Error::io("read", Path::new("runs/x/config.json"))(io))
            .context("cannot resume")
            .unwrap_err();
        assert_eq!(e.to_string(), "cannot resume");
        assert_eq!(
            e.report(),
            "cannot resume: cannot read runs/x/config.json: No such file"
        );
        // A core error's message is said once, though it wraps another.
        let e = Err::<(), _>(LoadError::Rom(dqn_core::emu::cart::RomError::Empty))
            .with_context(|| "ROM x.bin")
            .unwrap_err();
        assert_eq!(e.report(), "ROM x.bin: the ROM image is empty");
        let e = Error::format(Path::new("s.u8"), "5 bytes is not a whole number of states");
        assert_eq!(e.report(), "s.u8: 5 bytes is not a whole number of states");
    }

    #[test]
    fn errors_cross_threads() {
        fn send_sync<T: Send + Sync + 'static>() {}
        send_sync::<Error>();
    }
}
