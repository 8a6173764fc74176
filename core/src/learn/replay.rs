//! The replay memory D of Algorithm 1: a fixed number of transitions over storage the
//! caller provides, every preprocessed frame stored once.
//!
//! Slot `i` holds one agent step: the newest frame of the state the agent acted in
//! (84x84 u8), the action taken (its index in the game's minimal action set), the
//! (clipped) reward and two flags: *terminal* (the step ended the episode, so no
//! bootstrap) and *start* (the frame is the first of an episode). The state of slot `i`
//! is rebuilt at sampling time from the frames of slots `i-3..=i`, and the next state
//! from `i-2..=i+1`; a frame from before the episode's start is replaced by zeros, so a
//! stack never reaches across an episode start (DeepMind's `concatFrames`). The frame
//! after a terminal step belongs to the next episode and is never read as a next state.
//!
//! A transition is sampled only when everything it needs is stored: its next frame has
//! been written (so the newest slot is never sampled), the frames of its stacks have not
//! been overwritten, and, when it is not terminal, its next frame is not the start of a
//! new episode (a truncated episode). Sampling is uniform over those, by rejection, from
//! the caller's random generator.
//!
//! Storage: [`ReplayMemory::bytes_for`] bytes for a capacity, frames first
//! (`capacity * 7056` bytes, 7.06 GB for the paper's one million), then 6 bytes of
//! metadata per slot. A host can hand in lazily committed memory (a fresh `mmap` or
//! `calloc`): slots are written in order, so resident memory grows with use.

use core::fmt;
use rand_core::RngCore;

use crate::learn::preprocess::{FRAME_LEN, STACK, STATE_LEN};

/// Bytes of metadata per slot: action, flags, reward (f32 little-endian).
pub const META_LEN: usize = 6;
/// Bytes of storage per slot.
pub const SLOT_LEN: usize = FRAME_LEN + META_LEN;
/// Draws before sampling gives up on finding a valid transition.
pub const MAX_DRAWS: u32 = 10_000;

const TERMINAL: u8 = 1;
const START: u8 = 2;

/// What the replay memory refuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ReplayError {
    /// Capacity below the minimum (a transition needs its frame and the next).
    CapacityTooSmall(usize),
    /// The storage has this many bytes, [`ReplayMemory::bytes_for`] asks for more.
    StorageTooSmall { have: usize, need: usize },
    /// Nothing sampleable is stored yet.
    Empty,
    /// [`MAX_DRAWS`] draws found no valid transition.
    NoValidTransition,
    /// The output buffers of a minibatch disagree in length.
    BatchMismatch,
    /// Restored counters that cannot describe this memory.
    BadState,
}

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ReplayError::CapacityTooSmall(n) => {
                write!(
                    f,
                    "replay capacity {n} is too small (at least {})",
                    MIN_CAPACITY
                )
            }
            ReplayError::StorageTooSmall { have, need } => write!(
                f,
                "replay storage has {have} bytes, {need} are needed for this capacity"
            ),
            ReplayError::Empty => write!(f, "the replay memory holds no complete transition"),
            ReplayError::NoValidTransition => write!(
                f,
                "no valid transition found in {MAX_DRAWS} draws (replay too small for its episodes?)"
            ),
            ReplayError::BatchMismatch => write!(f, "minibatch buffers have different lengths"),
            ReplayError::BadState => write!(f, "replay counters are inconsistent"),
        }
    }
}

impl core::error::Error for ReplayError {}

/// Smallest capacity: a state's four frames plus the next one.
pub const MIN_CAPACITY: usize = STACK + 1;

/// One step as it is stored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<'f> {
    /// The newest frame of the state acted in.
    pub frame: &'f [u8; FRAME_LEN],
    /// Index of the action in the minimal action set.
    pub action: u8,
    pub reward: f32,
    /// The step ended the episode (for learning: game over, or a life lost).
    pub terminal: bool,
    /// `frame` is the first frame of an episode.
    pub start: bool,
}

/// Where a minibatch is written: `n` samples, states `[n, 4, 84, 84]`.
pub struct BatchBuffers<'b> {
    pub states: &'b mut [u8],
    pub actions: &'b mut [u8],
    pub rewards: &'b mut [f32],
    pub terminals: &'b mut [bool],
    pub next_states: &'b mut [u8],
}

/// The replay memory over caller storage.
pub struct ReplayMemory<'s> {
    frames: &'s mut [u8],
    meta: &'s mut [u8],
    capacity: usize,
    /// Next slot to write.
    cursor: usize,
    /// Slots holding data.
    len: usize,
}

impl<'s> ReplayMemory<'s> {
    /// Storage bytes for `capacity` slots; `usize::MAX` (which no allocation can
    /// satisfy) where the product does not fit, so that no capacity makes it panic.
    pub const fn bytes_for(capacity: usize) -> usize {
        capacity.saturating_mul(SLOT_LEN)
    }

    /// An empty memory of `capacity` slots in `storage` (its contents are ignored).
    pub fn new(storage: &'s mut [u8], capacity: usize) -> Result<Self, ReplayError> {
        if capacity < MIN_CAPACITY {
            return Err(ReplayError::CapacityTooSmall(capacity));
        }
        let need = capacity
            .checked_mul(SLOT_LEN)
            .ok_or(ReplayError::CapacityTooSmall(capacity))?;
        if storage.len() < need {
            return Err(ReplayError::StorageTooSmall {
                have: storage.len(),
                need,
            });
        }
        let (frames, rest) = storage.split_at_mut(capacity * FRAME_LEN);
        let meta = &mut rest[..capacity * META_LEN];
        Ok(ReplayMemory {
            frames,
            meta,
            capacity,
            cursor: 0,
            len: 0,
        })
    }

    /// A memory whose storage already holds `len` slots ending before `cursor` (a
    /// checkpoint's): the storage must be what [`ReplayMemory::storage`] gave.
    pub fn restore(
        storage: &'s mut [u8],
        capacity: usize,
        cursor: usize,
        len: usize,
    ) -> Result<Self, ReplayError> {
        let mut m = Self::new(storage, capacity)?;
        if cursor >= capacity || len > capacity || (len < capacity && cursor != len) {
            return Err(ReplayError::BadState);
        }
        m.cursor = cursor;
        m.len = len;
        Ok(m)
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Slots holding data.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Next slot to be written.
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    /// The used storage: the frames of slots `0..len` and, separately, their metadata
    /// (what a checkpoint saves; with `restore` it rebuilds the memory).
    pub fn storage(&self) -> (&[u8], &[u8]) {
        (
            &self.frames[..self.len * FRAME_LEN],
            &self.meta[..self.len * META_LEN],
        )
    }

    /// Mutable [`ReplayMemory::storage`] for slots `0..len` (loading a checkpoint after
    /// [`ReplayMemory::restore`]).
    pub fn storage_mut(&mut self) -> (&mut [u8], &mut [u8]) {
        (
            &mut self.frames[..self.len * FRAME_LEN],
            &mut self.meta[..self.len * META_LEN],
        )
    }

    /// Stores one step, overwriting the oldest when full.
    pub fn push(&mut self, step: &Step<'_>) {
        let i = self.cursor;
        self.frames[i * FRAME_LEN..(i + 1) * FRAME_LEN].copy_from_slice(step.frame);
        let m = &mut self.meta[i * META_LEN..(i + 1) * META_LEN];
        m[0] = step.action;
        m[1] = (u8::from(step.terminal) * TERMINAL) | (u8::from(step.start) * START);
        m[2..6].copy_from_slice(&step.reward.to_le_bytes());
        self.cursor = (i + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Slot of the `age`-th oldest stored step (`age < len`).
    fn slot(&self, age: usize) -> usize {
        (self.cursor + self.capacity - self.len + age) % self.capacity
    }

    fn flags(&self, slot: usize) -> u8 {
        self.meta[slot * META_LEN + 1]
    }

    /// Whether the step `age` steps after the oldest can be sampled.
    fn valid(&self, age: usize) -> bool {
        if age + 1 >= self.len {
            return false; // its next frame is not stored yet
        }
        let slot = self.slot(age);
        let next = self.slot(age + 1);
        let f = self.flags(slot);
        if f & TERMINAL == 0 && self.flags(next) & START != 0 {
            return false; // truncated episode: the next frame is another episode's
        }
        // The frames before it, back to the episode start, must still be stored.
        for back in 0..STACK - 1 {
            if self.flags(self.slot(age - back)) & START != 0 {
                return true;
            }
            if age == back {
                return false;
            }
        }
        true
    }

    /// Writes the stack ending at the `age`-th oldest step into `out` (`[4, 84, 84]`):
    /// frames at or after the episode start, zeros before it.
    fn write_stack(&self, age: usize, out: &mut [u8]) {
        let mut reached_start = false;
        for k in 0..STACK {
            // k = 0 is the newest frame, written to channel 3.
            let channel = STACK - 1 - k;
            let dst = &mut out[channel * FRAME_LEN..(channel + 1) * FRAME_LEN];
            if reached_start || k > age {
                dst.fill(0);
                continue;
            }
            let slot = self.slot(age - k);
            dst.copy_from_slice(&self.frames[slot * FRAME_LEN..(slot + 1) * FRAME_LEN]);
            if self.flags(slot) & START != 0 {
                reached_start = true;
            }
        }
    }

    /// Whether a minibatch can be drawn (at least one complete transition).
    pub fn can_sample(&self) -> bool {
        self.len >= 2
    }

    /// Draws `out.actions.len()` transitions uniformly (with replacement) from the valid
    /// ones and writes them into `out`.
    pub fn sample(&self, rng: &mut impl RngCore, out: BatchBuffers<'_>) -> Result<(), ReplayError> {
        let n = out.actions.len();
        if out.rewards.len() != n
            || out.terminals.len() != n
            || out.states.len() != n * STATE_LEN
            || out.next_states.len() != n * STATE_LEN
        {
            return Err(ReplayError::BatchMismatch);
        }
        if !self.can_sample() {
            return Err(ReplayError::Empty);
        }
        // Candidates: every step but the newest.
        let candidates = (self.len - 1) as u64;
        for b in 0..n {
            let mut draws = 0;
            let age = loop {
                let age = below(rng, candidates) as usize;
                if self.valid(age) {
                    break age;
                }
                draws += 1;
                if draws == MAX_DRAWS {
                    return Err(ReplayError::NoValidTransition);
                }
            };
            let slot = self.slot(age);
            let m = &self.meta[slot * META_LEN..(slot + 1) * META_LEN];
            out.actions[b] = m[0];
            out.terminals[b] = m[1] & TERMINAL != 0;
            out.rewards[b] = f32::from_le_bytes([m[2], m[3], m[4], m[5]]);
            self.write_stack(age, &mut out.states[b * STATE_LEN..(b + 1) * STATE_LEN]);
            self.write_stack(
                age + 1,
                &mut out.next_states[b * STATE_LEN..(b + 1) * STATE_LEN],
            );
        }
        Ok(())
    }
}

/// A uniform integer in `0..n` (`n > 0`), without modulo bias (Lemire's multiply and
/// reject).
pub fn below(rng: &mut impl RngCore, n: u64) -> u64 {
    if n <= 1 {
        return 0;
    }
    let threshold = n.wrapping_neg() % n;
    loop {
        let m = u128::from(rng.next_u64()) * u128::from(n);
        if (m as u64) >= threshold {
            return (m >> 64) as u64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;
    use rand_xorshift::XorShiftRng;

    extern crate std;
    use std::vec;
    use std::vec::Vec;

    fn frame(v: u8) -> [u8; FRAME_LEN] {
        [v; FRAME_LEN]
    }

    #[test]
    fn storage_size_of_any_capacity_is_an_answer_not_a_panic() {
        assert_eq!(ReplayMemory::bytes_for(1000), 1000 * SLOT_LEN);
        assert_eq!(ReplayMemory::bytes_for(1 << 62), usize::MAX);
        assert_eq!(ReplayMemory::bytes_for(usize::MAX), usize::MAX);
    }

    /// Pushes steps whose frame value is `id`, rewards `id as f32`.
    fn push(m: &mut ReplayMemory<'_>, id: u8, terminal: bool, start: bool) {
        m.push(&Step {
            frame: &frame(id),
            action: id % 3,
            reward: f32::from(id),
            terminal,
            start,
        });
    }

    fn stack_values(s: &[u8]) -> [u8; 4] {
        let mut v = [0; 4];
        for (c, x) in v.iter_mut().enumerate() {
            let f = &s[c * FRAME_LEN..(c + 1) * FRAME_LEN];
            assert!(f.iter().all(|&p| p == f[0]));
            *x = f[0];
        }
        v
    }

    fn sample_all(m: &ReplayMemory<'_>, n: usize, seed: u64) -> Vec<([u8; 4], [u8; 4], f32, bool)> {
        let mut rng = XorShiftRng::seed_from_u64(seed);
        let mut states = vec![0u8; n * STATE_LEN];
        let mut next = vec![0u8; n * STATE_LEN];
        let mut actions = vec![0u8; n];
        let mut rewards = vec![0f32; n];
        let mut terminals = vec![false; n];
        m.sample(
            &mut rng,
            BatchBuffers {
                states: &mut states,
                actions: &mut actions,
                rewards: &mut rewards,
                terminals: &mut terminals,
                next_states: &mut next,
            },
        )
        .unwrap();
        (0..n)
            .map(|b| {
                (
                    stack_values(&states[b * STATE_LEN..(b + 1) * STATE_LEN]),
                    stack_values(&next[b * STATE_LEN..(b + 1) * STATE_LEN]),
                    rewards[b],
                    terminals[b],
                )
            })
            .collect()
    }

    #[test]
    fn stacks_never_cross_an_episode_start() {
        let cap = 16;
        let mut storage = vec![0u8; ReplayMemory::bytes_for(cap)];
        let mut m = ReplayMemory::new(&mut storage, cap).unwrap();
        // Episode A: 1..=5 (5 terminal); episode B: 6..=9 (so far).
        for id in 1..=5u8 {
            push(&mut m, id, id == 5, id == 1);
        }
        for id in 6..=9u8 {
            push(&mut m, id, false, id == 6);
        }
        let samples = sample_all(&m, 400, 7);
        let mut seen = [false; 10];
        for (s, n, r, t) in samples {
            let id = s[3];
            seen[usize::from(id)] = true;
            assert_eq!(r, f32::from(id));
            assert_eq!(t, id == 5);
            assert_ne!(id, 9, "the newest step has no next frame yet");
            let ep_start = if id <= 5 { 1 } else { 6 };
            for k in 0..4u8 {
                let want = if id >= ep_start + k { id - k } else { 0 };
                assert_eq!(s[3 - usize::from(k)], want, "state of {id}");
            }
            if id != 5 {
                assert_eq!(n[3], id + 1);
                for k in 0..4u8 {
                    let nid = id + 1;
                    let want = if nid >= ep_start + k { nid - k } else { 0 };
                    assert_eq!(n[3 - usize::from(k)], want, "next state of {id}");
                }
            }
        }
        for (id, seen) in seen.iter().enumerate().skip(1).take(8) {
            assert!(seen, "step {id} never sampled");
        }
    }

    #[test]
    fn wrapped_memory_never_uses_overwritten_frames() {
        let cap = 8;
        let mut storage = vec![0u8; ReplayMemory::bytes_for(cap)];
        let mut m = ReplayMemory::new(&mut storage, cap).unwrap();
        // One long episode 1..=20: slots now hold 13..=20.
        for id in 1..=20u8 {
            push(&mut m, id, false, id == 1);
        }
        assert_eq!(m.len(), cap);
        for (s, n, _, _) in sample_all(&m, 300, 3) {
            let id = s[3];
            // Needs id-3 >= 13 and id+1 <= 20.
            assert!((16..=19).contains(&id), "{id}");
            assert_eq!(s, [id - 3, id - 2, id - 1, id]);
            assert_eq!(n, [id - 2, id - 1, id, id + 1]);
        }
    }

    #[test]
    fn truncated_episode_end_is_not_sampled() {
        let cap = 10;
        let mut storage = vec![0u8; ReplayMemory::bytes_for(cap)];
        let mut m = ReplayMemory::new(&mut storage, cap).unwrap();
        for id in 1..=4u8 {
            push(&mut m, id, false, id == 1); // 4 is followed by a new episode
        }
        for id in 5..=7u8 {
            push(&mut m, id, false, id == 5);
        }
        for (s, _, _, _) in sample_all(&m, 300, 11) {
            assert_ne!(s[3], 4);
            assert_ne!(s[3], 7);
        }
    }

    #[test]
    fn refuses_bad_storage_and_state() {
        let mut small = vec![0u8; 10];
        assert!(matches!(
            ReplayMemory::new(&mut small, 8),
            Err(ReplayError::StorageTooSmall { .. })
        ));
        assert_eq!(
            ReplayMemory::new(&mut small, 2).err(),
            Some(ReplayError::CapacityTooSmall(2))
        );
        let mut storage = vec![0u8; ReplayMemory::bytes_for(8)];
        assert_eq!(
            ReplayMemory::restore(&mut storage, 8, 9, 3).err(),
            Some(ReplayError::BadState)
        );
        assert_eq!(
            ReplayMemory::restore(&mut storage, 8, 2, 3).err(),
            Some(ReplayError::BadState)
        );
        let m = ReplayMemory::new(&mut storage, 8).unwrap();
        let mut rng = XorShiftRng::seed_from_u64(0);
        let r = m.sample(
            &mut rng,
            BatchBuffers {
                states: &mut [],
                actions: &mut [],
                rewards: &mut [],
                terminals: &mut [],
                next_states: &mut [],
            },
        );
        assert_eq!(r, Err(ReplayError::Empty));
    }

    #[test]
    fn below_is_in_range_and_roughly_uniform() {
        let mut rng = XorShiftRng::seed_from_u64(5);
        let mut counts = [0u32; 7];
        for _ in 0..70_000 {
            counts[below(&mut rng, 7) as usize] += 1;
        }
        for c in counts {
            assert!((9_000..11_000).contains(&c), "{counts:?}");
        }
        assert_eq!(below(&mut rng, 1), 0);
    }
}
