// An inline spec with an expression syntax error: the error is at the literal, with the line
// and column of the problem within the spec.

pdac_macros::robot!(
    spec = r#"
[robot]
name = "broken"
urdf = "../../../robots/gorilla2/sagittal.urdf"

[theta]
symbol = "theta"
passive = "ankle"
range = [-0.35, 0.35]

[interlock]
ankle = "theta"
hip_swing = "2*theta +"
hip_trunk = "theta"
"#
);

fn main() {}
