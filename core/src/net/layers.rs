//! Layer pairs, forward and backward, on one sample (convolutions) or a minibatch
//! (linear). Outputs come first; every buffer's shape is in a comment. Convolutions are
//! im2col + GEMM; the im2col matrix lives in a caller-owned buffer.

use super::arch::Conv;
use super::gemm::{GemmScratch, Kernel, View};

/// `col[(c, ky, kx), (oy, ox)] = inp[c, oy * s + ky, ox * s + kx]`.
pub fn im2col(col: &mut [f32], inp: &[f32], cv: &Conv) {
    // col: [C_in * k * k, H' * W'], inp: [C_in, H, W]
    let (k, s, side, so) = (cv.k, cv.stride, cv.side_in, cv.side_out());
    let p = cv.positions();
    let mut r = 0;
    for c in 0..cv.c_in {
        let plane = &inp[c * side * side..(c + 1) * side * side];
        for ky in 0..k {
            for kx in 0..k {
                let row = &mut col[r * p..(r + 1) * p];
                for oy in 0..so {
                    let src = &plane[(oy * s + ky) * side + kx..];
                    let dst = &mut row[oy * so..(oy + 1) * so];
                    if s == 1 {
                        dst.copy_from_slice(&src[..so]);
                    } else {
                        for (ox, d) in dst.iter_mut().enumerate() {
                            *d = src[ox * s];
                        }
                    }
                }
                r += 1;
            }
        }
    }
}

/// The adjoint of [`im2col`]: `dinp = 0; dinp[c, oy*s+ky, ox*s+kx] += dcol[...]`.
pub fn col2im(dinp: &mut [f32], dcol: &[f32], cv: &Conv) {
    // dinp: [C_in, H, W], dcol: [C_in * k * k, H' * W']
    let (k, s, side, so) = (cv.k, cv.stride, cv.side_in, cv.side_out());
    let p = cv.positions();
    dinp[..cv.in_len()].fill(0.0);
    let mut r = 0;
    for c in 0..cv.c_in {
        let plane = &mut dinp[c * side * side..(c + 1) * side * side];
        for ky in 0..k {
            for kx in 0..k {
                let row = &dcol[r * p..(r + 1) * p];
                for oy in 0..so {
                    let base = (oy * s + ky) * side + kx;
                    for ox in 0..so {
                        plane[base + ox * s] += row[oy * so + ox];
                    }
                }
                r += 1;
            }
        }
    }
}

/// Convolution of one sample: `out = W * inp + b` (no activation).
#[allow(clippy::too_many_arguments)]
pub fn conv_forward(
    out: &mut [f32], // [C_out, H', W']
    col: &mut [f32], // scratch [C_in * k * k, H' * W']
    inp: &[f32],     // [C_in, H, W]
    w: &[f32],       // [C_out, C_in, k, k]
    b: &[f32],       // [C_out]
    cv: &Conv,
    kern: Kernel,
    gs: &mut GemmScratch,
) {
    let (p, kk) = (cv.positions(), cv.patch());
    im2col(col, inp, cv);
    for (row, &bias) in out.chunks_exact_mut(p).zip(&b[..cv.c_out]) {
        row.fill(bias);
    }
    let col = &col[..kk * p];
    kern.gemm(
        cv.c_out,
        p,
        kk,
        View::rows(w, kk),
        View::rows(col, p),
        out,
        p,
        1,
        true,
        gs,
    );
}

/// Backward of [`conv_forward`] for one sample: accumulates `dw`, `db`; writes `dinp`
/// when given (the first layer's input needs no gradient).
#[allow(clippy::too_many_arguments)]
pub fn conv_backward(
    dinp: Option<&mut [f32]>, // [C_in, H, W]
    dw: &mut [f32],           // [C_out, C_in, k, k], accumulated
    db: &mut [f32],           // [C_out], accumulated
    dout: &[f32],             // [C_out, H', W']
    inp: &[f32],              // [C_in, H, W]
    w: &[f32],                // [C_out, C_in, k, k]
    col: &mut [f32],          // scratch [C_in * k * k, H' * W']
    dcol: &mut [f32],         // scratch [C_in * k * k, H' * W']
    cv: &Conv,
    kern: Kernel,
    gs: &mut GemmScratch,
) {
    let (p, kk, co) = (cv.positions(), cv.patch(), cv.c_out);
    let dout = &dout[..co * p];
    im2col(col, inp, cv);
    // dW[co, r] += Σ_p dout[co, p] · col[r, p]
    kern.gemm(
        co,
        kk,
        p,
        View::rows(dout, p),
        View::trans(&col[..kk * p], p),
        dw,
        kk,
        1,
        true,
        gs,
    );
    for (d, row) in db[..co].iter_mut().zip(dout.chunks_exact(p)) {
        *d += sum(row);
    }
    if let Some(dinp) = dinp {
        // dcol[r, p] = Σ_co W[co, r] · dout[co, p]
        kern.gemm(
            kk,
            p,
            co,
            View::trans(&w[..co * kk], kk),
            View::rows(dout, p),
            dcol,
            p,
            1,
            false,
            gs,
        );
        col2im(dinp, dcol, cv);
    }
}

/// Fully connected layer on `n` samples: `out[b, o] = Σ_i inp[b, i] W[o, i] + bias[o]`;
/// `out` rows are `ld_out` apart (Q-values use a row of MAX_ACTIONS).
#[allow(clippy::too_many_arguments)]
pub fn linear_forward(
    out: &mut [f32], // [n, ld_out], first `o` columns written
    inp: &[f32],     // [n, i]
    w: &[f32],       // [o, i]
    b: &[f32],       // [o]
    n: usize,
    i: usize,
    o: usize,
    ld_out: usize,
    kern: Kernel,
    gs: &mut GemmScratch,
) {
    for row in out.chunks_mut(ld_out).take(n) {
        row[..o].copy_from_slice(&b[..o]);
    }
    if n == 1 {
        kern.gemv(out, w, inp, o, i);
    } else {
        kern.gemm(
            n,
            o,
            i,
            View::rows(&inp[..n * i], i),
            View::trans(&w[..o * i], i),
            out,
            ld_out,
            1,
            true,
            gs,
        );
    }
}

/// Backward of [`linear_forward`]: accumulates `dw`, `db`; writes `dinp` when given.
#[allow(clippy::too_many_arguments)]
pub fn linear_backward(
    dinp: Option<&mut [f32]>, // [n, i]
    dw: &mut [f32],           // [o, i], accumulated
    db: &mut [f32],           // [o], accumulated
    dout: &[f32],             // [n, ld_out]
    inp: &[f32],              // [n, i]
    w: &[f32],                // [o, i]
    n: usize,
    i: usize,
    o: usize,
    ld_out: usize,
    kern: Kernel,
    gs: &mut GemmScratch,
) {
    // dW[o, i] += Σ_b dout[b, o] · inp[b, i]
    kern.gemm(
        o,
        i,
        n,
        View::trans(dout, ld_out),
        View::rows(&inp[..n * i], i),
        dw,
        i,
        1,
        true,
        gs,
    );
    for (j, d) in db[..o].iter_mut().enumerate() {
        let mut s = 0.0;
        for b in 0..n {
            s += dout[b * ld_out + j];
        }
        *d += s;
    }
    if let Some(dinp) = dinp {
        // dinp[b, i] = Σ_o dout[b, o] · W[o, i]
        kern.gemm(
            n,
            i,
            o,
            View::rows(dout, ld_out),
            View::rows(&w[..o * i], i),
            dinp,
            i,
            1,
            false,
            gs,
        );
    }
}

/// In-place ReLU.
pub fn relu_forward(x: &mut [f32]) {
    for v in x {
        *v = if *v > 0.0 { *v } else { 0.0 };
    }
}

/// `dx *= (y > 0)` where `y` is the ReLU's output.
pub fn relu_backward(dx: &mut [f32], y: &[f32]) {
    for (d, &v) in dx.iter_mut().zip(y) {
        if v <= 0.0 {
            *d = 0.0;
        }
    }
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
