//! The paper's preprocessing phi: from ALE screens to 84x84 grey frames, and the stack of
//! the last four of them that the Q-network sees.
//!
//! Two modes ([`PhiMode`]):
//!
//! - [`PhiMode::Nips2013`], the paper's: the last frame of the skip in ALE's greyscale,
//!   resized to 110 rows x 84 columns with area averaging, rows 18..102 kept (84x84), as
//!   the best-known public reimplementations of the paper crop it (`deep_q_rl`'s
//!   `crop` method, offset 18).
//! - [`PhiMode::Nature2015`]: the pixel-wise maximum of the last two frames of the skip
//!   (each in ALE's greyscale), resized to 84x84 with area averaging: gymnasium's
//!   `AtariPreprocessing` (`cv2.resize(..., interpolation=cv2.INTER_AREA)`).
//!
//! # Area averaging, bit for bit
//!
//! [`AreaResize`] reproduces OpenCV's `INTER_AREA` down-scaling of a u8 image with a
//! non-integer ratio (`resizeArea_<uchar, float>`): every destination pixel is the
//! average of the source pixels its footprint covers, partly covered pixels weighted by
//! the covered fraction. OpenCV computes the weights in double precision, stores them as
//! f32, and accumulates in f32 in a fixed order: for each source row (in order), a
//! horizontal pass `buf[dx] += src[sx] * alpha` over the column table, then
//! `sum[dx] += beta * buf[dx]` (the first row of a destination row assigns instead of
//! adding); the destination is `sum` rounded half to even and saturated. Any other order
//! of the same sums differs in the last bit often enough to flip a rounding, so this
//! module keeps exactly that order. `fixtures/preprocess/` holds frames and OpenCV's
//! outputs; `tests/preprocess_golden.rs` checks u8 equality.

use libm::rintf;

use crate::ale::screen::{SCREEN_HEIGHT, SCREEN_PIXELS, SCREEN_WIDTH};

/// Side of a preprocessed frame.
pub const FRAME_SIDE: usize = 84;
/// Bytes of one preprocessed frame, `[84, 84]` u8.
pub const FRAME_LEN: usize = FRAME_SIDE * FRAME_SIDE;
/// Frames in a state (the paper's "last 4 frames").
pub const STACK: usize = 4;
/// Bytes of one state, `[4, 84, 84]` u8, oldest frame first.
pub const STATE_LEN: usize = STACK * FRAME_LEN;

/// Rows of the intermediate image of [`PhiMode::Nips2013`] (`84 * 210 / 160`, rounded).
pub const NIPS_RESIZED_ROWS: usize = 110;
/// First row kept of the 110-row image ([`PhiMode::Nips2013`]).
pub const NIPS_CROP_TOP: usize = 18;

/// Which preprocessing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PhiMode {
    /// The paper: grey, 110x84 area resize, rows 18..102.
    Nips2013,
    /// Nature / gymnasium: max of the last two grey frames, 84x84 area resize.
    Nature2015,
}

impl PhiMode {
    /// `nips2013` or `nature2015`.
    pub const fn name(self) -> &'static str {
        match self {
            PhiMode::Nips2013 => "nips2013",
            PhiMode::Nature2015 => "nature2015",
        }
    }

    /// How many of the last frames of a skip the mode reads (1 or 2).
    pub const fn frames_used(self) -> usize {
        match self {
            PhiMode::Nips2013 => 1,
            PhiMode::Nature2015 => 2,
        }
    }
}

/// One entry of an area table: destination index, source index, weight.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Tap {
    dst: u16,
    src: u16,
    weight: f32,
}

/// Most entries of a table: each source index feeds at most two destinations.
const MAX_TAPS: usize = 2 * SCREEN_HEIGHT;

/// The taps of a 1-D area down-scaling of `src_len` samples to `dst_len`.
#[derive(Clone, Copy, Debug)]
struct AreaTable {
    taps: [Tap; MAX_TAPS],
    len: usize,
}

impl AreaTable {
    /// The footprint of destination `d` is `[d * scale, (d + 1) * scale)` in source
    /// coordinates; a source sample fully inside weighs `1 / width`, the partly covered
    /// first and last ones their covered fraction of that (fractions under 1e-3 are
    /// dropped, as OpenCV does). Needs `src_len >= dst_len`.
    fn new(src_len: usize, dst_len: usize) -> AreaTable {
        let mut t = AreaTable {
            taps: [Tap::default(); MAX_TAPS],
            len: 0,
        };
        let scale = src_len as f64 / dst_len as f64;
        let n = src_len as f64;
        for d in 0..dst_len {
            let start = d as f64 * scale;
            let end = start + scale;
            let width = if n - start < scale { n - start } else { scale };
            let last_full = (libm::floor(end) as usize).min(src_len - 1);
            let first_full = (libm::ceil(start) as usize).min(last_full);
            if first_full as f64 - start > 1e-3 {
                t.push(
                    d,
                    first_full - 1,
                    ((first_full as f64 - start) / width) as f32,
                );
            }
            for s in first_full..last_full {
                t.push(d, s, (1.0 / width) as f32);
            }
            let tail = end - last_full as f64;
            if tail > 1e-3 {
                let covered = if tail < 1.0 { tail } else { 1.0 };
                let covered = if covered < width { covered } else { width };
                t.push(d, last_full, (covered / width) as f32);
            }
        }
        t
    }

    fn push(&mut self, dst: usize, src: usize, weight: f32) {
        if let Some(slot) = self.taps.get_mut(self.len) {
            *slot = Tap {
                dst: dst as u16,
                src: src as u16,
                weight,
            };
            self.len += 1;
        }
    }

    fn taps(&self) -> &[Tap] {
        &self.taps[..self.len]
    }
}

/// OpenCV's `INTER_AREA` down-scaling of a 210x160 u8 screen to `rows` x 84.
#[derive(Clone, Copy, Debug)]
pub struct AreaResize {
    columns: AreaTable,
    rows: AreaTable,
    dst_rows: usize,
}

impl AreaResize {
    /// The tables for 210x160 -> `dst_rows` x 84 (`dst_rows` in `1..=210`).
    pub fn new(dst_rows: usize) -> AreaResize {
        let dst_rows = dst_rows.clamp(1, SCREEN_HEIGHT);
        AreaResize {
            columns: AreaTable::new(SCREEN_WIDTH, FRAME_SIDE),
            rows: AreaTable::new(SCREEN_HEIGHT, dst_rows),
            dst_rows,
        }
    }

    /// Destination rows.
    pub fn dst_rows(&self) -> usize {
        self.dst_rows
    }

    /// Resizes `src` (`[210, 160]`) and writes destination rows `keep` (a range of
    /// `0..dst_rows`) into `out` (`[keep.len(), 84]`); other rows are not computed.
    pub fn resize_rows(
        &self,
        src: &[u8; SCREEN_PIXELS],
        keep: core::ops::Range<usize>,
        out: &mut [u8],
    ) {
        let keep = keep.start.min(self.dst_rows)..keep.end.min(self.dst_rows);
        let mut sum = [0.0f32; FRAME_SIDE];
        let mut buf = [0.0f32; FRAME_SIDE];
        let mut current: Option<usize> = None;
        for tap in self.rows.taps() {
            let (dy, sy) = (usize::from(tap.dst), usize::from(tap.src));
            if !keep.contains(&dy) {
                continue;
            }
            buf.fill(0.0);
            let row = &src[sy * SCREEN_WIDTH..(sy + 1) * SCREEN_WIDTH];
            for c in self.columns.taps() {
                let v = f32::from(row[usize::from(c.src)]) * c.weight;
                buf[usize::from(c.dst)] += v;
            }
            if current == Some(dy) {
                for (s, &b) in sum.iter_mut().zip(buf.iter()) {
                    *s += tap.weight * b;
                }
            } else {
                if let Some(prev) = current {
                    store_row(&sum, prev - keep.start, out);
                }
                for (s, &b) in sum.iter_mut().zip(buf.iter()) {
                    *s = tap.weight * b;
                }
                current = Some(dy);
            }
        }
        if let Some(prev) = current {
            store_row(&sum, prev - keep.start, out);
        }
    }
}

/// `saturate_cast<uchar>(float)`: round half to even, clamp to 0..=255.
fn store_row(sum: &[f32; FRAME_SIDE], row: usize, out: &mut [u8]) {
    if let Some(dst) = out.get_mut(row * FRAME_SIDE..(row + 1) * FRAME_SIDE) {
        for (d, &s) in dst.iter_mut().zip(sum.iter()) {
            *d = rintf(s).clamp(0.0, 255.0) as u8;
        }
    }
}

/// The preprocessing of one mode, its tables computed once.
#[derive(Clone, Copy, Debug)]
pub struct Phi {
    mode: PhiMode,
    resize: AreaResize,
}

impl Phi {
    pub fn new(mode: PhiMode) -> Phi {
        let rows = match mode {
            PhiMode::Nips2013 => NIPS_RESIZED_ROWS,
            PhiMode::Nature2015 => FRAME_SIDE,
        };
        Phi {
            mode,
            resize: AreaResize::new(rows),
        }
    }

    pub fn mode(&self) -> PhiMode {
        self.mode
    }

    /// phi of one skip: `last` is the grey screen after the skip's last frame,
    /// `previous` the one before it (ignored by [`PhiMode::Nips2013`]; pass `last` again
    /// when the skip was a single frame).
    pub fn frame(
        &self,
        previous: &[u8; SCREEN_PIXELS],
        last: &[u8; SCREEN_PIXELS],
        out: &mut [u8; FRAME_LEN],
    ) {
        match self.mode {
            PhiMode::Nips2013 => self.resize.resize_rows(
                last,
                NIPS_CROP_TOP..NIPS_CROP_TOP + FRAME_SIDE,
                &mut out[..],
            ),
            PhiMode::Nature2015 => {
                let mut pooled = [0u8; SCREEN_PIXELS];
                max_pool(previous, last, &mut pooled);
                self.resize
                    .resize_rows(&pooled, 0..FRAME_SIDE, &mut out[..]);
            }
        }
    }
}

/// Pixel-wise maximum of two screens (`np.maximum`).
pub fn max_pool(a: &[u8; SCREEN_PIXELS], b: &[u8; SCREEN_PIXELS], out: &mut [u8; SCREEN_PIXELS]) {
    for ((o, &x), &y) in out.iter_mut().zip(a.iter()).zip(b.iter()) {
        *o = x.max(y);
    }
}

/// The last [`STACK`] preprocessed frames of the current episode, oldest first; frames
/// from before the episode's start are zero (DeepMind's convention, which the replay
/// memory follows when it rebuilds a stack).
#[derive(Clone)]
pub struct FrameStack {
    state: [u8; STATE_LEN],
}

impl Default for FrameStack {
    fn default() -> Self {
        FrameStack {
            state: [0; STATE_LEN],
        }
    }
}

impl FrameStack {
    /// Starts an episode whose first frame is `first`: three zero frames, then it.
    pub fn start(&mut self, first: &[u8; FRAME_LEN]) {
        self.state[..STATE_LEN - FRAME_LEN].fill(0);
        self.state[STATE_LEN - FRAME_LEN..].copy_from_slice(first);
    }

    /// Drops the oldest frame and appends `frame`.
    pub fn push(&mut self, frame: &[u8; FRAME_LEN]) {
        self.state.copy_within(FRAME_LEN.., 0);
        self.state[STATE_LEN - FRAME_LEN..].copy_from_slice(frame);
    }

    /// The state `[4, 84, 84]`, oldest frame first.
    pub fn state(&self) -> &[u8; STATE_LEN] {
        &self.state
    }

    /// The newest frame.
    pub fn newest(&self) -> &[u8] {
        &self.state[STATE_LEN - FRAME_LEN..]
    }

    /// Replaces the whole state (restoring a checkpoint).
    pub fn set_state(&mut self, state: &[u8; STATE_LEN]) {
        self.state.copy_from_slice(state);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_have_unit_weight_per_destination() {
        for (src, dst) in [(160, 84), (210, 84), (210, 110)] {
            let t = AreaTable::new(src, dst);
            let mut total = [0.0f64; 110];
            for tap in t.taps() {
                total[usize::from(tap.dst)] += f64::from(tap.weight);
                assert!(usize::from(tap.src) < src);
            }
            for (d, w) in total[..dst].iter().enumerate() {
                assert!((w - 1.0).abs() < 1e-5, "{src}->{dst}: row {d} weighs {w}");
            }
        }
    }

    #[test]
    fn constant_images_stay_constant() {
        for v in [0u8, 1, 77, 128, 255] {
            let src = [v; SCREEN_PIXELS];
            for mode in [PhiMode::Nips2013, PhiMode::Nature2015] {
                let mut out = [0u8; FRAME_LEN];
                Phi::new(mode).frame(&src, &src, &mut out);
                assert!(out.iter().all(|&x| x == v), "{mode:?} {v}");
            }
        }
    }

    #[test]
    fn nature_takes_the_maximum_of_two_frames() {
        let mut a = [0u8; SCREEN_PIXELS];
        let b = [0u8; SCREEN_PIXELS];
        // A bright 3x5 block in the first frame only survives the max.
        for y in 100..103 {
            for x in 80..85 {
                a[y * SCREEN_WIDTH + x] = 200;
            }
        }
        let phi = Phi::new(PhiMode::Nature2015);
        let (mut ab, mut ba, mut bb) = ([0u8; FRAME_LEN], [0u8; FRAME_LEN], [0u8; FRAME_LEN]);
        phi.frame(&a, &b, &mut ab);
        phi.frame(&b, &a, &mut ba);
        phi.frame(&b, &b, &mut bb);
        assert_eq!(ab, ba);
        assert!(ab.iter().any(|&x| x > 0));
        assert!(bb.iter().all(|&x| x == 0));
        // nips2013 reads only the last frame.
        let nips = Phi::new(PhiMode::Nips2013);
        nips.frame(&a, &b, &mut ab);
        assert!(ab.iter().all(|&x| x == 0));
    }

    #[test]
    fn stack_shifts_oldest_out() {
        let mut s = FrameStack::default();
        let f = |v: u8| [v; FRAME_LEN];
        s.start(&f(1));
        assert_eq!(&s.state()[..3 * FRAME_LEN], &[0u8; 3 * FRAME_LEN][..]);
        s.push(&f(2));
        s.push(&f(3));
        s.push(&f(4));
        s.push(&f(5));
        for (i, v) in [2u8, 3, 4, 5].iter().enumerate() {
            assert!(
                s.state()[i * FRAME_LEN..(i + 1) * FRAME_LEN]
                    .iter()
                    .all(|x| x == v)
            );
        }
        assert_eq!(s.newest(), &f(5)[..]);
    }
}
