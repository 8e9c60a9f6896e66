//! Synthetic robots for benchmarks and tests: spatial serial chains of any length, with mixed
//! joint axes, rotated joint frames and full inertia tensors, as URDF text. Deterministic for a
//! given seed; joints are named `j1 … jn` and links `link0 … linkn`, in q order.

use std::fmt::Write;

/// A small deterministic generator (64-bit LCG, high bits), so that chains do not depend on
/// a random-number crate's version.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// URDF text of a serial chain of `n` revolute joints. Axes cycle through x, y, z and an
/// oblique unit axis; joint origins are rotated by random roll-pitch-yaw angles; each link is a
/// box-like body (principal moments from random box sides, so the triangle inequality holds)
/// whose inertia frame is rotated, giving a full tensor.
pub fn serial_chain(n: usize, seed: u64) -> String {
    let mut r = Lcg(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<?xml version=\"1.0\"?>\n<robot name=\"chain{n}\">\n  <link name=\"link0\"/>"
    );
    for k in 1..=n {
        let m = r.range(0.5, 3.0);
        let (a, b, c) = (r.range(0.05, 0.2), r.range(0.05, 0.2), r.range(0.1, 0.4));
        let p = [
            m / 12.0 * (b * b + c * c),
            m / 12.0 * (a * a + c * c),
            m / 12.0 * (a * a + b * b),
        ];
        let rpy = [r.range(-0.5, 0.5), r.range(-0.5, 0.5), r.range(-0.5, 0.5)];
        let rot = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        let i = rot.matrix()
            * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(p))
            * rot.matrix().transpose();
        let com = [
            r.range(-0.03, 0.03),
            r.range(-0.03, 0.03),
            r.range(0.05, 0.2),
        ];
        let _ = writeln!(
            s,
            "  <link name=\"link{k}\">\n    <inertial>\n      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n      <mass value=\"{m}\"/>\n      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>\n  </link>",
            com[0],
            com[1],
            com[2],
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)]
        );
        let axis = match k % 4 {
            0 => "1 0 0",
            1 => "0 1 0",
            2 => "0 0 1",
            _ => "0.6 0 0.8",
        };
        let xyz = if k == 1 {
            [0.0; 3]
        } else {
            [
                r.range(-0.02, 0.02),
                r.range(-0.02, 0.02),
                r.range(0.15, 0.35),
            ]
        };
        let orpy = [r.range(-0.5, 0.5), r.range(-0.5, 0.5), r.range(-0.5, 0.5)];
        let _ = writeln!(
            s,
            "  <joint name=\"j{k}\" type=\"revolute\">\n    <parent link=\"link{}\"/>\n    <child link=\"link{k}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>\n    <axis xyz=\"{axis}\"/>\n    <limit lower=\"-6.283185307179586\" upper=\"6.283185307179586\" effort=\"1000\" velocity=\"1000\"/>\n  </joint>",
            k - 1,
            xyz[0],
            xyz[1],
            xyz[2],
            orpy[0],
            orpy[1],
            orpy[2]
        );
    }
    s.push_str("</robot>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chains_parse_and_are_deterministic() {
        for n in [1, 3, 24] {
            let text = serial_chain(n, 7);
            assert_eq!(text, serial_chain(n, 7));
            let robot = crate::parse_urdf(&text).expect("valid URDF");
            assert_eq!(robot.dof(), n);
            assert_eq!(
                robot.joint_names().last().map(String::as_str),
                Some(format!("j{n}").as_str())
            );
        }
        assert_ne!(serial_chain(3, 1), serial_chain(3, 2));
    }
}
