//! Plots of a walk with plotters (SVG and PNG, no system font libraries): the joint angles and
//! velocities over time (the paper's Figs. 13b and 14b) and the θ–θ̇ phase portrait with the
//! impacts marked. Text needs a TrueType font: the first of [`FONT_PATHS`] that exists (or
//! `$PDAC_FONT`) is loaded at run time; without one the plots are drawn without text.

use std::path::Path;

use pdac_sim::walk::Walk;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::CliError;

/// Where a TrueType font is looked for.
pub const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// Registers a font once; whether text can be drawn.
pub(crate) fn fonts() -> bool {
    static FONT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FONT.get_or_init(|| {
        let env = std::env::var("PDAC_FONT").ok();
        let candidates = env.iter().map(String::as_str).chain(FONT_PATHS);
        for p in candidates {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

pub(crate) type PlotResult = Result<(), Box<dyn std::error::Error>>;

pub(crate) const COLOURS: [RGBColor; 6] = [RED, BLUE, GREEN, MAGENTA, CYAN, BLACK];

pub(crate) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-9);
    (lo - pad, hi + pad)
}

/// One panel: several series over time.
fn panel<DB: DrawingBackend, const N: usize>(
    area: &DrawingArea<DB, Shift>,
    w: &Walk<N>,
    title: &str,
    pick: impl Fn(&pdac_sim::plant::Sample<N>, usize) -> f64,
    text: bool,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let t_end = w.trace.last().map_or(1.0, |s| s.t).max(1e-6);
    let (lo, hi) = range(
        w.trace
            .iter()
            .flat_map(|s| (0..N).map(|j| pick(s, j)).collect::<Vec<_>>()),
    );
    let mut b = ChartBuilder::on(area);
    b.margin(10);
    if text {
        b.caption(title, ("sans-serif", 20))
            .x_label_area_size(35)
            .y_label_area_size(55);
    }
    let mut chart = b.build_cartesian_2d(0.0..t_end, lo..hi)?;
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc("t [s]");
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw()?;
    for j in 0..N {
        let c = COLOURS[j % COLOURS.len()];
        let s = chart.draw_series(LineSeries::new(
            w.trace.iter().map(|s| (s.t, pick(s, j))),
            &c,
        ))?;
        if text {
            s.label(w.joints[j].clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
    }
    if text {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

fn joints<DB: DrawingBackend, const N: usize>(
    root: DrawingArea<DB, Shift>,
    w: &Walk<N>,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let text = fonts();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((2, 1));
    panel(&areas[0], w, "joint angles q [rad]", |s, j| s.q[j], text)?;
    panel(
        &areas[1],
        w,
        "joint velocities dq/dt [rad/s]",
        |s, j| s.qd[j],
        text,
    )?;
    root.present()?;
    Ok(())
}

fn phase<DB: DrawingBackend, const N: usize>(
    root: DrawingArea<DB, Shift>,
    w: &Walk<N>,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let text = fonts();
    root.fill(&WHITE)?;
    let (x0, x1) = range(w.trace.iter().map(|s| s.theta));
    let (y0, y1) = range(w.trace.iter().map(|s| s.theta_dot));
    let mut b = ChartBuilder::on(&root);
    b.margin(10);
    if text {
        b.caption("phase portrait (impacts: circles)", ("sans-serif", 20))
            .x_label_area_size(35)
            .y_label_area_size(55);
    }
    let mut chart = b.build_cartesian_2d(x0..x1, y0..y1)?;
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc("theta [rad]").y_desc("dtheta/dt [rad/s]");
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw()?;
    // One line per step, so the impacts' jumps are not drawn as lines.
    let last = w.trace.iter().map(|s| s.step).max().unwrap_or(0);
    for k in 1..=last {
        let pts: Vec<_> = w
            .trace
            .iter()
            .filter(|s| s.step == k)
            .map(|s| (s.theta, s.theta_dot))
            .collect();
        chart.draw_series(LineSeries::new(pts, &BLUE))?;
    }
    // The impacts: the state just before (red) and just after (black) each contact.
    let mut before = Vec::new();
    let mut after = Vec::new();
    for pair in w.trace.windows(2) {
        if pair[1].step == pair[0].step + 1 && (pair[1].t - pair[0].t).abs() < 1e-12 {
            before.push((pair[0].theta, pair[0].theta_dot));
            after.push((pair[1].theta, pair[1].theta_dot));
        }
    }
    chart.draw_series(before.into_iter().map(|p| Circle::new(p, 4, RED.filled())))?;
    chart.draw_series(after.into_iter().map(|p| Circle::new(p, 4, BLACK)))?;
    root.present()?;
    Ok(())
}

/// Renders to an exclusively created temporary file beside the target and renames it over the
/// target ([`crate::atomic::write_with`]: the target must be a regular file or missing).
pub(crate) fn atomically(
    path: &Path,
    draw: impl FnOnce(&Path) -> PlotResult,
) -> Result<(), CliError> {
    crate::atomic::write_with(path, draw)
}

/// The files [`write_plots`] writes.
pub const PLOT_FILES: [&str; 4] = ["joints.svg", "joints.png", "phase.svg", "phase.png"];

/// Write `joints.{svg,png}` and `phase.{svg,png}` into `dir`.
pub fn write_plots<const N: usize>(dir: &Path, w: &Walk<N>) -> Result<(), CliError> {
    let size = (1000, 700);
    atomically(&dir.join("joints.svg"), |p| {
        joints(SVGBackend::new(p, size).into_drawing_area(), w)
    })?;
    atomically(&dir.join("joints.png"), |p| {
        joints(BitMapBackend::new(p, size).into_drawing_area(), w)
    })?;
    atomically(&dir.join("phase.svg"), |p| {
        phase(SVGBackend::new(p, (800, 600)).into_drawing_area(), w)
    })?;
    atomically(&dir.join("phase.png"), |p| {
        phase(BitMapBackend::new(p, (800, 600)).into_drawing_area(), w)
    })?;
    Ok(())
}
