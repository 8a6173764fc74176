//! The page's module: one game two ways, and the network that plays it.
//!
//! - The *console* ([`console_open`] ... [`console_act`]): ALE's environment as
//!   `std-host record` runs it (sticky actions off, the given frame skip), driven by the
//!   keyboard one frame per animation frame, and by the browser test through the golden
//!   action sequences.
//! - The *agent* ([`agent_reset`], [`agent_step`]): the same game seen through the
//!   paper's phi with its frame skip, as `std-host eval` plays it: each step the network's
//!   Q-values of the stacked state, the epsilon-greedy action, the skipped frames.
//! - The *network* ([`net_load`], [`net_q`]): a PyTorch `state_dict` of the nips2013
//!   architecture (a `std-host train` checkpoint's `network.safetensors`, F32, F16 or
//!   BF16), and its Q-values of raw states for the fixture check.

use rand_core::SeedableRng;
use rand_xorshift::XorShiftRng;

use dqn_core::ale::action::Action;
use dqn_core::ale::env::{Config, Env};
use dqn_core::ale::screen::{NTSC_PALETTE, SCREEN_PIXELS};
use dqn_core::ale::{RAM_SIZE, Rom};
use dqn_core::emu::console::Console;
use dqn_core::learn::agent::{self, Actor, EnvFactory};
use dqn_core::learn::net::gemm::View;
use dqn_core::learn::net::{
    GemmScratch, Kernel, MAX_ACTIONS, MAX_BATCH, Nips2013F32Workspace, Nips2013Params,
};
use dqn_core::learn::preprocess::PhiMode;

use crate::glue::{Global, Once, UPLOAD, fail, open_rom};

static PARAMS: Once<Nips2013Params> = Once::new(Nips2013Params::zeroed());
static WORKSPACE: Once<Nips2013F32Workspace> = Once::new(Nips2013F32Workspace::zeroed());

/// Episodes are cut at ALE v5's 108,000 frames (30 minutes), as in training.
const MAX_EPISODE_FRAMES: u32 = 108_000;

struct Play {
    rom: Rom<'static>,
    console: Option<Env<Console<'static>>>,
    agent: Option<Actor<'static>>,
    rng: XorShiftRng,
    params: &'static mut Nips2013Params,
    workspace: &'static mut Nips2013F32Workspace,
    has_network: bool,
    /// The last Q-values: of the agent's step, or of [`net_q`]'s states `[n, A]`.
    q: [f32; MAX_BATCH * MAX_ACTIONS],
    rgba: [u32; SCREEN_PIXELS],
}

static PLAY: Global<Option<Play>> = Global::new(None);

/// Runs `f` on the opened game; -1 (with the error text) before [`open`].
fn with_play(f: impl FnOnce(&mut Play) -> i32) -> i32 {
    PLAY.with(|p| match p {
        Some(p) => f(p),
        None => fail("no game: call open first"),
    })
}

/// Opens this instance's game: built-in Catch when `rom_len` is 0, else the uploaded
/// ROM named by the `name_len` bytes at `name_ptr`. Returns the size of the game's
/// minimal action set (the network's outputs), or -1.
#[unsafe(no_mangle)]
pub extern "C" fn open(rom_len: usize, name_len: usize) -> i32 {
    PLAY.with(|p| {
        if p.is_some() {
            return fail("this instance already has a game");
        }
        let rom = match open_rom(rom_len, name_len) {
            Ok(r) => r,
            Err(e) => return fail(e),
        };
        let (Some(params), Some(workspace)) = (PARAMS.take(), WORKSPACE.take()) else {
            return fail("the network buffers are taken");
        };
        *p = Some(Play {
            rom,
            console: None,
            agent: None,
            rng: XorShiftRng::seed_from_u64(0),
            params,
            workspace,
            has_network: false,
            q: [0.0; MAX_BATCH * MAX_ACTIONS],
            rgba: [0; SCREEN_PIXELS],
        });
        rom.game().spec().minimal_actions.len() as i32
    })
}

/// The game's ALE name, written to the name buffer; its length.
#[unsafe(no_mangle)]
pub extern "C" fn game_name() -> i32 {
    with_play(|p| {
        let name = p.rom.game().name().as_bytes();
        crate::glue::NAME.with(|n| {
            let len = name.len().min(n.len());
            n[..len].copy_from_slice(&name[..len]);
            len as i32
        })
    })
}

/// The ALE id (0..17) of minimal action `index`, or -1.
#[unsafe(no_mangle)]
pub extern "C" fn action_id(index: usize) -> i32 {
    with_play(|p| match p.rom.game().spec().minimal_actions.get(index) {
        Some(a) => i32::from(a.id()),
        None => fail("no such action"),
    })
}

/// A new console running the game, as `std-host record` builds it (frame skip
/// `frame_skip`, sticky actions off). `seed` 0 keeps the console's power-on generator as
/// record has it; another value reseeds it, so that each game differs.
#[unsafe(no_mangle)]
pub extern "C" fn console_open(frame_skip: u32, seed: u32) -> i32 {
    with_play(|p| {
        let config = Config {
            frame_skip,
            repeat_action_probability: 0.0,
            max_num_frames_per_episode: MAX_EPISODE_FRAMES,
            ..Config::default()
        };
        let console = p.rom.console().and_then(|mut c| {
            if seed != 0 {
                c.rng_mut().seed(seed);
            }
            Env::new(c, p.rom.game(), config).map_err(dqn_core::ale::LoadError::Env)
        });
        match console {
            Ok(env) => {
                p.console = Some(env);
                0
            }
            Err(e) => fail(e),
        }
    })
}

/// Plays ALE action `id` (0..17) for the frame skip; the reward.
#[unsafe(no_mangle)]
pub extern "C" fn console_act(id: u32) -> i32 {
    with_play(|p| {
        let Some(env) = &mut p.console else {
            return fail("no console: call console_open first");
        };
        let action = u8::try_from(id)
            .ok()
            .and_then(|id| Action::from_id(id).ok())
            .unwrap_or(Action::Noop);
        env.act(action)
    })
}

/// ALE's `reset_game` on the console.
#[unsafe(no_mangle)]
pub extern "C" fn console_reset() -> i32 {
    with_play(|p| match p.console.as_mut().map(Env::reset) {
        Some(Ok(())) => 0,
        Some(Err(e)) => fail(e),
        None => fail("no console"),
    })
}

/// Which environment a query reads: 0 the console, 1 the agent's.
fn env_of(p: &Play, which: u32) -> Option<&Env<Console<'static>>> {
    match which {
        0 => p.console.as_ref(),
        _ => p.agent.as_ref().map(Actor::env),
    }
}

/// `game_over()` (1 or 0) of environment `which`.
#[unsafe(no_mangle)]
pub extern "C" fn game_over(which: u32) -> i32 {
    with_play(|p| env_of(p, which).map_or(1, |e| i32::from(e.game_over())))
}

/// `lives()` of environment `which`.
#[unsafe(no_mangle)]
pub extern "C" fn lives(which: u32) -> i32 {
    with_play(|p| env_of(p, which).map_or(0, Env::lives))
}

/// `getEpisodeFrameNumber()` of environment `which`.
#[unsafe(no_mangle)]
pub extern "C" fn episode_frame(which: u32) -> i32 {
    with_play(|p| env_of(p, which).map_or(0, |e| e.episode_frame_number() as i32))
}

/// The screen of environment `which` as palette indices (210 x 160 bytes, `getScreen`).
#[unsafe(no_mangle)]
pub extern "C" fn screen_ptr(which: u32) -> *const u8 {
    PLAY.with(|p| {
        p.as_ref()
            .and_then(|p| env_of(p, which))
            .map_or(core::ptr::null(), |e| e.screen().as_ptr())
    })
}

/// The 128 RAM bytes of environment `which` (`getRAM`).
#[unsafe(no_mangle)]
pub extern "C" fn ram_ptr(which: u32) -> *const u8 {
    PLAY.with(|p| {
        p.as_ref()
            .and_then(|p| env_of(p, which))
            .map_or(core::ptr::null(), |e| e.ram().as_ptr())
    })
}

#[unsafe(no_mangle)]
pub extern "C" fn ram_len() -> usize {
    RAM_SIZE
}

/// The screen of environment `which` in RGBA for a canvas (ALE's NTSC palette); a
/// pointer to 210 x 160 little-endian `u32`s, valid until the next call.
#[unsafe(no_mangle)]
pub extern "C" fn screen_rgba(which: u32) -> *const u32 {
    PLAY.with(|p| {
        let Some(Play {
            console,
            agent,
            rgba,
            ..
        }) = p.as_mut()
        else {
            return core::ptr::null();
        };
        let env = match which {
            0 => console.as_ref(),
            _ => agent.as_ref().map(Actor::env),
        };
        let Some(env) = env else {
            return core::ptr::null();
        };
        for (px, &i) in rgba.iter_mut().zip(env.screen().iter()) {
            let c = NTSC_PALETTE[usize::from(i)];
            // 0xRRGGBB to the bytes R, G, B, A in memory.
            *px = 0xFF00_0000 | ((c & 0xFF) << 16) | (c & 0xFF00) | ((c >> 16) & 0xFF);
        }
        rgba.as_ptr()
    })
}

/// Loads `len` uploaded bytes of safetensors as the network (nips2013 layout); its
/// number of outputs (to play, the game's action count).
#[unsafe(no_mangle)]
pub extern "C" fn net_load(len: usize) -> i32 {
    with_play(|p| {
        let loaded = UPLOAD.with(|u| p.params.load_safetensors(&u[..len.min(u.len())]));
        p.has_network = loaded.is_ok();
        match loaded {
            Ok(()) => p.params.n_actions() as i32,
            Err(e) => fail(e),
        }
    })
}

/// Q-values of the `len` uploaded bytes as raw states `[n, 4, 84, 84]` (`n <= 32`) into
/// [`q_ptr`] `[n, A]`; `n`.
#[unsafe(no_mangle)]
pub extern "C" fn net_q(len: usize) -> i32 {
    with_play(|p| {
        if !p.has_network {
            return fail("no network loaded");
        }
        let (ws, params, q) = (&mut *p.workspace, &*p.params, &mut p.q);
        match UPLOAD.with(|u| ws.q_values(params, &u[..len.min(u.len())], q)) {
            Ok(n) => n as i32,
            Err(e) => fail(e),
        }
    })
}

/// The last Q-values (`f32`): the agent's step `[A]`, or [`net_q`]'s `[n, A]`.
#[unsafe(no_mangle)]
pub extern "C" fn q_ptr() -> *const f32 {
    PLAY.with(|p| p.as_ref().map_or(core::ptr::null(), |p| p.q.as_ptr()))
}

/// A new game for the network, as `std-host eval` plays it: the paper's phi and frame
/// skip, sticky actions off, a console seeded with `seed`. Returns the frames its start
/// took.
#[unsafe(no_mangle)]
pub extern "C" fn agent_reset(seed: u32) -> i32 {
    with_play(|p| {
        let config = agent::env_config(0.0, MAX_EPISODE_FRAMES);
        let built = EnvFactory::new(p.rom, config).and_then(|f| f.build(u64::from(seed)));
        let env = match built {
            Ok(env) => env,
            Err(e) => return fail(e),
        };
        let skip = agent::config::paper_frame_skip(p.rom.game());
        let mut actor = Actor::new(env, PhiMode::Nips2013, skip);
        p.rng = XorShiftRng::seed_from_u64(u64::from(seed));
        let frames = match actor.begin_episode(0, &mut p.rng) {
            Ok(f) => f as i32,
            Err(e) => return fail(e),
        };
        p.agent = Some(actor);
        frames
    })
}

/// One agent step: the network's Q-values of the state (into [`q_ptr`]), the action
/// epsilon-greedy in them with `epsilon` (the paper evaluates with 0.05), the frame skip
/// played. Returns the action's index in the minimal set; the step's reward is
/// [`agent_reward`].
#[unsafe(no_mangle)]
pub extern "C" fn agent_step(epsilon: f64) -> i32 {
    with_play(|p| {
        if !p.has_network {
            return fail("no network loaded");
        }
        let Some(actor) = &mut p.agent else {
            return fail("no agent game: call agent_reset first");
        };
        let (n, game) = (
            p.params.n_actions(),
            p.rom.game().spec().minimal_actions.len(),
        );
        if n != game {
            return fail(format_args!(
                "the network has {n} outputs, {} has {game} actions",
                p.rom.game()
            ));
        }
        if let Err(e) = p.workspace.q_values(p.params, actor.state(), &mut p.q[..n]) {
            return fail(e);
        }
        let action = if agent::uniform(&mut p.rng) < epsilon {
            dqn_core::learn::replay::below(&mut p.rng, n as u64) as usize
        } else {
            first_max(&p.q[..n])
        };
        let out = actor.act(action);
        REWARD.with(|r| *r = out.reward);
        action as i32
    })
}

static REWARD: Global<i32> = Global::new(0);

/// The reward of the last [`agent_step`].
#[unsafe(no_mangle)]
pub extern "C" fn agent_reward() -> i32 {
    REWARD.with(|r| *r)
}

/// Index of the first maximum (the network's greedy choice, as `Workspace::act`).
fn first_max(q: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in q.iter().enumerate() {
        if v > q[best] {
            best = i;
        }
    }
    best
}

/// The GEMM operands of [`gemm_kernels_agree`]: large enough for a product that crosses
/// every block boundary of the driver (`KC`, `MC`, `NC`).
const GEMM_A: usize = 100 * 300;
const GEMM_B: usize = 300 * 1030;
const GEMM_C: usize = 100 * 1030;
struct GemmOperands {
    a: [f32; GEMM_A],
    b: [f32; GEMM_B],
    /// `C` of the portable kernel, of the module's.
    c: [[f32; GEMM_C]; 2],
}
static GEMM: Once<GemmOperands> = Once::new(GemmOperands {
    a: [0.0; GEMM_A],
    b: [0.0; GEMM_B],
    c: [[0.0; GEMM_C]; 2],
});
static GEMM_SCRATCH: Once<GemmScratch> = Once::new(GemmScratch::new());

/// The GEMM kernel this module runs (`Kernel::detect`) against the portable one on the
/// network's shapes and ragged and block-crossing ones, every transposition of `A` and
/// `B`, accumulating or not, `C` row-major or transposed: the number of results that
/// differ in any bit (the simd128 kernel keeps the portable one's order of operations),
/// or -1. Once per instance.
#[unsafe(no_mangle)]
pub extern "C" fn gemm_kernels_agree() -> i32 {
    let (Some(GemmOperands { a, b, c }), Some(s)) = (GEMM.take(), GEMM_SCRATCH.take()) else {
        return fail("the GEMM buffers are taken");
    };
    let [c0, c1] = c;
    let mut x = 0x9e37_79b9_u32;
    for v in a.iter_mut().chain(b.iter_mut()) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        *v = (x >> 8) as f32 / (1u32 << 24) as f32 - 0.5;
    }
    let (portable, fast) = (Kernel::portable(), Kernel::detect());
    let mut differ = 0;
    // (m, n, k): conv1 and conv2 forward and weight gradient per sample, the fc layers
    // on a minibatch of 8 (forward, weight and input gradients), ragged and blocked.
    let shapes = [
        (16, 420, 64),
        (32, 90, 64),
        (16, 256, 400),
        (32, 256, 81),
        (96, 8, 300),
        (100, 300, 8),
        (8, 300, 100),
        (7, 13, 5),
        (33, 70, 300),
        (100, 1030, 300),
    ];
    for (m, n, k) in shapes {
        let (a, b) = (&a[..m * k], &b[..k * n]);
        for (ta, tb, acc, trans_c) in
            (0..16).map(|i| (i & 1 != 0, i & 2 != 0, i & 4 != 0, i & 8 != 0))
        {
            let av = if ta {
                View::trans(a, m)
            } else {
                View::rows(a, k)
            };
            let bv = if tb {
                View::trans(b, k)
            } else {
                View::rows(b, n)
            };
            let (rs, cs) = if trans_c { (1, m) } else { (n, 1) };
            for (kern, c) in [(portable, &mut *c0), (fast, &mut *c1)] {
                for (i, v) in c[..m * n].iter_mut().enumerate() {
                    *v = (i % 7) as f32 * 0.25;
                }
                kern.gemm(m, n, k, av, bv, &mut c[..m * n], rs, cs, acc, s);
            }
            differ += c0[..m * n]
                .iter()
                .zip(&c1[..m * n])
                .filter(|(p, f)| p.to_bits() != f.to_bits())
                .count();
        }
    }
    differ as i32
}

/// The name of the GEMM kernel this module runs (`portable`, `simd128`) into the name
/// buffer; its length.
#[unsafe(no_mangle)]
pub extern "C" fn gemm_kernel() -> i32 {
    let name = Kernel::detect().name().as_bytes();
    crate::glue::NAME.with(|n| {
        n[..name.len()].copy_from_slice(name);
    });
    name.len() as i32
}
