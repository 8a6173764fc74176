//! `std-host play`: an animated GIF of one epsilon-greedy game of a trained network, at
//! the game's frame rate, in ALE's RGB palette, with the score drawn under the screen
//! and, with `--values`, a strip plotting the predicted value `max_a Q(s, a)` over the
//! episode (the paper's Figure 3).
//!
//! The checkpoint is loaded and checked by `eval`'s code ([`crate::eval::load`]); the
//! game is the first game `eval` would play with the same seed. It is played twice: once
//! with the network (actions and values recorded), then again from the same seed with
//! the recorded actions while the frames are encoded, so that the value strip can span
//! the whole episode without holding every screen in memory.

use crate::args::parse_unit;
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::PathBuf;

use clap::Args;
use dqn_core::ale::screen::{NTSC_PALETTE, SCREEN_HEIGHT, SCREEN_RGB_BYTES, SCREEN_WIDTH};
use dqn_core::learn::agent::{Actor, EnvFactory, QPolicy, uniform};
use dqn_core::learn::net::Arch;
use dqn_core::learn::preprocess::PhiMode;
use dqn_core::learn::replay::below;
use rand_core::SeedableRng;
use rand_xorshift::XorShiftRng;

use crate::arch::{NetArch, with_arch};
use crate::error::{Error, Result};
use crate::eval::{self, EvalArgs, Loaded};
use crate::files::write_atomically;
use crate::font;
use crate::train::PhiArg;

#[derive(Args, Debug, Clone)]
pub struct PlayArgs {
    /// A checkpoint: its directory, its network.safetensors, a run directory (the newest
    /// of its latest checkpoint and final/), or a PyTorch safetensors state_dict of
    /// either network (a model `export` wrote plays with the game and the settings its
    /// entry in the manifest.json beside it records).
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// ROM file or game name (`catch` is built in) [default: the one the checkpoint was
    /// trained on, or the game a models manifest.json beside a safetensors file names].
    #[arg(long)]
    pub rom: Option<String>,
    /// As `eval --force-game`.
    #[arg(long)]
    pub force_game: bool,
    /// The GIF to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Epsilon of the epsilon-greedy policy.
    #[arg(long, default_value_t = 0.05, value_parser = parse_unit)]
    pub epsilon: f64,
    /// Seed (exploration, no-op starts, sticky actions), as `eval --seed`.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Stop the game after this many agent steps (keeps the GIF small).
    #[arg(long, default_value_t = 5000, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: u64,
    /// Plot the predicted value (max Q) over the episode in a strip under the screen.
    #[arg(long)]
    pub values: bool,
    #[arg(long, value_enum, help = crate::args::PRECISION_HELP)]
    pub precision: Option<crate::args::PrecisionArg>,
    /// Mode and difficulty [default: the checkpoint's, else the game's].
    #[command(flatten)]
    pub variant: crate::args::GameVariant,
    /// Pixel scale of the GIF (1: ALE's 160x210 screen).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub scale: u32,
    /// Network architecture, for a bare safetensors file [default: from the file's shapes].
    #[arg(long, value_enum)]
    pub arch: Option<NetArch>,
    /// Preprocessing [default: the checkpoint's, else the architecture's].
    #[arg(long, value_enum)]
    pub phi: Option<PhiArg>,
    /// Frames per agent step [default: the checkpoint's, else the preset's].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub frame_skip: Option<u32>,
    /// No-op starts 1..=N, N at most 10,000 [default: the checkpoint's, else the preset's].
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=crate::args::MAX_NOOP as i64))]
    pub noop_max: Option<u32>,
}

/// What a GIF shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaySummary {
    pub game: String,
    pub steps: u64,
    pub score: i64,
    /// The game ended (not cut by `--max-steps`).
    pub game_over: bool,
    /// GIF frames (one per agent step, plus the first screen).
    pub gif_frames: usize,
    pub width: usize,
    pub height: usize,
    pub frame_skip: u32,
    pub bytes: usize,
}

pub fn run(args: PlayArgs) -> Result<()> {
    let s = play(&args)?;
    println!(
        "{}: {} score {} in {} agent steps{}; {} frames {}x{}, {} bytes",
        args.out.display(),
        s.game,
        s.score,
        s.steps,
        if s.game_over {
            ""
        } else {
            " (cut at --max-steps)"
        },
        s.gif_frames,
        s.width,
        s.height,
        s.bytes
    );
    Ok(())
}

/// One recorded agent step.
struct Step {
    action: usize,
    reward: i32,
    frames: u32,
}

/// The recorded game: its steps and the value of every state, the first one and the
/// one after each step.
struct Episode {
    steps: Vec<Step>,
    values: Vec<f32>,
    game_over: bool,
}

/// Plays the game, renders it and writes the GIF atomically.
pub fn play(args: &PlayArgs) -> Result<PlaySummary> {
    let eval_args = EvalArgs {
        checkpoint: args.checkpoint.clone(),
        rom: args.rom.clone(),
        force_game: args.force_game,
        steps: None,
        episodes: None,
        epsilon: args.epsilon,
        seed: args.seed,
        arch: args.arch,
        phi: args.phi,
        frame_skip: args.frame_skip,
        noop_max: args.noop_max,
        sticky_actions: None,
        precision: args.precision,
        variant: args.variant,
        json: false,
    };
    let l = eval::load(&eval_args)?;
    let factory = l.factory()?;
    let episode = with_arch!(l.arch, record(&l, &factory, args))?;
    let (gif, width, height) = render(&l, &factory, args, &episode)?;
    write_atomically(&args.out, &gif).map_err(Error::io("write", &args.out))?;
    Ok(PlaySummary {
        game: l.game.name().to_string(),
        steps: episode.steps.len() as u64,
        score: episode.steps.iter().map(|s| i64::from(s.reward)).sum(),
        game_over: episode.game_over,
        gif_frames: episode.steps.len() + 1,
        width,
        height,
        frame_skip: l.frame_skip,
        bytes: gif.len(),
    })
}

/// A fresh actor at the start of the game `eval` would play first with `seed`.
fn start<'r>(
    factory: &EnvFactory<'r>,
    phi: PhiMode,
    frame_skip: u32,
    noop_max: u32,
    seed: u64,
) -> Result<(Actor<'r>, XorShiftRng)> {
    let mut rng = XorShiftRng::seed_from_u64(seed);
    let env = factory.build(seed)?;
    let mut actor = Actor::new(env, phi, frame_skip);
    actor.begin_episode(noop_max, &mut rng)?;
    Ok((actor, rng))
}

/// Plays the game with the network, recording actions, rewards and values. The random
/// draws are `agent::epsilon_greedy`'s, so the game is `eval`'s first.
fn record<A: Arch, const P: usize, const S: usize>(
    l: &Loaded,
    factory: &EnvFactory<'_>,
    args: &PlayArgs,
) -> Result<Episode> {
    let mut policy = eval::load_net::<A, P, S>(&l.net_bytes, &l.net_path, l.game, l.precision)?;
    let n = policy.n_actions() as u64;
    let (mut actor, mut rng) = start(factory, l.phi.mode(), l.frame_skip, l.noop_max, args.seed)?;
    let mut ep = Episode {
        steps: Vec::new(),
        values: Vec::new(),
        game_over: false,
    };
    loop {
        let (greedy, q) = policy.greedy(actor.state())?;
        ep.values.push(q);
        if ep.game_over || ep.steps.len() as u64 >= args.max_steps {
            break;
        }
        let action = if uniform(&mut rng) < args.epsilon {
            below(&mut rng, n) as usize
        } else {
            greedy
        };
        let out = actor.act(action);
        ep.steps.push(Step {
            action,
            reward: out.reward,
            frames: out.frames,
        });
        ep.game_over = out.game_over;
    }
    Ok(ep)
}

// Overlay colours: GIF palette slots after ALE's 128 colours.
const BAR: u8 = 128;
const TEXT: u8 = 129;
const CURVE: u8 = 130;
const MARKER: u8 = 131;
const AXIS: u8 = 132;
const STRIP: u8 = 133;
const OVERLAY: [u32; 6] = [0x181818, 0xffffff, 0xffc828, 0xff3c3c, 0x5a5a5a, 0x101020];

/// Text bar and value strip heights, in screen pixels.
const BAR_H: usize = 9;
const STRIP_H: usize = 56;

/// Maps ALE's RGB colours to GIF palette slots: its 128 colours (the even palette
/// entries), then the overlay colours.
struct Palette {
    rgb: Vec<u32>,
    slot: HashMap<u32, u8>,
}

impl Palette {
    fn new() -> Self {
        let mut rgb: Vec<u32> = NTSC_PALETTE.iter().step_by(2).copied().collect();
        rgb.extend(OVERLAY);
        let mut slot = HashMap::new();
        for (i, &c) in rgb.iter().enumerate().take(128) {
            slot.entry(c).or_insert(i as u8);
        }
        Palette { rgb, slot }
    }

    fn index(&mut self, c: u32) -> u8 {
        if let Some(&i) = self.slot.get(&c) {
            return i;
        }
        // Not one of the 128 (an odd palette index): the nearest colour, remembered.
        let d = |a: u32| {
            let f = |s: u32| ((a >> s) & 0xff) as i32 - ((c >> s) & 0xff) as i32;
            f(16).pow(2) + f(8).pow(2) + f(0).pow(2)
        };
        let i = (0..128).min_by_key(|&i| d(self.rgb[i])).unwrap_or(0) as u8;
        self.slot.insert(c, i);
        i
    }

    fn bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(768);
        for i in 0..256 {
            let c = self.rgb.get(i).copied().unwrap_or(0);
            out.extend([(c >> 16) as u8, (c >> 8) as u8, c as u8]);
        }
        out
    }
}

/// GIF delays in 1/100 s of each frame: frame `i` shows until step `i + 1` is played,
/// its emulator frames at 60 Hz, rounded on the running total so the GIF keeps the
/// game's pace; at least 2 (browsers slow smaller delays down), the last frame 1 s.
fn delays(steps: &[Step]) -> Vec<u16> {
    let mut out = Vec::with_capacity(steps.len() + 1);
    let (mut frames, mut shown) = (0u64, 0u64);
    for s in steps {
        frames += u64::from(s.frames);
        let t = (frames * 100 + 30) / 60;
        let d = t.saturating_sub(shown).max(2);
        shown += d;
        out.push(d.min(u64::from(u16::MAX)) as u16);
    }
    out.push(100);
    out
}

struct Canvas {
    w: usize,
    h: usize,
    px: Vec<u8>,
}

impl Canvas {
    fn set(&mut self, x: i64, y: i64, c: u8) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = c;
        }
    }

    fn fill(&mut self, x0: usize, y0: usize, w: usize, h: usize, c: u8) {
        for y in y0..(y0 + h).min(self.h) {
            for x in x0..(x0 + w).min(self.w) {
                self.px[y * self.w + x] = c;
            }
        }
    }

    fn text(&mut self, s: &str, x: i64, y: i64, scale: usize, c: u8) {
        font::draw(s, x, y, scale, |x, y| self.set(x, y, c));
    }

    fn line(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: u8) {
        let n = (x1 - x0).abs().max((y1 - y0).abs()).max(1);
        for i in 0..=n {
            self.set(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, c);
        }
    }
}

fn fmt_value(v: f32) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

/// Replays the recorded game from the same seed and encodes a frame after every step.
fn render(
    l: &Loaded,
    factory: &EnvFactory<'_>,
    args: &PlayArgs,
    ep: &Episode,
) -> Result<(Vec<u8>, usize, usize)> {
    let s = args.scale as usize;
    let w = SCREEN_WIDTH * s;
    let strip_h = if args.values { STRIP_H } else { 0 };
    let h = (SCREEN_HEIGHT + BAR_H + strip_h) * s;
    let mut canvas = Canvas {
        w,
        h,
        px: vec![BAR; w * h],
    };
    let mut palette = Palette::new();
    let (mut actor, _) = start(factory, l.phi.mode(), l.frame_skip, l.noop_max, args.seed)?;
    let delays = delays(&ep.steps);
    // The value strip's scale: the values' range, padded.
    let (lo, hi) = ep
        .values
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if hi - lo < 1e-6 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    };
    let strip_top = (SCREEN_HEIGHT + BAR_H) * s;
    let plot = (
        (2 * s) as i64,
        (strip_top + 9 * s) as i64,
        (w - 4 * s) as i64,
        ((strip_h.saturating_sub(11)) * s) as i64,
    );
    let point = |i: usize| -> (i64, i64) {
        let n = ep.values.len().saturating_sub(1).max(1) as i64;
        let v = ep.values.get(i).copied().unwrap_or(lo);
        let x = plot.0 + (plot.2 - 1) * i as i64 / n;
        let y = plot.1 + plot.3 - 1 - (((v - lo) / (hi - lo)) * (plot.3 - 1) as f32).round() as i64;
        (x, y)
    };
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, w as u16, h as u16, &palette.bytes())
            .map_err(Error::encode("the GIF"))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(Error::encode("the GIF"))?;
        let mut rgb = [0u8; SCREEN_RGB_BYTES];
        let mut score = 0i64;
        for (i, &delay) in delays.iter().enumerate() {
            if i > 0 {
                let st = &ep.steps[i - 1];
                let o = actor.act(st.action);
                if o.reward != st.reward {
                    return Err(Error::Encode {
                        what: "the GIF",
                        source: "the replayed game differs from the recorded one".into(),
                    });
                }
                score += i64::from(o.reward);
            }
            actor.env().screen_rgb(&mut rgb);
            for y in 0..SCREEN_HEIGHT {
                for x in 0..SCREEN_WIDTH {
                    let p = &rgb[(y * SCREEN_WIDTH + x) * 3..][..3];
                    let c = palette
                        .index(u32::from(p[0]) << 16 | u32::from(p[1]) << 8 | u32::from(p[2]));
                    for dy in 0..s {
                        let row = (y * s + dy) * w + x * s;
                        canvas.px[row..row + s].fill(c);
                    }
                }
            }
            canvas.fill(0, SCREEN_HEIGHT * s, w, BAR_H * s, BAR);
            let y = (SCREEN_HEIGHT * s + 2 * s) as i64;
            canvas.text(&format!("SCORE {score}"), (2 * s) as i64, y, s, TEXT);
            let step = format!("STEP {i}");
            canvas.text(
                &step,
                (w - 2 * s - font::text_width(&step, s)) as i64,
                y,
                s,
                TEXT,
            );
            if args.values {
                canvas.fill(0, strip_top, w, strip_h * s, STRIP);
                let v = ep.values.get(i).copied().unwrap_or(0.0);
                canvas.text(
                    &format!("MAX Q {}", fmt_value(v)),
                    (2 * s) as i64,
                    (strip_top + 2 * s) as i64,
                    s,
                    CURVE,
                );
                let range = format!("{} TO {}", fmt_value(lo), fmt_value(hi));
                canvas.text(
                    &range,
                    (w - 2 * s - font::text_width(&range, s)) as i64,
                    (strip_top + 2 * s) as i64,
                    s,
                    AXIS,
                );
                let (x0, y0) = (plot.0, plot.1 + plot.3);
                canvas.line((x0, y0), (x0 + plot.2 - 1, y0), AXIS);
                if lo < 0.0 && hi > 0.0 {
                    let zy = plot.1 + plot.3 - 1 - ((-lo / (hi - lo)) * (plot.3 - 1) as f32) as i64;
                    for x in (x0..x0 + plot.2).step_by(4) {
                        canvas.set(x, zy, AXIS);
                    }
                }
                for j in 1..=i {
                    canvas.line(point(j - 1), point(j), CURVE);
                }
                let (mx, my) = point(i);
                canvas.line((mx, plot.1), (mx, plot.1 + plot.3 - 1), AXIS);
                canvas.line(point(i.saturating_sub(1)), point(i), CURVE);
                for d in -(s as i64)..=s as i64 {
                    canvas.line((mx - s as i64, my + d), (mx + s as i64, my + d), MARKER);
                }
            }
            let f = gif::Frame {
                width: w as u16,
                height: h as u16,
                delay,
                buffer: Cow::Borrowed(&canvas.px[..]),
                ..gif::Frame::default()
            };
            enc.write_frame(&f).map_err(Error::encode("the GIF"))?;
        }
    }
    Ok((out, w, h))
}
