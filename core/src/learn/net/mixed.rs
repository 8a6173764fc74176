//! The network in mixed precision: every matrix product on bf16 operands with f32 sums
//! ([`super::bf16`]), everything else in f32, the whole minibatch in one product per
//! layer and kernel group.
//!
//! # What is rounded where
//!
//! Rounded to bf16 (nearest, ties to even): the weights as GEMM operands (a copy made
//! whenever the parameters change; the f32 master weights are untouched), the
//! activations entering each layer after the first, the output gradients entering each
//! backward product. Exact:
//! the input pixels (u8 values are bf16 integers; the 1/255 scale is applied to the f32
//! sum instead, where it costs one f32 rounding). f32: every sum, biases, ReLU, the
//! Q-values, the TD targets and loss, every gradient the products return (weights, bias,
//! data), and the optimizer. PyTorch's `autocast` rounds the same operands and, in
//! addition, stores each layer's output in bf16; ours stay f32.
//!
//! # Layout
//!
//! Activations are position-major: conv layer `i` reads its input as a space-to-depth
//! matrix `S[j][c']` with `q = side_in / stride`, position `j = b q² + y q + x` and depth
//! `c' = C_in s²` (for the first layer `c' = c s² + dy s + dx`, runs of `s` neighbouring
//! pixels; later `c' = (dy s + dx) C_in + c`, runs of whole channel vectors). Kernel group
//! `g = (gy, gx)` of the `t² = (k / s)²` groups reads `S` shifted by `off_g = gy q + gx`
//! rows, so the layer is `Y[j][co] = Σ_g S[j + off_g] · Wg[g]`, one product with `t²`
//! terms and no im2col copy. Positions with `x` or `y` past the output side are junk:
//! computed, never read forward, zero in every gradient. The junk tail of each sample
//! is exactly as long as the largest shift (`(t - 1)(q + 1)`), so no shifted read of a
//! valid position reaches into the next sample, and the backward pass reads the zeroed
//! output gradient shifted the other way. The fully connected layers run transposed
//! (`H^T = W · X^T`) so that the weight matrix is read in its PyTorch layout.

use core::ops::Range;

use super::arch::{Conv, Layout, MAX_ACTIONS, MAX_BATCH, MAX_CONVS, STATE_LEN};
use super::bf16::{
    Bf16Kernel, Shape, Term, to_bf16, up16, up32, vnni_from_bf16_rows, vnni_from_rows,
    vnni_from_transposed,
};
use super::layers::{relu, relu_passes};
use super::parallel::{Parallel, for_bands};
use super::simd;
use super::workspace::split;

/// Padded action count (a tile's 16 rows, and a depth of 32 in the backward product).
const AP: usize = 32;
/// Padded minibatch (the depth of the weight-gradient products of the linear layers).
const BP: usize = up32(MAX_BATCH);

/// The shifted-product form of one convolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConvGeo {
    pub ci: usize,
    pub co: usize,
    pub s: usize,
    pub k: usize,
    /// Groups per side, `k / s`.
    pub t: usize,
    /// Space-to-depth side, `side_in / s` (also the row width of the output grid).
    pub q: usize,
    /// Output side.
    pub so: usize,
    /// Depth `C_in s²`.
    pub cp: usize,
    /// Largest shift, `(t - 1)(q + 1)`.
    pub max_off: usize,
    /// Depth order: `c s² + dy s + dx` (the first layer) or `(dy s + dx) C_in + c`.
    pub channel_major: bool,
}

impl ConvGeo {
    const fn new(cv: &Conv, first: bool) -> Self {
        let (s, k) = (cv.stride, cv.k);
        let q = cv.side_in / s;
        let t = k / s;
        ConvGeo {
            ci: cv.c_in,
            co: cv.c_out,
            s,
            k,
            t,
            q,
            so: cv.side_out(),
            cp: cv.c_in * s * s,
            max_off: (t - 1) * (q + 1),
            channel_major: first,
        }
    }
    /// Positions of `n` samples, junk included.
    const fn positions(&self, n: usize) -> usize {
        n * self.q * self.q
    }
    /// Rows of `S` (positions rounded to a tile, plus the largest shift).
    const fn s_rows(&self) -> usize {
        self.s_rows_read(MAX_BATCH)
    }
    /// Rows of `S` the products on `n` samples read.
    const fn s_rows_read(&self, n: usize) -> usize {
        up16(self.positions(n)) + self.max_off
    }
    /// Row length of `S^T` (depth of the weight-gradient product, plus the shift).
    const fn st_len(&self) -> usize {
        up16(up32(self.positions(MAX_BATCH)) + self.max_off)
    }
    /// The depth index of input channel `c` at offset `(dy, dx)` inside a stride cell.
    const fn depth(&self, c: usize, dy: usize, dx: usize) -> usize {
        if self.channel_major {
            c * self.s * self.s + dy * self.s + dx
        } else {
            (dy * self.s + dx) * self.ci + c
        }
    }
    /// Shift of group `g`.
    const fn off(&self, g: usize) -> usize {
        (g / self.t) * self.q + g % self.t
    }
}

/// Copies of the bf16 weights a workspace keeps: the online network's and the target
/// network's, so that an update's forwards on both do not round either again.
pub const WEIGHT_SETS: usize = 2;

/// Offsets of every buffer of the mixed-precision passes: `h*` in the bf16 region,
/// `f*` in the f32 region.
#[derive(Clone, Copy, Debug)]
pub struct MixedLayout {
    pub geo: [ConvGeo; MAX_CONVS],
    pub n_convs: usize,
    pub hidden: usize,
    pub flat: usize,
    // bf16, per conv: S [s_rows][cp], S^T [cp][st_len], forward weights [t²][cp/2][co][2]
    // and backward weights [t²][co/2][cp][2] (each [`WEIGHT_SETS`] times), dY as VNNI over
    // positions [J/2][co][2], dY
    // padded in front by the largest shift [max_off + J][co].
    h_s: [usize; MAX_CONVS],
    h_st: [usize; MAX_CONVS],
    h_wg: [usize; MAX_CONVS],
    h_wgt: [usize; MAX_CONVS],
    h_dyv: [usize; MAX_CONVS],
    h_dyp: [usize; MAX_CONVS],
    /// X^T as VNNI over its features `[flat/2][BP][2]` (forward B), X as VNNI over
    /// samples `[BP/2][flat][2]` (weight-gradient B).
    h_xv: usize,
    h_xbv: usize,
    /// fc weights `[hidden][flat]` (per weight set), and as VNNI over outputs
    /// `[hidden/2][flat][2]`.
    h_w1: usize,
    h_w1v: usize,
    /// H^T as VNNI `[hidden/2][BP][2]`, H as VNNI over samples `[BP/2][hidden][2]`.
    h_hv: usize,
    h_hbv: usize,
    /// Output weights `[AP][hidden]` (per weight set) and VNNI over actions
    /// `[AP/2][hidden][2]`.
    h_w2: usize,
    h_w2v: usize,
    /// dQ `[BP][AP]`, dQ^T `[AP][BP]`, dH `[BP][hidden]`, dH^T `[hidden][BP]`.
    h_dq: usize,
    h_dqt: usize,
    h_dh: usize,
    h_dht: usize,
    pub h_len: usize,
    // f32, per conv: Y (post-ReLU) [J][co], dY [J][co], dS [J][cp], weight gradient
    // of the groups [t²][cp][co].
    f_y: [usize; MAX_CONVS],
    f_dy: [usize; MAX_CONVS],
    f_ds: [usize; MAX_CONVS],
    f_dwg: [usize; MAX_CONVS],
    /// H^T `[hidden][BP]`, H `[BP][hidden]`, Q^T `[AP][BP]`, dH `[BP][hidden]`, dX
    /// `[BP][flat]`, dW of the output layer `[AP][hidden]`.
    f_ht: usize,
    f_h: usize,
    f_qt: usize,
    f_dh: usize,
    f_dx: usize,
    f_dw2: usize,
    pub f_len: usize,
}

impl MixedLayout {
    pub const fn new(l: &Layout) -> Self {
        let empty = ConvGeo::new(&l.convs[0], true);
        let mut geo = [empty; MAX_CONVS];
        let z = [0usize; MAX_CONVS];
        let (mut h_s, mut h_st, mut h_wg, mut h_wgt, mut h_dyv, mut h_dyp) = (z, z, z, z, z, z);
        let (mut f_y, mut f_dy, mut f_ds, mut f_dwg) = (z, z, z, z);
        let (mut h, mut f) = (0, 0);
        let mut i = 0;
        while i < l.n_convs {
            let g = ConvGeo::new(&l.convs[i], i == 0);
            assert!(g.cp.is_multiple_of(32) && g.co.is_multiple_of(16));
            assert!(
                i == 0 || g.co.is_multiple_of(32),
                "a data gradient's depth is C_out"
            );
            geo[i] = g;
            let j = up16(g.positions(MAX_BATCH));
            let j32 = up32(g.positions(MAX_BATCH));
            let tt = g.t * g.t;
            h_s[i] = h;
            h += g.s_rows() * g.cp;
            h_st[i] = h;
            h += g.cp * g.st_len();
            h_wg[i] = h;
            h += WEIGHT_SETS * tt * g.cp * g.co;
            h_wgt[i] = h;
            h += WEIGHT_SETS * tt * g.co * g.cp;
            h_dyv[i] = h;
            h += j32 * g.co;
            h_dyp[i] = h;
            h += (g.max_off + j) * g.co;
            f_y[i] = f;
            f += j * g.co;
            f_dy[i] = f;
            f += j * g.co;
            f_ds[i] = f;
            f += j * g.cp;
            f_dwg[i] = f;
            f += tt * g.cp * g.co;
            i += 1;
        }
        let (hidden, flat) = (l.hidden, l.flat);
        assert!(flat % 32 == 0 && hidden % 32 == 0);
        let h_xv = h;
        h += flat * BP;
        let h_xbv = h;
        h += BP * flat;
        let h_w1 = h;
        h += WEIGHT_SETS * hidden * flat;
        let h_w1v = h;
        h += hidden * flat;
        let h_hv = h;
        h += hidden * BP;
        let h_hbv = h;
        h += BP * hidden;
        let h_w2 = h;
        h += WEIGHT_SETS * AP * hidden;
        let h_w2v = h;
        h += AP * hidden;
        let h_dq = h;
        h += BP * AP;
        let h_dqt = h;
        h += AP * BP;
        let h_dh = h;
        h += BP * hidden;
        let h_dht = h;
        h += hidden * BP;
        let f_ht = f;
        f += hidden * BP;
        let f_h = f;
        f += BP * hidden;
        let f_qt = f;
        f += AP * BP;
        let f_dh = f;
        f += BP * hidden;
        let f_dx = f;
        f += BP * flat;
        let f_dw2 = f;
        f += AP * hidden;
        MixedLayout {
            geo,
            n_convs: l.n_convs,
            hidden,
            flat,
            h_s,
            h_st,
            h_wg,
            h_wgt,
            h_dyv,
            h_dyp,
            h_xv,
            h_xbv,
            h_w1,
            h_w1v,
            h_hv,
            h_hbv,
            h_w2,
            h_w2v,
            h_dq,
            h_dqt,
            h_dh,
            h_dht,
            h_len: h,
            f_y,
            f_dy,
            f_ds,
            f_dwg,
            f_ht,
            f_h,
            f_qt,
            f_dh,
            f_dx,
            f_dw2,
            f_len: f,
        }
    }
}

/// The buffers of one worker's mixed-precision passes.
pub struct Bufs<'a> {
    pub h: &'a mut [u16],
    pub f: &'a mut [f32],
}

/// Weights of layer `i` regrouped as the forward operand `Wg[g]` (VNNI `[cp/2][co][2]`,
/// `B[c'][o] = W[o][c][gy s + dy][gx s + dx]`) and the backward one (VNNI over outputs,
/// `[co/2][cp][2]`, `B[o][c'] = the same weight`).
#[inline(never)]
fn conv_weights(wg: &mut [u16], wgt: &mut [u16], w: &[f32], g: &ConvGeo) {
    let (s, k, co, cp) = (g.s, g.k, g.co, g.cp);
    for grp in 0..g.t * g.t {
        let (gy, gx) = (grp / g.t, grp % g.t);
        let fwd = &mut wg[grp * cp * co..(grp + 1) * cp * co];
        let bwd = &mut wgt[grp * co * cp..(grp + 1) * co * cp];
        for o in 0..co {
            for c in 0..g.ci {
                for dy in 0..s {
                    for dx in 0..s {
                        let v = to_bf16(w[((o * g.ci + c) * k + gy * s + dy) * k + gx * s + dx]);
                        let d = g.depth(c, dy, dx);
                        fwd[(d / 2) * 2 * co + 2 * o + d % 2] = v;
                        bwd[(o / 2) * 2 * cp + 2 * d + o % 2] = v;
                    }
                }
            }
        }
    }
}

/// A pixel as bf16: integers up to 256 are exact.
#[inline(always)]
fn pixel(v: u8) -> u16 {
    (f32::from(v).to_bits() >> 16) as u16
}

/// The first layer's `S` from u8 states: `S[b q² + y q + x][c s² + dy s + dx] =
/// state[b][c][y s + dy][x s + dx]`, as bf16 integers; rows past `n` samples zero.
/// With stride 4 and AVX2, four cells at a time are transposed and widened in vector
/// registers; otherwise (and for the cells left over) each frame line is converted once,
/// then cut into its `q` runs of `s`.
/// Samples are split over the threads.
#[inline(never)]
fn s2d_frames(par: Option<&dyn Parallel>, sbuf: &mut [u16], states: &[u8], n: usize, g: &ConvGeo) {
    let (s, q, cp) = (g.s, g.q, g.cp);
    let side = q * s;
    let per = q * q * cp;
    for_bands(par, &mut sbuf[..n * per], per, &|r, band| {
        let mut line16 = [0u16; 128];
        assert!(side <= line16.len());
        for (k, out) in band.chunks_exact_mut(per).enumerate() {
            let b = r.start / per + k;
            let state = &states[b * STATE_LEN..(b + 1) * STATE_LEN];
            for y in 0..q {
                let rows = &mut out[y * q * cp..][..q * cp];
                for c in 0..g.ci {
                    let line = |dy: usize| &state[(c * side + y * s + dy) * side..][..side];
                    let col = c * s * s;
                    // Stride 4 (both architectures): whole groups of 4 cells in vector code.
                    let groups = q / 4;
                    let done = if s == 4
                        && simd::s2d4_pixels(
                            rows,
                            cp,
                            col,
                            [line(0), line(1), line(2), line(3)],
                            groups,
                        ) {
                        4 * groups
                    } else {
                        0
                    };
                    for dy in 0..s {
                        let line = &line(dy)[done * s..];
                        let line16 = &mut line16[..side - done * s];
                        for (d, &v) in line16.iter_mut().zip(line) {
                            *d = pixel(v);
                        }
                        let col = col + dy * s;
                        let rows = &mut rows[done * cp..];
                        if s == 4 {
                            // Fixed-size moves of 4 pixels.
                            for (row, run) in rows.chunks_exact_mut(cp).zip(line16.chunks_exact(4))
                            {
                                let run: &[u16; 4] = run.try_into().expect("chunks of 4");
                                let dst: &mut [u16; 4] =
                                    (&mut row[col..col + 4]).try_into().expect("4 elements");
                                *dst = *run;
                            }
                        } else {
                            for (row, run) in rows.chunks_exact_mut(cp).zip(line16.chunks_exact(s))
                            {
                                row[col..col + s].copy_from_slice(run);
                            }
                        }
                    }
                }
            }
        }
    });
    // Zero what the products read past the last sample (junk rows and shifts).
    sbuf[g.positions(n) * cp..g.s_rows_read(n) * cp].fill(0);
}

/// A later layer's `S` from the previous layer's output grid `y` (`[j][ci]` on rows of
/// `qp` positions): `S[b q² + Y q + X][(dy s + dx) ci + c] = y[b qp² + (Y s + dy) qp +
/// X s + dx][c]`. Samples are split over the threads.
#[inline(never)]
fn s2d_activations(
    par: Option<&dyn Parallel>,
    sbuf: &mut [u16],
    y: &[f32],
    n: usize,
    g: &ConvGeo,
    qp: usize,
) {
    let (s, q, ci, cp) = (g.s, g.q, g.ci, g.cp);
    let per = q * q * cp;
    for_bands(par, &mut sbuf[..n * per], per, &|r, band| {
        for (k, out) in band.chunks_exact_mut(per).enumerate() {
            let b = r.start / per + k;
            for yy in 0..q {
                for xx in 0..q {
                    let row = &mut out[(yy * q + xx) * cp..][..cp];
                    for dy in 0..s {
                        for dx in 0..s {
                            let src = (b * qp * qp + (yy * s + dy) * qp + xx * s + dx) * ci;
                            let dst = &mut row[(dy * s + dx) * ci..][..ci];
                            for (d, v) in dst.iter_mut().zip(&y[src..src + ci]) {
                                *d = to_bf16(*v);
                            }
                        }
                    }
                }
            }
        }
    });
    // Zero what the products read past the last sample (junk rows and shifts).
    sbuf[g.positions(n) * cp..g.s_rows_read(n) * cp].fill(0);
}

/// `dst[c][r] = src[r][c]` for `r < rows`, `c < cols` (rows of `dst` `ldd` apart, of
/// `src` `lds` apart), and `dst[c][r] = 0` for `rows <= r < ldd`: 16 x 16 blocks in
/// vector registers where the CPU has them, the edges (and every block elsewhere)
/// element by element; bands of 16 columns split over the threads.
#[inline(never)]
fn transpose(
    par: Option<&dyn Parallel>,
    dst: &mut [u16],
    ldd: usize,
    src: &[u16],
    lds: usize,
    rows: usize,
    cols: usize,
) {
    const B: usize = 16;
    for_bands(par, &mut dst[..cols * ldd], B * ldd, &|r, band| {
        let c_first = r.start / ldd;
        // `band` holds columns c_first.. of dst; `at(c, r)` indexes it.
        let scalar = |band: &mut [u16], r0: usize, r1: usize, c0: usize, c1: usize| {
            for c in c0..c1 {
                let d = &mut band[(c - c_first) * ldd + r0..(c - c_first) * ldd + r1];
                for (k, x) in d.iter_mut().enumerate() {
                    *x = src[(r0 + k) * lds + c];
                }
            }
        };
        let c_end = c_first + band.len() / ldd;
        let rf = rows / B * B;
        let mut c0 = c_first;
        while c0 < c_end {
            let c1 = (c0 + B).min(c_end);
            if c1 - c0 == B {
                for r0 in (0..rf).step_by(B) {
                    let d = &mut band[(c0 - c_first) * ldd + r0..];
                    if !simd::transpose16_u16(d, ldd, &src[r0 * lds + c0..], lds) {
                        scalar(band, r0, r0 + B, c0, c1);
                    }
                }
                scalar(band, rf, rows, c0, c1);
            } else {
                scalar(band, 0, rows, c0, c1);
            }
            for c in c0..c1 {
                band[(c - c_first) * ldd + rows..(c - c_first + 1) * ldd].fill(0);
            }
            c0 = c1;
        }
    });
}

/// Whether grid position `p` (of rows `q` wide) is a real output of side `so`.
#[inline(always)]
fn valid(p: usize, q: usize, so: usize) -> bool {
    let r = p % (q * q);
    r / q < so && r % q < so
}

/// The Q-network's passes in mixed precision, for one architecture's layout.
pub struct Mixed<'l> {
    pub l: &'l Layout,
    pub m: &'l MixedLayout,
    pub kern: Bf16Kernel,
    /// The host's threads, which share every product by bands of output rows.
    pub par: Option<&'l dyn Parallel>,
    /// Which of the [`WEIGHT_SETS`] bf16 weight copies the passes use.
    pub wset: usize,
}

impl Mixed<'_> {
    /// Layer `i`'s forward weights in the weight set in use.
    fn wg(&self, i: usize) -> Range<usize> {
        let g = &self.m.geo[i];
        self.in_set(self.m.h_wg[i], g.t * g.t * g.cp * g.co)
    }
    /// Layer `i`'s backward weights in the weight set in use.
    fn wgt(&self, i: usize) -> Range<usize> {
        let g = &self.m.geo[i];
        self.in_set(self.m.h_wgt[i], g.t * g.t * g.co * g.cp)
    }
    /// The fc weights in the weight set in use.
    fn w1(&self) -> Range<usize> {
        self.in_set(self.m.h_w1, self.m.hidden * self.m.flat)
    }
    /// The output weights in the weight set in use.
    fn w2(&self) -> Range<usize> {
        self.in_set(self.m.h_w2, AP * self.m.hidden)
    }
    fn in_set(&self, at: usize, len: usize) -> Range<usize> {
        assert!(self.wset < WEIGHT_SETS);
        let start = at + self.wset * len;
        start..start + len
    }

    /// [`Bf16Kernel::gemm`], its output rows split over the threads (every call here has
    /// `ldc == n`, so a band of rows is a contiguous band of `c`).
    fn gemm(&self, s: Shape, terms: &[Term<'_>], c: &mut [f32], accumulate: bool) {
        let kern = self.kern;
        let threads = self.par.map_or(1, |p| p.threads());
        // Below this many multiply-adds a hand-off costs more than it saves.
        let big = s.m * s.n * s.k * terms.len() >= 1 << 18;
        if threads == 1 || !big || s.ldc != s.n || s.m < 32 {
            return kern.gemm(s, terms, c, accumulate);
        }
        let rows = &mut c[..s.m * s.n];
        // Bands of 16 rows (a tile's): each element is still summed in the same order.
        for_bands(self.par, rows, 16 * s.n, &|r, band| {
            if r.is_empty() {
                return;
            }
            let row0 = r.start / s.n;
            let mut mine = [terms[0]; 16];
            for (d, t) in mine.iter_mut().zip(terms) {
                *d = Term {
                    a_row: t.a_row + row0,
                    ..*t
                };
            }
            let shape = Shape {
                m: r.len() / s.n,
                ..s
            };
            kern.gemm(shape, &mine[..terms.len()], band, accumulate);
        });
    }

    /// [`super::bf16::round_into`] in bands over the threads.
    fn round_into(&self, dst: &mut [u16], src: &[f32]) {
        for_bands(self.par, dst, 1 << 14, &|r, band| {
            super::bf16::round_into(band, &src[r]);
        });
    }

    /// [`vnni_from_rows`] (`dst` `[k / 2][n][2]` from `src` rows `lds` apart, rows past
    /// `rows` zero) in bands of row pairs over the threads.
    fn vnni_from_rows(
        &self,
        dst: &mut [u16],
        src: &[f32],
        rows: usize,
        k: usize,
        n: usize,
        lds: usize,
    ) {
        for_bands(self.par, &mut dst[..k * n], 16 * n, &|r, band| {
            let p0 = r.start / n;
            let src = &src[(p0 * lds).min(src.len())..];
            vnni_from_rows(band, src, rows.saturating_sub(p0), band.len() / n, n, lds);
        });
    }

    /// The bf16 copies of the weights `w` (the flat PyTorch layout) that the forward
    /// products read: each conv's groups (and their transposes for backward), the fc
    /// weights, and the output layer's first `n_actions` rows (the rest zero).
    pub fn prepare_weights(&self, bufs: &mut Bufs<'_>, w: &[f32], n_actions: usize) {
        let (l, m) = (self.l, self.m);
        for i in 0..m.n_convs {
            let (g, slot) = (&m.geo[i], &l.slots[i]);
            let [wg, wgt] = split(bufs.h, [self.wg(i), self.wgt(i)]);
            conv_weights(wg, wgt, &w[slot.w..slot.w + slot.w_len], g);
        }
        let (fc, out, hidden) = (l.fc(), l.out(), m.hidden);
        self.round_into(&mut bufs.h[self.w1()], &w[fc.w..fc.w + fc.w_len]);
        let w2 = &mut bufs.h[self.w2()];
        super::bf16::round_into(
            &mut w2[..n_actions * hidden],
            &w[out.w..out.w + n_actions * hidden],
        );
        w2[n_actions * hidden..].fill(0);
    }

    /// Forward on `n` states with parameters `w` (whose bf16 copies
    /// [`Mixed::prepare_weights`] made) and `n_actions`; Q-values into `q`
    /// `[n][MAX_ACTIONS]`. Keeps what backward reads.
    pub fn forward(
        &self,
        bufs: &mut Bufs<'_>,
        w: &[f32],
        n_actions: usize,
        states: &[u8],
        n: usize,
        q: &mut [f32],
    ) {
        let (l, m) = (self.l, self.m);
        let nb = up16(n.max(1));
        let mut qp = 0;
        for i in 0..m.n_convs {
            let (g, slot) = (&m.geo[i], &l.slots[i]);
            let tt = g.t * g.t;
            let sr = m.h_s[i]..m.h_s[i] + g.s_rows() * g.cp;
            if i == 0 {
                s2d_frames(self.par, &mut bufs.h[sr.clone()], states, n, g);
            } else {
                let p = &m.geo[i - 1];
                let y = &bufs.f[m.f_y[i - 1]..m.f_y[i - 1] + up16(p.positions(MAX_BATCH)) * p.co];
                s2d_activations(self.par, &mut bufs.h[sr.clone()], y, n, g, qp);
            }
            let j = up16(g.positions(n));
            let yr = m.f_y[i]..m.f_y[i] + j * g.co;
            let (sbuf, wg) = (&bufs.h[sr], &bufs.h[self.wg(i)]);
            let mut terms = [Term {
                a: sbuf,
                a_row: 0,
                b: wg,
            }; 16];
            for (grp, t) in terms[..tt].iter_mut().enumerate() {
                t.a_row = g.off(grp);
                t.b = &wg[grp * g.cp * g.co..(grp + 1) * g.cp * g.co];
            }
            let y = &mut bufs.f[yr];
            self.gemm(
                Shape {
                    m: j,
                    n: g.co,
                    k: g.cp,
                    lda: g.cp,
                    ldc: g.co,
                },
                &terms[..tt],
                y,
                false,
            );
            let bias = &w[slot.b..slot.b + g.co];
            for_bands(self.par, y, 64 * g.co, &|_, band| {
                for row in band.chunks_exact_mut(g.co) {
                    for (v, b) in row.iter_mut().zip(bias) {
                        // The first layer multiplied the raw pixels: scale the sum.
                        let x = if i == 0 { *v / 255.0 } else { *v } + b;
                        *v = relu(x);
                    }
                }
            });
            qp = g.q;
        }
        // X^T, the last conv's valid outputs in PyTorch's flatten order (c, y, x), as
        // VNNI over features: element (i, b) at (i / 2) 2nb + 2b + i % 2.
        let last = &m.geo[m.n_convs - 1];
        let (flat, hidden) = (m.flat, m.hidden);
        {
            let yl = &bufs.f[m.f_y[m.n_convs - 1]..];
            let xv = &mut bufs.h[m.h_xv..m.h_xv + flat * nb];
            let (so, per) = (last.so, last.q * last.q * last.co);
            for_bands(self.par, xv, 32 * nb, &|r, band| {
                band.fill(0);
                // Feature i = c so² + y so + x sits at grid offset (y q + x) co + c of its
                // sample; (c, y, x) advance with i.
                let i0 = r.start / nb;
                let (mut c, mut y, mut x) = (i0 / (so * so), (i0 / so) % so, i0 % so);
                let mut next = || {
                    let at = (y * last.q + x) * last.co + c;
                    x += 1;
                    if x == so {
                        x = 0;
                        y += 1;
                        if y == so {
                            y = 0;
                            c += 1;
                        }
                    }
                    at
                };
                for pair in band.chunks_exact_mut(2 * nb) {
                    let (a0, a1) = (next(), next());
                    for (b, v) in pair.chunks_exact_mut(2).take(n).enumerate() {
                        v[0] = to_bf16(yl[b * per + a0]);
                        v[1] = to_bf16(yl[b * per + a1]);
                    }
                }
            });
        }
        let fc = l.fc();
        {
            let ht = &mut bufs.f[m.f_ht..m.f_ht + hidden * nb];
            let t = [Term {
                a: &bufs.h[self.w1().start..],
                a_row: 0,
                b: &bufs.h[m.h_xv..m.h_xv + flat * nb],
            }];
            self.gemm(
                Shape {
                    m: hidden,
                    n: nb,
                    k: flat,
                    lda: flat,
                    ldc: nb,
                },
                &t,
                ht,
                false,
            );
        }
        {
            let [h, ht] = split(
                bufs.f,
                [m.f_h..m.f_h + BP * hidden, m.f_ht..m.f_ht + hidden * nb],
            );
            for b in 0..n {
                for o in 0..hidden {
                    let x = ht[o * nb + b] + w[fc.b + o];
                    h[b * hidden + o] = relu(x);
                }
            }
            h[n * hidden..].fill(0.0);
            vnni_from_transposed(
                &mut bufs.h[m.h_hv..m.h_hv + hidden * nb],
                h,
                nb,
                hidden,
                hidden,
            );
        }
        let out = l.out();
        let qt = &mut bufs.f[m.f_qt..m.f_qt + AP * nb];
        let t = [Term {
            a: &bufs.h[self.w2().start..],
            a_row: 0,
            b: &bufs.h[m.h_hv..m.h_hv + hidden * nb],
        }];
        self.gemm(
            Shape {
                m: AP,
                n: nb,
                k: hidden,
                lda: hidden,
                ldc: nb,
            },
            &t,
            qt,
            false,
        );
        for b in 0..n {
            for a in 0..n_actions {
                q[b * MAX_ACTIONS + a] = qt[a * nb + b] + w[out.b + a];
            }
        }
    }

    /// Backward from `dq` `[n][MAX_ACTIONS]` through the last [`Mixed::forward`] (on the
    /// same `states` and weights `w`), overwriting `grads` (the flat layout).
    pub fn backward(
        &self,
        bufs: &mut Bufs<'_>,
        w: &[f32],
        n_actions: usize,
        dq: &[f32],
        n: usize,
        grads: &mut [f32],
    ) {
        let (l, m) = (self.l, self.m);
        let (flat, hidden) = (m.flat, m.hidden);
        let nb = up16(n.max(1));
        let (fc, out) = (l.fc(), l.out());
        // Output layer. dQ [BP][AP] and dQ^T [AP][BP] in bf16, zero-padded.
        {
            let [dq16, dqt] = split(
                bufs.h,
                [m.h_dq..m.h_dq + BP * AP, m.h_dqt..m.h_dqt + AP * BP],
            );
            dq16.fill(0);
            dqt.fill(0);
            for b in 0..n {
                for a in 0..n_actions {
                    let v = to_bf16(dq[b * MAX_ACTIONS + a]);
                    dq16[b * AP + a] = v;
                    dqt[a * BP + b] = v;
                }
            }
        }
        grads[out.w..out.b + out.b_len].fill(0.0);
        for a in 0..n_actions {
            grads[out.b + a] = (0..n).map(|b| dq[b * MAX_ACTIONS + a]).sum();
        }
        // H as VNNI over samples [BP/2][hidden][2], then dW2 = dQ^T · H.
        self.vnni_from_rows(
            &mut bufs.h[m.h_hbv..m.h_hbv + BP * hidden],
            &bufs.f[m.f_h..m.f_h + BP * hidden],
            n,
            BP,
            hidden,
            hidden,
        );
        {
            let dw2 = &mut bufs.f[m.f_dw2..m.f_dw2 + AP * hidden];
            let t = [Term {
                a: &bufs.h[m.h_dqt..],
                a_row: 0,
                b: &bufs.h[m.h_hbv..m.h_hbv + BP * hidden],
            }];
            self.gemm(
                Shape {
                    m: AP,
                    n: hidden,
                    k: BP,
                    lda: BP,
                    ldc: hidden,
                },
                &t,
                dw2,
                false,
            );
            grads[out.w..out.w + n_actions * hidden].copy_from_slice(&dw2[..n_actions * hidden]);
        }
        // dH = dQ · W2, through the ReLU.
        {
            let w2v = &mut bufs.h[m.h_w2v..m.h_w2v + AP * hidden];
            self.vnni_from_rows(
                w2v,
                &w[out.w..out.w + n_actions * hidden],
                n_actions,
                AP,
                hidden,
                hidden,
            );
        }
        {
            let dh = &mut bufs.f[m.f_dh..m.f_dh + nb * hidden];
            let t = [Term {
                a: &bufs.h[m.h_dq..],
                a_row: 0,
                b: &bufs.h[m.h_w2v..m.h_w2v + AP * hidden],
            }];
            self.gemm(
                Shape {
                    m: nb,
                    n: hidden,
                    k: AP,
                    lda: AP,
                    ldc: hidden,
                },
                &t,
                dh,
                false,
            );
        }
        {
            let [dh, h] = split(
                bufs.f,
                [m.f_dh..m.f_dh + nb * hidden, m.f_h..m.f_h + BP * hidden],
            );
            for (d, y) in dh[..n * hidden].iter_mut().zip(&h[..n * hidden]) {
                if *y <= 0.0 {
                    *d = 0.0;
                }
            }
            dh[n * hidden..].fill(0.0);
            for o in 0..hidden {
                grads[fc.b + o] = (0..n).map(|b| dh[b * hidden + o]).sum();
            }
            let [dh16, dht] = split(
                bufs.h,
                [m.h_dh..m.h_dh + BP * hidden, m.h_dht..m.h_dht + hidden * BP],
            );
            dht.fill(0);
            for b in 0..nb {
                for o in 0..hidden {
                    let v = to_bf16(dh[b * hidden + o]);
                    dh16[b * hidden + o] = v;
                    dht[o * BP + b] = v;
                }
            }
        }
        // dW1 = dH^T · X, with X as VNNI over samples (rebuilt from the forward's X^T).
        {
            let [xbv, xv] = split(
                bufs.h,
                [m.h_xbv..m.h_xbv + BP * flat, m.h_xv..m.h_xv + flat * nb],
            );
            let xv = &*xv;
            // Rows of xbv are sample pairs: [BP / 2][flat][2].
            for_bands(self.par, xbv, 2 * flat, &|r, band| {
                band.fill(0);
                let b0 = 2 * (r.start / (2 * flat));
                for (k, pair) in band.chunks_exact_mut(2 * flat).enumerate() {
                    for h in 0..2 {
                        let b = b0 + 2 * k + h;
                        if b >= n {
                            continue;
                        }
                        for i in 0..flat {
                            pair[2 * i + h] = xv[(i / 2) * 2 * nb + 2 * b + i % 2];
                        }
                    }
                }
            });
        }
        {
            let t = [Term {
                a: &bufs.h[m.h_dht..],
                a_row: 0,
                b: &bufs.h[m.h_xbv..m.h_xbv + BP * flat],
            }];
            self.gemm(
                Shape {
                    m: hidden,
                    n: flat,
                    k: BP,
                    lda: BP,
                    ldc: flat,
                },
                &t,
                &mut grads[fc.w..fc.w + fc.w_len],
                false,
            );
        }
        // dX = dH · W1 (W1 as VNNI over its outputs).
        // From the bf16 copy the forward made of the same (online) weights.
        {
            let [w1v, w1] = split(bufs.h, [m.h_w1v..m.h_w1v + hidden * flat, self.w1()]);
            let w1 = &*w1;
            for_bands(
                self.par,
                &mut w1v[..hidden * flat],
                16 * flat,
                &|r, band| {
                    vnni_from_bf16_rows(band, &w1[r], band.len() / flat, flat);
                },
            );
        }
        {
            let dx = &mut bufs.f[m.f_dx..m.f_dx + nb * flat];
            let t = [Term {
                a: &bufs.h[m.h_dh..],
                a_row: 0,
                b: &bufs.h[m.h_w1v..m.h_w1v + hidden * flat],
            }];
            self.gemm(
                Shape {
                    m: nb,
                    n: flat,
                    k: hidden,
                    lda: hidden,
                    ldc: flat,
                },
                &t,
                dx,
                false,
            );
        }
        // Back onto the last conv's grid, through its ReLU.
        {
            let i = m.n_convs - 1;
            let g = &m.geo[i];
            let j = up16(g.positions(n));
            let [dy, y, dx] = split(
                bufs.f,
                [
                    m.f_dy[i]..m.f_dy[i] + j * g.co,
                    m.f_y[i]..m.f_y[i] + j * g.co,
                    m.f_dx..m.f_dx + nb * flat,
                ],
            );
            let so2 = g.so * g.so;
            let per = g.q * g.q * g.co;
            dy[n * per..].fill(0.0);
            let (y, dx) = (&*y, &*dx);
            for_bands(self.par, &mut dy[..n * per], per, &|r, band| {
                band.fill(0.0);
                for (k, out) in band.chunks_exact_mut(per).enumerate() {
                    let b = r.start / per + k;
                    for p in 0..so2 {
                        let (yy, xx) = (p / g.so, p % g.so);
                        let at = (yy * g.q + xx) * g.co;
                        for c in 0..g.co {
                            if relu_passes(y[b * per + at + c]) {
                                out[at + c] = dx[b * flat + c * so2 + p];
                            }
                        }
                    }
                }
            });
        }
        for i in (0..m.n_convs).rev() {
            self.conv_backward(bufs, i, n, grads);
        }
    }

    /// Layer `i`'s weight and bias gradients from its output gradient `dY` (zero on junk
    /// rows), and for `i > 0` the previous layer's output gradient through its ReLU.
    #[inline(never)]
    fn conv_backward(&self, bufs: &mut Bufs<'_>, i: usize, n: usize, grads: &mut [f32]) {
        let (l, m) = (self.l, self.m);
        let (g, slot) = (&m.geo[i], &l.slots[i]);
        let (co, cp, tt) = (g.co, g.cp, g.t * g.t);
        let jn = g.positions(n);
        let j16 = up16(jn);
        let j32 = up32(jn);
        let dyr = m.f_dy[i]..m.f_dy[i] + j16 * co;
        // Bias: the sum over positions (junk rows are zero), row by row, so that each
        // channel's terms are added in position order (from -0.0, as `Sum` does).
        {
            let db = &mut grads[slot.b..slot.b + co];
            db.fill(-0.0);
            for row in bufs.f[dyr.clone()].chunks_exact(co) {
                for (d, v) in db.iter_mut().zip(row) {
                    *d += *v;
                }
            }
        }
        // dY as VNNI over positions, zero past the last one.
        {
            let dyv = &mut bufs.h[m.h_dyv[i]..m.h_dyv[i] + j32 * co];
            self.vnni_from_rows(dyv, &bufs.f[dyr.clone()], jn, j32, co, co);
        }
        // S^T (zero past the stored rows).
        let st_len = g.st_len();
        {
            let [st, sbuf] = split(
                bufs.h,
                [
                    m.h_st[i]..m.h_st[i] + cp * st_len,
                    m.h_s[i]..m.h_s[i] + g.s_rows() * cp,
                ],
            );
            let rows = (jn + g.max_off).min(g.s_rows());
            transpose(self.par, st, st_len, &sbuf[..rows * cp], cp, rows, cp);
        }
        // dWg^T[g] = S^T (shifted by off_g columns) · dY.
        {
            let dwg = &mut bufs.f[m.f_dwg[i]..m.f_dwg[i] + tt * cp * co];
            let st = &bufs.h[m.h_st[i]..m.h_st[i] + cp * st_len];
            let dyv = &bufs.h[m.h_dyv[i]..m.h_dyv[i] + j32 * co];
            for grp in 0..tt {
                let t = [Term {
                    a: &st[g.off(grp)..],
                    a_row: 0,
                    b: dyv,
                }];
                self.gemm(
                    Shape {
                        m: cp,
                        n: co,
                        k: j32,
                        lda: st_len,
                        ldc: co,
                    },
                    &t,
                    &mut dwg[grp * cp * co..(grp + 1) * cp * co],
                    false,
                );
            }
            let dw = &mut grads[slot.w..slot.w + slot.w_len];
            let (s, k) = (g.s, g.k);
            for grp in 0..tt {
                let (gy, gx) = (grp / g.t, grp % g.t);
                for o in 0..co {
                    for c in 0..g.ci {
                        for dy in 0..s {
                            for dx in 0..s {
                                let v = dwg[grp * cp * co + g.depth(c, dy, dx) * co + o];
                                dw[((o * g.ci + c) * k + gy * s + dy) * k + gx * s + dx] =
                                    if i == 0 { v / 255.0 } else { v };
                            }
                        }
                    }
                }
            }
        }
        if i == 0 {
            return;
        }
        // dS = Σ_g dY (shifted back by off_g) · Wg[g]^T, dY padded in front.
        {
            let dyp = &mut bufs.h[m.h_dyp[i]..m.h_dyp[i] + (g.max_off + j16) * co];
            dyp[..g.max_off * co].fill(0);
            self.round_into(&mut dyp[g.max_off * co..], &bufs.f[dyr.clone()]);
        }
        {
            let ds = &mut bufs.f[m.f_ds[i]..m.f_ds[i] + j16 * cp];
            let dyp = &bufs.h[m.h_dyp[i]..m.h_dyp[i] + (g.max_off + j16) * co];
            let wgt = &bufs.h[self.wgt(i)];
            let mut terms = [Term {
                a: dyp,
                a_row: 0,
                b: wgt,
            }; 16];
            for (grp, t) in terms[..tt].iter_mut().enumerate() {
                t.a_row = g.max_off - g.off(grp);
                t.b = &wgt[grp * co * cp..(grp + 1) * co * cp];
            }
            self.gemm(
                Shape {
                    m: j16,
                    n: cp,
                    k: co,
                    lda: co,
                    ldc: cp,
                },
                &terms[..tt],
                ds,
                false,
            );
        }
        // Depth to space onto the previous grid, through the previous ReLU.
        let p = &m.geo[i - 1];
        let jp = up16(p.positions(n));
        let [dyp_f, yp, ds] = split(
            bufs.f,
            [
                m.f_dy[i - 1]..m.f_dy[i - 1] + jp * p.co,
                m.f_y[i - 1]..m.f_y[i - 1] + jp * p.co,
                m.f_ds[i]..m.f_ds[i] + j16 * cp,
            ],
        );
        let (s, q, qp, ci) = (g.s, g.q, p.q, g.ci);
        let per = qp * qp * ci;
        dyp_f[n * per..].fill(0.0);
        let (ds, yp) = (&*ds, &*yp);
        // Samples split over the threads.
        for_bands(self.par, &mut dyp_f[..n * per], per, &|r, band| {
            band.fill(0.0);
            for (k, out) in band.chunks_exact_mut(per).enumerate() {
                let b = r.start / per + k;
                let yb = &yp[b * per..(b + 1) * per];
                for yy in 0..q {
                    for xx in 0..q {
                        let src = &ds[(b * q * q + yy * q + xx) * cp..][..cp];
                        for dy in 0..s {
                            for dx in 0..s {
                                let dst = ((yy * s + dy) * qp + xx * s + dx) * ci;
                                let from = &src[(dy * s + dx) * ci..][..ci];
                                let (o, y) = (&mut out[dst..dst + ci], &yb[dst..dst + ci]);
                                for ((o, y), v) in o.iter_mut().zip(y).zip(from) {
                                    if relu_passes(*y) {
                                        *o = *v;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        });
        debug_assert!((0..jp).all(|r| valid(r, qp, p.so) || dyp_f[r * ci] == 0.0));
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    #[test]
    fn first_layer_space_to_depth_holds_its_definition() {
        use crate::learn::net::arch::ArchKind;
        for arch in ArchKind::ALL {
            let g = ConvGeo::new(&arch.layout().convs[0], true);
            let n = 3;
            let states: Vec<u8> = (0..n * STATE_LEN).map(|i| (i * 7919 % 251) as u8).collect();
            let mut sbuf = std::vec![0xffffu16; g.s_rows_read(n) * g.cp];
            s2d_frames(None, &mut sbuf, &states, n, &g);
            let (s, q, side) = (g.s, g.q, g.q * g.s);
            for b in 0..n {
                for (y, x, c, dy, dx) in (0..q * q * g.ci * s * s).map(|i| {
                    let (cell, d) = (i / (g.ci * s * s), i % (g.ci * s * s));
                    (cell / q, cell % q, d / (s * s), d / s % s, d % s)
                }) {
                    let v = states[b * STATE_LEN + (c * side + y * s + dy) * side + x * s + dx];
                    let got = sbuf[(b * q * q + y * q + x) * g.cp + c * s * s + dy * s + dx];
                    assert_eq!(got, pixel(v), "{arch:?} sample {b} cell ({y}, {x}) c {c}");
                }
            }
            assert!(sbuf[g.positions(n) * g.cp..].iter().all(|&v| v == 0));
        }
    }

    #[test]
    fn transpose_holds_its_definition_at_every_edge() {
        for &(rows, cols) in &[(16, 16), (37, 64), (5, 3), (48, 33), (64, 256)] {
            let (lds, ldd) = (cols + 3, rows + 5);
            let src: Vec<u16> = (0..rows * lds).map(|i| (i * 7919 % 65521) as u16).collect();
            let mut dst = std::vec![0xffffu16; cols * ldd + 7];
            transpose(None, &mut dst, ldd, &src, lds, rows, cols);
            for c in 0..cols {
                for r in 0..ldd {
                    let want = if r < rows { src[r * lds + c] } else { 0 };
                    assert_eq!(dst[c * ldd + r], want, "{rows}x{cols}: ({c}, {r})");
                }
            }
        }
    }
}
