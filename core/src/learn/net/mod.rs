//! The Q-network: a statically sized f32 convolutional network with forward, backward,
//! the TD loss and optimizers, in buffers whose sizes are known at compile time.
//!
//! Two architectures ([`Nips2013`], the paper's, and [`Nature2015`]) share one
//! implementation; an architecture is a set of constants ([`Arch::LAYOUT`]), and the
//! buffer sizes are const generic parameters that the aliases ([`Nips2013Trainer`], ...)
//! fill in, checked against the architecture at compile time.
//!
//! Memory, in the llm.c style:
//!
//! - [`Params`]: one flat `[f32; P]` in PyTorch's order and layouts (`conv1.weight`
//!   OIHW, `conv1.bias`, ..., `fc.weight` `[out, in]`, `fc.bias`, `out.weight`,
//!   `out.bias`), the output layer sized for [`MAX_ACTIONS`] rows of which the first
//!   `n_actions` are used. Gradients and optimizer moments share this layout, so a
//!   target-network copy and an optimizer step are single loops.
//! - [`Workspace`]: what one thread needs to run forward and backward on up to
//!   [`MAX_BATCH`] samples: its own gradient buffer, the activations, the im2col buffers
//!   and the GEMM packing buffers.
//! - [`Trainer`]: online and target parameters, the optimizer moments, one workspace.
//!
//! `core::mem::size_of` of the trainer is all the memory it uses (64-bit targets):
//!
//! | | parameters | `size_of` trainer | `size_of` extra workspace |
//! |---|---|---|---|
//! | [`Nips2013Trainer`] | 680,770 | 16,965,216 B (16.2 MiB) | 6,072,844 B (5.8 MiB) |
//! | [`Nature2015Trainer`] | 1,693,362 | 39,244,832 B (37.4 MiB) | 12,150,988 B (11.6 MiB) |
//!
//! (online + target + two moments + the workspace's gradient, activations for 32
//! samples, one sample's im2row and space-to-depth buffers, regrouped conv weights, and
//! 1.1 MB of GEMM packing buffers). They are too big for a default
//! stack: put them in a `static`, or box them on a thread with a big stack.
//!
//! Splitting a minibatch: [`Workspace::td_gradient`] computes the gradient of a range of
//! the minibatch (scaled as part of the whole mean), and [`Trainer::apply`] adds the
//! other workspaces' gradients to its own in the order given and steps the optimizer;
//! a host with `k` threads gets the same result on every run.

pub mod arch;
pub mod gemm;
pub mod layers;
pub mod optim;
pub mod safetensors;
mod simd;

use core::fmt;
use core::marker::PhantomData;
use core::ops::Range;

pub use arch::{Arch, Conv, Layout, MAX_ACTIONS, MAX_BATCH, Nature2015, Nips2013, STATE_LEN};
pub use gemm::{GemmScratch, Kernel};
pub use optim::Optimizer;

use layers::{Input, conv_backward, conv_forward, linear_backward, linear_forward};
use layers::{relu_backward, relu_forward};
use rand_core::{RngCore, SeedableRng};

/// Parameters of the paper's network.
pub type Nips2013Params = Params<Nips2013, { Nips2013::PARAMS }>;
/// Parameters of the Nature network.
pub type Nature2015Params = Params<Nature2015, { Nature2015::PARAMS }>;
/// A worker of the paper's network.
pub type Nips2013Workspace = Workspace<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>;
/// A worker of the Nature network.
pub type Nature2015Workspace =
    Workspace<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>;
/// The trainer of the paper's network.
pub type Nips2013Trainer = Trainer<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>;
/// The trainer of the Nature network.
pub type Nature2015Trainer = Trainer<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>;

/// What can go wrong with input handed to the network.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum NetError {
    /// The action count is not in `1..=18`.
    BadActionCount(usize),
    /// More than [`MAX_BATCH`] samples.
    BatchTooLarge(usize),
    /// The fields of a minibatch have different lengths.
    BatchMismatch,
    /// A states slice whose length is not a whole number of `[4, 84, 84]` states.
    BadStatesLength(usize),
    /// An action index `>= n_actions` at this position of the minibatch.
    BadAction { index: usize, action: u8 },
    /// A sample range outside the minibatch.
    BadRange,
    /// Two networks with different action counts.
    ActionCountMismatch,
}

impl fmt::Display for NetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            NetError::BadActionCount(n) => {
                write!(f, "action count {n} is not in 1..={MAX_ACTIONS}")
            }
            NetError::BatchTooLarge(n) => {
                write!(
                    f,
                    "minibatch of {n} samples exceeds the maximum {MAX_BATCH}"
                )
            }
            NetError::BatchMismatch => write!(f, "minibatch fields have different lengths"),
            NetError::BadStatesLength(n) => write!(
                f,
                "states buffer of {n} bytes is not a whole number of {STATE_LEN}-byte states"
            ),
            NetError::BadAction { index, action } => {
                write!(f, "sample {index}: action {action} is out of range")
            }
            NetError::BadRange => write!(f, "sample range is outside the minibatch"),
            NetError::ActionCountMismatch => {
                write!(f, "online and target networks have different action counts")
            }
        }
    }
}

/// One tensor of the flat layout, as PyTorch names and shapes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TensorSpec {
    pub name: &'static str,
    pub shape: [usize; 4],
    pub rank: usize,
    /// Offset and length (floats) in the flat buffer.
    pub offset: usize,
    pub len: usize,
}

impl TensorSpec {
    /// The used dimensions of `shape`.
    pub fn dims(&self) -> &[usize] {
        &self.shape[..self.rank]
    }
    /// This tensor's part of a flat buffer (parameters, gradients or moments).
    pub fn of<'a>(&self, flat: &'a [f32]) -> &'a [f32] {
        &flat[self.offset..self.offset + self.len]
    }
    /// Mutable [`TensorSpec::of`].
    pub fn of_mut<'a>(&self, flat: &'a mut [f32]) -> &'a mut [f32] {
        &mut flat[self.offset..self.offset + self.len]
    }
}

const CONV_NAMES: [[&str; 2]; 3] = [
    ["conv1.weight", "conv1.bias"],
    ["conv2.weight", "conv2.bias"],
    ["conv3.weight", "conv3.bias"],
];

/// The PyTorch tensors of architecture `A` with `n_actions` outputs, in layout order.
pub fn tensor_specs<A: Arch>(n_actions: usize) -> heapless::Vec<TensorSpec, 10> {
    let l = &A::LAYOUT;
    let mut v = heapless::Vec::new();
    let mut push = |name, shape: [usize; 4], rank, offset, len| {
        let _ = v.push(TensorSpec {
            name,
            shape,
            rank,
            offset,
            len,
        });
    };
    for (i, names) in CONV_NAMES.iter().enumerate().take(l.n_convs) {
        let (c, s) = (l.convs[i], l.slots[i]);
        push(names[0], [c.c_out, c.c_in, c.k, c.k], 4, s.w, s.w_len);
        push(names[1], [c.c_out, 0, 0, 0], 1, s.b, s.b_len);
    }
    let (fc, out) = (l.fc(), l.out());
    push("fc.weight", [l.hidden, l.flat, 0, 0], 2, fc.w, fc.w_len);
    push("fc.bias", [l.hidden, 0, 0, 0], 1, fc.b, fc.b_len);
    push(
        "out.weight",
        [n_actions, l.hidden, 0, 0],
        2,
        out.w,
        n_actions * l.hidden,
    );
    push("out.bias", [n_actions, 0, 0, 0], 1, out.b, n_actions);
    v
}

fn check_actions(n_actions: usize) -> Result<(), NetError> {
    if (1..=MAX_ACTIONS).contains(&n_actions) {
        Ok(())
    } else {
        Err(NetError::BadActionCount(n_actions))
    }
}

/// The parameters of one network: a flat `[f32; P]` and the number of actions in use.
#[derive(Clone)]
pub struct Params<A: Arch, const P: usize> {
    /// All parameters in PyTorch's order; the unused output rows stay zero.
    pub flat: [f32; P],
    n_actions: usize,
    _arch: PhantomData<A>,
}

impl<A: Arch, const P: usize> Params<A, P> {
    const SIZE_OK: () = assert!(P == A::PARAMS, "P must equal A::PARAMS");

    /// All zeros with [`MAX_ACTIONS`] outputs (placeholder until [`Params::init`] or an
    /// import).
    pub const fn zeroed() -> Self {
        let () = Self::SIZE_OK;
        Params {
            flat: [0.0; P],
            n_actions: MAX_ACTIONS,
            _arch: PhantomData,
        }
    }

    /// The number of outputs in use.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// PyTorch's default initialisation of `Conv2d` and `Linear` in distribution: every
    /// weight and bias uniform in `±1 / sqrt(fan_in)`, drawn from `XorShiftRng` seeded
    /// with `seed`, layer by layer (weight, then bias).
    pub fn init(&mut self, seed: u64, n_actions: usize) -> Result<(), NetError> {
        check_actions(n_actions)?;
        let mut rng = rand_xorshift::XorShiftRng::seed_from_u64(seed);
        self.flat.fill(0.0);
        self.n_actions = n_actions;
        let l = &A::LAYOUT;
        for (i, s) in l.slots[..l.n_convs + 2].iter().enumerate() {
            let rows = if i == l.n_convs + 1 {
                n_actions
            } else {
                s.b_len
            };
            let bound = 1.0 / libm::sqrtf(s.fan_in as f32);
            for r in [s.w..s.w + rows * s.fan_in, s.b..s.b + rows] {
                for x in &mut self.flat[r] {
                    let u = (rng.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32);
                    *x = (2.0 * u - 1.0) * bound;
                }
            }
        }
        Ok(())
    }

    /// Copies every parameter from `other` (the target-network update).
    pub fn copy_from(&mut self, other: &Self) {
        self.flat.copy_from_slice(&other.flat);
        self.n_actions = other.n_actions;
    }

    /// The PyTorch tensors of this network.
    pub fn specs(&self) -> heapless::Vec<TensorSpec, 10> {
        tensor_specs::<A>(self.n_actions)
    }

    /// Loads a PyTorch `state_dict` saved with safetensors (F32, F16 or BF16): every
    /// tensor of [`Params::specs`] must be present with its exact shape; the action count
    /// comes from `out.weight`.
    pub fn load_safetensors(&mut self, bytes: &[u8]) -> Result<(), safetensors::Error> {
        let st = safetensors::SafeTensors::parse(bytes)?;
        let out = st.tensor("out.weight")?;
        let hidden = A::LAYOUT.hidden;
        let n_actions = match out.shape() {
            [a, h] if *h == hidden && (1..=MAX_ACTIONS).contains(a) => *a,
            _ => return Err(safetensors::Error::WrongShape("out.weight")),
        };
        // Validate everything before touching the parameters.
        let specs = tensor_specs::<A>(n_actions);
        for s in &specs {
            let t = st.tensor(s.name)?;
            if t.shape() != s.dims() {
                return Err(safetensors::Error::WrongShape(s.name));
            }
            t.check_float(s.name)?;
        }
        self.flat.fill(0.0);
        for s in &specs {
            let t = st.tensor(s.name)?;
            t.read_f32(s.of_mut(&mut self.flat))?;
        }
        self.n_actions = n_actions;
        Ok(())
    }

    /// Bytes [`Params::save_safetensors`] writes.
    pub fn safetensors_len(&self) -> usize {
        safetensors::encoded_len(&self.f32_tensors())
    }

    /// Writes the parameters as a safetensors file PyTorch loads into the same module
    /// (`load_state_dict(safetensors.torch.load_file(...))`). Returns the bytes written.
    pub fn save_safetensors(&self, out: &mut [u8]) -> Result<usize, safetensors::Error> {
        safetensors::write_f32(out, &self.f32_tensors())
    }

    fn f32_tensors(&self) -> heapless::Vec<safetensors::F32Tensor<'_>, 10> {
        let mut v = heapless::Vec::new();
        for s in &self.specs() {
            let _ = v.push(safetensors::F32Tensor {
                name: s.name,
                shape: s.shape,
                rank: s.rank,
                data: s.of(&self.flat),
            });
        }
        v
    }
}

/// The TD loss on the taken action's Q-value, averaged over the minibatch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Loss {
    /// `(Q - y)²` (the paper; PyTorch's `mse_loss`).
    Squared,
    /// Huber with threshold 1, i.e. the error clipped to `[-1, 1]` in the gradient (Nature's
    /// error clipping; PyTorch's `smooth_l1_loss`).
    Huber,
}

/// Which network gives `max_a' Q(s', a')`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum TargetMode {
    /// The network being trained (the paper).
    Online,
    /// A separate target network (Nature).
    Separate,
    /// Double DQN: the action from the online network, its value from the target network.
    Double,
}

/// The TD target and loss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TdConfig {
    pub gamma: f32,
    pub loss: Loss,
    pub target: TargetMode,
}

impl TdConfig {
    /// The paper: squared error, targets from the network itself, `gamma = 0.99`.
    pub const NIPS2013: TdConfig = TdConfig {
        gamma: 0.99,
        loss: Loss::Squared,
        target: TargetMode::Online,
    };
    /// Nature: Huber, a separate target network.
    pub const NATURE2015: TdConfig = TdConfig {
        gamma: 0.99,
        loss: Loss::Huber,
        target: TargetMode::Separate,
    };
}

/// A minibatch of transitions; states are `[n, 4, 84, 84]` u8 frames.
#[derive(Clone, Copy, Debug)]
pub struct Batch<'a> {
    pub states: &'a [u8],
    /// Index of the action taken, `< n_actions`.
    pub actions: &'a [u8],
    pub rewards: &'a [f32],
    pub terminals: &'a [bool],
    pub next_states: &'a [u8],
}

impl Batch<'_> {
    /// Number of samples, after checking that every field agrees and every action fits.
    pub fn validate(&self, n_actions: usize) -> Result<usize, NetError> {
        let n = self.actions.len();
        if n > MAX_BATCH {
            return Err(NetError::BatchTooLarge(n));
        }
        if self.rewards.len() != n || self.terminals.len() != n {
            return Err(NetError::BatchMismatch);
        }
        for s in [self.states, self.next_states] {
            if s.len() != n * STATE_LEN {
                return Err(NetError::BadStatesLength(s.len()));
            }
        }
        for (index, &action) in self.actions.iter().enumerate() {
            if usize::from(action) >= n_actions {
                return Err(NetError::BadAction { index, action });
            }
        }
        Ok(n)
    }
}

/// Scratch memory and a gradient buffer for one thread.
#[derive(Clone)]
pub struct Workspace<A: Arch, const P: usize, const S: usize> {
    /// The gradient of the last [`Workspace::td_gradient`], in the parameter layout.
    pub grads: [f32; P],
    mem: [f32; S],
    gemm: GemmScratch,
    kernel: Option<Kernel>,
    _arch: PhantomData<A>,
}

/// Disjoint mutable regions of `mem` (in any order). The ranges come from the layout,
/// never from input; overlapping ones are a bug and panic.
fn split<const N: usize>(mem: &mut [f32], r: [Range<usize>; N]) -> [&mut [f32]; N] {
    let mut order = [0usize; N];
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    order.sort_unstable_by_key(|&i| (r[i].start, r[i].end));
    let mut out: [&mut [f32]; N] = [(); N].map(|_| <&mut [f32]>::default());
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

impl<A: Arch, const P: usize, const S: usize> Workspace<A, P, S> {
    const SIZE_OK: () = assert!(P == A::PARAMS && S == A::SCRATCH, "P, S must match A");

    /// Zeroed; the GEMM kernel is detected on first use.
    pub const fn zeroed() -> Self {
        let () = Self::SIZE_OK;
        Workspace {
            grads: [0.0; P],
            mem: [0.0; S],
            gemm: GemmScratch::new(),
            kernel: None,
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

    /// Q-values of `n` states (`states` is `[n, 4, 84, 84]`, `n <= MAX_BATCH`) into
    /// `out` `[n, n_actions]`.
    pub fn q_values(
        &mut self,
        params: &Params<A, P>,
        states: &[u8],
        out: &mut [f32],
    ) -> Result<usize, NetError> {
        let n = states.len() / STATE_LEN;
        if states.len() != n * STATE_LEN {
            return Err(NetError::BadStatesLength(states.len()));
        }
        if n > MAX_BATCH {
            return Err(NetError::BatchTooLarge(n));
        }
        let a = params.n_actions;
        if out.len() < n * a {
            return Err(NetError::BatchMismatch);
        }
        self.forward(params, states, n);
        let q = &self.mem[A::LAYOUT.q..];
        for b in 0..n {
            out[b * a..(b + 1) * a].copy_from_slice(&q[b * MAX_ACTIONS..b * MAX_ACTIONS + a]);
        }
        Ok(n)
    }

    /// The greedy action for one state (first maximum on ties) and its Q-values.
    pub fn act(&mut self, params: &Params<A, P>, state: &[u8]) -> Result<usize, NetError> {
        if state.len() != STATE_LEN {
            return Err(NetError::BadStatesLength(state.len()));
        }
        self.forward(params, state, 1);
        Ok(argmax(
            &self.mem[A::LAYOUT.q..A::LAYOUT.q + params.n_actions],
        ))
    }

    /// Q-values of the last forward pass, sample `b` (after [`Workspace::act`] `b = 0`).
    pub fn last_q(&self, b: usize, n_actions: usize) -> &[f32] {
        let q = A::LAYOUT.q + b.min(MAX_BATCH - 1) * MAX_ACTIONS;
        &self.mem[q..q + n_actions.min(MAX_ACTIONS)]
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
        let a = online.n_actions;
        let total = batch.validate(a)?;
        if range.start > range.end || range.end > total {
            return Err(NetError::BadRange);
        }
        if td.target != TargetMode::Online && target.n_actions != a {
            return Err(NetError::ActionCountMismatch);
        }
        let n = range.len();
        if n == 0 {
            self.grads.fill(0.0);
            return Ok(0.0);
        }
        let l = A::LAYOUT;
        let (s0, s1) = (range.start * STATE_LEN, range.end * STATE_LEN);
        let next = &batch.next_states[s0..s1];

        // Targets y = r + gamma * max_a' Q(s', a') (r alone at a terminal).
        let mut qn = [0.0f32; MAX_BATCH];
        match td.target {
            TargetMode::Double => {
                self.forward(online, next, n);
                let mut best = [0usize; MAX_BATCH];
                for (b, best) in best[..n].iter_mut().enumerate() {
                    *best = argmax(&self.mem[l.q + b * MAX_ACTIONS..][..a]);
                }
                self.forward(target, next, n);
                for b in 0..n {
                    qn[b] = self.mem[l.q + b * MAX_ACTIONS + best[b]];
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
                    let row = &self.mem[l.q + b * MAX_ACTIONS..][..a];
                    *qn = row[argmax(row)];
                }
            }
        }
        let mut y = [0.0f32; MAX_BATCH];
        for b in 0..n {
            let i = range.start + b;
            y[b] = if batch.terminals[i] {
                batch.rewards[i]
            } else {
                batch.rewards[i] + td.gamma * qn[b]
            };
        }

        self.forward(online, &batch.states[s0..s1], n);
        let inv = 1.0 / total as f32;
        let mut loss = 0.0f32;
        let [q, dq] = split(
            &mut self.mem,
            [l.q..l.q + n * MAX_ACTIONS, l.dq..l.dq + n * MAX_ACTIONS],
        );
        dq.fill(0.0);
        for b in 0..n {
            let act = usize::from(batch.actions[range.start + b]);
            let d = q[b * MAX_ACTIONS + act] - y[b];
            let (l_b, g) = match td.loss {
                Loss::Squared => (d * d, 2.0 * inv * d),
                Loss::Huber => {
                    let ad = libm::fabsf(d);
                    if ad < 1.0 {
                        (0.5 * d * d, d * inv)
                    } else {
                        (ad - 0.5, if d > 0.0 { inv } else { -inv })
                    }
                }
            };
            loss += l_b;
            dq[b * MAX_ACTIONS + act] = g;
        }
        self.backward(online, &batch.states[s0..s1], n);
        Ok(loss * inv)
    }

    /// Forward on `n` states into the activation buffers (which backward reads).
    fn forward(&mut self, prm: &Params<A, P>, states: &[u8], n: usize) {
        let l = A::LAYOUT;
        let kern = self.kernel();
        let w = &prm.flat;
        for i in 0..l.n_convs {
            let (cv, s) = (&l.convs[i], &l.slots[i]);
            layers::regroup_weights(
                &mut self.mem[l.wg[i]..l.wg[i] + s.w_len],
                &w[s.w..s.w + s.w_len],
                cv,
            );
        }
        for b in 0..n {
            let state = &states[b * STATE_LEN..(b + 1) * STATE_LEN];
            for i in 0..l.n_convs {
                let (cv, s) = (&l.convs[i], &l.slots[i]);
                let out_r = l.act[i] + b * cv.out_len()..l.act[i] + (b + 1) * cv.out_len();
                let in_r = if i == 0 {
                    0..0
                } else {
                    l.act[i - 1] + b * cv.in_len()..l.act[i - 1] + (b + 1) * cv.in_len()
                };
                let [out, inp, ext, s2d, wg] = split(
                    &mut self.mem,
                    [
                        out_r,
                        in_r,
                        l.col..l.dcol,
                        l.s2d..l.s2d + STATE_LEN + layers::S2D_PAD,
                        l.wg[i]..l.wg[i] + s.w_len,
                    ],
                );
                conv_forward(
                    out,
                    ext,
                    s2d,
                    if i == 0 {
                        Input::U8(state)
                    } else {
                        Input::F32(inp)
                    },
                    wg,
                    &w[s.b..s.b + s.b_len],
                    cv,
                    kern,
                    &mut self.gemm,
                );
                relu_forward(out);
            }
        }
        let (fc, out) = (l.fc(), l.out());
        let last = l.act[l.n_convs - 1];
        let [hid, flat] = split(
            &mut self.mem,
            [l.hid..l.hid + n * l.hidden, last..last + n * l.flat],
        );
        linear_forward(
            hid,
            flat,
            &w[fc.w..fc.w + fc.w_len],
            &w[fc.b..fc.b + fc.b_len],
            n,
            l.flat,
            l.hidden,
            l.hidden,
            kern,
            &mut self.gemm,
        );
        relu_forward(hid);
        let a = prm.n_actions;
        let [q, hid] = split(
            &mut self.mem,
            [l.q..l.q + n * MAX_ACTIONS, l.hid..l.hid + n * l.hidden],
        );
        linear_forward(
            q,
            hid,
            &w[out.w..out.w + a * l.hidden],
            &w[out.b..out.b + a],
            n,
            l.hidden,
            a,
            MAX_ACTIONS,
            kern,
            &mut self.gemm,
        );
    }

    /// Backward from `dq` through the activations of the last forward on `states`,
    /// accumulating into `grads`.
    fn backward(&mut self, prm: &Params<A, P>, states: &[u8], n: usize) {
        let l = A::LAYOUT;
        let kern = self.kernel();
        let w = &prm.flat;
        let (fc, out) = (l.fc(), l.out());
        let a = prm.n_actions;
        {
            let [dhid, dq, hid] = split(
                &mut self.mem,
                [
                    l.dhid..l.dhid + n * l.hidden,
                    l.dq..l.dq + n * MAX_ACTIONS,
                    l.hid..l.hid + n * l.hidden,
                ],
            );
            let [dw, db] = split(
                &mut self.grads,
                [out.w..out.w + a * l.hidden, out.b..out.b + a],
            );
            linear_backward(
                Some(dhid),
                dw,
                db,
                dq,
                hid,
                &w[out.w..out.w + a * l.hidden],
                n,
                l.hidden,
                a,
                MAX_ACTIONS,
                false,
                kern,
                &mut self.gemm,
            );
            relu_backward(dhid, hid);
            // Only the used output rows are written; the rest of the layer stays zero.
            self.grads[out.w + a * l.hidden..out.b].fill(0.0);
            self.grads[out.b + a..out.b + out.b_len].fill(0.0);
        }
        let last = l.act[l.n_convs - 1];
        {
            let [dflat, dhid, flat] = split(
                &mut self.mem,
                [
                    l.dflat..l.dflat + n * l.flat,
                    l.dhid..l.dhid + n * l.hidden,
                    last..last + n * l.flat,
                ],
            );
            let [dw, db] = split(
                &mut self.grads,
                [fc.w..fc.w + fc.w_len, fc.b..fc.b + fc.b_len],
            );
            linear_backward(
                Some(dflat),
                dw,
                db,
                dhid,
                flat,
                &w[fc.w..fc.w + fc.w_len],
                n,
                l.flat,
                l.hidden,
                l.hidden,
                false,
                kern,
                &mut self.gemm,
            );
        }
        // The conv gradients accumulate over the samples.
        self.grads[..l.slots[l.n_convs].w].fill(0.0);
        for b in 0..n {
            // The gradient w.r.t. conv i's output (post-ReLU) lives at `cur`.
            let mut cur = l.dflat + b * l.flat;
            let bufs = [l.dcur, l.dprev];
            let mut t = 0;
            for i in (0..l.n_convs).rev() {
                let (cv, s) = (&l.convs[i], &l.slots[i]);
                let (ol, il) = (cv.out_len(), cv.in_len());
                let out_r = l.act[i] + b * ol..l.act[i] + (b + 1) * ol;
                {
                    let [d, y] = split(&mut self.mem, [cur..cur + ol, out_r]);
                    relu_backward(d, y);
                }
                let in_r = if i == 0 {
                    0..0
                } else {
                    l.act[i - 1] + b * il..l.act[i - 1] + (b + 1) * il
                };
                let next = bufs[t];
                t ^= 1;
                let [dout, inp, row, dext, dinp, s2d, wg] = split(
                    &mut self.mem,
                    [
                        cur..cur + ol,
                        in_r,
                        l.col..l.dcol,
                        l.dcol..l.wg[0],
                        next..next + if i > 0 { il } else { 0 },
                        l.s2d..l.s2d + STATE_LEN + layers::S2D_PAD,
                        l.wg[i]..l.wg[i] + s.w_len,
                    ],
                );
                let state = &states[b * STATE_LEN..(b + 1) * STATE_LEN];
                let [dw, db] = split(&mut self.grads, [s.w..s.w + s.w_len, s.b..s.b + s.b_len]);
                conv_backward(
                    if i > 0 { Some(dinp) } else { None },
                    dw,
                    db,
                    dout,
                    if i == 0 {
                        Input::U8(state)
                    } else {
                        Input::F32(inp)
                    },
                    wg,
                    row,
                    dext,
                    s2d,
                    cv,
                    kern,
                    &mut self.gemm,
                );
                cur = next;
            }
        }
    }
}

/// Index of the first maximum.
fn argmax(x: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in x.iter().enumerate() {
        if v > x[best] {
            best = i;
        }
    }
    best
}

/// What the trainer does on each update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrainConfig {
    pub td: TdConfig,
    pub optimizer: Optimizer,
}

/// Online and target networks, optimizer state and one workspace.
#[derive(Clone)]
pub struct Trainer<A: Arch, const P: usize, const S: usize> {
    pub online: Params<A, P>,
    pub target: Params<A, P>,
    /// First moment (RMSProp's `grad_avg`, Adam's `exp_avg`).
    pub m: [f32; P],
    /// Second moment (`square_avg`, `exp_avg_sq`).
    pub v: [f32; P],
    /// Optimizer steps taken.
    pub steps: u32,
    pub config: TrainConfig,
    pub workspace: Workspace<A, P, S>,
}

impl<A: Arch, const P: usize, const S: usize> Trainer<A, P, S> {
    /// All zeros, the paper's configuration. Call [`Trainer::init`] before use.
    pub const fn zeroed() -> Self {
        Trainer {
            online: Params::zeroed(),
            target: Params::zeroed(),
            m: [0.0; P],
            v: [0.0; P],
            steps: 0,
            config: TrainConfig {
                td: TdConfig::NIPS2013,
                optimizer: Optimizer::NIPS2013,
            },
            workspace: Workspace::zeroed(),
        }
    }

    /// Fresh PyTorch-style initialisation from `seed`, target = online, zero moments.
    pub fn init(
        &mut self,
        seed: u64,
        n_actions: usize,
        config: TrainConfig,
    ) -> Result<(), NetError> {
        self.online.init(seed, n_actions)?;
        self.target.copy_from(&self.online);
        self.reset_optimizer();
        self.config = config;
        Ok(())
    }

    /// Zeroes the moments and the step count.
    pub fn reset_optimizer(&mut self) {
        self.m.fill(0.0);
        self.v.fill(0.0);
        self.steps = 0;
    }

    /// Copies the online network into the target network.
    pub fn sync_target(&mut self) {
        self.target.copy_from(&self.online);
    }

    /// One training update on `batch` on this thread: gradient, then optimizer step.
    /// Returns the loss.
    pub fn update(&mut self, batch: &Batch<'_>) -> Result<f32, NetError> {
        let n = batch.validate(self.online.n_actions)?;
        let td = self.config.td;
        let loss = self
            .workspace
            .td_gradient(&self.online, &self.target, batch, 0..n, &td)?;
        self.apply(&[]);
        Ok(loss)
    }

    /// Borrows what worker threads need: the networks (shared), the configuration and
    /// this trainer's own workspace (the first slice's).
    pub fn parts(
        &mut self,
    ) -> (
        &Params<A, P>,
        &Params<A, P>,
        &TdConfig,
        &mut Workspace<A, P, S>,
    ) {
        (
            &self.online,
            &self.target,
            &self.config.td,
            &mut self.workspace,
        )
    }

    /// Adds `others`' gradients to the trainer's workspace gradient, in order, then takes
    /// one optimizer step.
    pub fn apply(&mut self, others: &[&Workspace<A, P, S>]) {
        let g = &mut self.workspace.grads;
        for o in others {
            for (x, y) in g.iter_mut().zip(o.grads.iter()) {
                *x += *y;
            }
        }
        self.steps = self.steps.saturating_add(1);
        self.config.optimizer.step(
            &mut self.online.flat,
            g,
            &mut self.m,
            &mut self.v,
            self.steps,
        );
    }
}

#[cfg(test)]
mod tests;
