//! The persistent worker threads the core's network passes and optimizer split their work
//! over ([`dqn_core::learn::net::Parallel`]), built on first use and kept for the life
//! of the process, so no update starts a thread.
//!
//! One update hands out dozens of jobs a few microseconds to a millisecond long, one per
//! matrix product, so the hand-off must cost far less than a thread wake-up. A job has
//! `threads` shares; every thread, the caller included, claims shares from a counter
//! until none is left, so a worker that is slow to wake (the machine busy with other
//! processes) leaves its share to the caller instead of stalling it. Which thread runs a
//! share never changes what the share computes. Idle workers spin on the job counter
//! for a while after their last share, then sleep on a condition variable: between
//! updates (the agent stepping the emulator) they cost nothing.

use crate::error::{Error, Result};
use dqn_core::learn::net::Parallel;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// How long an idle worker spins before it sleeps: longer than the gaps between the
/// products of one update, shorter than the agent's steps between updates.
const SPIN: Duration = Duration::from_micros(200);

/// Spins before a waiting thread starts yielding its core on every check (a few
/// microseconds), so that an oversubscribed machine still makes progress.
const YIELD_AFTER: u32 = 4096;

/// A job as the workers see it: the caller's closure with its lifetime erased.
#[derive(Clone, Copy)]
struct Job(*const (dyn Fn(usize) + Sync));

// SAFETY: the closure is `Sync`, so calling it from other threads is allowed; the pointer
// is only called for a share claimed while `Pool::run` (which owns the borrow) waits
// for that share to finish.
unsafe impl Send for Job {}

struct Shared {
    /// The current job and its number.
    job: Mutex<(u64, Option<Job>)>,
    wake: Condvar,
    /// The current job's number; a change wakes the workers.
    epoch: AtomicU64,
    /// The job's number (high 32 bits) and its next unclaimed share (low 32 bits): a
    /// share is claimed by a compare-and-swap that only succeeds for the current job.
    claim: AtomicU64,
    /// Shares of the current job finished.
    done: AtomicUsize,
    /// Workers asleep on `wake`.
    sleeping: AtomicUsize,
    /// A worker's share of the current job panicked.
    panicked: AtomicBool,
}

impl Shared {
    /// Claims the next share of job `epoch`, if any is left.
    fn claim(&self, epoch: u64, shares: usize) -> Option<usize> {
        let tag = (epoch & 0xffff_ffff) << 32;
        let mut cur = self.claim.load(Ordering::Acquire);
        loop {
            let next = (cur & 0xffff_ffff) as usize;
            if cur & !0xffff_ffff != tag || next >= shares {
                return None;
            }
            match self.claim.compare_exchange_weak(
                cur,
                cur + 1,
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                Ok(_) => return Some(next),
                Err(now) => cur = now,
            }
        }
    }
}

/// A pool of `threads` threads: the caller and `threads - 1` workers.
pub struct Pool {
    shared: Arc<Shared>,
    threads: usize,
    /// `run` is not reentrant: one job at a time.
    busy: Mutex<()>,
}

impl Parallel for Pool {
    fn threads(&self) -> usize {
        self.threads
    }

    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let _one = self.busy.lock().unwrap_or_else(|e| e.into_inner());
        let s = &*self.shared;
        // SAFETY (lifetime erasure): a worker calls this pointer only for a share it
        // claimed, and this function returns only after every share has finished, so the
        // closure outlives every call.
        let erased: &'static (dyn Fn(usize) + Sync) = unsafe { std::mem::transmute(job) };
        let epoch = s.epoch.load(Ordering::Relaxed) + 1;
        s.done.store(0, Ordering::Relaxed);
        {
            let mut slot = s.job.lock().unwrap_or_else(|e| e.into_inner());
            *slot = (epoch, Some(Job(erased)));
            s.claim
                .store((epoch & 0xffff_ffff) << 32, Ordering::Release);
            s.epoch.store(epoch, Ordering::Release);
        }
        if s.sleeping.load(Ordering::Acquire) > 0 {
            s.wake.notify_all();
        }
        let mut mine = Ok(());
        while let Some(t) = s.claim(epoch, self.threads) {
            let r = catch_unwind(AssertUnwindSafe(|| job(t)));
            s.done.fetch_add(1, Ordering::AcqRel);
            if r.is_err() && mine.is_ok() {
                mine = r;
            }
        }
        let mut spins = 0u32;
        while s.done.load(Ordering::Acquire) != self.threads {
            // A share a worker claimed and then lost its core for: give the core away
            // rather than spin through the time slice.
            spins = spins.saturating_add(1);
            if spins < YIELD_AFTER {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if s.panicked.swap(false, Ordering::AcqRel) {
            panic!("a worker thread panicked in a network job");
        }
    }
}

fn worker(s: Arc<Shared>, shares: usize) {
    let mut seen = 0u64;
    loop {
        let start = Instant::now();
        let mut spins = 0u32;
        while s.epoch.load(Ordering::Acquire) == seen {
            spins = spins.wrapping_add(1);
            if spins < YIELD_AFTER {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
            if spins.is_multiple_of(256) && start.elapsed() > SPIN {
                let mut slot = s.job.lock().unwrap_or_else(|e| e.into_inner());
                s.sleeping.fetch_add(1, Ordering::AcqRel);
                while s.epoch.load(Ordering::Acquire) == seen {
                    slot = s.wake.wait(slot).unwrap_or_else(|e| e.into_inner());
                }
                s.sleeping.fetch_sub(1, Ordering::AcqRel);
                break;
            }
        }
        let (epoch, job) = *s.job.lock().unwrap_or_else(|e| e.into_inner());
        seen = epoch;
        let Some(Job(f)) = job else { continue };
        while let Some(t) = s.claim(epoch, shares) {
            // SAFETY: share `t` of job `epoch` was claimed, so `Pool::run` is still
            // waiting for it and the closure is alive (see there).
            let f = unsafe { &*f };
            if catch_unwind(AssertUnwindSafe(|| f(t))).is_err() {
                s.panicked.store(true, Ordering::Release);
            }
            s.done.fetch_add(1, Ordering::AcqRel);
        }
    }
}

/// The process's pool of `threads` threads (built on first use).
pub fn pool(threads: usize) -> Result<&'static Pool> {
    static POOLS: OnceLock<Mutex<Vec<&'static Pool>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(Vec::new()));
    // The list is only pushed to, so a panic elsewhere cannot leave it half-changed.
    let mut pools = pools.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = pools.iter().find(|p| p.threads == threads) {
        return Ok(p);
    }
    if threads == 0 {
        return Err(Error::Usage(
            "a worker pool needs at least one thread".to_string(),
        ));
    }
    let shared = Arc::new(Shared {
        job: Mutex::new((0, None)),
        wake: Condvar::new(),
        epoch: AtomicU64::new(0),
        claim: AtomicU64::new(0),
        done: AtomicUsize::new(0),
        sleeping: AtomicUsize::new(0),
        panicked: AtomicBool::new(false),
    });
    for t in 1..threads {
        let s = Arc::clone(&shared);
        std::thread::Builder::new()
            .name(format!("dqn-worker-{t}"))
            .spawn(move || worker(s, threads))
            .map_err(|source| Error::Threads { threads, source })?;
    }
    // One pool per thread count for the whole process: leaked on purpose.
    let p: &'static Pool = Box::leak(Box::new(Pool {
        shared,
        threads,
        busy: Mutex::new(()),
    }));
    pools.push(p);
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_share_runs_once_per_job() {
        let p = pool(3).unwrap();
        for round in 0..2000 {
            let hits: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
            p.run(&|t| {
                hits[t].fetch_add(1, Ordering::Relaxed);
            });
            for h in &hits {
                assert_eq!(h.load(Ordering::Relaxed), 1, "round {round}");
            }
            if round % 500 == 0 {
                // Let the workers fall asleep, so the wake-up path runs too.
                std::thread::sleep(Duration::from_millis(2));
            }
        }
    }
}
