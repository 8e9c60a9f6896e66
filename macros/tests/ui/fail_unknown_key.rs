// A misspelled key: one error, at the key, and none from the code that uses the robot.

mod gorilla {
    pdac_macros::robot!(pth = "../../../robots/gorilla2/sagittal.toml");
}

use gorilla::{PhaseMain, Robot};
use pdac_runtime::{FullModel, ReducedModel};

fn main() {
    let robot: Robot = Robot::default();
    let _ = robot.mass_matrix(&[0.0; 3]);
    let phase: PhaseMain = robot.phase_main();
    let _ = phase.f(0.0, 1.0);
}
