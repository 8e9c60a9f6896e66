//! The figures of the 3-D walk: the paper's Figs. 13 and 14 (joint angles and angular
//! velocities, lateral (a) and sagittal (b)), the CIPM phase portrait of Fig. 7(c), and a
//! stick-figure animation (an animated SVG, side and front views).

use std::fmt::Write as _;
use std::path::Path;

use pdac_sim::walk3d::Walk3d;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::CliError;
use crate::plot::{COLOURS, PlotResult, atomically, fonts, range};

/// A named series of (x, y) points; several `pieces` are drawn unjoined (e.g. one per step).
pub(crate) struct Series {
    pub(crate) label: String,
    pub(crate) pieces: Vec<Vec<(f64, f64)>>,
}

pub(crate) fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    text: bool,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let pts = || series.iter().flat_map(|s| s.pieces.iter().flatten());
    let (x0, x1) = range(pts().map(|p| p.0));
    let (y0, y1) = range(pts().map(|p| p.1));
    let mut b = ChartBuilder::on(area);
    b.margin(10);
    if text {
        b.caption(title, ("sans-serif", 18))
            .x_label_area_size(35)
            .y_label_area_size(60);
    }
    let mut chart = b.build_cartesian_2d(x0..x1, y0..y1)?;
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc(x_desc).y_desc(y_desc);
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw()?;
    for (k, s) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        for (n, piece) in s.pieces.iter().enumerate() {
            let drawn = chart.draw_series(LineSeries::new(piece.iter().copied(), &c))?;
            if text && n == 0 {
                drawn
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
            }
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

/// Splits a trace into pieces at its steps (so that impacts are not drawn as slopes).
pub(crate) fn by_step<T>(
    trace: &[T],
    step: impl Fn(&T) -> usize,
    xy: impl Fn(&T) -> (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut last = usize::MAX;
    for s in trace {
        if step(s) != last {
            out.push(Vec::new());
            last = step(s);
        }
        if let Some(p) = out.last_mut() {
            p.push(xy(s));
        }
    }
    out
}

/// Fig. 13 (`angles`) or Fig. 14 (`!angles`): (a) lateral φ and l − l₀, (b) sagittal joints.
fn joints_figure<DB: DrawingBackend, const N: usize>(
    root: DrawingArea<DB, Shift>,
    w: &Walk3d<N>,
    angles: bool,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let text = fonts();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((3, 1));
    let lat = &w.lateral_trace;
    let l0 = 0.6;
    let (phi, len) = if angles {
        (
            Series {
                label: "phi (world)".into(),
                pieces: by_step(lat, |s| s.step, |s| (s.t, s.phi_world)),
            },
            Series {
                label: "l - l0".into(),
                pieces: by_step(lat, |s| s.step, |s| (s.t, 1e3 * (s.l - l0))),
            },
        )
    } else {
        (
            Series {
                label: "dphi/dt (world)".into(),
                pieces: by_step(lat, |s| s.step, |s| (s.t, s.phi_world_dot)),
            },
            Series {
                label: "dl/dt".into(),
                pieces: by_step(lat, |s| s.step, |s| (s.t, 1e3 * s.l_dot)),
            },
        )
    };
    let (fig, what, unit, lunit) = if angles {
        ("Fig. 13", "angles", "rad", "mm")
    } else {
        ("Fig. 14", "angular velocities", "rad/s", "mm/s")
    };
    panel(
        &areas[0],
        &format!("{fig}(a) lateral: pendulum angle"),
        "t [s]",
        unit,
        &[phi],
        text,
    )?;
    panel(
        &areas[1],
        &format!("{fig}(a) lateral: pendulum length (the pelvis lift)"),
        "t [s]",
        lunit,
        &[len],
        text,
    )?;
    let sag: Vec<Series> = (0..3)
        .map(|j| Series {
            label: w.joints[j].to_string(),
            pieces: by_step(
                &w.sagittal_trace,
                |s| s.step,
                |s| (s.t, if angles { s.q[j] } else { s.qd[j] }),
            ),
        })
        .collect();
    panel(
        &areas[2],
        &format!("{fig}(b) sagittal joint {what}"),
        "t [s]",
        unit,
        &sag,
        text,
    )?;
    root.present()?;
    Ok(())
}

/// Fig. 7(c): the CIPM phase portrait, the centre of mass's lateral position from the middle
/// between the feet against its velocity, with the separatrices of the two pendulums
/// (linearised about each foot at l₀: ẏ = ±ω (y − y_f), ω² = m g l₀/(m l₀² + J)).
fn cipm_figure<DB: DrawingBackend, const N: usize>(
    root: DrawingArea<DB, Shift>,
    w: &Walk3d<N>,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let text = fonts();
    root.fill(&WHITE)?;
    let pts = by_step(
        &w.lateral_trace,
        |s| s.step,
        |s| {
            let mid = 0.5 * (s.foot_y + s.other_foot_y);
            let v = s.l_dot * s.phi_world.sin() + s.l * s.phi_world_dot * s.phi_world.cos();
            (s.com[0] - mid, v)
        },
    );
    let (m, j, g, l0) = (22.0f64, 0.6f64, 9.81f64, 0.6f64);
    let omega = (m * g * l0 / (m * l0 * l0 + j)).sqrt();
    let half = 0.5 * w.steps.first().map_or(0.16, |s| s.foot_width);
    let (x0, x1) = range(
        pts.iter()
            .flatten()
            .map(|p| p.0)
            .chain([-1.1 * half, 1.1 * half]),
    );
    let (y0, y1) = range(pts.iter().flatten().map(|p| p.1));
    let mut b = ChartBuilder::on(&root);
    b.margin(10);
    if text {
        b.caption(
            "Fig. 7(c) CIPM phase portrait (dashed: separatrices of the two pendulums)",
            ("sans-serif", 18),
        )
        .x_label_area_size(35)
        .y_label_area_size(60);
    }
    let mut chart = b.build_cartesian_2d(x0..x1, y0..y1)?;
    let mut mesh = chart.configure_mesh();
    if text {
        mesh.x_desc("centre of mass y from the middle of the feet [m]")
            .y_desc("dy/dt [m/s]");
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw()?;
    for yf in [-half, half] {
        for sgn in [-1.0, 1.0] {
            let line: Vec<(f64, f64)> = (0..=40)
                .map(|k| {
                    let x = x0 + (x1 - x0) * k as f64 / 40.0;
                    (x, sgn * omega * (x - yf))
                })
                .filter(|p| p.1 >= y0 && p.1 <= y1)
                .collect();
            chart.draw_series(DashedLineSeries::new(line, 4, 4, BLACK.mix(0.5).into()))?;
        }
    }
    for piece in &pts {
        chart.draw_series(LineSeries::new(piece.iter().copied(), &BLUE))?;
    }
    root.present()?;
    Ok(())
}

/// The stick-figure animation: one SVG with the side view (left) and the front view (right),
/// each line's end points animated by SMIL `<animate>` over the walk's frames; it loops.
pub fn animation_svg<const N: usize>(w: &Walk3d<N>) -> String {
    let frames = &w.frames;
    let dur = frames.last().map_or(1.0, |f| f.t).max(0.04) + 0.04;
    let n = frames.len().max(1);
    // Side view follows the walker: x relative to the hip, drawn 1.6 m wide.
    let (wpx, hpx, scale) = (480.0, 420.0, 300.0);
    let side_xy = |p: [f64; 2], com_x: f64| {
        (
            wpx * 0.5 + scale * (p[0] - com_x),
            hpx - 40.0 - scale * p[1],
        )
    };
    let mean_y = frames.iter().map(|f| f.front[0][0]).sum::<f64>() / n as f64;
    let front_xy = |p: [f64; 2]| {
        (
            wpx + wpx * 0.5 + scale * (p[0] - mean_y),
            hpx - 40.0 - scale * p[1],
        )
    };
    let mut out = svg_views(
        wpx,
        hpx,
        &[
            "side view (x forward), following the centre of mass",
            "front view (y to the side)",
        ],
    );
    let ground = hpx - 40.0;
    let _ = writeln!(
        out,
        r#"<line x1="0" y1="{ground}" x2="{}" y2="{ground}" stroke="grey" stroke-width="2"/>"#,
        2.0 * wpx
    );
    let _ = writeln!(
        out,
        r#"<line x1="{wpx}" y1="0" x2="{wpx}" y2="{hpx}" stroke="lightgrey" stroke-width="1"/>"#
    );
    // Lines: (view, from index, to index, colour, width).
    // The stance (swing) foot to the centre of mass, in both views.
    let lines: [(u8, usize, usize, &str, f64); 4] = [
        (0, 0, 1, "red", 4.0),  // stance leg
        (0, 1, 2, "blue", 4.0), // swing leg
        (1, 0, 1, "red", 4.0),  // stance leg, front
        (1, 1, 2, "blue", 4.0), // swing leg, front
    ];
    for (view, a, b, colour, width) in lines {
        let mut vals = [String::new(), String::new(), String::new(), String::new()];
        for f in frames {
            let com_x = f.side[1][0];
            let (p, q) = if view == 0 {
                (side_xy(f.side[a], com_x), side_xy(f.side[b], com_x))
            } else {
                (front_xy(f.front[a]), front_xy(f.front[b]))
            };
            for (v, x) in vals.iter_mut().zip([p.0, p.1, q.0, q.1]) {
                let _ = write!(v, "{x:.1};");
            }
        }
        let first = |v: &String| v.split(';').next().unwrap_or("0").to_string();
        let _ = write!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="{width}" stroke-linecap="round">"#,
            first(&vals[0]),
            first(&vals[1]),
            first(&vals[2]),
            first(&vals[3])
        );
        for (attr, v) in ["x1", "y1", "x2", "y2"].iter().zip(vals.iter()) {
            let _ = write!(
                out,
                r#"<animate attributeName="{attr}" dur="{dur:.3}s" repeatCount="indefinite" calcMode="discrete" values="{}"/>"#,
                v.trim_end_matches(';')
            );
        }
        let _ = writeln!(out, "</line>");
    }
    // The centre of mass in both views.
    for view in 0..2 {
        let mut cx = String::new();
        let mut cy = String::new();
        for f in frames {
            let p = if view == 0 {
                side_xy(f.side[1], f.side[1][0])
            } else {
                front_xy(f.front[1])
            };
            let _ = write!(cx, "{:.1};", p.0);
            let _ = write!(cy, "{:.1};", p.1);
        }
        let _ = writeln!(
            out,
            r#"<circle r="7" fill="black"><animate attributeName="cx" dur="{dur:.3}s" repeatCount="indefinite" calcMode="discrete" values="{}"/><animate attributeName="cy" dur="{dur:.3}s" repeatCount="indefinite" calcMode="discrete" values="{}"/></circle>"#,
            cx.trim_end_matches(';'),
            cy.trim_end_matches(';')
        );
    }
    let _ = writeln!(out, "</svg>");
    out
}

/// The files [`write_plots`] writes.
pub const PLOT_FILES: [&str; 7] = [
    "fig13.svg",
    "fig13.png",
    "fig14.svg",
    "fig14.png",
    "fig7c.svg",
    "fig7c.png",
    "walk.svg",
];

/// Write `fig13.{svg,png}`, `fig14.{svg,png}`, `fig7c.{svg,png}` and `walk.svg` into `dir`.
pub fn write_plots<const N: usize>(dir: &Path, w: &Walk3d<N>) -> Result<Vec<String>, CliError> {
    let size = (1000, 900);
    let mut written = Vec::new();
    for (name, angles) in [("fig13", true), ("fig14", false)] {
        atomically(&dir.join(format!("{name}.svg")), |p| {
            joints_figure(SVGBackend::new(p, size).into_drawing_area(), w, angles)
        })?;
        atomically(&dir.join(format!("{name}.png")), |p| {
            joints_figure(BitMapBackend::new(p, size).into_drawing_area(), w, angles)
        })?;
        written.push(format!("{name}.svg"));
        written.push(format!("{name}.png"));
    }
    atomically(&dir.join("fig7c.svg"), |p| {
        cipm_figure(SVGBackend::new(p, (900, 650)).into_drawing_area(), w)
    })?;
    atomically(&dir.join("fig7c.png"), |p| {
        cipm_figure(BitMapBackend::new(p, (900, 650)).into_drawing_area(), w)
    })?;
    written.push("fig7c.svg".into());
    written.push("fig7c.png".into());
    crate::atomic::write(&dir.join("walk.svg"), animation_svg(w).as_bytes())?;
    written.push("walk.svg".into());
    Ok(written)
}

/// The opening of an animation's SVG: a white page of one `wpx` × `hpx` panel a view, each
/// titled at its top left.
pub(crate) fn svg_views(wpx: f64, hpx: f64, titles: &[&str]) -> String {
    let width = titles.len() as f64 * wpx;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{hpx}" viewBox="0 0 {width} {hpx}">"#,
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (i, title) in titles.iter().enumerate() {
        let _ = write!(
            out,
            r#"<text x="{}" y="20" font-family="sans-serif" font-size="14">{title}</text>"#,
            i as f64 * wpx + 10.0
        );
    }
    out.push('\n');
    out
}
