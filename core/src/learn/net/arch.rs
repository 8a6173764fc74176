//! The two architectures as constants: layer shapes, the flat parameter layout and the
//! per-worker scratch layout, all computed at compile time.

use super::layers::S2D_PAD;

/// Frames stacked into one state (the paper's phi keeps the last 4).
pub const FRAMES: usize = 4;
/// Side of a pre-processed frame.
pub const SIDE: usize = 84;
/// Bytes of one state, `[4, 84, 84]` u8.
pub const STATE_LEN: usize = FRAMES * SIDE * SIDE;
/// The full ALE action set; a game uses its own minimal subset `1..=MAX_ACTIONS`.
pub const MAX_ACTIONS: usize = 18;
/// Largest minibatch (the paper's 32).
pub const MAX_BATCH: usize = 32;
/// At most this many convolutions in an architecture.
pub const MAX_CONVS: usize = 3;

/// One convolution (valid padding, square kernel): `[C_in, H, W] -> [C_out, H', W']`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Conv {
    pub c_in: usize,
    pub side_in: usize,
    pub c_out: usize,
    pub k: usize,
    pub stride: usize,
}

impl Conv {
    /// Output side `(side_in - k) / stride + 1`.
    pub const fn side_out(&self) -> usize {
        (self.side_in - self.k) / self.stride + 1
    }
    /// Output positions per channel, `H' * W'`.
    pub const fn positions(&self) -> usize {
        self.side_out() * self.side_out()
    }
    /// Rows of the im2col matrix (the fan-in), `C_in * k * k`.
    pub const fn patch(&self) -> usize {
        self.c_in * self.k * self.k
    }
    /// Input floats per sample.
    pub const fn in_len(&self) -> usize {
        self.c_in * self.side_in * self.side_in
    }
    /// Output floats per sample.
    pub const fn out_len(&self) -> usize {
        self.c_out * self.positions()
    }
    /// Weight floats, `[C_out, C_in, k, k]`.
    pub const fn weights(&self) -> usize {
        self.c_out * self.patch()
    }
}

/// Offsets of one layer's weight and bias in the flat parameter buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    pub w: usize,
    pub b: usize,
    pub w_len: usize,
    pub b_len: usize,
    /// The fan-in, for PyTorch's default initialisation bound `1 / sqrt(fan_in)`.
    pub fan_in: usize,
}

/// Where everything lives: the parameters, and the memory of a forward pass followed by
/// what backward adds (a [`super::Workspace`] has both). Offsets and lengths are in floats; every per-sample
/// region is sized for [`MAX_BATCH`] samples.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub convs: [Conv; MAX_CONVS],
    pub n_convs: usize,
    /// Conv layers' slots, then `fc`, then `out` (sized for [`MAX_ACTIONS`]).
    pub slots: [Slot; MAX_CONVS + 2],
    pub flat: usize,
    pub hidden: usize,
    pub params: usize,
    /// The activations of a forward pass and the regrouped conv weights.
    pub fwd: ForwardLayout,
    /// The gradients of a backward pass.
    pub bwd: BackwardLayout,
    /// One lane's scratch (offsets inside the lane).
    pub lane: LaneLayout,
    /// [`LANES`] lanes' scratch, one after another.
    pub lanes: Region,
    /// Floats of a training workspace's memory (forward, backward and the lanes).
    pub scratch: usize,
}

/// Threads an f32 pass splits its work over at most: each has its own [`LaneLayout`]
/// scratch and GEMM packing buffers (1.7-1.9 MB) in every workspace, the firmware's and
/// the web page's included, so the count is fixed at compile time, at the two cores of
/// the machines this project runs on.
pub const LANES: usize = 2;

/// A region of a flat buffer: offset and length (floats).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub offset: usize,
    pub len: usize,
}

impl Region {
    const EMPTY: Region = Region { offset: 0, len: 0 };

    /// `offset..offset + len`.
    pub const fn range(&self) -> core::ops::Range<usize> {
        self.offset..self.offset + self.len
    }
}

/// Forward-pass memory.
#[derive(Clone, Copy, Debug)]
pub struct ForwardLayout {
    /// Post-ReLU output of conv `i`, `[B, C_out, H', W']`.
    pub conv: [Region; MAX_CONVS],
    /// Post-ReLU fc output, `[B, hidden]`.
    pub hidden: Region,
    /// Q-values, `[B, MAX_ACTIONS]` (row stride MAX_ACTIONS).
    pub q: Region,
    /// Each conv's weights regrouped for the shifted GEMMs (`layers::regroup_weights`),
    /// `[t * t, C_out, C_in * s * s]`.
    pub wg: [Region; MAX_CONVS],
}

/// Backward-pass memory.
#[derive(Clone, Copy, Debug)]
pub struct BackwardLayout {
    /// dL/dQ, `[B, MAX_ACTIONS]`.
    pub dq: Region,
    /// dL/d(fc output), `[B, hidden]`.
    pub dhidden: Region,
    /// dL/d(flattened last conv output), `[B, flat]`.
    pub dflat: Region,
    /// dL/d(output of conv `i`) below the last conv (whose gradient is `dflat`),
    /// `[B, C_out, H', W']`.
    pub dconv: [Region; MAX_CONVS],
}

/// The scratch one lane (thread) of an f32 pass works in, for one sample at a time.
#[derive(Clone, Copy, Debug)]
pub struct LaneLayout {
    /// The widened conv output, `[C_out, H', H / s]` of the largest conv (forward), and
    /// the widened output gradient (backward).
    pub ext: Region,
    /// Space-to-depth copy of a conv input (the largest, `[4, 84, 84]`), plus zero
    /// padding; a conv input gradient before [`depth_to_space`](super::layers), and the
    /// first layer's scaled frames.
    pub s2d: Region,
    /// The lane's part of a conv weight gradient in the grouped layout of the shifted
    /// GEMMs, `[t * t, C' , C_out]` (see [`conv_weight_grad`](super::layers)), as large
    /// as the largest conv's weights.
    pub dwg: Region,
    /// The lane's columns of a conv weight gradient, `[C_out, C_in * k * k]` of the
    /// largest conv at most.
    pub dw: Region,
    /// Floats of one lane.
    pub len: usize,
}

/// Hands out consecutive regions.
struct Alloc(usize);

impl Alloc {
    const fn take(&mut self, len: usize) -> Region {
        let r = Region {
            offset: self.0,
            len,
        };
        self.0 += len;
        r
    }
}

impl Layout {
    /// Computes the layout of `convs` followed by `fc(hidden)` and `out`.
    pub const fn new(convs: &[Conv], hidden: usize) -> Layout {
        assert!(!convs.is_empty() && convs.len() <= MAX_CONVS);
        assert!(convs[0].c_in == FRAMES && convs[0].side_in == SIDE);
        let empty = Slot {
            w: 0,
            b: 0,
            w_len: 0,
            b_len: 0,
            fan_in: 0,
        };
        let mut slots = [empty; MAX_CONVS + 2];
        let mut arr = [convs[0]; MAX_CONVS];
        let mut off = 0;
        let mut i = 0;
        let mut max_w = 0;
        let mut max_ext = 0;
        while i < convs.len() {
            let c = convs[i];
            if i > 0 {
                let p = convs[i - 1];
                assert!(c.c_in == p.c_out && c.side_in == p.side_out());
            }
            // Space-to-depth im2col needs the stride to divide the input side.
            assert!(c.side_in >= c.k && c.stride > 0 && c.side_in.is_multiple_of(c.stride));
            assert!(c.k.is_multiple_of(c.stride));
            arr[i] = c;
            slots[i] = Slot {
                w: off,
                b: off + c.weights(),
                w_len: c.weights(),
                b_len: c.c_out,
                fan_in: c.patch(),
            };
            off += c.weights() + c.c_out;
            if c.weights() > max_w {
                max_w = c.weights();
            }
            let ext = c.c_out * c.side_out() * (c.side_in / c.stride);
            if ext > max_ext {
                max_ext = ext;
            }
            i += 1;
        }
        let last = convs[convs.len() - 1];
        let flat = last.out_len();
        let n = convs.len();
        slots[n] = Slot {
            w: off,
            b: off + hidden * flat,
            w_len: hidden * flat,
            b_len: hidden,
            fan_in: flat,
        };
        off += hidden * flat + hidden;
        slots[n + 1] = Slot {
            w: off,
            b: off + MAX_ACTIONS * hidden,
            w_len: MAX_ACTIONS * hidden,
            b_len: MAX_ACTIONS,
            fan_in: hidden,
        };
        off += MAX_ACTIONS * hidden + MAX_ACTIONS;
        let params = off;

        let mut at = Alloc(0);
        let mut conv = [Region::EMPTY; MAX_CONVS];
        let mut i = 0;
        while i < convs.len() {
            conv[i] = at.take(MAX_BATCH * convs[i].out_len());
            i += 1;
        }
        let hidden_r = at.take(MAX_BATCH * hidden);
        let q = at.take(MAX_BATCH * MAX_ACTIONS);
        let mut wg = [Region::EMPTY; MAX_CONVS];
        let mut i = 0;
        while i < convs.len() {
            wg[i] = at.take(convs[i].weights());
            i += 1;
        }
        let dq = at.take(MAX_BATCH * MAX_ACTIONS);
        let dhidden = at.take(MAX_BATCH * hidden);
        let dflat = at.take(MAX_BATCH * flat);
        let mut dconv = [Region::EMPTY; MAX_CONVS];
        let mut i = 0;
        while i + 1 < convs.len() {
            dconv[i] = at.take(MAX_BATCH * convs[i].out_len());
            i += 1;
        }
        let mut lane_at = Alloc(0);
        let lane = LaneLayout {
            ext: lane_at.take(max_ext),
            s2d: lane_at.take(STATE_LEN + S2D_PAD),
            dwg: lane_at.take(max_w),
            dw: lane_at.take(max_w),
            len: 0,
        };
        let lane = LaneLayout {
            len: lane_at.0,
            ..lane
        };
        let lanes = at.take(LANES * lane.len);
        Layout {
            convs: arr,
            n_convs: n,
            slots,
            flat,
            hidden,
            params,
            fwd: ForwardLayout {
                conv,
                hidden: hidden_r,
                q,
                wg,
            },
            bwd: BackwardLayout {
                dq,
                dhidden,
                dflat,
                dconv,
            },
            lane,
            lanes,
            scratch: at.0,
        }
    }

    /// The fully connected hidden layer's slot.
    pub const fn fc(&self) -> Slot {
        self.slots[self.n_convs]
    }
    /// The output layer's slot (sized for MAX_ACTIONS rows).
    pub const fn out(&self) -> Slot {
        self.slots[self.n_convs + 1]
    }
}

/// A Q-network architecture: conv stack, hidden width, and the derived sizes.
pub trait Arch: 'static + Copy + Default + Send + Sync + core::fmt::Debug {
    /// `nips2013` or `nature2015`.
    const NAME: &'static str;
    /// All offsets and sizes.
    const LAYOUT: Layout;
    /// Floats in the flat parameter buffer.
    const PARAMS: usize = Self::LAYOUT.params;
    /// The buffers of the mixed-precision passes ([`super::mixed`]).
    const MIXED: super::mixed::MixedLayout = super::mixed::MixedLayout::new(&Self::LAYOUT);
    /// Floats of a training workspace's memory (forward and backward) that runs in f32
    /// only.
    const SCRATCH_F32: usize = Self::LAYOUT.scratch;
    /// Floats of a training workspace's memory that runs in either precision: the f32
    /// passes' layout, then the mixed passes' f32 buffers and their bf16 buffers (two
    /// per float).
    const SCRATCH: usize = Self::SCRATCH_F32 + Self::MIXED.f_len + Self::MIXED.h_len.div_ceil(2);
}

/// The architectures by name, for settings and files (a preset, a checkpoint's
/// manifest); code is generic over [`Arch`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArchKind {
    /// [`Nips2013`].
    Nips2013,
    /// [`Nature2015`].
    Nature2015,
}

impl ArchKind {
    /// Both, in order.
    pub const ALL: [ArchKind; 2] = [ArchKind::Nips2013, ArchKind::Nature2015];

    /// [`Arch::NAME`] of the architecture.
    pub const fn name(self) -> &'static str {
        match self {
            ArchKind::Nips2013 => Nips2013::NAME,
            ArchKind::Nature2015 => Nature2015::NAME,
        }
    }

    /// The architecture named `name` ([`Arch::NAME`]).
    pub fn from_name(name: &str) -> Option<ArchKind> {
        ArchKind::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The architecture whose first convolution has `c_out` output channels (how a bare
    /// `state_dict` tells which network it holds).
    pub fn from_conv1_channels(c_out: usize) -> Option<ArchKind> {
        ArchKind::ALL
            .into_iter()
            .find(|a| a.layout().convs[0].c_out == c_out)
    }

    /// [`Arch::LAYOUT`] of the architecture.
    pub const fn layout(self) -> &'static Layout {
        match self {
            ArchKind::Nips2013 => &Nips2013::LAYOUT,
            ArchKind::Nature2015 => &Nature2015::LAYOUT,
        }
    }
}

/// The paper's network: conv 16x8x8/4, conv 32x4x4/2, fc 256, out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Nips2013;

/// The Nature 2015 network: conv 32x8x8/4, conv 64x4x4/2, conv 64x3x3/1, fc 512, out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Nature2015;

const NIPS_CONVS: [Conv; 2] = [
    Conv {
        c_in: 4,
        side_in: 84,
        c_out: 16,
        k: 8,
        stride: 4,
    },
    Conv {
        c_in: 16,
        side_in: 20,
        c_out: 32,
        k: 4,
        stride: 2,
    },
];

const NATURE_CONVS: [Conv; 3] = [
    Conv {
        c_in: 4,
        side_in: 84,
        c_out: 32,
        k: 8,
        stride: 4,
    },
    Conv {
        c_in: 32,
        side_in: 20,
        c_out: 64,
        k: 4,
        stride: 2,
    },
    Conv {
        c_in: 64,
        side_in: 9,
        c_out: 64,
        k: 3,
        stride: 1,
    },
];

impl Arch for Nips2013 {
    const NAME: &'static str = "nips2013";
    const LAYOUT: Layout = Layout::new(&NIPS_CONVS, 256);
}

impl Arch for Nature2015 {
    const NAME: &'static str = "nature2015";
    const LAYOUT: Layout = Layout::new(&NATURE_CONVS, 512);
}

const _: () = assert!(Nips2013::LAYOUT.flat == 2592);
const _: () = assert!(Nature2015::LAYOUT.flat == 3136);
