//! Layer pairs, forward and backward, on one sample (convolutions) or a minibatch
//! (linear). Outputs come first; every buffer's shape is in a comment. Convolutions are
//! space-to-depth + shifted GEMMs forward and backward, in caller-owned
//! scratch. A layer's parameters travel as one struct ([`ConvLayer`], [`Linear`]), its
//! gradients as another ([`LayerGrads`]), and the GEMM it runs on as a third ([`Gemm`]).

use core::ops::Range;

use super::arch::Conv;
use super::gemm::{GemmScratch, Kernel, View};

/// What a layer multiplies with: the GEMM kernel and its packing buffers.
pub struct Gemm<'a> {
    pub kernel: Kernel,
    pub scratch: &'a mut GemmScratch,
}

/// A layer's parameter gradients, accumulated or overwritten as each backward says.
pub struct LayerGrads<'a> {
    /// Same shape as the weights.
    pub dw: &'a mut [f32],
    /// `[out]`.
    pub db: &'a mut [f32],
}

/// A convolution as its passes read it: the shape, the weights regrouped by
/// [`regroup_weights`] and the bias.
#[derive(Clone, Copy)]
pub struct ConvLayer<'a> {
    pub conv: &'a Conv,
    /// `[t * t, C_out, C_in * s * s]`.
    pub wg: &'a [f32],
    /// `[C_out]`.
    pub b: &'a [f32],
}

/// One sample's scratch of [`conv_forward`].
pub struct ConvScratch<'a> {
    /// The widened output `[C_out, H', q]` (`q = H / s`).
    pub ext: &'a mut [f32],
    /// `[C_in * s * s, q, q]` + [`S2D_PAD`].
    pub s2d: &'a mut [f32],
}

/// A fully connected layer on `n` samples: `out[b, o] = Σ_i inp[b, i] W[o, i] + bias[o]`,
/// `out` rows `ld_out` apart (Q-values use rows of MAX_ACTIONS).
#[derive(Clone, Copy)]
pub struct Linear<'a> {
    /// `[o, i]`.
    pub w: &'a [f32],
    /// `[o]`.
    pub b: &'a [f32],
    pub i: usize,
    pub o: usize,
    pub n: usize,
    pub ld_out: usize,
}

/// A layer input: activations, or the u8 frames of a state (scaled by 1/255 on the fly).
#[derive(Clone, Copy)]
pub enum Input<'a> {
    F32(&'a [f32]),
    U8(&'a [u8]),
}

/// A frame byte as the network sees it: `v / 255`, rounded as PyTorch's
/// `x.float() / 255.0` (a division, not a multiply by 1/255; the compiler vectorizes it).
#[inline(always)]
fn unit(v: u8) -> f32 {
    f32::from(v) / 255.0
}

/// Space-to-depth by the stride of the input channels `chans` (from `c0 = chans.start`):
/// `s2d[(c - c0)*s*s + dy*s + dx, Y, X] = inp[c, Y*s + dy, X*s + dx]`. A stride-`s`
/// convolution becomes a stride-1 one over `s*s` times the channels, whose im2col rows
/// are contiguous runs.
fn space_to_depth(s2d: &mut [f32], inp: Input<'_>, cv: &Conv, chans: Range<usize>) {
    // One copy per stride: with `s` a constant, each input row splits into its `s`
    // output rows through vector shuffles instead of one strided load per element.
    match cv.stride {
        4 => space_to_depth_s::<4>(s2d, inp, cv, chans),
        2 => space_to_depth_s::<2>(s2d, inp, cv, chans),
        1 => space_to_depth_s::<1>(s2d, inp, cv, chans),
        _ => space_to_depth_any(s2d, inp, cv, chans),
    }
}

fn space_to_depth_s<const S: usize>(
    s2d: &mut [f32],
    inp: Input<'_>,
    cv: &Conv,
    chans: Range<usize>,
) {
    // s2d: [chans * S * S, q, q], inp: [C_in, H, W]
    let side = cv.side_in;
    let q = side / S;
    let plane = q * q;
    let c0 = chans.start;
    for c in chans {
        for y_in in 0..q * S {
            let (y, dy) = (y_in / S, y_in % S);
            let at = c * side * side + y_in * side;
            let first = ((c - c0) * S * S + dy * S) * plane + y * q;
            let mut planes = s2d[first..first + (S - 1) * plane + q].chunks_mut(plane);
            let mut rows: [&mut [f32]; S] =
                core::array::from_fn(|_| planes.next().map_or(&mut [][..], |r| &mut r[..q]));
            match inp {
                Input::F32(x) => {
                    for (xx, run) in x[at..at + q * S].chunks_exact(S).enumerate() {
                        for (row, v) in rows.iter_mut().zip(run) {
                            row[xx] = *v;
                        }
                    }
                }
                Input::U8(x) => {
                    for (xx, run) in x[at..at + q * S].chunks_exact(S).enumerate() {
                        for (row, v) in rows.iter_mut().zip(run) {
                            row[xx] = unit(*v);
                        }
                    }
                }
            }
        }
    }
}

/// [`space_to_depth`] for a stride without its own copy.
fn space_to_depth_any(s2d: &mut [f32], inp: Input<'_>, cv: &Conv, chans: Range<usize>) {
    let (s, side) = (cv.stride, cv.side_in);
    let q = side / s;
    let mut o = 0;
    for c in chans {
        for dy in 0..s {
            for dx in 0..s {
                for y in 0..q {
                    let row = c * side * side + (y * s + dy) * side + dx;
                    let dst = &mut s2d[o..o + q];
                    match inp {
                        Input::F32(x) => {
                            for (xx, d) in dst.iter_mut().enumerate() {
                                *d = x[row + xx * s];
                            }
                        }
                        Input::U8(x) => {
                            for (xx, d) in dst.iter_mut().enumerate() {
                                *d = unit(x[row + xx * s]);
                            }
                        }
                    }
                    o += q;
                }
            }
        }
    }
}

/// Floats of zero padding a space-to-depth buffer needs past the input (the shifted
/// GEMMs read up to `k / s` elements beyond the last row).
pub const S2D_PAD: usize = 64;

/// The shifted-GEMM form of a convolution. After space-to-depth (`q = H / s`, `t = k / s`,
/// `C' = C_in * s * s`), output position `(oy, ox)` of kernel group `(gy, gx)` reads input
/// `[c', oy + gy, ox + gx]`. Computing `q` columns per output row (the last `t - 1` are
/// junk and dropped) makes that read `s2d[c' * q² + gy * q + gx + (oy * q + ox)]`: for each
/// of the `t²` groups, a plain GEMM over a row-major view of the input with row stride
/// `q²` — no im2col copy at all. `wg[g]` holds the weights of group `g` as `[C_out, C']`.
pub fn regroup_weights(wg: &mut [f32], w: &[f32], cv: &Conv) {
    // wg: [t * t, C_out, C_in * s * s], w: [C_out, C_in, k, k]
    let (k, s, ci, co) = (cv.k, cv.stride, cv.c_in, cv.c_out);
    let (t, cs) = (k / s, ci * s * s);
    for g in 0..t * t {
        let (gy, gx) = (g / t, g % t);
        for o in 0..co {
            let dst = &mut wg[(g * co + o) * cs..(g * co + o + 1) * cs];
            for c in 0..ci {
                for dy in 0..s {
                    for dx in 0..s {
                        dst[c * s * s + dy * s + dx] =
                            w[((o * ci + c) * k + gy * s + dy) * k + gx * s + dx];
                    }
                }
            }
        }
    }
}

/// Convolution of one sample: `out = W * inp + b` (no activation).
pub fn conv_forward(
    out: &mut [f32], // [C_out, H', W']
    inp: Input<'_>,  // [C_in, H, W]
    layer: &ConvLayer<'_>,
    scratch: ConvScratch<'_>,
    g: &mut Gemm<'_>,
) {
    let ConvLayer { conv: cv, wg, b } = *layer;
    let ConvScratch { ext, s2d } = scratch;
    let (s, so, co) = (cv.stride, cv.side_out(), cv.c_out);
    let (q, t, cs) = (cv.side_in / s, cv.k / s, cv.c_in * s * s);
    let n = so * q;
    space_to_depth(s2d, inp, cv, 0..cv.c_in);
    s2d[cv.in_len()..cv.in_len() + S2D_PAD].fill(0.0);
    let ext = &mut ext[..co * n];
    for (row, &bias) in ext.chunks_exact_mut(n).zip(&b[..co]) {
        row.fill(bias);
    }
    for grp in 0..t * t {
        let base = (grp / t) * q + grp % t;
        g.kernel.gemm(
            co,
            n,
            cs,
            View::rows(&wg[grp * co * cs..(grp + 1) * co * cs], cs),
            View {
                data: &s2d[base..],
                rs: q * q,
                cs: 1,
            },
            ext,
            n,
            1,
            true,
            g.scratch,
        );
    }
    for (o, e) in out[..co * so * so]
        .chunks_exact_mut(so)
        .zip(ext.chunks_exact(q))
    {
        copy_short(o, &e[..so]);
    }
}

/// The weight gradient of [`conv_forward`] for one sample, the weights of input channels
/// `chans`, as the adjoint of its shifted GEMMs: accumulates `dwg` `[t * t, C'', C_out]`
/// (`C'' = chans * s * s`), whose group `g` is `dwg[g][c'', co] += Σ_j s2d[c'', base_g +
/// j] · dext[j, co]` over the `q`-wide output rows `j` (the junk columns' gradient zero),
/// with `dext` (the output gradient widened and transposed) and `s2d` (the input's
/// space-to-depth) as scratch. [`ungroup_weight_grad`] turns it into `[C_out, chans, k,
/// k]`. No im2row copy: each group reads the space-to-depth rows in place.
#[allow(clippy::too_many_arguments)]
pub fn conv_weight_grad(
    dwg: &mut [f32],
    dout: &[f32],   // [C_out, H', W']
    inp: Input<'_>, // [C_in, H, W]
    cv: &Conv,
    chans: Range<usize>,
    dext: &mut [f32],
    s2d: &mut [f32],
    g: &mut Gemm<'_>,
) {
    let (s, so, co) = (cv.stride, cv.side_out(), cv.c_out);
    let (q, t) = (cv.side_in / s, cv.k / s);
    let (n, cs) = (so * q, chans.len() * s * s);
    let planes = cs * q * q;
    space_to_depth(s2d, inp, cv, chans);
    // Past the planes the groups read junk columns only, whose gradient is zero; zeros
    // there keep 0 · junk finite.
    s2d[planes..planes + S2D_PAD].fill(0.0);
    let dext = &mut dext[..n * co];
    for (j, row) in dext.chunks_exact_mut(co).enumerate() {
        let (oy, ox) = (j / q, j % q);
        if ox < so {
            for (d, o) in row.iter_mut().zip(0..co) {
                *d = dout[(o * so + oy) * so + ox];
            }
        } else {
            row.fill(0.0);
        }
    }
    for grp in 0..t * t {
        let base = (grp / t) * q + grp % t;
        g.kernel.gemm(
            cs,
            co,
            n,
            View {
                data: &s2d[base..],
                rs: q * q,
                cs: 1,
            },
            View::rows(dext, co),
            &mut dwg[grp * cs * co..(grp + 1) * cs * co],
            co,
            1,
            true,
            g.scratch,
        );
    }
}

/// The weight gradient of `c_len` input channels in [`conv_weight_grad`]'s grouped
/// layout `dwg` `[t * t, c_len * s * s, C_out]` as `dw` `[C_out, c_len, k, k]`: the inverse
/// of [`regroup_weights`]' permutation, transposed.
pub fn ungroup_weight_grad(dw: &mut [f32], dwg: &[f32], cv: &Conv, c_len: usize) {
    let (k, s, co) = (cv.k, cv.stride, cv.c_out);
    let (t, cs) = (k / s, c_len * s * s);
    for g in 0..t * t {
        let (gy, gx) = (g / t, g % t);
        for c in 0..c_len {
            for dy in 0..s {
                for dx in 0..s {
                    let from = &dwg[(g * cs + (c * s + dy) * s + dx) * co..][..co];
                    let col = (c * k + gy * s + dy) * k + gx * s + dx;
                    for (o, v) in from.iter().enumerate() {
                        dw[o * c_len * k * k + col] = *v;
                    }
                }
            }
        }
    }
}

/// `db[r] += Σ_p dout[r, p]` for one sample's output gradient rows `dout` `[rows, p]`.
pub fn conv_bias_grad(db: &mut [f32], dout: &[f32], p: usize) {
    for (d, r) in db.iter_mut().zip(dout.chunks_exact(p)) {
        *d += sum(r);
    }
}

/// The input gradient of [`conv_forward`] for one sample into `dinp`, with `dext` (the
/// widened output gradient) and `s2d` as scratch.
pub fn conv_input_grad(
    dinp: &mut [f32], // [C_in, H, W]
    dout: &[f32],     // [C_out, H', W']
    layer: &ConvLayer<'_>,
    dext: &mut [f32],
    s2d: &mut [f32],
    g: &mut Gemm<'_>,
) {
    let ConvLayer { conv: cv, wg, .. } = *layer;
    let co = cv.c_out;
    let dout = &dout[..co * cv.positions()];
    // The adjoint of the shifted GEMMs: ds2d[c', base + j] += Σ_co wg[co, c'] dext[co, j],
    // with dout spread over the q-wide rows (junk columns zero).
    let (s, so, side) = (cv.stride, cv.side_out(), cv.side_in);
    let (q, t, cs) = (side / s, cv.k / s, cv.c_in * s * s);
    let n = so * q;
    let dext = &mut dext[..co * n];
    for (e, d) in dext.chunks_exact_mut(q).zip(dout.chunks_exact(so)) {
        copy_short(&mut e[..so], d);
        for x in &mut e[so..] {
            *x = 0.0;
        }
    }
    s2d[..cv.in_len() + S2D_PAD].fill(0.0);
    for grp in 0..t * t {
        let base = (grp / t) * q + grp % t;
        g.kernel.gemm(
            cs,
            n,
            co,
            View::trans(&wg[grp * co * cs..(grp + 1) * co * cs], cs),
            View::rows(dext, n),
            &mut s2d[base..],
            q * q,
            1,
            true,
            g.scratch,
        );
    }
    depth_to_space(dinp, s2d, cv);
}

/// The inverse permutation of [`space_to_depth`].
fn depth_to_space(out: &mut [f32], s2d: &[f32], cv: &Conv) {
    let (s, side) = (cv.stride, cv.side_in);
    let q = side / s;
    let mut o = 0;
    for c in 0..cv.c_in {
        for dy in 0..s {
            for dx in 0..s {
                for y in 0..q {
                    let row = c * side * side + (y * s + dy) * side + dx;
                    for (xx, v) in s2d[o..o + q].iter().enumerate() {
                        out[row + xx * s] = *v;
                    }
                    o += q;
                }
            }
        }
    }
}

/// [`Linear`] forward: `out[b, ..o] = W inp[b] + bias` for the `n` samples. `one_state`:
/// the pass is on a single state (acting), a matrix-vector product; a minibatch's
/// samples are columns of one GEMM, whichever of them this call computes.
pub fn linear_forward(
    out: &mut [f32], // [n, ld_out], first `o` columns written
    inp: &[f32],     // [n, i]
    layer: &Linear<'_>,
    one_state: bool,
    g: &mut Gemm<'_>,
) {
    let Linear {
        w,
        b,
        i,
        o,
        n,
        ld_out,
    } = *layer;
    for row in out.chunks_mut(ld_out).take(n) {
        row[..o].copy_from_slice(&b[..o]);
    }
    if one_state {
        g.kernel.gemv(out, w, inp, o, i);
    } else {
        // out^T[o, n] = W[o, i] · inp^T[i, n]: the weights are read in place, only the
        // (small) minibatch is packed.
        g.kernel.gemm(
            o,
            n,
            i,
            View::rows(&w[..o * i], i),
            View::trans(&inp[..n * i], i),
            out,
            1,
            ld_out,
            true,
            g.scratch,
        );
    }
}

/// Backward of [`linear_forward`] on the `n` samples, in two independent parts a thread
/// may take a share of: writes (overwrites) the output rows `rows` of `dw` `[o, i]` and
/// `db` (`grads` holds those rows), and, when given, the rows `samples` of `dinp`
/// `[n, i]` (`dinp` holds those rows).
#[allow(clippy::too_many_arguments)]
pub fn linear_backward(
    dinp: Option<&mut [f32]>, // [samples, i]
    grads: LayerGrads<'_>,    // [rows, i], [rows]
    dout: &[f32],             // [n, ld_out]
    inp: &[f32],              // [n, i]
    layer: &Linear<'_>,
    rows: Range<usize>,
    samples: Range<usize>,
    g: &mut Gemm<'_>,
) {
    let Linear {
        w, i, o, n, ld_out, ..
    } = *layer;
    let LayerGrads { dw, db } = grads;
    // dW[o, i] = Σ_b dout[b, o] · inp[b, i]
    g.kernel.gemm(
        rows.len(),
        i,
        n,
        View::trans(&dout[rows.start..], ld_out),
        View::rows(&inp[..n * i], i),
        dw,
        i,
        1,
        false,
        g.scratch,
    );
    for (j, d) in rows.zip(db.iter_mut()) {
        let mut s = 0.0;
        for b in 0..n {
            s += dout[b * ld_out + j];
        }
        *d = s;
    }
    if let Some(dinp) = dinp {
        // dinp[b, i] = Σ_o dout[b, o] · W[o, i]
        g.kernel.gemm(
            samples.len(),
            i,
            o,
            View::rows(&dout[samples.start * ld_out..], ld_out),
            View::rows(&w[..o * i], i),
            dinp,
            i,
            1,
            false,
            g.scratch,
        );
    }
}

/// In-place ReLU, PyTorch's: a NaN stays NaN (`max(x, 0)` would hide a NaN weight
/// behind finite, wrong Q-values), and -0 becomes +0.
pub fn relu_forward(x: &mut [f32]) {
    for v in x {
        *v = relu(*v);
    }
}

/// ReLU of one value: 0 for `x <= 0` (-0 included), else `x`, NaN included.
#[inline(always)]
pub fn relu(x: f32) -> f32 {
    if x <= 0.0 { 0.0 } else { x }
}

/// Whether the ReLU passes the gradient at output `y`: PyTorch's `threshold_backward`
/// zeroes it only where `y <= 0`, so a NaN output passes it on.
#[inline(always)]
pub fn relu_passes(y: f32) -> bool {
    y > 0.0 || y.is_nan()
}

/// `dx *= (y > 0)` where `y` is the ReLU's output (NaN passing, as [`relu_passes`]).
pub fn relu_backward(dx: &mut [f32], y: &[f32]) {
    for (d, &v) in dx.iter_mut().zip(y) {
        if v <= 0.0 {
            *d = 0.0;
        }
    }
}

/// `dst.copy_from_slice(src)` for the short rows of the conv outputs and their gradients
/// (the run lengths these architectures have), as inline fixed-size moves: a `memcpy` call per
/// 3-to-20-float run costs more than the copy.
#[inline(always)]
fn copy_short(dst: &mut [f32], src: &[f32]) {
    macro_rules! fixed {
        ($($n:literal)*) => {
            match (dst.len(), src.len()) {
                $(($n, $n) => {
                    let mut v = [0.0f32; $n];
                    v.copy_from_slice(&src[..$n]);
                    dst[..$n].copy_from_slice(&v);
                })*
                _ => dst.copy_from_slice(src),
            }
        };
    }
    fixed!(3 4 7 8 9 20)
}

fn sum(x: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let mut it = x.chunks_exact(8);
    for c in &mut it {
        for l in 0..8 {
            acc[l] += c[l];
        }
    }
    let mut s: f32 = it.remainder().iter().sum();
    for a in acc {
        s += a;
    }
    s
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    #[test]
    fn space_to_depth_follows_its_definition_for_every_stride() {
        for stride in 1..=4 {
            let cv = Conv {
                c_in: 3,
                c_out: 1,
                k: stride * 2,
                stride,
                side_in: 12,
            };
            let (s, side, q) = (stride, cv.side_in, cv.side_in / stride);
            let len = cv.c_in * side * side;
            let bytes: Vec<u8> = (0..len).map(|i| (i * 37 % 251) as u8).collect();
            let floats: Vec<f32> = bytes.iter().map(|&b| unit(b)).collect();
            for inp in [Input::U8(&bytes), Input::F32(&floats)] {
                for chans in [0..3, 1..3, 2..3] {
                    let mut got = std::vec![-1.0f32; len];
                    space_to_depth(&mut got, inp, &cv, chans.clone());
                    for c in chans.clone() {
                        let cl = c - chans.start;
                        for (dy, dx) in (0..s).flat_map(|dy| (0..s).map(move |dx| (dy, dx))) {
                            for (y, x) in (0..q).flat_map(|y| (0..q).map(move |x| (y, x))) {
                                let want =
                                    floats[c * side * side + (y * s + dy) * side + x * s + dx];
                                let at = ((cl * s * s + dy * s + dx) * q + y) * q + x;
                                assert_eq!(got[at].to_bits(), want.to_bits(), "stride {s} at {at}");
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_weight_gradient_follows_its_definition() {
        // dW[o, c, ky, kx] = Σ_{oy, ox} dout[o, oy, ox] · inp[c, oy·s + ky, ox·s + kx],
        // summed over two samples, for the input channels of each lane.
        let kernel = Kernel::portable();
        let mut scratch = crate::util::in_place::boxed::<GemmScratch>(());
        for (stride, k, side) in [(4, 8, 20), (2, 4, 10), (1, 3, 9)] {
            let cv = Conv {
                c_in: 3,
                c_out: 5,
                k,
                stride,
                side_in: side,
            };
            let (so, p) = (cv.side_out(), cv.positions());
            let value = |i: usize, m: usize| ((i * m % 97) as f32 - 48.0) / 16.0;
            let inputs: Vec<Vec<f32>> = (0..2)
                .map(|b| (0..cv.in_len()).map(|i| value(i + b, 31)).collect())
                .collect();
            let douts: Vec<Vec<f32>> = (0..2)
                .map(|b| (0..cv.c_out * p).map(|i| value(i + 7 * b, 53)).collect())
                .collect();
            for chans in [0..3, 0..1, 1..3] {
                let cl = chans.len();
                let mut dwg = std::vec![0.0f32; cv.c_out * cl * k * k];
                let mut dext = std::vec![f32::NAN; cv.c_out * so * (side / stride)];
                let mut s2d = std::vec![f32::NAN; cv.in_len() + S2D_PAD];
                for (x, d) in inputs.iter().zip(&douts) {
                    let mut g = Gemm {
                        kernel,
                        scratch: &mut scratch,
                    };
                    let inp = Input::F32(x);
                    conv_weight_grad(
                        &mut dwg,
                        d,
                        inp,
                        &cv,
                        chans.clone(),
                        &mut dext,
                        &mut s2d,
                        &mut g,
                    );
                }
                let mut dw = std::vec![f32::NAN; dwg.len()];
                ungroup_weight_grad(&mut dw, &dwg, &cv, cl);
                for o in 0..cv.c_out {
                    for (ci, c) in chans.clone().enumerate() {
                        for (ky, kx) in (0..k).flat_map(|y| (0..k).map(move |x| (y, x))) {
                            let mut want = 0.0f64;
                            for (x, d) in inputs.iter().zip(&douts) {
                                for (oy, ox) in (0..so).flat_map(|y| (0..so).map(move |x| (y, x))) {
                                    let at = c * side * side + (oy * stride + ky) * side;
                                    want += f64::from(d[(o * so + oy) * so + ox])
                                        * f64::from(x[at + ox * stride + kx]);
                                }
                            }
                            let got = dw[((o * cl + ci) * k + ky) * k + kx];
                            assert!(
                                (f64::from(got) - want).abs() < 1e-3,
                                "stride {stride}, channels {chans:?}: dW[{o}, {c}, {ky}, {kx}] \
                                 = {got}, want {want}"
                            );
                        }
                    }
                }
            }
        }
    }
}
