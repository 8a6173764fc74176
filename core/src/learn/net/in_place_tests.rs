//! `util::in_place` on the structures it exists for: built in place on a small stack,
//! each equals the one built by value.

extern crate std;

use crate::learn::net::{
    Batch, Loss, Nature2015Trainer, Nips2013Policy, Optimizer, STATE_LEN, TargetMode, TdConfig,
    TrainConfig,
};
use crate::util::in_place::boxed;
use std::boxed::Box;
use std::vec::Vec;

const CONFIG: TrainConfig = TrainConfig {
    td: TdConfig {
        gamma: 0.99,
        loss: Loss::Huber,
        target: TargetMode::Separate,
    },
    optimizer: Optimizer::RmsProp {
        lr: 2.5e-4,
        alpha: 0.95,
        eps: 0.01,
        centered: true,
    },
};

/// Runs `f` on a stack of `mib` MiB.
fn on_stack<T: Send + 'static>(mib: usize, f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(mib << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

/// One update's loss and the online parameters after it.
fn one_update(t: &mut Nature2015Trainer) -> (u32, Vec<u32>) {
    t.init(7, 6).unwrap();
    let states: Vec<u8> = (0..2 * STATE_LEN).map(|i| (i * 31 % 251) as u8).collect();
    let next: Vec<u8> = states.iter().map(|b| b.wrapping_mul(3)).collect();
    let batch = Batch {
        states: &states,
        actions: &[1, 4],
        rewards: &[1.0, -1.0],
        terminals: &[false, true],
        next_states: &next,
    };
    let loss = t.update(&batch).unwrap();
    (
        loss.to_bits(),
        t.online.flat().iter().map(|x| x.to_bits()).collect(),
    )
}

#[test]
fn a_trainer_built_in_place_is_zeroed_and_trains_alike() {
    // 1 MiB: a trainer (16-37 MiB) that passed through this stack would overflow it.
    let mut in_place = on_stack(1, || {
        let t = boxed::<Nature2015Trainer>(CONFIG);
        assert!(t.m.iter().chain(t.v.iter()).all(|&x| x.to_bits() == 0));
        assert!(t.workspace.grads.iter().all(|&x| x.to_bits() == 0));
        assert_eq!((t.steps, t.config), (0, CONFIG));
        assert_eq!(t.online.n_actions(), crate::learn::net::MAX_ACTIONS);
        t
    });
    // The value `zeroed` builds, on a stack it fits (the test thread's 2 MiB does not).
    let mut by_value = on_stack(256, || Box::new(Nature2015Trainer::zeroed(CONFIG)));
    assert_eq!(one_update(&mut in_place), one_update(&mut by_value));
}

#[test]
fn a_policy_built_in_place_acts_as_one_built_by_value() {
    fn q(p: &mut Nips2013Policy) -> [u32; 4] {
        let state: Vec<u8> = (0..STATE_LEN).map(|i| (i % 256) as u8).collect();
        p.params.init(3, 4).unwrap();
        let mut out = [0.0f32; 4];
        p.q_values(&state, &mut out).unwrap();
        out.map(f32::to_bits)
    }
    let mut in_place = on_stack(1, || boxed::<Nips2013Policy>(()));
    let mut by_value = on_stack(256, || Box::new(Nips2013Policy::zeroed()));
    assert_eq!(q(&mut in_place), q(&mut by_value));
}
