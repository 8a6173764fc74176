//! Unit tests of the network: finite-difference gradients, slicing, kernels agreeing,
//! initialisation statistics, safetensors round trips and robustness.

extern crate std;

use super::*;
use crate::learn::net::safetensors::Stored;
use std::boxed::Box;
use std::vec::Vec;

/// Runs `f` on a thread with a stack big enough to build the trainers by value.
fn big<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(512 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

fn xorshift(seed: &mut u64) -> u64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    *seed
}

struct OwnedBatch {
    s: Vec<u8>,
    a: Vec<u8>,
    r: Vec<f32>,
    t: Vec<bool>,
    s2: Vec<u8>,
}

impl OwnedBatch {
    fn new(n: usize, n_actions: usize, seed: u64) -> Self {
        let mut x = seed | 1;
        let mut bytes = |len| (0..len).map(|_| (xorshift(&mut x) >> 56) as u8).collect();
        let s = bytes(n * STATE_LEN);
        let s2 = bytes(n * STATE_LEN);
        OwnedBatch {
            s,
            s2,
            a: (0..n).map(|i| ((i * 7 + 3) % n_actions) as u8).collect(),
            r: (0..n).map(|i| [1.0, -1.0, 0.0, 2.5][i % 4]).collect(),
            t: (0..n).map(|i| i % 3 == 2).collect(),
        }
    }
    fn batch(&self) -> Batch<'_> {
        Batch {
            states: &self.s,
            actions: &self.a,
            rewards: &self.r,
            terminals: &self.t,
            next_states: &self.s2,
        }
    }
}

fn finite_differences<A: Arch, const P: usize, const S: usize>(loss: Loss) {
    let mut online = Box::new(Params::<A, P>::zeroed());
    let mut target = Box::new(Params::<A, P>::zeroed());
    online.init(1, 6).unwrap();
    target.init(2, 6).unwrap();
    let mut ws = Box::new(Workspace::<A, P, S>::zeroed());
    let data = OwnedBatch::new(4, 6, 99);
    let batch = data.batch();
    // A fixed target network, so the loss is a function of the online parameters only.
    let td = TdConfig {
        gamma: 0.99,
        loss,
        target: TargetMode::Separate,
    };
    ws.td_gradient(&online, &target, &batch, 0..4, &td).unwrap();
    let grads: Vec<f32> = ws.grads.to_vec();
    let mut checked = 0;
    let mut bad = Vec::new();
    let mut seed = 7u64;
    for spec in &online.specs() {
        let g = spec.of(&grads);
        let scale = g.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        // The largest-gradient elements and a few random ones.
        let mut idx: Vec<usize> = (0..g.len()).collect();
        idx.sort_by(|&i, &j| g[j].abs().partial_cmp(&g[i].abs()).unwrap());
        idx.truncate(3);
        for _ in 0..3 {
            idx.push((xorshift(&mut seed) as usize) % g.len());
        }
        for &i in &idx {
            let k = spec.offset + i;
            let h = 1e-2f32 * online.flat()[k].abs().max(0.05);
            let orig = online.flat()[k];
            online.flat_mut()[k] = orig + h;
            let lp = ws.td_gradient(&online, &target, &batch, 0..4, &td).unwrap() as f64;
            online.flat_mut()[k] = orig - h;
            let lm = ws.td_gradient(&online, &target, &batch, 0..4, &td).unwrap() as f64;
            online.flat_mut()[k] = orig;
            let fd = (lp - lm) / (2.0 * h as f64);
            let err = (fd - g[i] as f64).abs();
            checked += 1;
            if err > 2e-2 * scale as f64 + 1e-4 {
                bad.push((spec.name, i, g[i], fd));
            }
        }
    }
    // ReLU kinks can spoil the odd central difference; allow one in twenty.
    assert!(
        bad.len() * 20 <= checked,
        "{} {:?}: {} of {checked} finite differences disagree: {bad:?}",
        A::NAME,
        loss,
        bad.len()
    );
}

#[test]
fn finite_difference_gradients_nips2013() {
    big(|| {
        finite_differences::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>(Loss::Squared);
        finite_differences::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>(Loss::Huber);
    });
}

#[test]
fn finite_difference_gradients_nature2015() {
    big(|| {
        finite_differences::<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>(
            Loss::Huber,
        );
    });
}

#[test]
fn slices_sum_to_the_whole_and_kernels_agree() {
    big(|| {
        let mut p = Box::new(Nature2015Params::zeroed());
        p.init(5, 4).unwrap();
        let data = OwnedBatch::new(6, 4, 3);
        let batch = data.batch();
        let td = TdConfig {
            gamma: 0.99,
            loss: Loss::Huber,
            target: TargetMode::Separate,
        };
        let mut whole = Box::new(Nature2015Workspace::zeroed());
        whole.set_kernel(Kernel::portable());
        let l = whole.td_gradient(&p, &p, &batch, 0..6, &td).unwrap();
        let mut a = Box::new(Nature2015Workspace::zeroed());
        let mut b = Box::new(Nature2015Workspace::zeroed());
        a.set_kernel(Kernel::portable());
        let la = a.td_gradient(&p, &p, &batch, 0..2, &td).unwrap();
        let lb = b.td_gradient(&p, &p, &batch, 2..6, &td).unwrap();
        assert!((l - la - lb).abs() < 1e-5 * l.abs().max(1.0));
        let scale = whole.grads.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        for i in 0..Nature2015::PARAMS {
            let d = (whole.grads[i] - a.grads[i] - b.grads[i]).abs();
            assert!(
                d <= 1e-4 * scale,
                "param {i}: {} vs {}",
                whole.grads[i],
                a.grads[i] + b.grads[i]
            );
        }
        // Every available kernel gives the same Q-values.
        let mut q0 = [0.0f32; 6 * 4];
        whole.q_values(&p, &data.s, &mut q0).unwrap();
        for k in Kernel::available() {
            let mut w = Box::new(Nature2015Workspace::zeroed());
            w.set_kernel(k);
            let mut q = [0.0f32; 6 * 4];
            w.q_values(&p, &data.s, &mut q).unwrap();
            for (x, y) in q.iter().zip(&q0) {
                assert!((x - y).abs() < 1e-5 * y.abs().max(1.0), "{}", k.name());
            }
            // The single-state path agrees with the batched one.
            let act = w.act(&p, &data.s[STATE_LEN..2 * STATE_LEN]).unwrap();
            for (x, y) in w.last_q(0, 4).iter().zip(&q0[4..8]) {
                assert!((x - y).abs() < 1e-5 * y.abs().max(1.0));
            }
            assert!(act < 4);
        }
    });
}

#[test]
fn init_matches_pytorch_default_distribution() {
    big(|| {
        let mut p = Box::new(Nips2013Params::zeroed());
        p.init(42, 18).unwrap();
        for s in &p.specs() {
            let fan_in = if s.rank == 1 {
                // Bias: fan_in of its layer's weight.
                p.specs()
                    .iter()
                    .find(|w| w.offset + w.len == s.offset)
                    .unwrap()
                    .len
                    / s.len
            } else {
                s.len / s.shape[0]
            };
            let bound = 1.0 / (fan_in as f32).sqrt();
            let x = s.of(p.flat());
            assert!(x.iter().all(|v| v.abs() <= bound), "{}", s.name);
            if x.len() > 1000 {
                let n = x.len() as f64;
                let mean = x.iter().map(|&v| v as f64).sum::<f64>() / n;
                let var = x.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n;
                let want = (bound as f64).powi(2) / 3.0;
                assert!(
                    mean.abs() < 4.0 * (want / n).sqrt(),
                    "{} mean {mean}",
                    s.name
                );
                assert!(
                    (var / want - 1.0).abs() < 0.05,
                    "{} var {var} want {want}",
                    s.name
                );
            }
        }
        // Seeded: same seed, same parameters; unused output rows stay zero.
        let mut q = Box::new(Nips2013Params::zeroed());
        q.init(42, 4).unwrap();
        let out = Nips2013::LAYOUT.out();
        assert!(q.flat()[out.w + 4 * 256..out.b].iter().all(|&v| v == 0.0));
        assert_eq!(p.flat()[..out.w], q.flat()[..out.w]);
    });
}

#[test]
fn safetensors_stored_as_bf16_load_as_the_rounded_parameters() {
    big(|| {
        let mut p = Box::new(Nips2013Params::zeroed());
        p.init(3, 6).unwrap();
        let mut f32_buf = std::vec![0u8; p.safetensors_len(Stored::F32)];
        p.save_safetensors(&mut f32_buf, Stored::F32).unwrap();
        let mut buf = std::vec![0u8; p.safetensors_len(Stored::Bf16)];
        let n = p.save_safetensors(&mut buf, Stored::Bf16).unwrap();
        assert_eq!(n, buf.len());
        let header_len = |b: &[u8]| u64::from_le_bytes(b[..8].try_into().unwrap()) as usize;
        let data_len = |b: &[u8]| b.len() - 8 - header_len(b);
        assert_eq!(2 * data_len(&buf), data_len(&f32_buf));
        let header = core::str::from_utf8(&buf[8..8 + header_len(&buf)]).unwrap();
        assert_eq!(header.matches("\"dtype\":\"BF16\"").count(), 8, "{header}");
        let mut q = Box::new(Nips2013Params::zeroed());
        q.load_safetensors(&buf).unwrap();
        assert_eq!(q.n_actions(), 6);
        for (i, (x, y)) in p.flat().iter().zip(q.flat()).enumerate() {
            assert_eq!(
                bf16::from_bf16(bf16::to_bf16(*x)).to_bits(),
                y.to_bits(),
                "element {i}"
            );
        }
        assert!(
            p.flat().iter().zip(q.flat()).any(|(x, y)| x != y),
            "nothing was rounded"
        );
    });
}

#[test]
fn safetensors_round_trip_and_corruption() {
    big(|| {
        let mut p = Box::new(Nips2013Params::zeroed());
        p.init(3, 6).unwrap();
        let mut buf = std::vec![0u8; p.safetensors_len(Stored::F32)];
        let n = p.save_safetensors(&mut buf, Stored::F32).unwrap();
        assert_eq!(n, buf.len());
        let mut q = Box::new(Nips2013Params::zeroed());
        q.load_safetensors(&buf).unwrap();
        assert_eq!(q.n_actions(), 6);
        assert_eq!(p.flat()[..], q.flat()[..]);
        // Every truncation is an error, never a panic.
        for cut in (0..buf.len()).step_by(997).chain(0..200) {
            assert!(q.load_safetensors(&buf[..cut]).is_err());
        }
        // Random corruption of the header never panics.
        let hl = u64::from_le_bytes(buf[..8].try_into().unwrap()) as usize;
        let mut x = 5u64;
        for _ in 0..3000 {
            let mut c = buf[..8 + hl].to_vec();
            c.extend_from_slice(&buf[8 + hl..]);
            for _ in 0..1 + xorshift(&mut x) % 4 {
                let i = (xorshift(&mut x) as usize) % (8 + hl);
                c[i] = (xorshift(&mut x) >> 56) as u8;
            }
            let _ = q.load_safetensors(&c);
        }
        // Wrong architecture: a nips file into a nature network.
        let mut r = Box::new(Nature2015Params::zeroed());
        assert_eq!(
            r.load_safetensors(&buf).unwrap_err(),
            safetensors::Error::WrongShape("out.weight")
        );
        // An element index past the tensor is `None`, whatever its size (no overflow).
        let st = safetensors::SafeTensors::parse(&buf).unwrap();
        let w = st.tensor("fc.bias").unwrap();
        assert!(w.get_f64(0).is_some());
        for i in [
            256,
            usize::MAX / 4,
            usize::MAX / 4 + 1,
            usize::MAX - 1,
            usize::MAX,
        ] {
            assert_eq!(w.get_f64(i), None, "element {i}");
        }
        let e = safetensors::SafeTensors::parse(b"\x02\0\0\0\0\0\0\0{}").unwrap();
        assert!(e.find("x").unwrap().is_none());
        assert!(safetensors::SafeTensors::parse(b"\x05\0\0\0\0\0\0\0{\"a\":").is_err());
        let meta = b"{\"__metadata__\":{\"a\":[1,{\"b\":null}],\"c\":\"d\"}}";
        let mut f = (meta.len() as u64).to_le_bytes().to_vec();
        f.extend_from_slice(meta);
        assert!(safetensors::SafeTensors::parse(&f).is_ok());
    });
}

#[test]
fn bad_input_is_an_error() {
    big(|| {
        let cfg = TrainConfig {
            td: TdConfig {
                gamma: 0.95,
                loss: Loss::Squared,
                target: TargetMode::Online,
            },
            optimizer: Optimizer::LasagneRmsProp {
                lr: 2e-4,
                rho: 0.99,
                eps: 4e-6,
            },
        };
        let mut t = Box::new(Nips2013Trainer::zeroed(cfg));
        assert_eq!(t.init(0, 0), Err(NetError::BadActionCount(0)));
        assert_eq!(t.init(0, 19), Err(NetError::BadActionCount(19)));
        t.init(0, 3).unwrap();
        let mut data = OwnedBatch::new(2, 3, 1);
        data.a[1] = 3;
        assert_eq!(
            t.update(&data.batch()),
            Err(NetError::BadAction {
                index: 1,
                action: 3
            })
        );
        data.a[1] = 0;
        data.s.pop();
        assert_eq!(
            t.update(&data.batch()),
            Err(NetError::BadStatesLength(2 * STATE_LEN - 1))
        );
        let data = OwnedBatch::new(2, 3, 1);
        let l0 = t.update(&data.batch()).unwrap();
        assert!(l0.is_finite());
        let t = &mut *t;
        assert_eq!(
            t.workspace
                .td_gradient(&t.online, &t.target, &data.batch(), 1..3, &t.config.td),
            Err(NetError::BadRange)
        );
    });
}

#[test]
fn documented_sizes() {
    // The numbers in the module docs.
    use core::mem::size_of;
    assert_eq!(Nips2013::PARAMS, 680_770);
    assert_eq!(Nature2015::PARAMS, 1_693_362);
    if size_of::<usize>() == 8 {
        assert_eq!(size_of::<Nips2013Trainer>(), 36_470_696);
        assert_eq!(size_of::<Nips2013Workspace>(), 25_578_312);
        assert_eq!(size_of::<Nips2013F32Workspace>(), 7_718_216);
        assert_eq!(size_of::<Nature2015Trainer>(), 76_399_976);
        assert_eq!(size_of::<Nature2015Workspace>(), 49_306_120);
        assert_eq!(size_of::<Nature2015F32Workspace>(), 15_713_544);
    }
}

#[test]
fn moments_of_a_zero_gradient_never_become_subnormal() {
    let rules = [
        Optimizer::RmsProp {
            lr: 2.5e-4,
            alpha: 0.95,
            eps: 0.01,
            centered: false,
        },
        Optimizer::RmsProp {
            lr: 2.5e-4,
            alpha: 0.95,
            eps: 0.01,
            centered: true,
        },
        Optimizer::DeepMindRmsProp {
            lr: 2.5e-4,
            decay: 0.95,
            eps: 0.01,
        },
        Optimizer::LasagneRmsProp {
            lr: 2e-4,
            rho: 0.99,
            eps: 4e-6,
        },
        Optimizer::Adam {
            lr: 1e-4,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        },
    ];
    for rule in rules {
        // Lane 0 decays from just above the smallest normal; lane 1 from a normal
        // value far above it; the 5th element takes the scalar tail.
        let n = 5;
        let mut p = std::vec![0.5f32; n];
        let g = std::vec![0.0f32; n];
        let mut m = std::vec![f32::MIN_POSITIVE * 1.01; n];
        let mut v = m.clone();
        m[1] = 1e-3;
        v[1] = 1e-3;
        for step in 1..=200_000 {
            rule.step(&mut p, &g, &mut m, &mut v, step);
            for x in m.iter().chain(&v) {
                assert!(!x.is_subnormal(), "{rule:?} step {step}: moment {x:e}");
            }
        }
        // Uncentered and Lasagne's RMSProp have no first moment and leave `m` alone.
        let uses_m = !matches!(
            rule,
            Optimizer::RmsProp {
                centered: false,
                ..
            } | Optimizer::LasagneRmsProp { .. }
        );
        assert!(v.iter().all(|&x| x == 0.0), "{rule:?}: {v:?}");
        assert!(!uses_m || m.iter().all(|&x| x == 0.0), "{rule:?}: {m:?}");
    }
}

/// Threads for the tests: one scoped thread per extra worker, per job.
struct Scoped(usize);

impl Parallel for Scoped {
    fn threads(&self) -> usize {
        self.0
    }
    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        std::thread::scope(|s| {
            for t in 1..self.0 {
                s.spawn(move || job(t));
            }
            job(0);
        });
    }
}

/// Losses, online parameters and first moments after two updates on `n` samples in
/// `precision` on `threads` threads (none set for 1), and the Q-values after them.
fn two_updates<A: Arch, const P: usize, const S: usize>(
    precision: Precision,
    threads: usize,
    n: usize,
) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>) {
    let data = OwnedBatch::new(n, 6, 5);
    let config = TrainConfig {
        td: TdConfig {
            gamma: 0.99,
            loss: Loss::Huber,
            target: TargetMode::Double,
        },
        optimizer: Optimizer::Adam {
            lr: 1e-4,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        },
    };
    let mut t = crate::util::in_place::boxed::<Trainer<A, P, S>>(config);
    t.init(3, 6).unwrap();
    t.workspace.set_precision(precision).unwrap();
    if threads > 1 {
        t.workspace
            .set_parallel(std::boxed::Box::leak(std::boxed::Box::new(Scoped(threads))));
    }
    let losses: Vec<f32> = (0..2).map(|_| t.update(&data.batch()).unwrap()).collect();
    let mut q = std::vec![0.0f32; n * 6];
    t.workspace.q_values(&t.online, &data.s, &mut q).unwrap();
    (losses, t.online.flat().to_vec(), t.m.to_vec(), q)
}

/// f32 on several threads splits each layer's products, never a sum: the same bits as
/// one thread, with more threads than lanes too, and on a minibatch that does not split
/// evenly.
fn f32_same_bits_on_any_number_of_threads<A: Arch, const P: usize, const S: usize>() {
    for n in [32, 5] {
        let one = two_updates::<A, P, S>(Precision::F32, 1, n);
        assert!(one.0.iter().all(|l| l.is_finite()) && one.0[0] != one.0[1]);
        for threads in [2, 3, 5] {
            let many = two_updates::<A, P, S>(Precision::F32, threads, n);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let what = |w| std::format!("{} {w}, {n} samples, {threads} threads", A::NAME);
            assert_eq!(bits(&one.0), bits(&many.0), "{}", what("losses"));
            assert!(bits(&one.1) == bits(&many.1), "{}", what("parameters"));
            assert!(bits(&one.2) == bits(&many.2), "{}", what("moments"));
            assert!(bits(&one.3) == bits(&many.3), "{}", what("Q-values"));
        }
    }
}

#[test]
fn f32_updates_give_the_same_bits_on_any_number_of_threads() {
    big(|| {
        f32_same_bits_on_any_number_of_threads::<
            Nips2013,
            { Nips2013::PARAMS },
            { Nips2013::SCRATCH_F32 },
        >();
        f32_same_bits_on_any_number_of_threads::<
            Nature2015,
            { Nature2015::PARAMS },
            { Nature2015::SCRATCH_F32 },
        >();
    });
}

#[test]
fn bf16_updates_give_the_same_bits_on_any_number_of_threads() {
    big(|| {
        let data = OwnedBatch::new(32, 6, 5);
        let config = TrainConfig {
            td: TdConfig {
                gamma: 0.99,
                loss: Loss::Huber,
                target: TargetMode::Separate,
            },
            optimizer: Optimizer::Adam {
                lr: 1e-4,
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-8,
            },
        };
        let run = |threads: usize| {
            let mut t = std::boxed::Box::new(Nature2015Trainer::zeroed(config));
            t.init(3, 6).unwrap();
            t.workspace.set_precision(Precision::Bf16).unwrap();
            if threads > 1 {
                t.workspace
                    .set_parallel(std::boxed::Box::leak(std::boxed::Box::new(Scoped(threads))));
            }
            let losses: std::vec::Vec<f32> =
                (0..2).map(|_| t.update(&data.batch()).unwrap()).collect();
            (losses, t.online.flat().to_vec(), t.m.to_vec())
        };
        let one = run(1);
        for threads in [2, 3] {
            let many = run(threads);
            assert_eq!(one.0, many.0, "losses with {threads} threads");
            assert!(
                one.1 == many.1 && one.2 == many.2,
                "parameters with {threads} threads"
            );
        }
        assert!(one.0.iter().all(|l| l.is_finite()));
    });
}

#[test]
fn an_f32_workspace_refuses_bf16() {
    big(|| {
        let mut ws = std::boxed::Box::new(Nips2013F32Workspace::zeroed());
        assert_eq!(
            ws.set_precision(Precision::Bf16),
            Err(NetError::NoRoomForBf16)
        );
        assert_eq!(ws.set_precision(Precision::F32), Ok(()));
    });
}

#[test]
fn lasagne_rmsprop_is_its_definition() {
    // `lasagne.updates.rmsprop` in f32, element by element: the vectorized chunks and the
    // scalar tail (37 = 2 * 16 + 5) give exactly these values.
    let (lr, rho, eps) = (2e-4f32, 0.99f32, 4e-6f32);
    let opt = Optimizer::LasagneRmsProp { lr, rho, eps };
    let mut seed = 11u64;
    let mut r = || (xorshift(&mut seed) >> 40) as f32 / (1u64 << 24) as f32 - 0.5;
    let n = 37;
    let mut p: Vec<f32> = (0..n).map(|_| r()).collect();
    let mut v: Vec<f32> = (0..n).map(|_| r().abs() * 1e-3).collect();
    let mut m = std::vec![0.0f32; n];
    let (mut p_ref, mut v_ref) = (p.clone(), v.clone());
    for step in 1..=5 {
        let g: Vec<f32> = (0..n).map(|_| r() * 1e-2).collect();
        opt.step(&mut p, &g, &mut m, &mut v, step);
        for i in 0..n {
            v_ref[i] = rho * v_ref[i] + (1.0 - rho) * (g[i] * g[i]);
            p_ref[i] -= lr * g[i] / libm::sqrtf(v_ref[i] + eps);
        }
        assert_eq!(p, p_ref, "parameters after step {step}");
        assert_eq!(v, v_ref, "second moments after step {step}");
    }
    assert!(m.iter().all(|&x| x == 0.0));
}

#[test]
fn bf16_acting_sees_every_change_of_the_parameters() {
    big(|| {
        let mut p = Box::new(Nips2013Params::zeroed());
        p.init(5, 4).unwrap();
        let mut ws = Box::new(Nips2013Workspace::zeroed());
        ws.set_precision(Precision::Bf16).unwrap();
        let state: Vec<u8> = (0..STATE_LEN).map(|i| (i * 31 % 251) as u8).collect();
        ws.act(&p, &state).unwrap();
        let before: Vec<f32> = ws.last_q(0, 4).to_vec();
        // The cached bf16 weights are reused while nothing changes.
        ws.act(&p, &state).unwrap();
        assert_eq!(ws.last_q(0, 4), &before[..]);
        // A change through `flat_mut` (here the first output's bias) is seen at once.
        let out = Nips2013::LAYOUT.out();
        p.flat_mut()[out.b] += 1.0;
        ws.act(&p, &state).unwrap();
        assert!((ws.last_q(0, 4)[0] - (before[0] + 1.0)).abs() < 1e-5);
        assert_eq!(ws.last_q(0, 4)[1..], before[1..]);
        // So is a different network with the same address history, and a copy.
        let mut other = Box::new(Nips2013Params::zeroed());
        other.init(6, 4).unwrap();
        ws.act(&other, &state).unwrap();
        let theirs: Vec<f32> = ws.last_q(0, 4).to_vec();
        assert_ne!(theirs, before);
        p.copy_from(&other);
        ws.act(&p, &state).unwrap();
        assert_eq!(ws.last_q(0, 4), &theirs[..]);
        // Three networks in turn through the two weight sets: each sees its own.
        let mut third = Box::new(Nips2013Params::zeroed());
        third.init(7, 4).unwrap();
        let mut fresh = Box::new(Nips2013Workspace::zeroed());
        fresh.set_precision(Precision::Bf16).unwrap();
        fresh.act(&third, &state).unwrap();
        let thirds: Vec<f32> = fresh.last_q(0, 4).to_vec();
        for _ in 0..2 {
            for (net, want) in [(&other, &theirs), (&third, &thirds), (&p, &theirs)] {
                ws.act(net, &state).unwrap();
                assert_eq!(ws.last_q(0, 4), &want[..]);
            }
        }
    });
}

#[test]
fn a_nan_before_the_last_layer_makes_the_q_values_nan_as_in_pytorch() {
    big(|| {
        let state: Vec<u8> = (0..STATE_LEN).map(|i| (i * 31 % 251) as u8).collect();
        let layout = Nips2013::LAYOUT;
        // A NaN bias of the first conv and of the hidden layer: PyTorch's ReLU keeps
        // the NaN, so it reaches every Q-value (a ReLU that maps it to 0 gives finite,
        // wrong ones).
        for at in [layout.slots[0].b, layout.fc().b] {
            for precision in [Precision::F32, Precision::Bf16] {
                let mut p = Box::new(Nips2013Params::zeroed());
                p.init(5, 4).unwrap();
                p.flat_mut()[at] = f32::NAN;
                let mut ws = Box::new(Nips2013Workspace::zeroed());
                ws.set_precision(precision).unwrap();
                let mut q = [0.0f32; 4];
                ws.q_values(&p, &state, &mut q).unwrap();
                assert!(q.iter().all(|x| x.is_nan()), "{precision:?} {at}: {q:?}");
            }
        }
    });
}

#[test]
fn relu_keeps_nan_and_is_unchanged_on_finite_values() {
    let mut x = [
        f32::NAN,
        -1.0,
        -0.0,
        0.0,
        2.5,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ];
    layers::relu_forward(&mut x);
    assert!(x[0].is_nan());
    // -0 and +0 both give +0, as `x > 0 ? x : 0` did.
    let bits: Vec<u32> = x[1..].iter().map(|v| v.to_bits()).collect();
    let want: Vec<u32> = [0.0f32, 0.0, 0.0, 2.5, f32::INFINITY, 0.0]
        .iter()
        .map(|v| v.to_bits())
        .collect();
    assert_eq!(bits, want);
    assert!(layers::relu_passes(f32::NAN) && layers::relu_passes(1e-30));
    assert!(!layers::relu_passes(0.0) && !layers::relu_passes(-0.0));
}

#[test]
fn weights_with_a_nan_or_an_infinity_are_refused_naming_the_tensor() {
    big(|| {
        let layout = Nips2013::LAYOUT;
        for (at, bad, name, i) in [
            (layout.fc().w + 7, f32::NAN, "fc.weight", 7),
            (layout.slots[1].b + 2, f32::INFINITY, "conv2.bias", 2),
            (layout.out().w + 5, f32::NEG_INFINITY, "out.weight", 5),
        ] {
            let mut p = Box::new(Nips2013Params::zeroed());
            p.init(3, 4).unwrap();
            p.flat_mut()[at] = bad;
            let mut buf = std::vec![0u8; p.safetensors_len(Stored::F32)];
            p.save_safetensors(&mut buf, Stored::F32).unwrap();
            let mut q = Box::new(Nips2013Params::zeroed());
            q.init(4, 4).unwrap();
            let before = q.flat().to_vec();
            let e = q.load_safetensors(&buf).unwrap_err();
            assert_eq!(e, safetensors::Error::NonFinite(name, i), "{e}");
            assert!(std::format!("{e}").contains(name));
            assert_eq!(q.flat()[..], before[..], "the parameters were touched");
        }
    });
}

#[test]
fn non_finite_elements_are_found_from_their_bits_as_from_their_values() {
    let mut x = 0x5eed_u64;
    for (dtype, size) in [
        ("F32", 4usize),
        ("BF16", 2),
        ("F16", 2),
        ("F64", 8),
        ("I32", 4),
    ] {
        let mut found = 0;
        for trial in 0..300 {
            let n = 1 + trial % 40;
            let mut data: Vec<u8> = (0..n * size)
                .map(|_| (xorshift(&mut x) >> 56) as u8)
                .collect();
            // Some elements with every exponent bit set (an infinity or a NaN), some with
            // all but one (large but finite).
            if trial % 3 == 0 {
                let at = (xorshift(&mut x) as usize % n) * size;
                let top = &mut data[at + size - 2..at + size];
                let exponent: u16 = match dtype {
                    "F16" => 0x7c00,
                    "F64" => 0x7ff0,
                    _ => 0x7f80,
                };
                let mut v = u16::from_le_bytes([top[0], top[1]]) | exponent;
                if trial % 2 == 0 {
                    v &= !(exponent & exponent.wrapping_neg());
                }
                top.copy_from_slice(&v.to_le_bytes());
            }
            let header = std::format!(
                "{{\"t\":{{\"dtype\":\"{dtype}\",\"shape\":[{n}],\"data_offsets\":[0,{}]}}}}",
                data.len()
            );
            let mut file = (header.len() as u64).to_le_bytes().to_vec();
            file.extend_from_slice(header.as_bytes());
            file.extend_from_slice(&data);
            let st = safetensors::SafeTensors::parse(&file).unwrap();
            let t = st.tensor("t").unwrap();
            let by_value = (0..n).find(|&i| t.get_f64(i).is_some_and(|v| !(v as f32).is_finite()));
            assert_eq!(t.first_non_finite(), by_value, "{dtype} trial {trial}");
            found += usize::from(by_value.is_some());
        }
        // Both outcomes were seen for every float type; no integer is ever non-finite.
        if dtype == "I32" {
            assert_eq!(found, 0);
        } else {
            assert!((1..300).contains(&found), "{dtype}: {found} of 300");
        }
    }
}
