// A spec file whose interlock names a joint the URDF does not have: the error is at the path,
// as `file:line:col: message`.

pdac_macros::robot!(path = "robots/unknown_joint.toml");

fn main() {}
