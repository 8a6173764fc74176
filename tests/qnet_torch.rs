//! Golden suite: the Q-network against PyTorch (fixtures from
//! `fixtures/torch/make_fixtures.py`).
//!
//! For both architectures and every GEMM kernel this CPU has: Q-values of the online and
//! target networks, loss and every gradient for squared error / Huber with online, target
//! and Double-DQN targets, and losses and parameters after 3 steps of RMSprop, centered
//! RMSprop, DeepMind's RMSProp and Adam. Then `infer`'s path (a PyTorch-written
//! safetensors file, states never seen) and bad files. Then the bf16 mode with every
//! bf16 kernel against PyTorch's `torch.autocast` (see [`run_arch_bf16`] for its bar). Prints, per tensor, the max
//! absolute and relative difference; an element passes when it is within 1e-5 absolute
//! or 1e-4 relative (the bar) and also within 1e-4 of the tensor's largest
//! magnitude (gradients are mostly far below 1e-5, where the absolute bar alone would
//! accept anything). The fixtures are committed: if they are missing the suite fails.

use dqn_core::learn::net::safetensors::{SafeTensors, TensorView};
use dqn_core::learn::net::*;
use std::path::Path;

const ABS: f64 = 1e-5;
const REL: f64 = 1e-4;

/// SplitMix64 outputs 1..=n of stream `seed`, as in the script.
fn splitmix(seed: u64, n: usize) -> impl Iterator<Item = u64> {
    (1..=n as u64).map(move |i| {
        let x = seed.wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let z = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        let z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    })
}

fn uniform(seed: u64, out: &mut [f32], bound: f32) {
    let n = out.len();
    for (x, h) in out.iter_mut().zip(splitmix(seed, n)) {
        let u = (h >> 40) as f32 * (1.0 / 16_777_216.0);
        *x = (2.0 * u - 1.0) * bound;
    }
}

fn states(seed: u64, n: usize) -> Vec<u8> {
    splitmix(seed, n * STATE_LEN)
        .map(|h| (h >> 56) as u8)
        .collect()
}

/// The script's `set_weights`: tensor `t` in state_dict order from stream `seed*100+t`.
fn set_weights<A: Arch, const P: usize>(p: &mut Params<A, P>, seed: u64, n_actions: usize) {
    p.init(0, n_actions).unwrap();
    let specs = p.specs();
    for (t, s) in specs.iter().enumerate() {
        let fan_in = if s.rank == 1 {
            specs[t - 1].len / s.len
        } else {
            s.len / s.shape[0]
        };
        let bound = 1.0 / (fan_in as f32).sqrt();
        uniform(seed * 100 + t as u64, s.of_mut(p.flat_mut()), bound);
    }
}

#[derive(Default)]
struct Report {
    rows: Vec<String>,
    failures: Vec<String>,
    verbose: bool,
}

impl Report {
    /// Compares `got` with `want` (whole, or at `idx` when given) and records a row.
    fn compare(&mut self, label: &str, got: &[f32], want: &TensorView, idx: Option<&TensorView>) {
        let n = want.numel();
        let scale = (0..n).fold(0.0f64, |m, k| m.max(want.get_f64(k).unwrap().abs()));
        let (mut max_abs, mut max_rel, mut bad, mut first) = (0.0f64, 0.0f64, 0usize, None);
        for k in 0..n {
            let i = match idx {
                Some(ix) => ix.get_f64(k).unwrap() as usize,
                None => k,
            };
            let w = want.get_f64(k).unwrap();
            let g = match got.get(i) {
                Some(&g) => g as f64,
                None => {
                    self.failures
                        .push(format!("{label}: index {i} out of range"));
                    return;
                }
            };
            let d = (g - w).abs();
            let rel = d / w.abs().max(1e-30);
            max_abs = max_abs.max(d);
            if w.abs() >= 1e-3 * scale {
                max_rel = max_rel.max(rel);
            }
            // The bar, plus one that scales with the tensor: gradients are often
            // far below 1e-5, where the absolute bar alone would accept anything.
            let ok = (d <= ABS || rel <= REL) && d <= REL * scale;
            if !ok {
                bad += 1;
                first.get_or_insert((i, g, w));
            }
        }
        let len = if idx.is_some() { got.len() } else { n };
        let what = if idx.is_some() {
            format!("{n} of {len}")
        } else {
            format!("{n}")
        };
        let status = if bad == 0 { "ok" } else { "FAIL" };
        if self.verbose || bad > 0 {
            self.rows.push(format!(
                "{label:<52} {what:>16} {max_abs:>11.3e} {max_rel:>11.3e}  {status}"
            ));
        }
        if let Some((i, g, w)) = first {
            self.failures.push(format!(
                "{label}: {bad} elements off; first at {i}: got {g:e}, want {w:e}"
            ));
        }
    }

    /// See [`run_arch_bf16`]: `got` against the f32 result `exact`, with a bar three
    /// times autocast's (`auto`) deviation from it.
    fn compare_to_autocast(
        &mut self,
        label: &str,
        got: &[f32],
        exact: &TensorView,
        auto: &TensorView,
        idx: Option<&TensorView>,
    ) {
        let n = exact.numel();
        let (mut ours, mut theirs, mut scale) = (0.0f64, 0.0f64, 0.0f64);
        let (mut ours_sq, mut theirs_sq) = (0.0f64, 0.0f64);
        for k in 0..n {
            let i = idx.map_or(k, |ix| ix.get_f64(k).unwrap() as usize);
            let w = exact.get_f64(k).unwrap();
            let (d_ours, d_theirs) = (
                (f64::from(got[i]) - w).abs(),
                (auto.get_f64(k).unwrap() - w).abs(),
            );
            ours = ours.max(d_ours);
            theirs = theirs.max(d_theirs);
            ours_sq += d_ours * d_ours;
            theirs_sq += d_theirs * d_theirs;
            scale = scale.max(w.abs());
        }
        let (stat, ok) = if n >= 64 {
            let (o, t) = ((ours_sq / n as f64).sqrt(), (theirs_sq / n as f64).sqrt());
            ((o, t, "rms"), o <= 3.0 * t)
        } else {
            ((ours, theirs, "max"), ours <= 3.0 * theirs + scale / 256.0)
        };
        let (ours, theirs, what) = stat;
        let ok = ok && ours.is_finite();
        self.rows.push(format!(
            "{label:<60} {what} ours {ours:>10.3e} autocast {theirs:>10.3e}  {}",
            if ok { "ok" } else { "FAIL" }
        ));
        if !ok {
            self.failures.push(format!(
                "{label}: {what} deviation from f32 {ours:e} is over the bar (autocast's {theirs:e})"
            ));
        }
    }

    /// Full-tensor sums of a sampled tensor: sum and sum of |x|, within REL of sum |x|.
    fn compare_sums(&mut self, label: &str, got: &[f32], want: &TensorView) {
        let s: f64 = got.iter().map(|&x| x as f64).sum();
        let a: f64 = got.iter().map(|&x| (x as f64).abs()).sum();
        let (ws, wa) = (want.get_f64(0).unwrap(), want.get_f64(1).unwrap());
        let tol = REL * wa + 1e-6;
        if (s - ws).abs() > tol || (a - wa).abs() > tol {
            self.failures.push(format!(
                "{label}: full-tensor sums ({s:e}, {a:e}) vs PyTorch ({ws:e}, {wa:e})"
            ));
        }
    }
}

/// The fixture minibatch's actions, rewards and terminal flags (`b` samples).
fn minibatch_fields(st: &SafeTensors, b: usize) -> (Vec<u8>, Vec<f32>, Vec<bool>) {
    let field = |key: &str| -> Vec<f64> {
        let t = get(st, key);
        (0..b).map(|i| t.get_f64(i).unwrap()).collect()
    };
    (
        field("actions").iter().map(|&a| a as u8).collect(),
        field("rewards").iter().map(|&r| r as f32).collect(),
        field("terminals").iter().map(|&t| t != 0.0).collect(),
    )
}

fn get<'a>(st: &SafeTensors<'a>, key: &str) -> TensorView<'a> {
    match st.find(key) {
        Ok(Some(t)) => t,
        other => panic!("fixture tensor `{key}` unreadable: {other:?}"),
    }
}

/// Compares a flat buffer (gradients or parameters) tensor by tensor with `prefix.name`.
fn compare_flat<A: Arch>(
    rep: &mut Report,
    st: &SafeTensors,
    label: &str,
    prefix: &str,
    flat: &[f32],
    n_actions: usize,
) {
    for s in &tensor_specs::<A>(n_actions) {
        let key = format!("{prefix}.{}", s.name);
        let want = get(st, &key);
        let got = s.of(flat);
        let l = format!("{label} {}", s.name);
        match st.find(&format!("idx.{}", s.name)).unwrap() {
            Some(idx) if want.numel() != got.len() => {
                rep.compare(&l, got, &want, Some(&idx));
                rep.compare_sums(&l, got, &get(st, &format!("{key}.sum")));
            }
            _ => rep.compare(&l, got, &want, None),
        }
    }
}

const CASES: [(&str, Loss, TargetMode); 3] = [
    ("mse_online", Loss::Squared, TargetMode::Online),
    ("huber_target", Loss::Huber, TargetMode::Separate),
    ("huber_double", Loss::Huber, TargetMode::Double),
];

fn optimizers() -> [(&'static str, &'static str, Optimizer); 4] {
    [
        (
            "rmsprop",
            "mse_online",
            Optimizer::RmsProp {
                lr: 2.5e-4,
                alpha: 0.95,
                eps: 0.01,
                centered: false,
            },
        ),
        (
            "rmsprop_centered",
            "huber_target",
            Optimizer::RmsProp {
                lr: 2.5e-4,
                alpha: 0.95,
                eps: 0.01,
                centered: true,
            },
        ),
        (
            "deepmind_rmsprop",
            "huber_target",
            Optimizer::DeepMindRmsProp {
                lr: 2.5e-4,
                decay: 0.95,
                eps: 0.01,
            },
        ),
        (
            "adam",
            "huber_double",
            Optimizer::Adam {
                lr: 1e-4,
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-8,
            },
        ),
    ]
}

fn run_arch<A: Arch, const P: usize, const S: usize>(dir: &Path, rep: &mut Report) {
    let path = dir.join(format!("{}.safetensors", A::NAME));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let st = SafeTensors::parse(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let cfg = get(&st, "config");
    let (seed, n_actions, b) = (
        cfg.get_f64(0).unwrap() as u64,
        cfg.get_f64(1).unwrap() as usize,
        cfg.get_f64(2).unwrap() as usize,
    );
    let mut online = Box::new(Params::<A, P>::zeroed());
    let mut target = Box::new(Params::<A, P>::zeroed());
    set_weights(&mut online, seed, n_actions);
    set_weights(&mut target, seed + 1, n_actions);
    let s = states(seed * 10 + 1, b);
    let s2 = states(seed * 10 + 2, b);
    // The generators agree with the script's.
    let wh = get(&st, "check.weights_head");
    let sh = get(&st, "check.states_head");
    for (i, &w) in online.flat()[..16].iter().enumerate() {
        assert_eq!(w as f64, wh.get_f64(i).unwrap(), "weight generator differs");
    }
    for (i, &x) in s[..64].iter().enumerate() {
        assert_eq!(x as f64, sh.get_f64(i).unwrap(), "state generator differs");
    }
    let (actions, rewards, terminals) = minibatch_fields(&st, b);
    let batch = Batch {
        states: &s,
        actions: &actions,
        rewards: &rewards,
        terminals: &terminals,
        next_states: &s2,
    };

    let best = Kernel::detect();
    for kern in Kernel::available() {
        rep.verbose = kern == best;
        let tag = format!("{} {:<8}", A::NAME, kern.name());
        let mut ws = Box::new(Workspace::<A, P, S>::zeroed());
        ws.set_kernel(kern);
        let mut q = vec![0.0f32; b * n_actions];
        for (key, net, input) in [
            ("q", &online, &s),
            ("q_next_online", &online, &s2),
            ("q_next_target", &target, &s2),
        ] {
            ws.q_values(net, input, &mut q).unwrap();
            rep.compare(&format!("{tag} {key}"), &q, &get(&st, key), None);
        }
        for (case, loss, mode) in CASES {
            let td = TdConfig {
                gamma: 0.99,
                loss,
                target: mode,
            };
            let l = ws.td_gradient(&online, &target, &batch, 0..b, &td).unwrap();
            let label = format!("{tag} {case}");
            rep.compare(
                &format!("{label} loss"),
                &[l],
                &get(&st, &format!("{case}.loss")),
                None,
            );
            compare_flat::<A>(
                rep,
                &st,
                &format!("{label} grad"),
                &format!("{case}.grad"),
                &ws.grads,
                n_actions,
            );
            // The same gradient from two slices summed in order (the threaded path).
            let mut ws2 = Box::new(Workspace::<A, P, S>::zeroed());
            ws2.set_kernel(kern);
            let l0 = ws.td_gradient(&online, &target, &batch, 0..3, &td).unwrap();
            let l1 = ws2
                .td_gradient(&online, &target, &batch, 3..b, &td)
                .unwrap();
            for (x, y) in ws.grads.iter_mut().zip(ws2.grads.iter()) {
                *x += *y;
            }
            rep.compare(
                &format!("{label} loss (2 slices)"),
                &[l0 + l1],
                &get(&st, &format!("{case}.loss")),
                None,
            );
            compare_flat::<A>(
                rep,
                &st,
                &format!("{label} grad (2 slices)"),
                &format!("{case}.grad"),
                &ws.grads,
                n_actions,
            );
        }
        for (name, case, opt) in optimizers() {
            let (_, loss, mode) = CASES.iter().find(|c| c.0 == case).copied().unwrap();
            let mut tr = Box::new(Trainer::<A, P, S>::zeroed(TrainConfig {
                td: TdConfig {
                    gamma: 0.99,
                    loss,
                    target: mode,
                },
                optimizer: opt,
            }));
            tr.init(0, n_actions).unwrap();
            tr.online.copy_from(&online);
            tr.target.copy_from(&target);
            tr.workspace.set_kernel(kern);
            let mut losses = Vec::new();
            for _ in 0..3 {
                losses.push(tr.update(&batch).unwrap());
            }
            let label = format!("{tag} {name}");
            rep.compare(
                &format!("{label} loss x3"),
                &losses,
                &get(&st, &format!("{name}.loss")),
                None,
            );
            compare_flat::<A>(
                rep,
                &st,
                &format!("{label} param"),
                &format!("{name}.param"),
                tr.online.flat(),
                n_actions,
            );
        }
        if !rep.verbose {
            rep.rows.push(format!(
                "{tag} (all Q / loss / gradient / optimizer tensors compared; rows only on failure)"
            ));
        }
    }
}

/// Every tensor the suite compares, computed by one workspace set-up: `(fixture key,
/// values)`, the gradient and parameter buffers as whole flat buffers under their
/// prefix.
fn outputs<A: Arch, const P: usize, const S: usize>(
    setup: &dyn Fn(&mut Workspace<A, P, S>),
    online: &Params<A, P>,
    target: &Params<A, P>,
    batch: &Batch<'_>,
    s: &[u8],
    s2: &[u8],
) -> Vec<(String, Vec<f32>)> {
    let (b, n_actions) = (batch.actions.len(), online.n_actions());
    let mut out = Vec::new();
    let mut ws = Box::new(Workspace::<A, P, S>::zeroed());
    setup(&mut ws);
    for (key, net, input) in [
        ("q", online, s),
        ("q_next_online", online, s2),
        ("q_next_target", target, s2),
    ] {
        let mut q = vec![0.0f32; b * n_actions];
        ws.q_values(net, input, &mut q).unwrap();
        out.push((key.to_string(), q));
    }
    for (case, loss, mode) in CASES {
        let td = TdConfig {
            gamma: 0.99,
            loss,
            target: mode,
        };
        let l = ws.td_gradient(online, target, batch, 0..b, &td).unwrap();
        out.push((format!("{case}.loss"), vec![l]));
        out.push((format!("{case}.grad"), ws.grads.to_vec()));
    }
    for (name, case, opt) in optimizers() {
        let (_, loss, mode) = CASES.iter().find(|c| c.0 == case).copied().unwrap();
        let td = TdConfig {
            gamma: 0.99,
            loss,
            target: mode,
        };
        let mut tr = Box::new(Trainer::<A, P, S>::zeroed(TrainConfig {
            td,
            optimizer: opt,
        }));
        tr.init(0, n_actions).unwrap();
        tr.online.copy_from(online);
        tr.target.copy_from(target);
        setup(&mut tr.workspace);
        let losses: Vec<f32> = (0..3).map(|_| tr.update(batch).unwrap()).collect();
        out.push((format!("{name}.loss"), losses));
        out.push((format!("{name}.param"), tr.online.flat().to_vec()));
    }
    out
}

/// The bf16 mode against PyTorch's autocast. Both round the same operands but add in
/// different orders (and autocast also rounds each layer's output), and a ReLU whose
/// input lies within rounding of zero may switch, so results differ by far more than f32
/// rounding and neither is "the" answer. The bar is derived from PyTorch itself: per
/// tensor, our deviation from the f32 result must be at most three times autocast's own
/// deviation from it — the bf16 mode is as accurate as PyTorch's, up to a factor 3
/// (observed: 0.5-1.4 on Q-values and gradients, up to 2.5 on Adam's parameters,
/// whose first steps move each weight by about `lr` times the sign of its gradient, so
/// that a near-zero gradient's sign decides a whole step). Deviation is the root mean square over the tensor's elements; a tensor of fewer
/// than 64 elements (losses, biases) has too few for a stable mean, so there the largest
/// deviation is compared, with an allowance of one bf16 rounding (2^-8) of the tensor's
/// largest magnitude: a single near-zero gradient whose sign differs moves an Adam
/// parameter by a whole step.
fn run_arch_bf16<A: Arch, const P: usize, const S: usize>(dir: &Path, rep: &mut Report) {
    let read = |name: String| {
        let path = dir.join(&name);
        std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    };
    let (f32_bytes, bf16_bytes) = (
        read(format!("{}.safetensors", A::NAME)),
        read(format!("{}.bf16.safetensors", A::NAME)),
    );
    let exact = SafeTensors::parse(&f32_bytes).unwrap();
    let auto = SafeTensors::parse(&bf16_bytes).unwrap();
    let cfg = get(&exact, "config");
    let (seed, n_actions, b) = (
        cfg.get_f64(0).unwrap() as u64,
        cfg.get_f64(1).unwrap() as usize,
        cfg.get_f64(2).unwrap() as usize,
    );
    let mut online = Box::new(Params::<A, P>::zeroed());
    let mut target = Box::new(Params::<A, P>::zeroed());
    set_weights(&mut online, seed, n_actions);
    set_weights(&mut target, seed + 1, n_actions);
    let (s, s2) = (states(seed * 10 + 1, b), states(seed * 10 + 2, b));
    let (actions, rewards, terminals) = minibatch_fields(&exact, b);
    let batch = Batch {
        states: &s,
        actions: &actions,
        rewards: &rewards,
        terminals: &terminals,
        next_states: &s2,
    };
    let specs = tensor_specs::<A>(n_actions);
    for kern in Bf16Kernel::available(dqn_tests::amx_permitted()) {
        let setup = move |ws: &mut Workspace<A, P, S>| {
            ws.set_precision(Precision::Bf16).unwrap();
            ws.set_bf16_kernel(kern);
        };
        let tag = format!("{} bf16 {:<10}", A::NAME, kern.name());
        for (key, got) in outputs::<A, P, S>(&setup, &online, &target, &batch, &s, &s2) {
            // One comparison per tensor: whole ones by key, flat buffers per parameter.
            let tensors: Vec<(String, &[f32])> =
                if key.ends_with(".grad") || key.ends_with(".param") {
                    specs
                        .iter()
                        .map(|t| (format!("{key}.{}", t.name), t.of(&got)))
                        .collect()
                } else {
                    vec![(key.clone(), &got[..])]
                };
            for (k, g) in tensors {
                let (w, a) = (get(&exact, &k), get(&auto, &k));
                let name = k.rsplit('.').take(2).collect::<Vec<_>>();
                let idx = if w.numel() != g.len() {
                    Some(get(&exact, &format!("idx.{}.{}", name[1], name[0])))
                } else {
                    None
                };
                rep.compare_to_autocast(&format!("{tag} {k}"), g, &w, &a, idx.as_ref());
            }
        }
    }
}

/// `std-host infer`'s path: a PyTorch-written state_dict, states the training fixtures
/// never used; then what bad files do.
fn run_infer(dir: &Path, rep: &mut Report) {
    let wpath = dir.join("infer_nips2013.safetensors");
    let bytes = std::fs::read(&wpath).unwrap_or_else(|e| panic!("{}: {e}", wpath.display()));
    let states = std::fs::read(dir.join("infer_states.u8")).expect("infer_states.u8");
    let q_bytes = std::fs::read(dir.join("infer_q.f32")).expect("infer_q.f32");
    let mut p = Box::new(Nips2013Params::zeroed());
    p.load_safetensors(&bytes).unwrap();
    let a = p.n_actions();
    let n = states.len() / STATE_LEN;
    assert_eq!(q_bytes.len(), n * a * 4, "infer_q.f32 has the wrong size");
    let mut ws = Box::new(Nips2013Workspace::zeroed());
    let mut q = vec![0.0f32; n * a];
    ws.q_values(&p, &states, &mut q).unwrap();
    // Present the raw f32 file as a tensor view for the comparison.
    let header = format!(
        "{{\"q\":{{\"dtype\":\"F32\",\"shape\":[{n},{a}],\"data_offsets\":[0,{}]}}}}",
        q_bytes.len()
    );
    let mut file = (header.len() as u64).to_le_bytes().to_vec();
    file.extend_from_slice(header.as_bytes());
    file.extend_from_slice(&q_bytes);
    let st = SafeTensors::parse(&file).unwrap();
    rep.verbose = true;
    rep.compare(
        "infer nips2013 (PyTorch state_dict, BF16)",
        &q,
        &get(&st, "q"),
        None,
    );
    // One state at a time (the acting path) gives the same values.
    let mut single = vec![0.0f32; n * a];
    for i in 0..n {
        ws.act(&p, &states[i * STATE_LEN..(i + 1) * STATE_LEN])
            .unwrap();
        single[i * a..(i + 1) * a].copy_from_slice(ws.last_q(0, a));
    }
    rep.compare(
        "infer nips2013 single-state forward",
        &single,
        &get(&st, "q"),
        None,
    );

    // Bad files are errors.
    let mut nat = Box::new(Nature2015Params::zeroed());
    assert!(
        nat.load_safetensors(&bytes).is_err(),
        "nips weights into nature"
    );
    for cut in [0, 7, 8, 100, bytes.len() / 2, bytes.len() - 1] {
        assert!(
            p.load_safetensors(&bytes[..cut]).is_err(),
            "truncated at {cut}"
        );
    }
    let bad = bytes
        .iter()
        .map(|&c| if c == b'[' { b'{' } else { c })
        .collect::<Vec<_>>();
    assert!(p.load_safetensors(&bad).is_err(), "corrupt header");
    assert!(
        ws.q_values(&p, &states[1..], &mut q).is_err(),
        "odd states length"
    );
}

fn main() {
    let dir = match dqn_tests::data_path("qnet_torch", "QNET_TORCH_DIR", "fixtures/torch") {
        Some(d) => d,
        None => panic!("fixtures/torch is committed; its absence is a failure"),
    };
    let rep = std::thread::Builder::new()
        .stack_size(1 << 30)
        .spawn(move || {
            let mut rep = Report::default();
            run_arch::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>(&dir, &mut rep);
            run_arch::<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>(&dir, &mut rep);
            run_arch_bf16::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>(&dir, &mut rep);
            run_arch_bf16::<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>(
                &dir, &mut rep,
            );
            run_infer(&dir, &mut rep);
            rep
        })
        .unwrap()
        .join()
        .expect("qnet_torch panicked");
    println!(
        "{:<52} {:>16} {:>11} {:>11}",
        "tensor (kernel, case)", "elements", "max abs", "max rel"
    );
    println!(
        "(max rel over elements with |x| >= 1e-3 max|x|; an element passes within 1e-5 abs or \
         1e-4 rel, and within 1e-4 of the tensor's max |x|)"
    );
    for r in &rep.rows {
        println!("{r}");
    }
    if rep.failures.is_empty() {
        println!(
            "qnet_torch: all f32 tensors within {ABS:e} absolute or {REL:e} relative; all bf16 \
             tensors within 3x autocast's deviation from f32"
        );
    } else {
        for f in &rep.failures {
            eprintln!("FAIL {f}");
        }
        eprintln!("qnet_torch: {} failures", rep.failures.len());
        std::process::exit(1);
    }
}
