//! The paper's separation assumption measured on the reference robot in 3-D
//! (`docs/SEPARATION.md`). A 3-D walk on the planar plants (the sagittal 3-link model and the
//! CIPM, full dynamics, the library's velocity servos) is mapped onto the spatial robot
//! `robots/gorilla2/spatial.urdf` through the views of `docs/ROBOT3D.md`, and the terms of the
//! spatial passive-joint equations that the planar models leave out are measured along it
//! (`pdac_sim::separation`). Then over a grid of step lengths and hip (foot) widths, each
//! width a variant of the URDF with its own CIPM, the planar plants against the spatial plant
//! (`pdac_sim::walk_spatial`, the lateral placement on its joints): a map of survival.
//!
//! ```text
//! cargo run --release -p pdac-sim --example separation [-- --quick]
//! ```
//!
//! Prints Markdown tables; `--quick` runs the reference command only; `--plot FILE.svg` draws
//! the terms over step 20 of the reference command on the spatial robot's own CIPM. Text in the
//! plot needs a TrueType font (`$PDAC_FONT`, else DejaVu Sans where Debian puts it).

use pdac_codegen::dynamics::{Dynamics, Evaluator, Options, ParamMode};
use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Sagittal;
use pdac_sim::plant::spatial::SpatialSettings;
use pdac_sim::separation::{
    LateralView, PlaneSummary, Relative, StepSummary, Terms, Views, gait_states, lateral_view,
    summarise, terms,
};
use pdac_sim::walk::{Command, PlantKind, WalkOptions};
use pdac_sim::walk_spatial::{SpatialLateral, SpatialRobot, walk_spatial};
use pdac_sim::walk3d::{Walk3dOptions, walk3d};

type Error = Box<dyn std::error::Error>;

/// The spatial robot with its hips `width` apart (the URDF's is 0.16 m): the swing hip's origin
/// and the trunk's centre of mass (over the middle of the hips) move.
fn spatial(width: f64) -> Result<(Evaluator, LateralView), Error> {
    let robot = pdac_codegen::parse_urdf(&variant(width)?)?;
    let mass: f64 = robot
        .bodies
        .iter()
        .flat_map(|b| &b.parts)
        .map(|p| p.inertial.mass)
        .sum();
    let opts = Options {
        params: ParamMode::Numeric,
        ..Options::default()
    };
    let mut arena = pdac_codegen::sym::Arena::new();
    let mut model = Dynamics::derive(&mut arena, &robot, &opts).evaluator(&arena);
    let view = lateral_view(&mut model, 10, 0, mass, 9.81)?;
    Ok((model, view))
}

/// The text of `spatial.urdf` with its hips `width` apart ([`spatial`]).
fn variant(width: f64) -> Result<String, Error> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.urdf");
    let text = std::fs::read_to_string(path)?;
    let hip = r#"<origin xyz="0 0.16 0" rpy="0 0 0"/>"#;
    let com =
        r#"<origin xyz="0.0026361236656428236 0.08 0.19998262637544151" rpy="0 0.013181 0"/>"#;
    if !(text.contains(hip) && text.contains(com)) {
        return Err(
            "spatial.urdf no longer has the hip origin and trunk centre this example edits".into(),
        );
    }
    Ok(text.replace(hip, &format!(r#"<origin xyz="0 {width} 0" rpy="0 0 0"/>"#)).replace(
        com,
        &format!(
            r#"<origin xyz="0.0026361236656428236 {} 0.19998262637544151" rpy="0 0.013181 0"/>"#,
            width / 2.0
        ),
    ))
}

/// The same command on the spatial plant of the width's variant, its lateral plane driven by
/// the placement (`pdac_sim::walk_spatial`): the steps it walks, and how it fell.
fn spatial_walk_of(width: f64, cmd: &Command) -> Result<(usize, Option<String>), Error> {
    let text = variant(width)?;
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.toml");
    let robot = SpatialRobot::load_with(&path, |_| {
        pdac_codegen::parse_urdf(&text).map_err(|e| e.to_string())
    })?;
    let mut lateral = Lateral::default();
    lateral.params.m_body = robot.mass;
    lateral.params.Ixx_body = robot.cipm.inertia;
    lateral.params.l0 = robot.cipm.l0;
    let opts = robot.lateral_options();
    let w = walk_spatial(
        &Sagittal::default(),
        &robot,
        Some(SpatialLateral {
            robot: &lateral,
            options: &opts,
        }),
        cmd,
        &WalkOptions::default(),
        SpatialSettings::default(),
        None,
        |_| {},
    )?;
    Ok((w.steps.len(), w.fell.map(|f| f.to_string())))
}

/// The views of `robots/gorilla2/spatial.toml` (docs/ROBOT3D.md), with the rest angle of a
/// width variant.
fn views(rest: f64) -> Result<Views, Error> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.toml");
    let v = pdac_sim::walk_spatial::SpatialRobot::load(&path)?.views;
    Ok(Views {
        lateral_rest: rest,
        ..v
    })
}

/// A walk's coupling terms step by step, the steps walked, the fall, and the steady φ range.
struct Measured {
    rows: Vec<Terms>,
    steps: Vec<StepSummary>,
    walked: usize,
    fell: Option<String>,
    phi: (f64, f64),
}

fn measure(
    model: &mut Evaluator,
    rest: f64,
    lateral: &Lateral,
    cmd: &Command,
    foot_width: f64,
) -> Result<Measured, Error> {
    let opts = Walk3dOptions {
        foot_width,
        ..Walk3dOptions::default()
    };
    let w = walk3d(
        &Sagittal::default(),
        lateral,
        PlantKind::Full,
        cmd,
        &opts,
        |_| {},
    )?;
    let gait = gait_states(&w.sagittal_trace, &w.lateral_trace, 0.01);
    let v = views(rest)?;
    let rows = gait
        .iter()
        .map(|g| terms(model, &v, g))
        .collect::<Result<Vec<_>, _>>()?;
    let walked = w.steps.len();
    let phi = gait
        .iter()
        .filter(|g| g.step >= 6 && g.step <= walked)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), g| {
            (a.min(g.phi), b.max(g.phi))
        });
    Ok(Measured {
        rows: rows.clone(),
        // The states after the last contact belong to no completed step.
        steps: summarise(&rows)
            .into_iter()
            .filter(|s| s.step <= walked)
            .collect(),
        walked,
        fell: w.fell.map(|f| f.to_string()),
        phi,
    })
}

/// The lateral robot as the CIPM of the spatial one.
fn own_cipm(view: &LateralView) -> Result<Lateral, Error> {
    let mut l = Lateral::default();
    if !(l.params.set("l0", view.l0) && l.params.set("Ixx_body", view.inertia)) {
        return Err("the lateral robot has no parameters l0 and Ixx_body".into());
    }
    Ok(l)
}

fn pct(r: Relative) -> String {
    format!("{:.2} / {:.2} @{:.2}", 100.0 * r.rms, 100.0 * r.max, r.at)
}

fn row(label: &str, p: &PlaneSummary) -> String {
    format!(
        "| {label} | {} | {} | {} | {} | {:+.2} / {:.2} @{:.2} |",
        pct(p.momentum_from_pose),
        pct(p.momentum_from_other),
        pct(p.gravity_from_pose),
        pct(p.velocity),
        100.0 * p.impulse.end,
        100.0 * p.impulse.max,
        p.impulse.at
    )
}

/// Over steps `from..`: the mean RMS, and the largest max with its place.
fn steady(
    s: &[StepSummary],
    from: usize,
    plane: impl Fn(&StepSummary) -> PlaneSummary,
) -> PlaneSummary {
    let steps: Vec<PlaneSummary> = s.iter().filter(|x| x.step >= from).map(&plane).collect();
    let pick = |f: &dyn Fn(&PlaneSummary) -> Relative| {
        let n = steps.len().max(1) as f64;
        let mut r = Relative {
            rms: steps.iter().map(|p| f(p).rms).sum::<f64>() / n,
            ..Relative::default()
        };
        for p in &steps {
            if f(p).max > r.max {
                (r.max, r.at) = (f(p).max, f(p).at);
            }
        }
        r
    };
    PlaneSummary {
        momentum_from_pose: pick(&|p| p.momentum_from_pose),
        momentum_from_other: pick(&|p| p.momentum_from_other),
        gravity_from_pose: pick(&|p| p.gravity_from_pose),
        velocity: pick(&|p| p.velocity),
        impulse: {
            let n = steps.len().max(1) as f64;
            let mut i = pdac_sim::separation::Impulse {
                end: steps.iter().map(|p| p.impulse.end).sum::<f64>() / n,
                ..Default::default()
            };
            for p in &steps {
                if p.impulse.max > i.max {
                    (i.max, i.at) = (p.impulse.max, p.impulse.at);
                }
            }
            i
        },
    }
}

/// The largest term of a plane, by its max.
fn largest(p: PlaneSummary) -> String {
    [
        ("momentum, other plane", p.momentum_from_other),
        ("velocity", p.velocity),
        ("momentum, own pose", p.momentum_from_pose),
        ("gravity, own pose", p.gravity_from_pose),
    ]
    .into_iter()
    .max_by(|a, b| a.1.max.total_cmp(&b.1.max))
    .map(|(k, r)| {
        format!(
            "{k}: {}; impulse at the end {:+.2}",
            pct(r),
            100.0 * p.impulse.end
        )
    })
    .unwrap_or_default()
}

const HEADER: &str = "| | momentum, own pose | momentum, other plane | gravity, own pose | velocity ∂T/∂qₚ | ankle impulse needed: at the end / max @ |\n|---|---|---|---|---|---|";

fn report(title: &str, m: &Measured, every_step: bool) {
    println!(
        "## {title}: {} steps, fell: {}, steady φ in [{:.4}, {:.4}] rad\n",
        m.walked,
        m.fell.as_deref().unwrap_or("no"),
        m.phi.0,
        m.phi.1
    );
    println!("Per cent of the planar term's RMS over the step: RMS / max @ where in the step.\n");
    println!("{HEADER}");
    if every_step {
        for x in &m.steps {
            println!("{}", row(&format!("{} sagittal", x.step), &x.sagittal));
            println!("{}", row(&format!("{} lateral", x.step), &x.lateral));
        }
    }
    println!(
        "{}",
        row("steady sagittal", &steady(&m.steps, 6, |x| x.sagittal))
    );
    println!(
        "{}",
        row("steady lateral", &steady(&m.steps, 6, |x| x.lateral))
    );
    println!();
}

fn main() -> Result<(), Error> {
    let quick = std::env::args().any(|a| a == "--quick");
    let every = std::env::args().any(|a| a == "--every-step");
    let (mut model, view) = spatial(0.16)?;
    println!(
        "The spatial robot's CIPM (hips 0.16 m apart): l0 = {:.6} m, J = {:.6} kg m², φ at q = 0: {:.6} rad\n",
        view.l0, view.inertia, view.rest
    );
    let cmd = Command::default();
    let m = measure(&mut model, view.rest, &Lateral::default(), &cmd, 0.16)?;
    report(
        "The README's walk: the reference CIPM (l0 = 0.6 m, J = 0.6 kg m²)",
        &m,
        every,
    );
    let m = measure(&mut model, view.rest, &own_cipm(&view)?, &cmd, 0.16)?;
    report(
        "The same command on the spatial robot's own CIPM",
        &m,
        every,
    );
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--plot") {
        let path = args.get(i + 1).ok_or("--plot needs a file")?;
        plot(&m.rows, 20, std::path::Path::new(path))?;
    }
    if quick {
        return Ok(());
    }
    println!(
        "## Over step length and hip width (the spatial robot's own CIPM at each width; steady steps 6-25)\n"
    );
    println!(
        "| λᵈ (m) | width (m) | steps | fell | steady φ (rad) | sagittal: largest term, RMS / max @ | lateral: largest term, RMS / max @ | spatial plant: steps | spatial plant: fell |\n|---|---|---|---|---|---|---|---|---|"
    );
    for width in [0.14, 0.16, 0.18, 0.20, 0.22] {
        let (mut model, view) = spatial(width)?;
        let lateral = own_cipm(&view)?;
        for lambda in [0.05, 0.10, 0.15, 0.20, 0.225] {
            let cmd = Command {
                step_length: lambda,
                ..Command::default()
            };
            let spatial = match spatial_walk_of(width, &cmd) {
                Ok((n, fell)) => format!("{n} | {}", fell.as_deref().unwrap_or("no")),
                Err(e) => format!("0 | {e}"),
            };
            match measure(&mut model, view.rest, &lateral, &cmd, width) {
                Ok(m) if m.walked < 6 => println!(
                    "| {lambda:.3} | {width:.2} | {} | {} | | | | {spatial} |",
                    m.walked,
                    m.fell.as_deref().unwrap_or("no")
                ),
                Ok(m) => println!(
                    "| {lambda:.3} | {width:.2} | {} | {} | [{:.3}, {:.3}] | {} | {} | {spatial} |",
                    m.walked,
                    m.fell.as_deref().unwrap_or("no"),
                    m.phi.0,
                    m.phi.1,
                    largest(steady(&m.steps, 6, |x| x.sagittal)),
                    largest(steady(&m.steps, 6, |x| x.lateral))
                ),
                Err(e) => println!("| {lambda:.3} | {width:.2} | 0 | {e} | | | | {spatial} |"),
            }
        }
    }
    Ok(())
}

/// A plotted line: its name, colour and value at a state.
type Series = (
    &'static str,
    plotters::style::RGBColor,
    Box<dyn Fn(&Terms) -> f64>,
);

/// Register a TrueType font for the plot's text; false if there is none.
fn font() -> bool {
    let env = std::env::var("PDAC_FONT").ok();
    let paths = env
        .iter()
        .map(String::as_str)
        .chain(["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"]);
    for p in paths {
        if let Ok(bytes) = std::fs::read(p) {
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            use plotters::style::{FontStyle, register_font};
            if register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                return true;
            }
        }
    }
    false
}

/// The coupling terms of step `step` over its phase, each in per cent of the RMS of the planar
/// term it joins: the sagittal plane above, the lateral below.
fn plot(rows: &[Terms], step: usize, path: &std::path::Path) -> Result<(), Error> {
    use plotters::prelude::*;
    if path.extension().is_some_and(|e| e == "png") {
        draw(
            BitMapBackend::new(path, (900, 700)).into_drawing_area(),
            rows,
            step,
        )
    } else {
        draw(
            SVGBackend::new(path, (900, 700)).into_drawing_area(),
            rows,
            step,
        )
    }
}

fn draw<DB: plotters::prelude::DrawingBackend>(
    root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    rows: &[Terms],
    step: usize,
) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let text = font();
    let rows: Vec<&Terms> = rows.iter().filter(|t| t.step == step).collect();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((2, 1));
    type Pick = fn(&Terms) -> pdac_sim::separation::PlaneTerms;
    let planes: [(&str, Pick); 2] = [
        ("sagittal passive joint (stance ankle pitch)", |t| {
            t.sagittal
        }),
        ("lateral passive joint (stance ankle roll)", |t| t.lateral),
    ];
    for (area, (title, plane)) in areas.iter().zip(planes) {
        let n = rows.len().max(1) as f64;
        let rms =
            |f: &dyn Fn(&Terms) -> f64| (rows.iter().map(|t| f(t).powi(2)).sum::<f64>() / n).sqrt();
        let l = rms(&|t| plane(t).momentum_view).max(1e-300);
        let g = rms(&|t| plane(t).gravity_view).max(1e-300);
        let series: [Series; 4] = [
            (
                "momentum, own pose / L",
                BLUE,
                Box::new(move |t| 100.0 * plane(t).momentum_from_pose / l),
            ),
            (
                "momentum, other plane / L",
                RED,
                Box::new(move |t| 100.0 * plane(t).momentum_from_other / l),
            ),
            (
                "gravity, own pose / G",
                GREEN,
                Box::new(move |t| 100.0 * plane(t).gravity_from_pose / g),
            ),
            (
                "velocity dT/dq / G",
                MAGENTA,
                Box::new(move |t| 100.0 * plane(t).velocity / g),
            ),
        ];
        let (lo, hi) = series
            .iter()
            .flat_map(|(_, _, f)| rows.iter().map(|t| f(t)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let pad = 0.05 * (hi - lo).max(1e-9);
        let mut b = ChartBuilder::on(area);
        b.margin(10);
        if text {
            b.caption(format!("step {step}: {title}"), ("sans-serif", 18))
                .x_label_area_size(35)
                .y_label_area_size(55);
        }
        let mut chart = b.build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))?;
        let mut mesh = chart.configure_mesh();
        if text {
            mesh.x_desc("phase of the step")
                .y_desc("% of the planar term's RMS");
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw()?;
        for (name, colour, f) in &series {
            let s = chart.draw_series(LineSeries::new(
                rows.iter().map(|t| (t.phase, f(t))),
                colour,
            ))?;
            if text {
                let c = *colour;
                s.label(*name)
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
    }
    root.present()?;
    Ok(())
}
