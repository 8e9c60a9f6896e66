//! What the spatial plant's tests share: the reference robot's spatial files walked with the
//! lateral placement.

use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Sagittal;
use pdac_sim::plant::spatial::SpatialSettings;
use pdac_sim::walk::{Command, WalkOptions};
use pdac_sim::walk_spatial::{SpatialLateral, SpatialRobot, SpatialWalk, walk_spatial};

/// `robots/gorilla2/<file>`.
pub fn robot(file: &str) -> SpatialRobot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/gorilla2")
        .join(file);
    SpatialRobot::load(&path).unwrap()
}

/// The reference command's first `steps` steps on `spatial`, its lateral plane driven by the
/// generated lateral robot with the spatial robot's CIPM, from the lateral design's release.
pub fn placed_walk(spatial: &SpatialRobot, steps: usize) -> SpatialWalk<3> {
    let mut lateral = Lateral::default();
    lateral.params.m_body = spatial.mass;
    lateral.params.Ixx_body = spatial.cipm.inertia;
    lateral.params.l0 = spatial.cipm.l0;
    let options = spatial.lateral_options();
    let cmd = Command {
        steps,
        ..Command::default()
    };
    walk_spatial(
        &Sagittal::default(),
        spatial,
        Some(SpatialLateral {
            robot: &lateral,
            options: &options,
        }),
        &cmd,
        &WalkOptions::default(),
        SpatialSettings::default(),
        None,
        |_| {},
    )
    .unwrap()
}
