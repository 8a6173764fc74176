//! Forward and backward on a minibatch: the [`Workspace`] one thread trains and acts with.
//!
//! A workspace's memory is one flat buffer laid out by [`Layout`]; each pass sees it as
//! named views (llm.c's `ActivationTensors`): `Activations` (what forward computes and
//! backward reads), `ForwardScratch` (one sample's convolution scratch) and, for
//! training, `Backward` (the activation gradients and backward scratch). Convolutions
//! run one sample at a time; the fully connected layers on the whole minibatch.

use core::marker::PhantomData;
use core::ops::Range;

use super::arch::{Arch, Layout, MAX_ACTIONS, MAX_BATCH, MAX_CONVS, STATE_LEN};
use super::bf16::Bf16Kernel;
use super::gemm::{GemmScratch, Kernel};
use super::layers::{
    self, ConvBackScratch, ConvLayer, ConvScratch, Gemm, Input, LayerGrads, Linear, conv_backward,
    conv_forward, linear_backward, linear_forward, relu_backward, relu_forward,
};
use super::parallel::Parallel;
use super::td::{self, Batch, TargetMode, TdConfig};
use super::{NetError, Params};
use super::{mixed, simd};

/// The activations of a forward pass on up to [`MAX_BATCH`] samples.
pub(super) struct Activations<'a> {
    /// Post-ReLU output of conv `i`, `[B, C_out, H', W']` (empty past the last conv);
    /// the last one, flattened, is the fc input `[B, flat]`.
    pub conv: [&'a mut [f32]; MAX_CONVS],
    /// Post-ReLU fc output, `[B, hidden]`.
    pub hidden: &'a mut [f32],
    /// Q-values, `[B, MAX_ACTIONS]` (the first `n_actions` of each row used).
    pub q: &'a mut [f32],
}

/// One sample's scratch of the forward convolutions (backward reuses `wg` and `s2d`).
pub(super) struct ForwardScratch<'a> {
    /// Widened conv output, `[C_out, H', H / s]`.
    pub ext: &'a mut [f32],
    /// Conv `i`'s weights regrouped for the shifted GEMMs, `[t * t, C_out, C_in * s * s]`.
    pub wg: [&'a mut [f32]; MAX_CONVS],
    /// Space-to-depth copy of the conv input, `[C_in * s * s, q, q]` + padding.
    pub s2d: &'a mut [f32],
}

/// What backward adds: the activation gradients and its scratch.
pub(super) struct Backward<'a> {
    /// dL/dQ, `[B, MAX_ACTIONS]`.
    pub dq: &'a mut [f32],
    /// dL/d(fc output), `[B, hidden]`.
    pub dhidden: &'a mut [f32],
    /// dL/d(flattened last conv output), `[B, flat]`.
    pub dflat: &'a mut [f32],
    /// One sample's conv output gradients, two ping-pong buffers `[C_out, H', W']`.
    pub dconv: [&'a mut [f32]; 2],
    /// One sample's im2row matrix, `[H' * W', C_in * k * k]`.
    pub row: &'a mut [f32],
    /// One sample's widened output gradient, `[C_out, H', H / s]`.
    pub dext: &'a mut [f32],
}

/// The forward views of `mem` (at least [`Layout::forward`] floats).
pub(super) fn forward_views<'a>(
    mem: &'a mut [f32],
    l: &Layout,
) -> (Activations<'a>, ForwardScratch<'a>) {
    let f = &l.fwd;
    let [c0, c1, c2, hidden, q, ext, w0, w1, w2, s2d] = split(
        mem,
        [
            f.conv[0].range(),
            f.conv[1].range(),
            f.conv[2].range(),
            f.hidden.range(),
            f.q.range(),
            f.ext.range(),
            f.wg[0].range(),
            f.wg[1].range(),
            f.wg[2].range(),
            f.s2d.range(),
        ],
    );
    (
        Activations {
            conv: [c0, c1, c2],
            hidden,
            q,
        },
        ForwardScratch {
            ext,
            wg: [w0, w1, w2],
            s2d,
        },
    )
}

/// Every view of a training workspace's memory.
struct Views<'a> {
    act: Activations<'a>,
    fs: ForwardScratch<'a>,
    bw: Backward<'a>,
}

/// The forward and backward views of a training workspace's `mem`.
fn views<'a>(mem: &'a mut [f32], l: &Layout) -> Views<'a> {
    let (fwd, bwd) = mem.split_at_mut(l.forward);
    let (act, fs) = forward_views(fwd, l);
    let b = &l.bwd;
    let at = |r: super::arch::Region| r.offset - l.forward..r.offset - l.forward + r.len;
    let [dq, dhidden, dflat, d0, d1, row, dext] = split(
        bwd,
        [
            at(b.dq),
            at(b.dhidden),
            at(b.dflat),
            at(b.dconv[0]),
            at(b.dconv[1]),
            at(b.row),
            at(b.dext),
        ],
    );
    Views {
        act,
        fs,
        bw: Backward {
            dq,
            dhidden,
            dflat,
            dconv: [d0, d1],
            row,
            dext,
        },
    }
}

/// Disjoint mutable regions of `mem` (in any order). The ranges come from the layout,
/// never from input; overlapping ones are a bug and panic.
pub(super) fn split<T, const N: usize>(mem: &mut [T], r: [Range<usize>; N]) -> [&mut [T]; N] {
    let mut order = [0usize; N];
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    order.sort_unstable_by_key(|&i| (r[i].start, r[i].end));
    let mut out: [&mut [T]; N] = [(); N].map(|_| <&mut [T]>::default());
    let mut rest = mem;
    let mut base = 0;
    for &i in &order {
        let (s, e) = (r[i].start, r[i].end);
        assert!(s >= base && e >= s, "scratch regions overlap: {r:?}");
        let tail = core::mem::take(&mut rest);
        let (_, tail) = tail.split_at_mut(s - base);
        let (mid, tail) = tail.split_at_mut(e - s);
        out[i] = mid;
        rest = tail;
        base = e;
    }
    out
}

/// Forward on `n <= MAX_BATCH` states `[n, 4, 84, 84]` into `act`: every conv (post-ReLU),
/// the fc layer (post-ReLU) and the Q-values.
pub(super) fn forward<A: Arch, const P: usize>(
    prm: &Params<A, P>,
    states: &[u8],
    n: usize,
    act: &mut Activations<'_>,
    fs: &mut ForwardScratch<'_>,
    g: &mut Gemm<'_>,
) {
    let l = &A::LAYOUT;
    let w = prm.flat();
    for i in 0..l.n_convs {
        let (cv, s) = (&l.convs[i], &l.slots[i]);
        layers::regroup_weights(fs.wg[i], &w[s.w..s.w + s.w_len], cv);
    }
    for b in 0..n {
        let state = &states[b * STATE_LEN..(b + 1) * STATE_LEN];
        for i in 0..l.n_convs {
            let (cv, s) = (&l.convs[i], &l.slots[i]);
            let (below, this) = act.conv.split_at_mut(i);
            let out = &mut this[0][b * cv.out_len()..(b + 1) * cv.out_len()];
            let inp = match below.last() {
                None => Input::U8(state),
                Some(prev) => Input::F32(&prev[b * cv.in_len()..(b + 1) * cv.in_len()]),
            };
            let layer = ConvLayer {
                conv: cv,
                wg: fs.wg[i],
                b: &w[s.b..s.b + s.b_len],
            };
            let scratch = ConvScratch {
                ext: fs.ext,
                s2d: fs.s2d,
            };
            conv_forward(out, inp, &layer, scratch, g);
            relu_forward(out);
        }
    }
    let (fc, out) = (l.fc(), l.out());
    let flat = &act.conv[l.n_convs - 1][..n * l.flat];
    let hidden = &mut act.hidden[..n * l.hidden];
    let fc = Linear {
        w: &w[fc.w..fc.w + fc.w_len],
        b: &w[fc.b..fc.b + fc.b_len],
        i: l.flat,
        o: l.hidden,
        n,
        ld_out: l.hidden,
    };
    linear_forward(hidden, flat, &fc, g);
    relu_forward(hidden);
    let a = prm.n_actions();
    let out = Linear {
        w: &w[out.w..out.w + a * l.hidden],
        b: &w[out.b..out.b + a],
        i: l.hidden,
        o: a,
        n,
        ld_out: MAX_ACTIONS,
    };
    linear_forward(&mut act.q[..n * MAX_ACTIONS], hidden, &out, g);
}

/// Backward from `bw.dq` through the activations of the last forward on `states`,
/// writing every parameter's gradient into `grads`.
fn backward<A: Arch, const P: usize>(
    prm: &Params<A, P>,
    states: &[u8],
    n: usize,
    v: &mut Views<'_>,
    grads: &mut [f32; P],
    g: &mut Gemm<'_>,
) {
    let Views { act, fs, bw } = v;
    let l = &A::LAYOUT;
    let w = prm.flat();
    let (fc, out) = (l.fc(), l.out());
    let a = prm.n_actions();
    let hidden = &act.hidden[..n * l.hidden];
    let dhidden = &mut bw.dhidden[..n * l.hidden];
    {
        let out_layer = Linear {
            w: &w[out.w..out.w + a * l.hidden],
            b: &w[out.b..out.b + a],
            i: l.hidden,
            o: a,
            n,
            ld_out: MAX_ACTIONS,
        };
        let [dw, db] = split(grads, [out.w..out.w + a * l.hidden, out.b..out.b + a]);
        let dq = &bw.dq[..n * MAX_ACTIONS];
        linear_backward(
            Some(&mut *dhidden),
            LayerGrads { dw, db },
            dq,
            hidden,
            &out_layer,
            g,
        );
        relu_backward(dhidden, hidden);
        // Only the used output rows are written; the rest of the layer stays zero.
        grads[out.w + a * l.hidden..out.b].fill(0.0);
        grads[out.b + a..out.b + out.b_len].fill(0.0);
    }
    {
        let fc_layer = Linear {
            w: &w[fc.w..fc.w + fc.w_len],
            b: &w[fc.b..fc.b + fc.b_len],
            i: l.flat,
            o: l.hidden,
            n,
            ld_out: l.hidden,
        };
        let [dw, db] = split(grads, [fc.w..fc.w + fc.w_len, fc.b..fc.b + fc.b_len]);
        let flat = &act.conv[l.n_convs - 1][..n * l.flat];
        linear_backward(
            Some(&mut bw.dflat[..n * l.flat]),
            LayerGrads { dw, db },
            dhidden,
            flat,
            &fc_layer,
            g,
        );
    }
    // The conv gradients accumulate over the samples.
    grads[..l.slots[l.n_convs].w].fill(0.0);
    for b in 0..n {
        let state = &states[b * STATE_LEN..(b + 1) * STATE_LEN];
        let [d0, d1] = &mut bw.dconv;
        for (step, i) in (0..l.n_convs).rev().enumerate() {
            let (cv, s) = (&l.convs[i], &l.slots[i]);
            let (ol, il) = (cv.out_len(), cv.in_len());
            // dL/d(conv i's output): the top conv's is sample b of dflat; below it they
            // alternate between the two dconv buffers.
            let (dout, dinp): (&mut [f32], &mut [f32]) = match step {
                0 => (&mut bw.dflat[b * ol..(b + 1) * ol], &mut **d0),
                _ if step % 2 == 1 => (&mut **d0, &mut **d1),
                _ => (&mut **d1, &mut **d0),
            };
            let dout = &mut dout[..ol];
            relu_backward(dout, &act.conv[i][b * ol..(b + 1) * ol]);
            let inp = match i {
                0 => Input::U8(state),
                _ => Input::F32(&act.conv[i - 1][b * il..(b + 1) * il]),
            };
            let [dw, db] = split(grads, [s.w..s.w + s.w_len, s.b..s.b + s.b_len]);
            let layer = ConvLayer {
                conv: cv,
                wg: fs.wg[i],
                b: &w[s.b..s.b + s.b_len],
            };
            let scratch = ConvBackScratch {
                row: bw.row,
                dext: bw.dext,
                s2d: fs.s2d,
            };
            conv_backward(
                if i > 0 { Some(&mut dinp[..il]) } else { None },
                LayerGrads { dw, db },
                dout,
                inp,
                &layer,
                scratch,
                g,
            );
        }
    }
}

/// Index of the first maximum.
pub(super) fn argmax(x: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in x.iter().enumerate() {
        if v > x[best] {
            best = i;
        }
    }
    best
}

/// Which arithmetic the matrix products use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// Everything in f32 (PyTorch's default).
    #[default]
    F32,
    /// bf16 operands, f32 sums and everything else in f32 ([`super::mixed`]).
    Bf16,
}

impl Precision {
    /// `f32` or `bf16`.
    pub const fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::Bf16 => "bf16",
        }
    }
}

/// Scratch memory and a gradient buffer for one thread.
#[derive(Clone)]
pub struct Workspace<A: Arch, const P: usize, const S: usize> {
    /// The gradient of the last [`Workspace::td_gradient`], in the parameter layout.
    pub grads: [f32; P],
    /// [`Activations`], [`ForwardScratch`] and [`Backward`], laid out by [`Layout`];
    /// then, in a workspace that can run in bf16, the buffers of [`super::mixed`].
    mem: [f32; S],
    gemm: GemmScratch,
    kernel: Option<Kernel>,
    precision: Precision,
    bf16: Option<Bf16Kernel>,
    /// The [`Params::stamp`]s of the parameters whose bf16 copies the mixed buffers'
    /// weight sets hold: acting, and an update's forward on the target network, reuse
    /// them until an update (or a load) changes the parameters.
    bf16_weights_of: [Option<usize>; mixed::WEIGHT_SETS],
    /// The weight set of the last forward (which backward uses).
    bf16_wset: usize,
    /// The host's threads, which the bf16 passes split their products over.
    par: Option<&'static dyn Parallel>,
    _arch: PhantomData<A>,
}

// `Workspace::zeroed`, built where it is to live (`util::in_place`).
crate::in_place! {
    impl[A: Arch, const P: usize, const S: usize] Workspace<A, P, S>, (_: ()) {
        zeroed { grads, mem }
        nested { gemm = (()) }
        value {
            kernel = None,
            precision = Precision::F32,
            bf16 = None,
            bf16_weights_of = [None; mixed::WEIGHT_SETS],
            bf16_wset = 0,
            par = None,
            _arch = PhantomData,
        }
    }
}

impl<A: Arch, const P: usize, const S: usize> Workspace<A, P, S> {
    const SIZE_OK: () = assert!(
        P == A::PARAMS && (S == A::SCRATCH || S == A::SCRATCH_F32),
        "P, S must match A"
    );

    /// Zeroed; the GEMM kernel is detected on first use.
    pub const fn zeroed() -> Self {
        let () = Self::SIZE_OK;
        Workspace {
            grads: [0.0; P],
            mem: [0.0; S],
            gemm: GemmScratch::new(),
            kernel: None,
            precision: Precision::F32,
            bf16: None,
            bf16_weights_of: [None; mixed::WEIGHT_SETS],
            bf16_wset: 0,
            par: None,
            _arch: PhantomData,
        }
    }

    /// Forces a GEMM kernel (e.g. [`Kernel::portable`] to compare against SIMD).
    pub fn set_kernel(&mut self, k: Kernel) {
        self.kernel = Some(k);
    }

    /// The kernel in use.
    pub fn kernel(&mut self) -> Kernel {
        *self.kernel.get_or_insert_with(Kernel::detect)
    }

    /// Chooses the arithmetic of the matrix products. A workspace sized for f32 only
    /// ([`super::Nips2013F32Workspace`], ...) has no room for the bf16 buffers.
    pub fn set_precision(&mut self, p: Precision) -> Result<(), NetError> {
        if p == Precision::Bf16 && S < A::SCRATCH {
            return Err(NetError::NoRoomForBf16);
        }
        self.precision = p;
        Ok(())
    }

    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// Lets the bf16 passes split their work over the host's threads (results are the
    /// same bits with any number of threads).
    pub fn set_parallel(&mut self, par: &'static dyn Parallel) {
        self.par = Some(par);
    }

    /// The threads set by [`Workspace::set_parallel`].
    pub fn parallel(&self) -> Option<&'static dyn Parallel> {
        self.par
    }

    /// Forces the bf16 kernel (to compare kernels in tests).
    pub fn set_bf16_kernel(&mut self, k: Bf16Kernel) {
        self.bf16 = Some(k);
    }

    /// The bf16 kernel in use ([`Bf16Kernel::detect_permitted`] unless forced).
    pub fn bf16_kernel(&mut self) -> Bf16Kernel {
        *self.bf16.get_or_insert_with(Bf16Kernel::detect_permitted)
    }

    /// The name of the kernel the matrix products run on at the chosen precision.
    pub fn kernel_name(&mut self) -> &'static str {
        match self.precision {
            Precision::F32 => self.kernel().name(),
            Precision::Bf16 => self.bf16_kernel().name(),
        }
    }

    /// The mixed-precision passes over `mem`: the Q-values and their gradient stay where
    /// the f32 passes keep them, the rest lives past the f32 layout.
    fn mixed<'m>(
        mem: &'m mut [f32],
        kern: Bf16Kernel,
        par: Option<&'static dyn Parallel>,
        wset: usize,
    ) -> (mixed::Mixed<'static>, [&'m mut [f32]; 4]) {
        let l = A::LAYOUT;
        let ml = &A::MIXED;
        let f0 = l.scratch;
        let h0 = f0 + ml.f_len;
        let [q, dq, f, h] = split(
            mem,
            [
                l.fwd.q.range(),
                l.bwd.dq.range(),
                f0..f0 + ml.f_len,
                h0..h0 + ml.h_len.div_ceil(2),
            ],
        );
        let engine = mixed::Mixed {
            l: &A::LAYOUT,
            m: &A::MIXED,
            kern,
            par,
            wset,
        };
        (engine, [q, dq, f, h])
    }

    /// Forward on `n` states; the Q-values are then in [`Workspace::q`], the
    /// activations kept for backward.
    fn forward(&mut self, params: &Params<A, P>, states: &[u8], n: usize) {
        match self.precision {
            Precision::F32 => {
                let kernel = self.kernel();
                let (mut act, mut fs) = forward_views(&mut self.mem, &A::LAYOUT);
                let mut g = Gemm {
                    kernel,
                    scratch: &mut self.gemm,
                };
                forward(params, states, n, &mut act, &mut fs, &mut g);
            }
            Precision::Bf16 => {
                let kern = self.bf16_kernel();
                let key = Some(params.stamp());
                // The set holding these parameters, else the one the last forward did
                // not use (an update alternates the target and online networks).
                let held = self.bf16_weights_of.iter().position(|&k| k == key);
                let wset = held.unwrap_or((self.bf16_wset + 1) % mixed::WEIGHT_SETS);
                self.bf16_weights_of[wset] = key;
                self.bf16_wset = wset;
                let (engine, [q, _, f, h]) = Self::mixed(&mut self.mem, kern, self.par, wset);
                let mut bufs = mixed::Bufs {
                    h: simd::as_bf16_mut(h),
                    f,
                };
                if held.is_none() {
                    engine.prepare_weights(&mut bufs, params.flat(), params.n_actions());
                }
                engine.forward(&mut bufs, params.flat(), params.n_actions(), states, n, q);
            }
        }
    }

    /// Backward from the Q-value gradient through the last forward on `states` (with
    /// `params`), into `grads`.
    fn backward(&mut self, params: &Params<A, P>, states: &[u8], n: usize) {
        match self.precision {
            Precision::F32 => {
                let kernel = self.kernel();
                let mut v = views(&mut self.mem, &A::LAYOUT);
                let mut g = Gemm {
                    kernel,
                    scratch: &mut self.gemm,
                };
                backward(params, states, n, &mut v, &mut self.grads, &mut g);
            }
            Precision::Bf16 => {
                let kern = self.bf16_kernel();
                let wset = self.bf16_wset;
                let (engine, [_, dq, f, h]) = Self::mixed(&mut self.mem, kern, self.par, wset);
                let mut bufs = mixed::Bufs {
                    h: simd::as_bf16_mut(h),
                    f,
                };
                engine.backward(
                    &mut bufs,
                    params.flat(),
                    params.n_actions(),
                    dq,
                    n,
                    &mut self.grads,
                );
            }
        }
    }

    /// Q-values of `n` states (`states` is `[n, 4, 84, 84]`, `n <= MAX_BATCH`) into
    /// `out` `[n, n_actions]`.
    pub fn q_values(
        &mut self,
        params: &Params<A, P>,
        states: &[u8],
        out: &mut [f32],
    ) -> Result<usize, NetError> {
        let n = check_states(states, params.n_actions(), out.len())?;
        self.forward(params, states, n);
        copy_q(self.q(), params.n_actions(), n, out);
        Ok(n)
    }

    /// The greedy action for one state (first maximum on ties); its Q-values are then
    /// [`Workspace::last_q`] of sample 0.
    pub fn act(&mut self, params: &Params<A, P>, state: &[u8]) -> Result<usize, NetError> {
        if state.len() != STATE_LEN {
            return Err(NetError::BadStatesLength(state.len()));
        }
        self.forward(params, state, 1);
        Ok(argmax(&self.q()[..params.n_actions()]))
    }

    /// Q-values of the last forward pass, sample `b` (after [`Workspace::act`] `b = 0`).
    pub fn last_q(&self, b: usize, n_actions: usize) -> &[f32] {
        row_q(self.q(), b, n_actions)
    }

    /// The Q-value region `[MAX_BATCH, MAX_ACTIONS]` of the activations.
    fn q(&self) -> &[f32] {
        &self.mem[A::LAYOUT.fwd.q.range()]
    }

    /// The TD-loss gradient of samples `range` of `batch`, written to [`Workspace::grads`]
    /// (overwritten), scaled as that slice's share of the mean over the whole minibatch.
    /// Returns the slice's share of the loss. `target` is only read for
    /// [`TargetMode::Separate`] and [`TargetMode::Double`].
    pub fn td_gradient(
        &mut self,
        online: &Params<A, P>,
        target: &Params<A, P>,
        batch: &Batch<'_>,
        range: Range<usize>,
        td: &TdConfig,
    ) -> Result<f32, NetError> {
        let a = online.n_actions();
        let total = batch.validate(a)?;
        if range.start > range.end || range.end > total {
            return Err(NetError::BadRange);
        }
        if td.target != TargetMode::Online && target.n_actions() != a {
            return Err(NetError::ActionCountMismatch);
        }
        let n = range.len();
        if n == 0 {
            self.grads.fill(0.0);
            return Ok(0.0);
        }
        let (s0, s1) = (range.start * STATE_LEN, range.end * STATE_LEN);
        let (states, next) = (&batch.states[s0..s1], &batch.next_states[s0..s1]);

        // max_a' Q(s', a') from the network the mode names.
        let mut qn = [0.0f32; MAX_BATCH];
        match td.target {
            TargetMode::Double => {
                self.forward(online, next, n);
                let mut best = [0usize; MAX_BATCH];
                for (b, best) in best[..n].iter_mut().enumerate() {
                    *best = argmax(row_q(self.q(), b, a));
                }
                self.forward(target, next, n);
                for b in 0..n {
                    qn[b] = self.q()[b * MAX_ACTIONS + best[b]];
                }
            }
            mode => {
                let net = if mode == TargetMode::Online {
                    online
                } else {
                    target
                };
                self.forward(net, next, n);
                for (b, qn) in qn[..n].iter_mut().enumerate() {
                    let row = row_q(self.q(), b, a);
                    *qn = row[argmax(row)];
                }
            }
        }
        let mut y = [0.0f32; MAX_BATCH];
        td::targets(batch, range.clone(), &qn[..n], td.gamma, &mut y[..n]);

        self.forward(online, states, n);
        let l = A::LAYOUT;
        let [q, dq] = split(&mut self.mem, [l.fwd.q.range(), l.bwd.dq.range()]);
        let loss = td::loss_gradient(
            td.loss,
            &q[..n * MAX_ACTIONS],
            &y[..n],
            &batch.actions[range],
            total,
            &mut dq[..n * MAX_ACTIONS],
        );
        self.backward(online, states, n);
        Ok(loss * (1.0 / total as f32))
    }
}

/// Checks `states` (`[n, 4, 84, 84]`, `n <= MAX_BATCH`) against an output of `out_len`
/// floats for `n_actions` each; returns `n`.
pub(super) fn check_states(
    states: &[u8],
    n_actions: usize,
    out_len: usize,
) -> Result<usize, NetError> {
    let n = states.len() / STATE_LEN;
    if states.len() != n * STATE_LEN {
        return Err(NetError::BadStatesLength(states.len()));
    }
    if n > MAX_BATCH {
        return Err(NetError::BatchTooLarge(n));
    }
    if out_len < n * n_actions {
        return Err(NetError::BatchMismatch);
    }
    Ok(n)
}

/// Sample `b`'s first `n_actions` Q-values of a `[MAX_BATCH, MAX_ACTIONS]` region.
pub(super) fn row_q(q: &[f32], b: usize, n_actions: usize) -> &[f32] {
    let at = b.min(MAX_BATCH - 1) * MAX_ACTIONS;
    &q[at..at + n_actions.min(MAX_ACTIONS)]
}

/// The first `n` rows of `q` `[MAX_BATCH, MAX_ACTIONS]` into `out` `[n, a]`.
pub(super) fn copy_q(q: &[f32], a: usize, n: usize, out: &mut [f32]) {
    for b in 0..n {
        out[b * a..(b + 1) * a].copy_from_slice(&q[b * MAX_ACTIONS..b * MAX_ACTIONS + a]);
    }
}
