//! The lateral pendulum's foot-contact map (Eqs. 63-67, `pdac_runtime::cipm`) against a direct
//! geometric computation on the shipped lateral model: the centre of mass's position and
//! velocity at the end of phase A from the compiled interlock, the new pendulum from the other
//! foot (`foot_width` = 0.16 m away, robots/gorilla2/reference-params.json), and the angular rate
//! of that pendulum, (r × v)/|r|², which is what a perfectly inelastic point contact keeps.

use pdac_codegen::compile::compile_file;
use pdac_runtime::cipm::{exact_impact_gain, paper_impact_gain};

use crate::common::root;

#[test]
fn lateral_impact_gain_is_the_geometric_one() {
    let c = compile_file(&root().join("robots/gorilla2/lateral.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let (phi1, phi2, width, m, j) = (0.1585, -0.1089, 0.16, 22.0, 0.6);
    let a = &c.eval_phase("A", &[phi1]).unwrap()[0];
    let b = &c.eval_phase("B", &[phi2]).unwrap()[0];
    let (l_a, a1) = (a.q[1], a.dq_dtheta[1]);
    let (l_b, lb_dot) = (b.q[1], b.dq_dtheta[1]);
    assert!(
        (l_a - 0.602).abs() < 1e-12 && (l_b - 0.598).abs() < 1e-12,
        "l_A {l_a}, l_B {l_b}"
    );
    assert!(lb_dot.abs() < 1e-12, "f_B'(phi2) = 0");
    // World frame (y lateral, z up), old foot at the origin, new foot at (width, 0).
    let p = [l_a * phi1.sin(), l_a * phi1.cos()];
    let r = [p[0] - width, p[1]];
    let r_len = (r[0] * r[0] + r[1] * r[1]).sqrt();
    // The spec's phi1, phi2 put the COM at one place seen from both feet (to 4 decimals).
    assert!((r_len - l_b).abs() < 2e-4, "|r| {r_len} vs l_B {l_b}");
    assert!(
        (r[0].atan2(r[1]) - phi2).abs() < 2e-4,
        "angle {} vs phi2 {phi2}",
        r[0].atan2(r[1])
    );
    // Velocity for phi1_dot = 1: l_dot e_r + l e_phi.
    let (e_r, e_phi) = ([phi1.sin(), phi1.cos()], [phi1.cos(), -phi1.sin()]);
    let v = [a1 * e_r[0] + l_a * e_phi[0], a1 * e_r[1] + l_a * e_phi[1]];
    let cross = r[1] * v[0] - r[0] * v[1];
    let point_mass = cross / (r_len * r_len);
    // Eq. (64) evaluated at the pendulum's actual angle from the new foot.
    let phi2_actual = r[0].atan2(r[1]);
    let h = paper_impact_gain(a1, l_a, r_len, phi1, phi2_actual);
    assert!(
        (h - point_mass).abs() < 1e-12,
        "H_l {h} vs geometric {point_mass}"
    );
    // With the pendulum's own inertia J, angular momentum about the new foot.
    let exact = (m * cross + j) / (m * r_len * r_len + j);
    let e = exact_impact_gain(m, j, a1, l_a, r_len, phi1, phi2_actual);
    assert!((e - exact).abs() < 1e-12, "{e} vs {exact}");
    eprintln!("lateral impact at the reference gait: H_l = {h:.6}, with J = {e:.6}");
    assert!(
        h > 0.9 && h < 1.0 && e > h,
        "J carries its own rotation through the impact"
    );
}
