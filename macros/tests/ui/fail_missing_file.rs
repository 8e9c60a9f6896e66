// A spec file that is not there: the error is at the path, naming where it was looked for,
// and the code that uses the robot (here at the crate's root) adds no error of its own.

pdac_macros::robot!(path = "robots/walker.toml");

fn main() {
    let _ = Robot::default().phase_main();
}
