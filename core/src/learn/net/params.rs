//! The parameters of one network ([`Params`]): a flat `[f32; P]` in PyTorch's order and
//! layouts, its tensors as PyTorch names them ([`TensorSpec`]), PyTorch's default
//! initialisation, and safetensors import and export.

use core::marker::PhantomData;
use core::sync::atomic::{AtomicUsize, Ordering};

use rand_core::{RngCore, SeedableRng};

use super::arch::{Arch, MAX_ACTIONS};
use super::{NetError, safetensors};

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

pub(super) fn check_actions(n_actions: usize) -> Result<(), NetError> {
    if (1..=MAX_ACTIONS).contains(&n_actions) {
        Ok(())
    } else {
        Err(NetError::BadActionCount(n_actions))
    }
}

/// Stamps handed to parameters on every change ([`Params::stamp`]).
static STAMPS: AtomicUsize = AtomicUsize::new(1);

/// The parameters of one network: a flat `[f32; P]` and the number of actions in use.
#[derive(Clone)]
pub struct Params<A: Arch, const P: usize> {
    /// All parameters in PyTorch's order; the unused output rows stay zero.
    flat: [f32; P],
    n_actions: usize,
    /// Names these values: a fresh number from [`STAMPS`] whenever they may change
    /// (every `&mut` access), copied with them. A workspace keeps the bf16 copies it made
    /// of the parameters with one stamp until it sees another.
    stamp: usize,
    _arch: PhantomData<A>,
}

// `Params::zeroed`, built where it is to live (`util::in_place`).
crate::in_place! {
    impl[A: Arch, const P: usize] Params<A, P>, (_: ()) {
        zeroed { flat }
        nested {}
        value { n_actions = MAX_ACTIONS, stamp = 0, _arch = PhantomData }
    }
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
            stamp: 0,
            _arch: PhantomData,
        }
    }

    /// All parameters in PyTorch's order; the unused output rows are zero.
    pub fn flat(&self) -> &[f32; P] {
        &self.flat
    }

    /// The parameters to change in place (an optimizer step, a finite difference).
    pub fn flat_mut(&mut self) -> &mut [f32; P] {
        self.stamp = STAMPS.fetch_add(1, Ordering::Relaxed);
        &mut self.flat
    }

    /// A number that changes whenever the parameters may have (equal stamps, equal
    /// values): two are equal only if the values were copied, never changed, in between
    /// (on a 32-bit target the counter wraps after 2^32 changes).
    pub fn stamp(&self) -> usize {
        self.stamp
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
        let flat = self.flat_mut();
        flat.fill(0.0);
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
        self.stamp = other.stamp;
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
            // A diverged run's weights: refused, not played with.
            if let Some(i) = t.first_non_finite() {
                return Err(safetensors::Error::NonFinite(s.name, i));
            }
        }
        let flat = self.flat_mut();
        flat.fill(0.0);
        for s in &specs {
            let t = st.tensor(s.name)?;
            t.read_f32(s.of_mut(flat))?;
        }
        self.n_actions = n_actions;
        Ok(())
    }

    /// Bytes [`Params::save_safetensors`] writes.
    pub fn safetensors_len(&self, stored: safetensors::Stored) -> usize {
        safetensors::encoded_len(&self.f32_tensors(), stored)
    }

    /// Writes the parameters as a safetensors file PyTorch loads into the same module
    /// (`load_state_dict(safetensors.torch.load_file(...))`), the elements stored as
    /// `stored`. Returns the bytes written.
    pub fn save_safetensors(
        &self,
        out: &mut [u8],
        stored: safetensors::Stored,
    ) -> Result<usize, safetensors::Error> {
        safetensors::write(out, &self.f32_tensors(), stored)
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
