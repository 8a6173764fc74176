//! `std-host plot`: PNG plots of training runs from their `metrics.jsonl`, the paper's
//! Figure 2: the average reward per episode (the evaluation's mean score, and the
//! training episodes' return as a running mean) and the average max Q on the held-out
//! states, against agent steps. Several run directories share the plots, one colour
//! each, with a legend of their names in a strip above the panels (never over the data);
//! both panels span the same agent steps, and each names its y axis above it. Lines and
//! axes are drawn with `plotters`' bitmap
//! backend, text with the built-in bitmap font (no font library), and the PNG is
//! written atomically.

use std::fs;
use std::path::{Path, PathBuf};

use clap::Args;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::files::write_atomically;
use crate::font;
use crate::train::metrics::{self, name};

#[derive(Args, Debug, Clone)]
pub struct PlotArgs {
    /// Run directories (each with a `metrics.jsonl`), one line each.
    #[arg(required = true)]
    pub run_dirs: Vec<PathBuf>,
    /// The PNG to write [default: FIRST_RUN_DIR/plots.png].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Training episodes averaged for the running mean of their return.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..))]
    pub window: u32,
}

/// The series of one run's metrics, `(global_step, value)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunMetrics {
    pub name: String,
    pub episodic_return: Vec<(f64, f64)>,
    pub eval_mean_score: Vec<(f64, f64)>,
    pub eval_avg_max_q: Vec<(f64, f64)>,
}

/// Image size.
pub const WIDTH: u32 = 1000;
pub const HEIGHT: u32 = 800;

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

pub fn run(args: PlotArgs) -> Result<()> {
    let out = plot(&args)?;
    println!("wrote {}", out.display());
    Ok(())
}

/// Reads the runs' metrics and writes the PNG; returns its path.
pub fn plot(args: &PlotArgs) -> Result<PathBuf> {
    let runs = args
        .run_dirs
        .iter()
        .map(|d| read_metrics(d))
        .collect::<Result<Vec<_>>>()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.run_dirs[0].join("plots.png"));
    let png = render(&runs, args.window as usize)?;
    write_atomically(&out, &png).map_err(Error::io("write", &out))?;
    Ok(out)
}

/// `RUN_DIR/plots.png` of one run (what `train` redraws after every evaluation).
pub fn plot_run(run_dir: &Path) -> Result<PathBuf> {
    plot(&PlotArgs {
        run_dirs: vec![run_dir.to_path_buf()],
        out: None,
        window: 20,
    })
}

/// The series of `RUN_DIR/metrics.jsonl`. A last line without its newline that is not
/// a JSON object (cut by a crash) is skipped with a note; any other line that is not
/// one is an error naming the file and the line. A file with no metric of the plots is
/// an error.
pub fn read_metrics(run_dir: &Path) -> Result<RunMetrics> {
    let p = run_dir.join(metrics::FILE);
    let bytes = fs::read(&p).map_err(Error::io("read", &p))?;
    let name = run_dir
        .canonicalize()
        .unwrap_or_else(|_| run_dir.to_path_buf())
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| run_dir.display().to_string());
    let mut m = RunMetrics {
        name,
        ..RunMetrics::default()
    };
    let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
    // `split` gives an empty piece after a final newline; a cut line has none after it.
    let cut = lines.len() - 1;
    for (i, line) in lines.iter().enumerate() {
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let o = match serde_json::from_slice(line) {
            Ok(serde_json::Value::Object(o)) => o,
            parsed => {
                let why = match parsed {
                    Err(e) => e.to_string(),
                    Ok(_) => "not a JSON object".to_string(),
                };
                if i == cut {
                    eprintln!(
                        "note: {}: line {}: skipped, cut short ({why})",
                        p.display(),
                        i + 1
                    );
                    continue;
                }
                return Err(Error::format(&p, format!("line {}: {why}", i + 1)));
            }
        };
        let Some(step) = o.get(name::GLOBAL_STEP).and_then(|v| v.as_f64()) else {
            continue;
        };
        for (key, series) in [
            (name::EPISODIC_RETURN, &mut m.episodic_return),
            (name::MEAN_SCORE, &mut m.eval_mean_score),
            (name::AVG_MAX_Q, &mut m.eval_avg_max_q),
        ] {
            if let Some(v) = o
                .get(key)
                .and_then(|v| v.as_f64())
                .filter(|v| v.is_finite())
            {
                series.push((step, v));
            }
        }
    }
    if m.episodic_return.is_empty() && m.eval_mean_score.is_empty() && m.eval_avg_max_q.is_empty() {
        return Err(Error::format(
            &p,
            "no charts/episodic_return, eval/mean_score or eval/avg_max_q lines",
        ));
    }
    Ok(m)
}

/// Running mean of the last `window` values.
fn running_mean(series: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(series.len());
    for (i, &(x, y)) in series.iter().enumerate() {
        sum += y;
        if i >= window {
            sum -= series[i - window].1;
        }
        out.push((x, sum / (i + 1).min(window) as f64));
    }
    out
}

/// Round tick values covering `lo..hi`: steps of 1, 2 or 5 times a power of ten.
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / n.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + step * 1e-9 && out.len() < 50 {
        out.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
        t += step;
    }
    out
}

fn label(v: f64) -> String {
    let a = v.abs();
    let (x, suffix) = if a >= 1e6 {
        (v / 1e6, "M")
    } else if a >= 1e3 {
        (v / 1e3, "K")
    } else {
        (v, "")
    };
    let s = if (x - x.round()).abs() < 1e-9 {
        format!("{x:.0}")
    } else if (x * 10.0 - (x * 10.0).round()).abs() < 1e-6 {
        format!("{x:.1}")
    } else {
        format!("{x:.2}")
    };
    format!("{s}{suffix}")
}

fn faint(c: RGBColor) -> RGBColor {
    let f = |v: u8| (u16::from(v) * 2 / 5 + 255 * 3 / 5) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Text to draw once `plotters` is done with the buffer: string, x, y, colour, where
/// `anchor` 0 is left, 1 centre, 2 right of `x`.
struct Label {
    text: String,
    x: i32,
    y: i32,
    anchor: u8,
    colour: RGBColor,
}

/// Lines: points, colour, whether to mark the points.
type Series<'a> = Vec<(&'a [(f64, f64)], RGBColor, bool)>;

/// The smallest and largest x of the series (`None` without points).
fn x_range(series: &Series<'_>) -> Option<(f64, f64)> {
    let xs = series.iter().flat_map(|(s, _, _)| s.iter().map(|p| p.0));
    xs.fold(None, |r, x| match r {
        None => Some((x, x)),
        Some((a, b)) => Some((a.min(x), b.max(x))),
    })
}

/// Draws one panel over the agent steps `xs`; returns its labels.
fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    title: &str,
    y_name: &str,
    series: &Series<'_>,
    xs: (f64, f64),
) -> Result<Vec<Label>> {
    let err = Error::encode::<DrawingAreaErrorKind<_>>("the plot");
    let mut labels = Vec::new();
    let (aw, _) = area.dim_in_pixel();
    let (ox, oy) = area.get_base_pixel();
    labels.push(Label {
        text: title.into(),
        x: ox + aw as i32 / 2,
        y: oy + 10,
        anchor: 1,
        colour: BLACK,
    });
    let pts = series.iter().flat_map(|(s, _, _)| s.iter());
    let (mut x0, mut x1) = xs;
    let (mut y0, mut y1) = (f64::MAX, f64::MIN);
    for &(_, y) in pts {
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if y0 > y1 {
        labels.push(Label {
            text: "NO DATA".into(),
            x: ox + aw as i32 / 2,
            y: oy + 150,
            anchor: 1,
            colour: BLACK,
        });
        return Ok(labels);
    }
    x0 = x0.min(0.0);
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 - y0 < 1e-9 {
        y0 -= 0.5;
        y1 += 0.5;
    }
    let pad = (y1 - y0) * 0.05;
    let (y0, y1) = (y0 - pad, y1 + pad);
    // Room for the title and the y axis's name above, the tick labels left and below,
    // and half of the last x tick label right.
    let mut chart = ChartBuilder::on(area)
        .margin_top(50)
        .margin_bottom(44)
        .margin_left(80)
        .margin_right(40)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let grid = RGBColor(225, 225, 225);
    let (xt, yt) = (ticks(x0, x1, 8), ticks(y0, y1, 6));
    for &t in &xt {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(t, y0), (t, y1)],
                grid,
            )))
            .map_err(err)?;
        let (px, py) = chart.backend_coord(&(t, y0));
        labels.push(Label {
            text: label(t),
            x: px,
            y: py + 8,
            anchor: 1,
            colour: BLACK,
        });
    }
    for &t in &yt {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x0, t), (x1, t)],
                grid,
            )))
            .map_err(err)?;
        let (px, py) = chart.backend_coord(&(x0, t));
        labels.push(Label {
            text: label(t),
            x: px - 8,
            y: py - 5,
            anchor: 2,
            colour: BLACK,
        });
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(x0, y1), (x0, y0), (x1, y0)],
            BLACK.stroke_width(2),
        )))
        .map_err(err)?;
    for &(s, c, dots) in series {
        chart
            .draw_series(LineSeries::new(s.iter().copied(), c.stroke_width(2)))
            .map_err(err)?;
        if dots && s.len() <= 200 {
            chart
                .draw_series(s.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(err)?;
        }
    }
    let (px, py) = chart.backend_coord(&(x1, y0));
    labels.push(Label {
        text: "AGENT STEPS".into(),
        x: px,
        y: py + 24,
        anchor: 2,
        colour: BLACK,
    });
    let (lx, ly) = chart.backend_coord(&(x0, y1));
    labels.push(Label {
        text: y_name.into(),
        x: lx - 8,
        y: ly - 18,
        anchor: 0,
        colour: BLACK,
    });
    Ok(labels)
}

/// Height of the legend strip for `n` runs.
fn legend_height(n: usize) -> u32 {
    if n == 0 { 0 } else { 12 + 16 * n as u32 }
}

/// Draws the legend (a colour swatch and a name per run) in its strip.
fn legend(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    entries: &[(String, RGBColor)],
) -> Result<Vec<Label>> {
    let err = Error::encode::<DrawingAreaErrorKind<_>>("the plot");
    let (ox, oy) = area.get_base_pixel();
    let mut labels = Vec::new();
    for (i, (name, c)) in entries.iter().enumerate() {
        let y = 8 + 16 * i as i32;
        area.draw(&Rectangle::new([(80, y + 3), (100, y + 6)], c.filled()))
            .map_err(err)?;
        labels.push(Label {
            text: name.clone(),
            x: ox + 106,
            y: oy + y,
            anchor: 0,
            colour: BLACK,
        });
    }
    Ok(labels)
}

/// The PNG of the runs' plots.
pub fn render(runs: &[RunMetrics], window: usize) -> Result<Vec<u8>> {
    let (w, h) = (WIDTH as usize, HEIGHT as usize);
    let mut buf = vec![255u8; w * h * 3];
    let smoothed: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|r| running_mean(&r.episodic_return, window))
        .collect();
    let colour = |i: usize| COLOURS[i % COLOURS.len()];
    let legend_entries: Vec<(String, RGBColor)> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| (r.name.clone(), colour(i)))
        .collect();
    let mut labels = Vec::new();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (WIDTH, HEIGHT)).into_drawing_area();
        let (strip, body) = root.split_vertically(legend_height(legend_entries.len()));
        let panels = body.split_evenly((2, 1));
        let mut reward: Series<'_> = Vec::new();
        for (i, s) in smoothed.iter().enumerate() {
            reward.push((s, faint(colour(i)), false));
        }
        for (i, r) in runs.iter().enumerate() {
            reward.push((&r.eval_mean_score, colour(i), true));
        }
        let q: Series<'_> = runs
            .iter()
            .enumerate()
            .map(|(i, r)| (&r.eval_avg_max_q[..], colour(i), true))
            .collect();
        // Both panels over the same agent steps, from 0.
        let xs = match (x_range(&reward), x_range(&q)) {
            (Some(a), Some(b)) => (a.0.min(b.0), a.1.max(b.1)),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => (0.0, 1.0),
        };
        labels.extend(legend(&strip, &legend_entries)?);
        labels.extend(panel(
            &panels[0],
            &format!(
                "AVERAGE REWARD PER EPISODE: EVALUATION (DOTS), TRAINING MEAN OF {window} (FAINT)"
            ),
            "SCORE",
            &reward,
            xs,
        )?);
        labels.extend(panel(
            &panels[1],
            "AVERAGE MAX Q ON HELD-OUT STATES",
            "AVG MAX Q",
            &q,
            xs,
        )?);
        root.present().map_err(Error::encode("the plot"))?;
    }
    for l in &labels {
        let scale = 2;
        let tw = font::text_width(&l.text, scale) as i32;
        let x = match l.anchor {
            0 => l.x,
            1 => l.x - tw / 2,
            _ => l.x - tw,
        };
        let RGBColor(r, g, b) = l.colour;
        font::draw(&l.text, x.into(), l.y.into(), scale, |x, y| {
            if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                let i = (y as usize * w + x as usize) * 3;
                buf[i..i + 3].copy_from_slice(&[r, g, b]);
            }
        });
    }
    let mut png = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png, WIDTH, HEIGHT);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(Error::encode("the PNG"))?;
        wr.write_image_data(&buf)
            .map_err(Error::encode("the PNG"))?;
    }
    Ok(png)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(label(250_000.0), "250K");
        assert_eq!(label(1_500_000.0), "1.5M");
        let m = running_mean(&[(1.0, 2.0), (2.0, 4.0), (3.0, 6.0)], 2);
        assert_eq!(m, vec![(1.0, 2.0), (2.0, 3.0), (3.0, 5.0)]);
    }

    #[test]
    fn a_bad_line_is_named_by_file_and_line_and_a_cut_last_line_is_skipped() {
        let d = std::env::temp_dir().join(format!("std-host-plot-lines-{}", std::process::id()));
        fs::create_dir_all(&d).unwrap();
        let p = d.join("metrics.jsonl");
        let good = "{\"global_step\":1,\"charts/episodic_return\":2.0}\n";
        fs::write(&p, format!("{good}{good}{{\"global_step\":3,\"charts/epi")).unwrap();
        assert_eq!(
            read_metrics(&d).unwrap().episodic_return,
            vec![(1.0, 2.0); 2]
        );
        for bad in ["[1, 2]\n", "{\"global_st\n", "\u{0}\u{ff}\n"] {
            fs::write(&p, format!("{good}{bad}{good}")).unwrap();
            let e = read_metrics(&d).unwrap_err().report();
            assert!(
                e.starts_with(&format!("{}: line 2: ", p.display())),
                "{bad:?}: {e}"
            );
        }
        let mut invalid_utf8 = good.as_bytes().to_vec();
        invalid_utf8.extend_from_slice(b"{\"a\":\"\xff\"}\n");
        fs::write(&p, &invalid_utf8).unwrap();
        let e = read_metrics(&d).unwrap_err().report();
        assert!(e.contains("metrics.jsonl: line 2: "), "{e}");
        let _ = fs::remove_dir_all(&d);
    }
}
