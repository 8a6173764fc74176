//! Unit tests of the agent's pieces that need no ROM (the ROM-driven suites are in
//! `tests/train_resume.rs`).

use super::*;

#[test]
fn epsilon_anneals_linearly_then_holds() {
    let s = EpsilonSchedule {
        start: 1.0,
        end: 0.1,
        decay_steps: 1_000_000,
    };
    assert_eq!(s.at(0), 1.0);
    assert!((s.at(500_000) - 0.55).abs() < 1e-12);
    assert!((s.at(999_999) - 0.1).abs() < 1e-5);
    assert_eq!(s.at(1_000_000), 0.1);
    assert_eq!(s.at(50_000_000), 0.1);
    let none = EpsilonSchedule {
        start: 1.0,
        end: 0.05,
        decay_steps: 0,
    };
    assert_eq!(none.at(0), 0.05);
}

#[test]
fn derived_seeds_differ_by_stream_and_index() {
    let a = seeds::derive(1, seeds::TRAIN_ENV, 0);
    assert_eq!(a, seeds::derive(1, seeds::TRAIN_ENV, 0));
    assert_ne!(a, seeds::derive(1, seeds::TRAIN_ENV, 1));
    assert_ne!(a, seeds::derive(1, seeds::EVAL, 0));
    assert_ne!(a, seeds::derive(2, seeds::TRAIN_ENV, 0));
}

#[test]
fn uniform_is_in_unit_interval() {
    let mut rng = XorShiftRng::seed_from_u64(9);
    let mut sum = 0.0;
    for _ in 0..10_000 {
        let u = uniform(&mut rng);
        assert!((0.0..1.0).contains(&u));
        sum += u;
    }
    assert!((sum / 10_000.0 - 0.5).abs() < 0.02);
}

#[test]
fn config_validation_names_the_problem() {
    let good = AgentConfig {
        phi: PhiMode::Nature2015,
        frame_skip: 4,
        noop_max: 30,
        terminal_on_life_loss: true,
        clip_rewards: true,
        epsilon: EpsilonSchedule {
            start: 1.0,
            end: 0.1,
            decay_steps: 100,
        },
        learning_starts: 50,
        train_every: 4,
        target_update_every: 100,
        batch_size: 32,
    };
    assert_eq!(good.validate(100), Ok(()));
    assert!(matches!(
        good.validate(50),
        Err(AgentError::BadConfig(m)) if m.contains("learning_starts")
    ));
    let bad = AgentConfig {
        batch_size: 33,
        ..good
    };
    assert!(matches!(bad.validate(100), Err(AgentError::BadConfig(_))));
    let bad = AgentConfig {
        train_every: 0,
        ..good
    };
    assert!(matches!(bad.validate(100), Err(AgentError::BadConfig(_))));
}

#[test]
fn presets_hold_the_readme_table() {
    use crate::ale::Game;
    use crate::learn::net::{ArchKind, Loss, Optimizer, TargetMode};
    let nips = Preset::Nips2013.for_game(Game::Pong);
    assert_eq!(nips.arch, ArchKind::Nips2013);
    assert_eq!(nips.train.td.gamma, 0.95);
    assert_eq!(nips.train.td.loss, Loss::Squared);
    assert_eq!(nips.train.td.target, TargetMode::Online);
    assert_eq!(
        nips.train.optimizer,
        Optimizer::LasagneRmsProp {
            lr: 2e-4,
            rho: 0.99,
            eps: 4e-6
        }
    );
    let a = nips.agent;
    assert_eq!(
        (
            a.learning_starts,
            a.train_every,
            a.target_update_every,
            a.batch_size
        ),
        (100, 1, 0, 32)
    );
    assert_eq!(
        (a.frame_skip, a.noop_max, a.terminal_on_life_loss),
        (4, 0, false)
    );
    assert_eq!(
        Preset::Nips2013
            .for_game(Game::SpaceInvaders)
            .agent
            .frame_skip,
        3
    );
    assert_eq!((nips.replay_size, nips.steps), (1_000_000, 10_000_000));

    let nature = Preset::Nature2015.for_game(Game::SpaceInvaders);
    assert_eq!(nature.arch, ArchKind::Nature2015);
    assert_eq!(nature.train.td.gamma, 0.99);
    assert_eq!(nature.train.td.target, TargetMode::Separate);
    assert_eq!(
        nature.train.optimizer,
        Optimizer::DeepMindRmsProp {
            lr: 2.5e-4,
            decay: 0.95,
            eps: 0.01 / 1024.0
        }
    );
    let a = nature.agent;
    assert_eq!(
        (
            a.learning_starts,
            a.train_every,
            a.target_update_every,
            a.frame_skip
        ),
        (50_000, 4, 10_000, 4)
    );
    assert!(a.terminal_on_life_loss && a.noop_max == 30);
    for p in [nips, nature] {
        assert_eq!(p.agent.validate(p.replay_size), Ok(()));
    }
}

#[test]
fn the_catch_and_fast_presets_are_the_documented_runs() {
    use crate::ale::Game;
    use crate::learn::net::{ArchKind, Loss, Optimizer, TargetMode};
    use crate::learn::preprocess::PhiMode;
    // catch: the paper's agent, resized (tests/catch_learns.rs trains it).
    let catch = Preset::Catch.for_game(Game::Catch);
    let paper = Preset::Nips2013.for_game(Game::Catch);
    assert_eq!(catch.train, paper.train);
    assert_eq!(catch.arch, ArchKind::Nips2013);
    assert_eq!(
        (catch.steps, catch.replay_size, catch.agent.learning_starts),
        (10_000, 10_000, 1_000)
    );
    assert_eq!(catch.agent.epsilon.decay_steps, 5_000);
    assert_eq!((catch.epoch_steps, catch.eval_steps), (2_000, 2_000));
    // fast: the docs/results.md command line.
    let fast = Preset::Fast.for_game(Game::Pong);
    assert_eq!(fast.arch, ArchKind::Nips2013);
    assert_eq!(fast.agent.phi, PhiMode::Nature2015);
    assert_eq!(
        fast.train.optimizer,
        Optimizer::Adam {
            lr: 1e-4,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1.5e-4
        }
    );
    assert_eq!(
        (
            fast.train.td.loss,
            fast.train.td.target,
            fast.train.td.gamma
        ),
        (Loss::Huber, TargetMode::Separate, 0.99)
    );
    let a = fast.agent;
    assert_eq!(
        (a.learning_starts, a.train_every, a.target_update_every),
        (10_000, 4, 1_000)
    );
    assert_eq!((a.epsilon.end, a.epsilon.decay_steps), (0.01, 100_000));
    assert_eq!(
        (
            fast.replay_size,
            fast.steps,
            fast.epoch_steps,
            fast.eval_steps
        ),
        (100_000, 3_000_000, 25_000, 8_000)
    );
    assert_eq!(Preset::default_for(Game::Catch), Preset::Catch);
    assert_eq!(Preset::default_for(Game::Breakout), Preset::Fast);
}
