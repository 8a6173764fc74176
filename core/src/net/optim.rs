//! Optimizers as single loops over the flat parameter, gradient and moment buffers.
//! The arithmetic follows PyTorch's single-tensor (`foreach=False`) CPU implementations
//! operation by operation, so results agree to the last few ulps.
//!
//! One deliberate difference: a moment that falls below `f32::MIN_POSITIVE` is stored as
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
    /// `torch.optim.Adam(lr, betas=(beta1, beta2), eps)` (no weight decay, no amsgrad).
    Adam {
        lr: f32,
        beta1: f32,
        beta2: f32,
        eps: f32,
    },
}

impl Optimizer {
    /// The paper's RMSProp in PyTorch terms (learning rate 2.5e-4 as in Nature's table;
    /// the 2013 paper gives no value), `alpha = 0.95`, `eps = 0.01`.
    pub const NIPS2013: Optimizer = Optimizer::RmsProp {
        lr: 2.5e-4,
        alpha: 0.95,
        eps: 0.01,
        centered: false,
    };
    /// The Nature 2015 / Dopamine optimizer: centered, `decay = 0.95`, `eps = 0.01`.
    pub const NATURE2015: Optimizer = Optimizer::DeepMindRmsProp {
        lr: 2.5e-4,
        decay: 0.95,
        eps: 0.01,
    };
    /// Adam as CleanRL's DQN uses it (`lr = 1e-4`, default betas, `eps = 1e-8`).
    pub const ADAM: Optimizer = Optimizer::Adam {
        lr: 1e-4,
        beta1: 0.9,
        beta2: 0.999,
        eps: 1e-8,
    };

    /// One step over the whole flat buffers. `step` is the 1-based step count (Adam's bias
    /// correction). `m` and `v` are the first and second moments.
    pub fn step(&self, p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], step: u32) {
        let n = p.len().min(g.len()).min(m.len()).min(v.len());
        let (p, g, m, v) = (&mut p[..n], &g[..n], &mut m[..n], &mut v[..n]);
        // Each rule is `moments(i) -> x`, then `p[i] = update(i, sqrt(x))`; square roots
        // are taken four lanes at a time (correctly rounded either way).
        match *self {
            Optimizer::RmsProp {
                lr,
                alpha,
                eps,
                centered,
            } => {
                let one_minus = 1.0 - alpha;
                lanes(
                    n,
                    |i| {
                        let gi = g[i];
                        v[i] = flush(v[i] * alpha + one_minus * gi * gi);
                        let x = if centered {
                            m[i] = flush(lerp(m[i], gi, one_minus));
                            v[i] + -m[i] * m[i]
                        } else {
                            v[i]
                        };
                        (x, gi)
                    },
                    |i, root, gi| p[i] += -lr * gi / (root + eps),
                );
            }
            Optimizer::DeepMindRmsProp { lr, decay, eps } => {
                let one_minus = 1.0 - decay;
                lanes(
                    n,
                    |i| {
                        let gi = g[i];
                        v[i] = flush(decay * v[i] + one_minus * (gi * gi));
                        m[i] = flush(decay * m[i] + one_minus * gi);
                        (v[i] - m[i] * m[i] + eps, gi)
                    },
                    |i, root, gi| p[i] -= lr * gi / root,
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
                    n,
                    |i| {
                        let gi = g[i];
                        m[i] = flush(lerp(m[i], gi, one_minus1));
                        v[i] = flush(v[i] * beta2 + one_minus2 * gi * gi);
                        (v[i], m[i])
                    },
                    |i, root, mi| {
                        let denom = root / bc2_sqrt + eps;
                        p[i] += -step_size * mi / denom;
                    },
                );
            }
        }
    }
}

/// Runs `pre` on every index (a radicand and a value to carry), takes the square roots
/// four at a time, and hands root and carried value to `post`.
#[inline(always)]
fn lanes(
    n: usize,
    mut pre: impl FnMut(usize) -> (f32, f32),
    mut post: impl FnMut(usize, f32, f32),
) {
    let mut i = 0;
    while i + 4 <= n {
        let (a, b, c, d) = (pre(i), pre(i + 1), pre(i + 2), pre(i + 3));
        let mut x = [a.0, b.0, c.0, d.0];
        super::simd::sqrt4(&mut x);
        for (l, (r, k)) in x.iter().zip([a.1, b.1, c.1, d.1]).enumerate() {
            post(i + l, *r, k);
        }
        i += 4;
    }
    while i < n {
        let (x, k) = pre(i);
        post(i, sqrtf(x), k);
        i += 1;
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
