//! Inertia tensors that no rigid body has, and what to do with them.
//!
//! A rigid body's rotational inertia about its centre of mass has principal moments
//! A ≤ B ≤ C that are non-negative and satisfy the triangle inequality A + B ≥ C (a consequence
//! of a non-negative mass density: A + B − C = 2∫z² dm). Tensors exported from CAD often break
//! it. pdac refuses them by default ([`InertiaPolicy::Strict`]); [`InertiaPolicy::AsGiven`]
//! evaluates them as Pinocchio does (which does not check), with a warning per link;
//! [`InertiaPolicy::Balance`] repairs them as MuJoCo's `<compiler balanceinertia="true">` does:
//! all three principal moments set to their mean, so the tensor becomes (tr I / 3)·𝟙, with a
//! warning per change.

use nalgebra::{Matrix3, SymmetricEigen};

/// How inertia tensors that break the rigid-body conditions are treated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum InertiaPolicy {
    /// Refuse them (the default).
    #[default]
    Strict,
    /// Evaluate them as given (as Pinocchio does), with a warning per link.
    AsGiven,
    /// Set the principal moments to their mean (as MuJoCo's `balanceinertia`), with a warning
    /// per link changed.
    Balance,
}

impl InertiaPolicy {
    /// The policies by their names: `strict`, `as-given`, `balance`.
    pub const ALL: [InertiaPolicy; 3] = [
        InertiaPolicy::Strict,
        InertiaPolicy::AsGiven,
        InertiaPolicy::Balance,
    ];

    /// Its name on the command line and in specs.
    pub fn name(self) -> &'static str {
        match self {
            InertiaPolicy::Strict => "strict",
            InertiaPolicy::AsGiven => "as-given",
            InertiaPolicy::Balance => "balance",
        }
    }

    /// The policy of a name, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl std::fmt::Display for InertiaPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for InertiaPolicy {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Self::from_name(s).ok_or_else(|| {
            format!("unknown inertia policy '{s}' (expected strict, as-given or balance)")
        })
    }
}

/// How a URDF is read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UrdfOptions {
    /// What to do with inertia tensors no rigid body has.
    pub inertia: InertiaPolicy,
    /// Leave `<mimic>` tags out (with a warning that counts them) instead of resolving them:
    /// for a model whose mimic joints are independent, where a tag naming an unknown joint
    /// means nothing.
    pub ignore_mimics: bool,
}

/// The principal moments (ascending) of the tensor `[ixx, ixy, ixz, iyy, iyz, izz]`, and a
/// tolerance for comparing them; `None` if the eigen-decomposition fails.
pub(super) fn principal_moments(inertia: [f64; 6]) -> Option<([f64; 3], f64)> {
    let scale = inertia.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return Some(([0.0; 3], 0.0));
    }
    let [ixx, ixy, ixz, iyy, iyz, izz] = inertia.map(|v| v / scale);
    let m = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let eigen = SymmetricEigen::try_new(m, f64::EPSILON, 10_000)?;
    let mut e = [
        eigen.eigenvalues[0],
        eigen.eigenvalues[1],
        eigen.eigenvalues[2],
    ];
    e.sort_by(f64::total_cmp);
    let tol = 1e-12 * e.iter().map(|v| v.abs()).sum::<f64>() * scale;
    Some((e.map(|v| v * scale), tol))
}

/// What is wrong with principal moments `[a, b, c]` (ascending), if anything.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Defect {
    /// A negative moment.
    NotPositiveSemiDefinite,
    /// a + b < c.
    Triangle,
}

/// The defect of principal moments (ascending) with tolerance `tol`; NaN moments fail the
/// first test.
pub(super) fn defect([a, b, c]: [f64; 3], tol: f64) -> Option<Defect> {
    let semi_definite = a >= -tol;
    // Ascending order: a + b >= c is the only one of the three inequalities that can fail.
    let triangle = a + b >= c - tol;
    if !semi_definite {
        Some(Defect::NotPositiveSemiDefinite)
    } else if !triangle {
        Some(Defect::Triangle)
    } else {
        None
    }
}

/// MuJoCo's `balanceinertia`: the tensor with all principal moments at their mean,
/// `(tr I / 3)·𝟙` as `[ixx, ixy, ixz, iyy, iyz, izz]`; `None` if the mean is not positive.
pub(super) fn balanced(inertia: [f64; 6]) -> Option<[f64; 6]> {
    let mean = (inertia[0] + inertia[3] + inertia[5]) / 3.0;
    (mean > 0.0 && mean.is_finite()).then_some([mean, 0.0, 0.0, mean, 0.0, mean])
}

/// The links' physics under parameter overrides (`--set m_trunk=…`, `--set Iyy_trunk=…`, the
/// names [`crate::dynamics`] gives a link's mass and its inertia in the link frame): every mass
/// non-negative, and, unless `policy` is [`InertiaPolicy::AsGiven`], every tensor one that a
/// rigid body has. One message a broken link; links no override touches are as the URDF was
/// checked.
pub fn physical_overrides(
    robot: &crate::model::Robot,
    overrides: &[(String, f64)],
    policy: InertiaPolicy,
) -> Vec<String> {
    let get = |name: &str| {
        overrides
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    };
    let mut problems = Vec::new();
    for part in robot.bodies.iter().flat_map(|b| &b.parts) {
        let link = &part.link;
        let mass_name = format!("m_{link}");
        if let Some(m) = get(&mass_name)
            && (m.is_nan() || m < 0.0)
        {
            problems.push(format!(
                "--set {mass_name}={m}: the mass of link '{link}' must be non-negative"
            ));
        }
        if policy == InertiaPolicy::AsGiven {
            continue;
        }
        let names = ["Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz"].map(|k| format!("{k}_{link}"));
        if names.iter().all(|n| get(n).is_none()) {
            continue;
        }
        // The URDF's tensor in the link frame (as the dynamics names it), then the overrides.
        let i = &part.inertial;
        let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
        let rc = nalgebra::Rotation3::from_euler_angles(
            i.origin.rpy[0],
            i.origin.rpy[1],
            i.origin.rpy[2],
        );
        let t = rc.matrix()
            * Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
            * rc.matrix().transpose();
        let given = [
            t[(0, 0)],
            t[(0, 1)],
            t[(0, 2)],
            t[(1, 1)],
            t[(1, 2)],
            t[(2, 2)],
        ];
        let mut tensor = given;
        for (k, n) in names.iter().enumerate() {
            if let Some(v) = get(n) {
                tensor[k] = v;
            }
        }
        let set: Vec<String> = names
            .iter()
            .filter_map(|n| get(n).map(|v| format!("{n}={v}")))
            .collect();
        match principal_moments(tensor).map(|(m, tol)| (m, defect(m, tol))) {
            Some((_, None)) => {}
            Some((moments, Some(d))) => problems.push(format!(
                "--set {}: link '{link}' would have principal moments of inertia {}, {}, {}, \
                 which {}",
                set.join(" "),
                moments[0],
                moments[1],
                moments[2],
                match d {
                    Defect::NotPositiveSemiDefinite => "are not all non-negative",
                    Defect::Triangle => "break the triangle inequality",
                }
            )),
            None => problems.push(format!(
                "--set {}: link '{link}' would have an inertia tensor with no principal moments",
                set.join(" ")
            )),
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for p in InertiaPolicy::ALL {
            assert_eq!(p.name().parse::<InertiaPolicy>(), Ok(p));
        }
        assert!("loose".parse::<InertiaPolicy>().is_err());
    }

    #[test]
    fn defects_and_the_balance() {
        // A box: fine.
        let (m, tol) = principal_moments([2.0, 0.0, 0.0, 3.0, 0.0, 4.0]).unwrap();
        assert_eq!(defect(m, tol), None);
        // 1 + 1 < 3: the triangle inequality fails; the balance is the mean 5/3.
        let bad = [1.0, 0.0, 0.0, 1.0, 0.0, 3.0];
        let (m, tol) = principal_moments(bad).unwrap();
        assert_eq!(defect(m, tol), Some(Defect::Triangle));
        let b = balanced(bad).unwrap();
        assert!((b[0] - 5.0 / 3.0).abs() < 1e-15 && b[1] == 0.0);
        let (m, tol) = principal_moments(b).unwrap();
        assert_eq!(defect(m, tol), None);
        // A negative moment.
        let (m, tol) = principal_moments([-1.0, 0.0, 0.0, 1.0, 0.0, 1.0]).unwrap();
        assert_eq!(defect(m, tol), Some(Defect::NotPositiveSemiDefinite));
        // The trace is invariant under rotation, so the balance is too: a rotated tensor of
        // the same moments balances to the same mean.
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.9);
        let i = r.matrix()
            * Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 3.0))
            * r.matrix().transpose();
        let rotated = [
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)],
        ];
        let b2 = balanced(rotated).unwrap();
        assert!((b2[0] - b[0]).abs() < 1e-14);
    }
}
