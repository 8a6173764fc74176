//! Forward and backward on a minibatch: the [`Workspace`] a learner trains and acts with.
//!
//! A workspace's memory is one flat buffer laid out by [`Layout`]; each pass sees it as
//! named views (llm.c's `ActivationTensors`): `Activations` (what forward computes and
//! backward reads), `Backward` (the activation gradients) and the scratch of each
//! [`LANES`] lane. Convolutions run one sample at a time; the fully connected layers on
//! the whole minibatch.
//!
//! In f32 each pass is split over the host's threads ([`Workspace::set_parallel`], at
//! most [`LANES`]), each thread a lane with its own scratch and GEMM packing buffers:
//! forward and the input gradients by samples, the weight gradients by output rows
//! (fully connected) or input channels (conv, whose samples a lane sums in order). Every
//! output element is computed by one lane with the same kernel and summation order as on
//! one thread, so the bits do not depend on the number of threads.

use core::marker::PhantomData;
use core::ops::Range;

use super::arch::{Arch, LANES, LaneLayout, Layout, MAX_ACTIONS, MAX_BATCH, MAX_CONVS, STATE_LEN};
use super::bf16::Bf16Kernel;
use super::gemm::{GemmScratch, Kernel};
use super::layers::{
    self, ConvLayer, ConvScratch, Gemm, Input, LayerGrads, Linear, conv_bias_grad, conv_forward,
    conv_input_grad, conv_weight_grad, linear_backward, linear_forward, relu_backward,
    relu_forward, ungroup_weight_grad,
};
use super::parallel::{self, Parallel};
use super::simd::{ColumnShares, Shares};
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

/// What backward adds: the activation gradients.
pub(super) struct Backward<'a> {
    /// dL/dQ, `[B, MAX_ACTIONS]`.
    pub dq: &'a mut [f32],
    /// dL/d(fc output), `[B, hidden]`.
    pub dhidden: &'a mut [f32],
    /// dL/d(flattened last conv output), `[B, flat]`.
    pub dflat: &'a mut [f32],
    /// dL/d(output of conv `i`) below the last conv, `[B, C_out, H', W']`.
    pub dconv: [&'a mut [f32]; MAX_CONVS],
}

/// Every view of a workspace's f32 memory.
struct Views<'a> {
    act: Activations<'a>,
    /// Conv `i`'s weights regrouped for the shifted GEMMs, `[t * t, C_out, C_in * s * s]`.
    wg: [&'a mut [f32]; MAX_CONVS],
    bw: Backward<'a>,
    /// [`LANES`] lanes' scratch ([`Lane`]).
    lanes: &'a mut [f32],
}

/// The views of a workspace's `mem` (at least [`Layout::scratch`] floats).
fn views<'a>(mem: &'a mut [f32], l: &Layout) -> Views<'a> {
    let (f, b) = (&l.fwd, &l.bwd);
    let [
        c0,
        c1,
        c2,
        hidden,
        q,
        w0,
        w1,
        w2,
        dq,
        dhidden,
        dflat,
        d0,
        d1,
        d2,
        lanes,
    ] = split(
        mem,
        [
            f.conv[0].range(),
            f.conv[1].range(),
            f.conv[2].range(),
            f.hidden.range(),
            f.q.range(),
            f.wg[0].range(),
            f.wg[1].range(),
            f.wg[2].range(),
            b.dq.range(),
            b.dhidden.range(),
            b.dflat.range(),
            b.dconv[0].range(),
            b.dconv[1].range(),
            b.dconv[2].range(),
            l.lanes.range(),
        ],
    );
    Views {
        act: Activations {
            conv: [c0, c1, c2],
            hidden,
            q,
        },
        wg: [w0, w1, w2],
        bw: Backward {
            dq,
            dhidden,
            dflat,
            dconv: [d0, d1, d2],
        },
        lanes,
    }
}

/// One lane's scratch ([`LaneLayout`]): what one thread of an f32 pass works in, one
/// sample at a time.
struct Lane<'a> {
    /// A widened conv output `[C_out, H', H / s]`, or its gradient.
    ext: &'a mut [f32],
    /// A space-to-depth conv input (+ padding) or input gradient; scaled frames.
    s2d: &'a mut [f32],
    /// The lane's part of a conv weight gradient, grouped as the shifted GEMMs compute it.
    dwg: &'a mut [f32],
    /// The lane's columns of a conv weight gradient.
    dw: &'a mut [f32],
}

fn lane_views<'a>(mem: &'a mut [f32], l: &LaneLayout) -> Lane<'a> {
    let [ext, s2d, dwg, dw] = split(
        mem,
        [l.ext.range(), l.s2d.range(), l.dwg.range(), l.dw.range()],
    );
    Lane { ext, s2d, dwg, dw }
}

/// What an f32 pass runs on: the GEMM kernel, the host's threads, and the GEMM packing
/// buffers of each lane.
struct Threads<'a> {
    kernel: Kernel,
    par: Option<&'static dyn Parallel>,
    /// Lanes the row and column splits use: the threads, at most [`LANES`].
    count: usize,
    gemm: &'a mut [GemmScratch; LANES],
}

/// What one lane of a pass does: `job(t, its scratch, its GEMM)`.
type LaneJob<'j> = dyn Fn(usize, &mut Lane<'_>, &mut Gemm<'_>) + Sync + 'j;

impl<'a> Threads<'a> {
    fn new(
        kernel: Kernel,
        par: Option<&'static dyn Parallel>,
        gemm: &'a mut [GemmScratch; LANES],
    ) -> Self {
        let count = par.map_or(1, |p| p.threads()).clamp(1, LANES);
        Threads {
            kernel,
            par,
            count,
            gemm,
        }
    }

    /// Runs `job` for every lane `t < count` (`count <= self.count`), on the host's
    /// threads when there is more than one, each with lane `t`'s scratch in `lanes`.
    fn run(&mut self, lanes: &mut [f32], layout: &LaneLayout, count: usize, job: &LaneJob<'_>) {
        let len = layout.len;
        let mem = Shares::new(lanes, |t| t * len..(t + 1) * len, count);
        let gemm = Shares::new(&mut self.gemm[..], |t| t..t + 1, count);
        let kernel = self.kernel;
        let one = |t: usize| {
            let mut lane = lane_views(mem.take(t), layout);
            let mut g = Gemm {
                kernel,
                scratch: &mut gemm.take(t)[0],
            };
            job(t, &mut lane, &mut g);
        };
        match self.par {
            Some(p) if count > 1 => p.run(&|t| {
                if t < count {
                    one(t)
                }
            }),
            _ => (0..count).for_each(one),
        }
    }
}

/// `data` `[n, len]` in bands of whole samples, one per lane.
fn sample_shares<'a>(data: &'a mut [f32], n: usize, len: usize, lanes: usize) -> Shares<'a, f32> {
    Shares::new(
        &mut data[..n * len],
        |t| {
            let r = parallel::band(n, lanes, t, 1);
            r.start * len..r.end * len
        },
        lanes,
    )
}

/// `data` `[rows, len]` (a weight gradient) in bands of whole rows, one per lane.
fn row_shares<'a>(data: &'a mut [f32], rows: usize, len: usize, lanes: usize) -> Shares<'a, f32> {
    sample_shares(data, rows, len, lanes)
}

/// A fully connected layer's backward as one job over the lanes: the gradients of its
/// weights and biases (`grads[ranges]`) in bands of output rows, the gradient at its
/// input `inp` (into `dinp`, through the ReLU that made `inp`) in bands of samples.
#[allow(clippy::too_many_arguments)]
fn linear_backward_lanes(
    layer: &Linear<'_>,
    grads: &mut [f32],
    ranges: [Range<usize>; 2],
    dout: &[f32],
    inp: &[f32],
    dinp: &mut [f32],
    lanes: &mut [f32],
    l: &Layout,
    th: &mut Threads<'_>,
) {
    let (o, i, n, all) = (layer.o, layer.i, layer.n, th.count);
    let samples = |t| parallel::band(n, all, t, 1);
    let rows = |t| parallel::band(o, all, t, 1);
    let [dw, db] = split(grads, ranges);
    let (dw, db) = (row_shares(dw, o, i, all), row_shares(db, o, 1, all));
    let dinp = sample_shares(dinp, n, i, all);
    th.run(lanes, &l.lane, all, &|t, _, g| {
        let (s, di) = (samples(t), dinp.take(t));
        let grads = LayerGrads {
            dw: dw.take(t),
            db: db.take(t),
        };
        linear_backward(
            Some(&mut *di),
            grads,
            dout,
            inp,
            layer,
            rows(t),
            s.clone(),
            g,
        );
        relu_backward(di, &inp[s.start * i..s.end * i]);
    });
}

/// Forward on `n <= MAX_BATCH` states `[n, 4, 84, 84]` into `v.act`: every conv
/// (post-ReLU), the fc layer (post-ReLU) and the Q-values. The samples are split over
/// the lanes; each computes its samples' every layer as one thread would.
fn forward<A: Arch, const P: usize>(
    prm: &Params<A, P>,
    states: &[u8],
    n: usize,
    v: &mut Views<'_>,
    th: &mut Threads<'_>,
) {
    let l = &A::LAYOUT;
    let w = prm.flat();
    for i in 0..l.n_convs {
        let (cv, s) = (&l.convs[i], &l.slots[i]);
        layers::regroup_weights(v.wg[i], &w[s.w..s.w + s.w_len], cv);
    }
    let count = th.count.min(n).max(1);
    let mut convs = v.act.conv.iter_mut();
    let convs: [Shares<'_, f32>; MAX_CONVS] = core::array::from_fn(|i| {
        let len = if i < l.n_convs {
            l.convs[i].out_len()
        } else {
            0
        };
        sample_shares(
            convs.next().map_or(&mut [][..], |c| &mut **c),
            n,
            len,
            count,
        )
    });
    let hidden = sample_shares(v.act.hidden, n, l.hidden, count);
    let q = sample_shares(v.act.q, n, MAX_ACTIONS, count);
    let wg: [&[f32]; MAX_CONVS] = [&*v.wg[0], &*v.wg[1], &*v.wg[2]];
    let (fc, out) = (l.fc(), l.out());
    let a = prm.n_actions();
    th.run(v.lanes, &l.lane, count, &|t, lane, g| {
        let samples = parallel::band(n, count, t, 1);
        let mut outs: [&mut [f32]; MAX_CONVS] = core::array::from_fn(|i| convs[i].take(t));
        let (hidden, q) = (hidden.take(t), q.take(t));
        let nb = samples.len();
        for (j, b) in samples.enumerate() {
            let state = &states[b * STATE_LEN..(b + 1) * STATE_LEN];
            for (i, &wg) in wg.iter().enumerate().take(l.n_convs) {
                let (cv, s) = (&l.convs[i], &l.slots[i]);
                let (below, this) = outs.split_at_mut(i);
                let out = &mut this[0][j * cv.out_len()..(j + 1) * cv.out_len()];
                let inp = match below.last() {
                    None => Input::U8(state),
                    Some(prev) => Input::F32(&prev[j * cv.in_len()..(j + 1) * cv.in_len()]),
                };
                let layer = ConvLayer {
                    conv: cv,
                    wg,
                    b: &w[s.b..s.b + s.b_len],
                };
                let scratch = ConvScratch {
                    ext: lane.ext,
                    s2d: lane.s2d,
                };
                conv_forward(out, inp, &layer, scratch, g);
                relu_forward(out);
            }
        }
        let flat = &outs[l.n_convs - 1][..nb * l.flat];
        let fc = Linear {
            w: &w[fc.w..fc.w + fc.w_len],
            b: &w[fc.b..fc.b + fc.b_len],
            i: l.flat,
            o: l.hidden,
            n: nb,
            ld_out: l.hidden,
        };
        linear_forward(hidden, flat, &fc, n == 1, g);
        relu_forward(hidden);
        let out = Linear {
            w: &w[out.w..out.w + a * l.hidden],
            b: &w[out.b..out.b + a],
            i: l.hidden,
            o: a,
            n: nb,
            ld_out: MAX_ACTIONS,
        };
        linear_forward(q, hidden, &out, n == 1, g);
    });
}

/// Backward from `v.bw.dq` through the activations of the last forward on `states`,
/// writing every parameter's gradient into `grads`. Each layer is one job over the
/// lanes: the weight gradient split by output rows (fully connected) or input channels
/// (conv: every sample, in order, into the lane's columns), the input gradient by
/// samples; every element is summed in the order one thread sums it.
fn backward<A: Arch, const P: usize>(
    prm: &Params<A, P>,
    states: &[u8],
    n: usize,
    v: &mut Views<'_>,
    grads: &mut [f32; P],
    th: &mut Threads<'_>,
) {
    let Views { act, wg, bw, lanes } = v;
    let l = &A::LAYOUT;
    let w = prm.flat();
    let (fc, out) = (l.fc(), l.out());
    let a = prm.n_actions();
    let all = th.count;
    let samples = |t| parallel::band(n, all, t, 1);
    let hid = l.hidden;
    let hidden = &act.hidden[..n * hid];
    // Only the used output rows are written; the rest of the layer stays zero.
    grads[out.w + a * hid..out.b].fill(0.0);
    grads[out.b + a..out.b + out.b_len].fill(0.0);
    let out_layer = Linear {
        w: &w[out.w..out.w + a * hid],
        b: &w[out.b..out.b + a],
        i: hid,
        o: a,
        n,
        ld_out: MAX_ACTIONS,
    };
    let out_grads = [out.w..out.w + a * hid, out.b..out.b + a];
    let dq = &bw.dq[..n * MAX_ACTIONS];
    linear_backward_lanes(
        &out_layer, grads, out_grads, dq, hidden, bw.dhidden, lanes, l, th,
    );
    let top = l.n_convs - 1;
    let fc_layer = Linear {
        w: &w[fc.w..fc.w + fc.w_len],
        b: &w[fc.b..fc.b + fc.b_len],
        i: l.flat,
        o: hid,
        n,
        ld_out: hid,
    };
    let fc_grads = [fc.w..fc.w + fc.w_len, fc.b..fc.b + fc.b_len];
    let (dhidden, flat) = (&bw.dhidden[..n * hid], &act.conv[top][..n * l.flat]);
    // The input gradient goes through the last conv's ReLU.
    linear_backward_lanes(
        &fc_layer, grads, fc_grads, dhidden, flat, bw.dflat, lanes, l, th,
    );
    for i in (0..l.n_convs).rev() {
        let (cv, s) = (&l.convs[i], &l.slots[i]);
        let (ol, il, p, kk) = (cv.out_len(), cv.in_len(), cv.positions(), cv.k * cv.k);
        let chans = |t| parallel::band(cv.c_in, all, t, 1);
        let rows = |t| parallel::band(cv.c_out, all, t, 1);
        let [dw, db] = split(grads, [s.w..s.w + s.w_len, s.b..s.b + s.b_len]);
        let dw = ColumnShares::new(
            dw,
            cv.c_out,
            cv.patch(),
            |t| {
                let c = chans(t);
                c.start * kk..c.end * kk
            },
            all,
        );
        let db = row_shares(db, cv.c_out, 1, all);
        // dL/d(this conv's output), its ReLU applied, and where its input's goes.
        let (below, this) = bw.dconv.split_at_mut(i);
        let dout: &[f32] = if i == top {
            &bw.dflat[..n * ol]
        } else {
            &this[0][..n * ol]
        };
        let dinp = below.last_mut().map(|d| sample_shares(d, n, il, all));
        let inp = if i > 0 {
            Some(&act.conv[i - 1][..n * il])
        } else {
            None
        };
        let layer = ConvLayer {
            conv: cv,
            wg: &wg[i][..],
            b: &w[s.b..s.b + s.b_len],
        };
        th.run(lanes, &l.lane, all, &|t, lane, g| {
            // The weight gradient of the lane's input channels, summed over the samples
            // in order (from zero, as one thread sums it), then put in its columns.
            let c = chans(t);
            let dwg = &mut lane.dwg[..cv.c_out * c.len() * kk];
            dwg.fill(0.0);
            if !c.is_empty() {
                for b in 0..n {
                    let x = match inp {
                        None => Input::U8(&states[b * STATE_LEN..(b + 1) * STATE_LEN]),
                        Some(x) => Input::F32(&x[b * il..(b + 1) * il]),
                    };
                    let d = &dout[b * ol..(b + 1) * ol];
                    conv_weight_grad(dwg, d, x, cv, c.clone(), lane.ext, lane.s2d, g);
                }
            }
            let dwl = &mut lane.dw[..cv.c_out * c.len() * kk];
            ungroup_weight_grad(dwl, dwg, cv, c.len());
            dw.write(t, dwl);
            let (r, db) = (rows(t), db.take(t));
            db.fill(0.0);
            for b in 0..n {
                conv_bias_grad(db, &dout[b * ol + r.start * p..b * ol + r.end * p], p);
            }
            // The input gradient of the lane's samples, through the ReLU below.
            if let (Some(dinp), Some(x)) = (&dinp, inp) {
                let (s, d) = (samples(t), dinp.take(t));
                for (j, b) in s.enumerate() {
                    let di = &mut d[j * il..(j + 1) * il];
                    let d_out = &dout[b * ol..(b + 1) * ol];
                    conv_input_grad(di, d_out, &layer, lane.ext, lane.s2d, g);
                    relu_backward(di, &x[b * il..(b + 1) * il]);
                }
            }
        });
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

/// Scratch memory and a gradient buffer for one learner or policy (its passes may run
/// on several threads: [`Workspace::set_parallel`]).
#[derive(Clone)]
pub struct Workspace<A: Arch, const P: usize, const S: usize> {
    /// The gradient of the last [`Workspace::td_gradient`], in the parameter layout.
    pub grads: [f32; P],
    /// [`Activations`], [`ForwardScratch`] and [`Backward`], laid out by [`Layout`];
    /// then, in a workspace that can run in bf16, the buffers of [`super::mixed`].
    mem: [f32; S],
    /// Each lane's GEMM packing buffers.
    gemm: [GemmScratch; LANES],
    kernel: Option<Kernel>,
    precision: Precision,
    bf16: Option<Bf16Kernel>,
    /// The [`Params::stamp`]s of the parameters whose bf16 copies the mixed buffers'
    /// weight sets hold: acting, and an update's forward on the target network, reuse
    /// them until an update (or a load) changes the parameters.
    bf16_weights_of: [Option<usize>; mixed::WEIGHT_SETS],
    /// The weight set of the last forward (which backward uses).
    bf16_wset: usize,
    /// The host's threads, which the passes split their products over.
    par: Option<&'static dyn Parallel>,
    _arch: PhantomData<A>,
}

// `Workspace::zeroed`, built where it is to live (`util::in_place`).
crate::in_place! {
    impl[A: Arch, const P: usize, const S: usize] Workspace<A, P, S>, (_: ()) {
        zeroed { grads, mem, gemm }
        nested { }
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

    const NO_GEMM: GemmScratch = GemmScratch::new();

    /// Zeroed; the GEMM kernel is detected on first use.
    pub const fn zeroed() -> Self {
        let () = Self::SIZE_OK;
        Workspace {
            grads: [0.0; P],
            mem: [0.0; S],
            gemm: [Self::NO_GEMM; LANES],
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

    /// Lets the passes (either precision) split their work over the host's threads
    /// (results are the same bits with any number of threads).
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
                let mut th = Threads::new(kernel, self.par, &mut self.gemm);
                forward(
                    params,
                    states,
                    n,
                    &mut views(&mut self.mem, &A::LAYOUT),
                    &mut th,
                );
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
                let mut th = Threads::new(kernel, self.par, &mut self.gemm);
                let mut v = views(&mut self.mem, &A::LAYOUT);
                backward(params, states, n, &mut v, &mut self.grads, &mut th);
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
