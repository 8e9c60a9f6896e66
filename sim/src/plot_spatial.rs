//! The figures of the walk on the spatial plant, drawn from its 3-D joints: the paper's Figs. 13
//! and 14 (the lower-body joints' angles and angular velocities, lateral (a) and sagittal (b))
//! and a stick-figure animation of the spatial tree's link frames (an animated SVG, side, front
//! and top views).
//!
//! The spatial tree is rooted at the stance foot and read from the other foot after each step
//! (`pdac_sim::spatial_impact`), so its joints are those of the stance and the swing leg: the
//! figures plot them by that role, as the tree measures them. A joint is lateral when its axis
//! at the zero pose is closer to the walking direction x than to y (a roll), sagittal otherwise;
//! the stance leg's joints are those between the root and the heaviest body (the trunk).

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use pdac_codegen::model::{JointKind, Pose, Robot};
use pdac_sim::walk_spatial::{SpatialRobot, SpatialWalk};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::CliError;
use crate::plot::{PlotResult, atomically, fonts};
use crate::plot3d::{Series, by_step, panel};

fn isometry(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

/// Each body's frame in the tree's root frame at joint angles `q` (body k ≥ 1 moved by
/// q[k − 1]); `None` when `q` is not one value per joint.
pub fn body_frames(tree: &Robot, q: &[f64]) -> Option<Vec<Isometry3<f64>>> {
    if q.len() != tree.dof() {
        return None;
    }
    let mut out = vec![Isometry3::identity(); tree.bodies.len()];
    for (k, b) in tree.bodies.iter().enumerate().skip(1) {
        let (j, parent) = (b.joint.as_ref()?, b.parent?);
        let mut t = out[parent];
        for c in &j.parent_chain {
            t *= isometry(&c.pose);
        }
        t *= isometry(&j.origin);
        let axis = Unit::new_normalize(Vector3::from(j.axis));
        let motion = match j.kind {
            JointKind::Prismatic { .. } => {
                Isometry3::translation(axis[0] * q[k - 1], axis[1] * q[k - 1], axis[2] * q[k - 1])
            }
            _ => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&axis, q[k - 1]),
            ),
        };
        out[k] = t * motion;
    }
    Some(out)
}

/// The joints' roles: (lateral, on the stance side) per joint, and the heaviest body.
fn roles(tree: &Robot) -> (Vec<(bool, bool)>, usize) {
    let mass = |k: usize| -> f64 { tree.bodies[k].parts.iter().map(|p| p.inertial.mass).sum() };
    let heaviest = (0..tree.bodies.len())
        .max_by(|a, b| mass(*a).total_cmp(&mass(*b)))
        .unwrap_or(0);
    let mut stance = vec![false; tree.bodies.len()];
    let mut k = Some(heaviest);
    while let Some(b) = k {
        stance[b] = true;
        k = tree.bodies[b].parent;
    }
    let frames = body_frames(tree, &vec![0.0; tree.dof()]);
    let roles = (1..tree.bodies.len())
        .map(|k| {
            let lateral = match (&frames, &tree.bodies[k].joint) {
                (Some(f), Some(j)) => {
                    let a = f[k].rotation * Vector3::from(j.axis);
                    a[0].abs() > a[1].abs()
                }
                _ => false,
            };
            (lateral, stance[k])
        })
        .collect();
    (roles, heaviest)
}

/// Fig. 13 (`angles`) or Fig. 14 (`!angles`) of the spatial walk.
fn joints_figure<DB: DrawingBackend, const N: usize>(
    root: DrawingArea<DB, Shift>,
    w: &SpatialWalk<N>,
    spatial: &SpatialRobot,
    angles: bool,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let text = fonts();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((3, 1));
    let names = spatial.tree.joint_names();
    let (roles, _) = roles(&spatial.tree);
    let series = |pick: &dyn Fn(&(bool, bool)) -> bool| -> Vec<Series> {
        (0..names.len())
            .filter(|&j| roles.get(j).is_some_and(pick))
            .map(|j| Series {
                label: names[j].clone(),
                pieces: by_step(
                    &w.spatial_trace,
                    |s| s.step,
                    |s| (s.t, if angles { s.q[j] } else { s.qd[j] }),
                ),
            })
            .collect()
    };
    let (fig, what, unit) = if angles {
        ("Fig. 13", "angles", "rad")
    } else {
        ("Fig. 14", "angular velocities", "rad/s")
    };
    panel(
        &areas[0],
        &format!("{fig}(a) lateral joint {what} (3-D plant)"),
        "t [s]",
        unit,
        &series(&|r| r.0),
        text,
    )?;
    panel(
        &areas[1],
        &format!("{fig}(b) sagittal joint {what}, stance leg"),
        "t [s]",
        unit,
        &series(&|r| !r.0 && r.1),
        text,
    )?;
    panel(
        &areas[2],
        &format!("{fig}(b) sagittal joint {what}, swing leg"),
        "t [s]",
        unit,
        &series(&|r| !r.0 && !r.1),
        text,
    )?;
    root.present()?;
    Ok(())
}

/// One frame of the animation: the world positions of each body's frame origin and of each
/// massive link's centre of mass, and the swing point.
struct Frame {
    origins: Vec<Point3<f64>>,
    coms: Vec<(usize, Point3<f64>)>,
    swing: Option<Point3<f64>>,
}

/// The frames of the animation, one every 40 ms of the 3-D trace, in the world frame: the
/// tree of step k + 1 is the one of step k moved to the contact, turned by ψ and mirrored in y
/// (`SpatialImpact::contact`, `yaw`).
fn frames<const N: usize>(w: &SpatialWalk<N>, spatial: &SpatialRobot) -> Vec<(f64, Frame)> {
    let tree = &spatial.tree;
    // World = o + A p for step k's tree.
    let mut worlds = vec![(Vector3::zeros(), nalgebra::Matrix3::identity())];
    for imp in &w.impacts {
        let (o, a) = *worlds.last().unwrap_or(&worlds[0]);
        let c = Vector3::from(imp.contact);
        let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), imp.yaw);
        let mirror = nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        worlds.push((o + a * c, a * turn.matrix() * mirror));
    }
    let swing_body = tree.find_link(&spatial.legs.swing_link);
    let mut out = Vec::new();
    let mut next = f64::NEG_INFINITY;
    for s in &w.spatial_trace {
        if s.t < next {
            continue;
        }
        let Some(f) = body_frames(tree, &s.q) else {
            continue;
        };
        next = s.t + 0.04;
        let (o, a) = worlds[(s.step.max(1) - 1).min(worlds.len() - 1)];
        let world = |p: Point3<f64>| Point3::from(o + a * p.coords);
        let origins = f.iter().map(|t| world(t * Point3::origin())).collect();
        let mut coms = Vec::new();
        for (k, b) in tree.bodies.iter().enumerate() {
            for part in b.parts.iter().filter(|p| p.inertial.mass > 0.0) {
                let mut t = f[k];
                for c in &part.chain {
                    t *= isometry(&c.pose);
                }
                let x = part.inertial.origin.xyz;
                coms.push((k, world(t * Point3::new(x[0], x[1], x[2]))));
            }
        }
        let swing = swing_body.map(|(k, chain)| {
            let mut t = f[k];
            for c in chain {
                t *= isometry(&c.pose);
            }
            let p = spatial.legs.swing_point;
            world(t * Point3::new(p[0], p[1], p[2]))
        });
        out.push((
            s.t,
            Frame {
                origins,
                coms,
                swing,
            },
        ));
    }
    out
}

/// The stick-figure animation of the spatial tree: side (x–z), front (y–z) and top (x–y)
/// views, each line between a body's frame and its parent's (and to each massive link's centre
/// of mass), animated by SMIL `<animate>` over the walk's frames; it loops. The stance leg is
/// red, the swing leg blue, the heaviest body (the trunk) black.
pub fn animation_svg<const N: usize>(w: &SpatialWalk<N>, spatial: &SpatialRobot) -> String {
    let frames = frames(w, spatial);
    let tree = &spatial.tree;
    let (roles, heaviest) = roles(tree);
    let dur = frames.last().map_or(1.0, |f| f.0).max(0.04) + 0.04;
    let (wpx, hpx, scale) = (400.0, 420.0, 300.0);
    let ground = hpx - 40.0;
    let n = frames.len().max(1) as f64;
    let mean_y = frames
        .iter()
        .map(|(_, f)| f.origins.get(heaviest).map_or(0.0, |p| p[1]))
        .sum::<f64>()
        / n;
    // The views: (x offset of the panel, the point's screen coordinates following the trunk).
    let view = |v: usize, p: &Point3<f64>, trunk: &Point3<f64>| -> (f64, f64) {
        match v {
            0 => (wpx * 0.5 + scale * (p[0] - trunk[0]), ground - scale * p[2]),
            1 => (wpx * 1.5 + scale * (p[1] - mean_y), ground - scale * p[2]),
            _ => (
                wpx * 2.5 + scale * (p[0] - trunk[0]),
                hpx * 0.5 - scale * (p[1] - mean_y),
            ),
        }
    };
    let colour = |k: usize| {
        if k == heaviest {
            "black"
        } else if k == 0 || roles.get(k - 1).is_some_and(|r| r.1) {
            "red"
        } else {
            "blue"
        }
    };
    let mut out = crate::plot3d::svg_views(
        wpx,
        hpx,
        &[
            "side view (x forward), following the trunk",
            "front view (y to the side)",
            "top view (x right, y up)",
        ],
    );
    let _ = writeln!(
        out,
        r#"<line x1="0" y1="{ground}" x2="{}" y2="{ground}" stroke="grey" stroke-width="2"/>"#,
        2.0 * wpx
    );
    for x in [wpx, 2.0 * wpx] {
        let _ = writeln!(
            out,
            r#"<line x1="{x}" y1="0" x2="{x}" y2="{hpx}" stroke="lightgrey" stroke-width="1"/>"#
        );
    }
    // Segments: (body, from, to) as indices into a frame's points: origins, then the centres of
    // mass, then the swing point.
    let Some((_, first)) = frames.first() else {
        let _ = writeln!(out, "</svg>");
        return out;
    };
    let origins = first.origins.len();
    let mut segments: Vec<(usize, usize, usize)> = Vec::new();
    for (k, b) in tree.bodies.iter().enumerate().skip(1) {
        if let Some(p) = b.parent {
            segments.push((k, p, k));
        }
    }
    for (i, (k, _)) in first.coms.iter().enumerate() {
        segments.push((*k, *k, origins + i));
    }
    if let (Some(_), Some((k, _))) = (first.swing, tree.find_link(&spatial.legs.swing_link)) {
        segments.push((k, k, origins + first.coms.len()));
    }
    let point = |f: &Frame, i: usize| -> Point3<f64> {
        if i < origins {
            f.origins[i]
        } else if i - origins < f.coms.len() {
            f.coms[i - origins].1
        } else {
            f.swing.unwrap_or(f.origins[0])
        }
    };
    for v in 0..3 {
        for &(body, a, b) in &segments {
            let mut vals = [String::new(), String::new(), String::new(), String::new()];
            for (_, f) in &frames {
                let trunk = f.origins[heaviest.min(origins - 1)];
                let (p, q) = (view(v, &point(f, a), &trunk), view(v, &point(f, b), &trunk));
                for (s, x) in vals.iter_mut().zip([p.0, p.1, q.0, q.1]) {
                    let _ = write!(s, "{x:.1};");
                }
            }
            let first = |s: &String| s.split(';').next().unwrap_or("0").to_string();
            let _ = write!(
                out,
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="4" stroke-linecap="round">"#,
                first(&vals[0]),
                first(&vals[1]),
                first(&vals[2]),
                first(&vals[3]),
                colour(body)
            );
            for (attr, s) in ["x1", "y1", "x2", "y2"].iter().zip(vals.iter()) {
                let _ = write!(
                    out,
                    r#"<animate attributeName="{attr}" dur="{dur:.3}s" repeatCount="indefinite" calcMode="discrete" values="{}"/>"#,
                    s.trim_end_matches(';')
                );
            }
            let _ = writeln!(out, "</line>");
        }
    }
    let _ = writeln!(out, "</svg>");
    out
}

/// The files [`write_plots`] writes.
pub const PLOT_FILES: [&str; 5] = [
    "fig13.svg",
    "fig13.png",
    "fig14.svg",
    "fig14.png",
    "walk.svg",
];

/// Write `fig13.{svg,png}`, `fig14.{svg,png}` and `walk.svg` into `dir`.
pub fn write_plots<const N: usize>(
    dir: &Path,
    w: &SpatialWalk<N>,
    spatial: &SpatialRobot,
) -> Result<Vec<String>, CliError> {
    let size = (1000, 900);
    let mut written = Vec::new();
    for (name, angles) in [("fig13", true), ("fig14", false)] {
        atomically(&dir.join(format!("{name}.svg")), |p| {
            joints_figure(
                SVGBackend::new(p, size).into_drawing_area(),
                w,
                spatial,
                angles,
            )
        })?;
        atomically(&dir.join(format!("{name}.png")), |p| {
            joints_figure(
                BitMapBackend::new(p, size).into_drawing_area(),
                w,
                spatial,
                angles,
            )
        })?;
        written.push(format!("{name}.svg"));
        written.push(format!("{name}.png"));
    }
    crate::atomic::write(&dir.join("walk.svg"), animation_svg(w, spatial).as_bytes())?;
    written.push("walk.svg".into());
    Ok(written)
}
