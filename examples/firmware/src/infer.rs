//! The paper's network on the PyTorch fixture states: the weights `std-host infer`'s test
//! loads (a PyTorch `state_dict` in bf16), every Q-value printed and compared with
//! PyTorch's within that test's tolerance (1e-5, or 1e-4 relative).

use core::fmt;

use dqn_core::learn::net::safetensors;
use dqn_core::learn::net::{
    MAX_ACTIONS, NetError, Nips2013F32Workspace, Nips2013Params, STATE_LEN,
};

use crate::{Ticks, say};

const WEIGHTS: &[u8] = include_bytes!("../../../fixtures/torch/infer_nips2013.safetensors");
const STATES: &[u8] = include_bytes!("../../../fixtures/torch/infer_states.u8");
const TORCH_Q: &[u8] = include_bytes!("../../../fixtures/torch/infer_q.f32");

/// Why the Q-values failed.
#[derive(Clone, Copy, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Failure {
    Weights(safetensors::Error),
    Net(NetError),
    /// `infer_q.f32` does not hold a value per state and action.
    Fixture,
    /// The first Q-value off by more than the tolerance: state, action.
    QValue(usize, usize),
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Weights(e) => write!(f, "infer_nips2013.safetensors: {e}"),
            Failure::Net(e) => write!(f, "network: {e}"),
            Failure::Fixture => write!(f, "infer_q.f32 does not match the states"),
            Failure::QValue(s, a) => write!(f, "Q(state {s}, action {a}) differs from PyTorch's"),
        }
    }
}

/// Prints and compares the six states' Q-values; the largest difference from PyTorch's.
pub fn check(clock: &Ticks) -> Result<f32, Failure> {
    // On the PSRAM stack (2.6 + 8.1 MiB), zeroed in place.
    let mut params = Nips2013Params::zeroed();
    let mut ws = Nips2013F32Workspace::zeroed();
    let t = clock.now();
    params.load_safetensors(WEIGHTS).map_err(Failure::Weights)?;
    say!("ticks load_weights 1 {}", clock.since(t));
    let a = params.n_actions();
    let n = STATES.len() / STATE_LEN;
    if TORCH_Q.len() != n * a * 4 {
        return Err(Failure::Fixture);
    }
    let (mut max_diff, mut first_bad) = (0.0f32, None);
    let mut q = [0.0f32; MAX_ACTIONS];
    let mut ticks = 0u64;
    for (i, state) in STATES.chunks_exact(STATE_LEN).enumerate() {
        let t = clock.now();
        ws.q_values(&params, state, &mut q[..a])
            .map_err(Failure::Net)?;
        ticks += u64::from(clock.since(t));
        for (j, &v) in q[..a].iter().enumerate() {
            say!("q {} {} {}", i, j, v);
            let at = (i * a + j) * 4;
            let want = f32::from_le_bytes([
                TORCH_Q[at],
                TORCH_Q[at + 1],
                TORCH_Q[at + 2],
                TORCH_Q[at + 3],
            ]);
            let d = (v - want).abs();
            max_diff = max_diff.max(d);
            if !(d <= 1e-5 || d <= 1e-4 * want.abs()) {
                first_bad = first_bad.or(Some(Failure::QValue(i, j)));
            }
        }
    }
    say!("ticks forward {} {}", n, ticks);
    first_bad.map_or(Ok(max_diff), Err)
}
