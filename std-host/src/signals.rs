//! Stopping a run cleanly on SIGINT (Ctrl-C) or SIGTERM.
//!
//! The first signal only raises a flag: the training loop sees it after the current
//! agent step, plays on to the end of the current game (a checkpoint can only be resumed
//! from an episode boundary, where the whole state is the counters, the RNG key, the
//! networks, the optimizer and the replay memory), writes a checkpoint and returns. A
//! second signal ends the process at once with the shell's status for the signal
//! (128 + its number), leaving the last checkpoint written before it.

use std::sync::atomic::{AtomicI32, Ordering};

/// The first signal received (0: none).
static RECEIVED: AtomicI32 = AtomicI32::new(0);

#[cfg(unix)]
extern "C" fn on_signal(sig: libc::c_int) {
    if RECEIVED
        .compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst)
        .is_err()
    {
        // SAFETY: _exit is async-signal-safe; it ends the process without running
        // destructors or flushing buffers, which is what a second Ctrl-C asks for.
        unsafe { libc::_exit(128 + sig) };
    }
}

/// Installs the handler for SIGINT and SIGTERM (idempotent) and clears the flag.
pub fn install() {
    RECEIVED.store(0, Ordering::SeqCst);
    #[cfg(unix)]
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler only touches an atomic and calls _exit, both
        // async-signal-safe; the sigaction struct is zeroed and then filled in.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as usize;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(sig, &action, std::ptr::null_mut());
        }
    }
}

/// The signal that asked the run to stop, if one did: `SIGINT` or `SIGTERM`.
pub fn received() -> Option<&'static str> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        #[cfg(unix)]
        libc::SIGTERM => Some("SIGTERM"),
        _ => Some("SIGINT"),
    }
}
