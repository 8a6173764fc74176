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

/// Where everything lives: parameters and the scratch memory of a worker.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub convs: [Conv; MAX_CONVS],
    pub n_convs: usize,
    /// Conv layers' slots, then `fc`, then `out` (sized for [`MAX_ACTIONS`]).
    pub slots: [Slot; MAX_CONVS + 2],
    pub flat: usize,
    pub hidden: usize,
    pub params: usize,
    // Scratch offsets (floats), per worker, each region sized for MAX_BATCH samples:
    /// Post-ReLU output of conv `i`, `[B, C, H, W]`.
    pub act: [usize; MAX_CONVS],
    /// Post-ReLU fc output `[B, hidden]`.
    pub hid: usize,
    /// Q-values `[B, MAX_ACTIONS]` (row stride MAX_ACTIONS).
    pub q: usize,
    /// dL/dQ `[B, MAX_ACTIONS]`.
    pub dq: usize,
    /// dL/d(fc output) `[B, hidden]`.
    pub dhid: usize,
    /// dL/d(flattened last conv output) `[B, flat]`.
    pub dflat: usize,
    /// Per-sample conv gradients, two ping-pong buffers of the largest conv output.
    pub dcur: usize,
    pub dprev: usize,
    /// One sample's im2row `[positions, patch]` (backward) or widened conv output
    /// `[C_out, H', H / s]` (forward); and the widened output gradient.
    pub col: usize,
    pub dcol: usize,
    /// Each conv's weights regrouped for the shifted GEMMs (`layers::regroup_weights`).
    pub wg: [usize; MAX_CONVS],
    /// Space-to-depth copy of one sample's conv input (largest input, `[4, 84, 84]`),
    /// plus zero padding.
    pub s2d: usize,
    pub scratch: usize,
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
        let mut max_out = 0;
        let mut max_col = 0;
        let mut max_ext = 0;
        while i < convs.len() {
            let c = convs[i];
            if i > 0 {
                let p = convs[i - 1];
                assert!(c.c_in == p.c_out && c.side_in == p.side_out());
            }
            // Space-to-depth im2col needs the stride to divide the input side.
            assert!(c.side_in >= c.k && c.stride > 0 && c.side_in % c.stride == 0);
            assert!(c.k % c.stride == 0);
            arr[i] = c;
            slots[i] = Slot {
                w: off,
                b: off + c.weights(),
                w_len: c.weights(),
                b_len: c.c_out,
                fan_in: c.patch(),
            };
            off += c.weights() + c.c_out;
            if c.out_len() > max_out {
                max_out = c.out_len();
            }
            if c.patch() * c.positions() > max_col {
                max_col = c.patch() * c.positions();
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

        let mut act = [0; MAX_CONVS];
        let mut s = 0;
        let mut i = 0;
        while i < convs.len() {
            act[i] = s;
            s += MAX_BATCH * convs[i].out_len();
            i += 1;
        }
        let hid = s;
        s += MAX_BATCH * hidden;
        let q = s;
        s += MAX_BATCH * MAX_ACTIONS;
        let dq = s;
        s += MAX_BATCH * MAX_ACTIONS;
        let dhid = s;
        s += MAX_BATCH * hidden;
        let dflat = s;
        s += MAX_BATCH * flat;
        let dcur = s;
        s += max_out;
        let dprev = s;
        s += max_out;
        let col = s;
        s += if max_col > max_ext { max_col } else { max_ext };
        let dcol = s;
        s += max_ext;
        let mut wg = [0; MAX_CONVS];
        let mut i = 0;
        while i < convs.len() {
            wg[i] = s;
            s += convs[i].weights();
            i += 1;
        }
        let s2d = s;
        s += STATE_LEN + S2D_PAD;
        Layout {
            convs: arr,
            n_convs: n,
            slots,
            flat,
            hidden,
            params,
            act,
            hid,
            q,
            dq,
            dhid,
            dflat,
            dcur,
            dprev,
            col,
            dcol,
            wg,
            s2d,
            scratch: s,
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
    /// Floats of scratch memory per worker.
    const SCRATCH: usize = Self::LAYOUT.scratch;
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
