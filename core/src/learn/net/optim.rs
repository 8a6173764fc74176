//! Optimizers as single loops over the flat parameter, gradient and moment buffers.
//! PyTorch's RMSprop and Adam follow its single-tensor (`foreach=False`) CPU
//! implementations operation by operation, so results agree to the last few ulps;
//! DeepMind's and Lasagne's RMSProp follow the formulas of their code (`NeuralQLearner.lua`,
//! `lasagne.updates.rmsprop`) in f32.
//!
//! One deliberate difference, in every variant: a moment that falls below `f32::MIN_POSITIVE` is stored as
//! zero. A weight whose gradient is exactly zero step after step (behind a dead ReLU)
//! has its moments decay geometrically into the subnormal range, where they stick (a
//! subnormal times 0.999 rounds back to itself), and x86 computes every operation on a
//! subnormal through a microcode assist ~100x slower: after a million Pong steps 6% of
//! the moments were subnormal and the Adam step took 10 ms instead of under 1. PyTorch
//! keeps them; the parameter update they would make is below `1e-38 * lr / eps`.

use libm::{powf, sqrtf};

/// An optimizer and its hyperparameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Optimizer {
    /// `torch.optim.RMSprop(lr, alpha, eps, centered)` (no momentum, no weight decay):
    /// `v = alpha v + (1 - alpha) g²`; with `centered`, `m = lerp(m, g, 1 - alpha)` and
    /// the denominator is `sqrt(v - m²) + eps`, else `sqrt(v) + eps`; `p -= lr g / denom`.
    RmsProp {
        lr: f32,
        alpha: f32,
        eps: f32,
        centered: bool,
    },
    /// The RMSProp of DeepMind's Nature code (`NeuralQLearner.lua`) and Dopamine
    /// (TensorFlow's centered RMSProp, momentum 0): `v = decay v + (1 - decay) g²`,
    /// `m = decay m + (1 - decay) g`, `p -= lr g / sqrt(v - m² + eps)` — epsilon inside
    /// the square root. Moments start at zero, as in the Lua code.
    DeepMindRmsProp { lr: f32, decay: f32, eps: f32 },
    /// Lasagne's `rmsprop` (`lasagne.updates.rmsprop`), which `deep_q_rl`'s NIPS settings
    /// use: `v = rho v + (1 - rho) g²`, `p -= lr g / sqrt(v + eps)` — epsilon inside the
    /// square root, no first moment (`m` is left alone).
    LasagneRmsProp { lr: f32, rho: f32, eps: f32 },
    /// `torch.optim.Adam(lr, betas=(beta1, beta2), eps)` (no weight decay, no amsgrad).
    Adam {
        lr: f32,
        beta1: f32,
        beta2: f32,
        eps: f32,
    },
}

impl Optimizer {
    /// One step over the whole flat buffers. `step` is the 1-based step count (Adam's bias
    /// correction). `m` and `v` are the first and second moments.
    pub fn step(&self, p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], step: u32) {
        if !super::simd::optimizer_step_wide(self, p, g, m, v, step) {
            self.step_lanes(p, g, m, v, step);
        }
    }

    /// [`Optimizer::step`]'s loops, inlined where they are compiled.
    #[inline(always)]
    pub(super) fn step_lanes(
        &self,
        p: &mut [f32],
        g: &[f32],
        m: &mut [f32],
        v: &mut [f32],
        step: u32,
    ) {
        // Each rule is `pre(g, m, v) -> (radicand, carry)`, updating the moments, then
        // `post(p, sqrt(radicand), carry)`; square roots are correctly rounded either way.
        match *self {
            Optimizer::RmsProp {
                lr,
                alpha,
                eps,
                centered,
            } => {
                let one_minus = 1.0 - alpha;
                lanes(
                    p,
                    g,
                    m,
                    v,
                    |gi, m, v| {
                        *v = flush(*v * alpha + one_minus * gi * gi);
                        let x = if centered {
                            *m = flush(lerp(*m, gi, one_minus));
                            *v + -*m * *m
                        } else {
                            *v
                        };
                        (x, gi)
                    },
                    |p, root, gi| *p += -lr * gi / (root + eps),
                );
            }
            Optimizer::DeepMindRmsProp { lr, decay, eps } => {
                let one_minus = 1.0 - decay;
                lanes(
                    p,
                    g,
                    m,
                    v,
                    |gi, m, v| {
                        *v = flush(decay * *v + one_minus * (gi * gi));
                        *m = flush(decay * *m + one_minus * gi);
                        (*v - *m * *m + eps, gi)
                    },
                    |p, root, gi| *p -= lr * gi / root,
                );
            }
            Optimizer::LasagneRmsProp { lr, rho, eps } => {
                let one_minus = 1.0 - rho;
                lanes(
                    p,
                    g,
                    m,
                    v,
                    |gi, _, v| {
                        *v = flush(rho * *v + one_minus * (gi * gi));
                        (*v + eps, gi)
                    },
                    |p, root, gi| *p -= lr * gi / root,
                );
            }
            Optimizer::Adam {
                lr,
                beta1,
                beta2,
                eps,
            } => {
                let t = step.max(1) as f32;
                // PyTorch computes these scalars in double precision and hands them to
                // the f32 kernels; f32 here differs by an ulp at most.
                let bc1 = 1.0 - powf(beta1, t);
                let bc2 = 1.0 - powf(beta2, t);
                let step_size = lr / bc1;
                let bc2_sqrt = sqrtf(bc2);
                let one_minus1 = 1.0 - beta1;
                let one_minus2 = 1.0 - beta2;
                lanes(
                    p,
                    g,
                    m,
                    v,
                    |gi, m, v| {
                        *m = flush(lerp(*m, gi, one_minus1));
                        *v = flush(*v * beta2 + one_minus2 * gi * gi);
                        (*v, *m)
                    },
                    |p, root, mi| {
                        let denom = root / bc2_sqrt + eps;
                        *p += -step_size * mi / denom;
                    },
                );
            }
        }
    }
}

/// Elements per chunk: `pre` and `post` run over fixed-size arrays without bounds
/// checks, which the compiler turns into vector code.
const CHUNK: usize = 16;

/// Runs `pre` on every element (moments updated in place, giving a radicand and a value
/// to carry), takes the square roots a chunk at a time, and hands root and carried value
/// to `post` with the parameter. The buffers are cut to the shortest.
#[inline(always)]
fn lanes(
    p: &mut [f32],
    g: &[f32],
    m: &mut [f32],
    v: &mut [f32],
    pre: impl Fn(f32, &mut f32, &mut f32) -> (f32, f32),
    post: impl Fn(&mut f32, f32, f32),
) {
    let n = p.len().min(g.len()).min(m.len()).min(v.len());
    let whole = n / CHUNK * CHUNK;
    let (p, p_tail) = p[..n].split_at_mut(whole);
    let (g, g_tail) = g[..n].split_at(whole);
    let (m, m_tail) = m[..n].split_at_mut(whole);
    let (v, v_tail) = v[..n].split_at_mut(whole);
    let chunks = p
        .chunks_exact_mut(CHUNK)
        .zip(g.chunks_exact(CHUNK))
        .zip(m.chunks_exact_mut(CHUNK).zip(v.chunks_exact_mut(CHUNK)));
    for ((p, g), (m, v)) in chunks {
        let mut x = [0.0f32; CHUNK];
        let mut carry = [0.0f32; CHUNK];
        for l in 0..CHUNK {
            (x[l], carry[l]) = pre(g[l], &mut m[l], &mut v[l]);
        }
        for q in x.chunks_exact_mut(4) {
            if let Ok(q) = <&mut [f32; 4]>::try_from(q) {
                super::simd::sqrt4(q);
            }
        }
        for l in 0..CHUNK {
            post(&mut p[l], x[l], carry[l]);
        }
    }
    let tail = p_tail
        .iter_mut()
        .zip(g_tail)
        .zip(m_tail.iter_mut().zip(v_tail.iter_mut()));
    for ((p, &g), (m, v)) in tail {
        let (x, carry) = pre(g, m, v);
        post(p, sqrtf(x), carry);
    }
}

/// A subnormal moment becomes zero (see the module doc).
#[inline(always)]
fn flush(x: f32) -> f32 {
    if libm::fabsf(x) < f32::MIN_POSITIVE {
        0.0
    } else {
        x
    }
}

/// `torch.lerp(a, b, w)` as ATen computes it.
#[inline(always)]
fn lerp(a: f32, b: f32, w: f32) -> f32 {
    if libm::fabsf(w) < 0.5 {
        a + w * (b - a)
    } else {
        b - (b - a) * (1.0 - w)
    }
}
