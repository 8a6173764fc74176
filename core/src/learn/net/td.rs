//! The TD target and loss: `y = r + gamma * max_a' Q(s', a')` (`r` alone at a terminal),
//! with `max_a'` taken by the network [`TargetMode`] names, and the squared or Huber
//! loss on the taken action's Q-value, averaged over the minibatch.

use core::ops::Range;

use super::NetError;
use super::arch::{MAX_ACTIONS, MAX_BATCH, STATE_LEN};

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

/// The targets `y` of samples `range` of `batch` from `max_a' Q(s', a')` of each (`qn`).
pub(super) fn targets(
    batch: &Batch<'_>,
    range: Range<usize>,
    qn: &[f32],
    gamma: f32,
    y: &mut [f32],
) {
    for (b, i) in range.enumerate() {
        y[b] = if batch.terminals[i] {
            batch.rewards[i]
        } else {
            batch.rewards[i] + gamma * qn[b]
        };
    }
}

/// The loss of each sample on its taken action (`actions[b]`), and its gradient
/// w.r.t. the Q-values in `dq` (zero for the other actions), both as the sample's share
/// of the mean over a minibatch of `total`. `q` and `dq` are `[n, MAX_ACTIONS]`. Returns
/// the samples' summed loss (not yet divided by `total`).
pub(super) fn loss_gradient(
    loss: Loss,
    q: &[f32],
    y: &[f32],
    actions: &[u8],
    total: usize,
    dq: &mut [f32],
) -> f32 {
    let inv = 1.0 / total as f32;
    let mut sum = 0.0f32;
    dq.fill(0.0);
    for (b, (&act, &y)) in actions.iter().zip(y).enumerate() {
        let at = b * MAX_ACTIONS + usize::from(act);
        let d = q[at] - y;
        let (l_b, g) = match loss {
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
        sum += l_b;
        dq[at] = g;
    }
    sum
}
