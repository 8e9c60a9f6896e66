//! What the plants and the walk need of a robot: the emitted full model, the reduced phase,
//! the impact maps and the rigid impact, behind one trait so that the simulator is generic
//! over the robot. Implemented for the emitted reference robot ([`Gorilla2`]); other shipped
//! robots can implement it later.

use pdac_generated::gorilla2_sagittal::{Params, PhaseMain, PhaseMainPrecomputed, Robot};
use pdac_runtime::{FullModel, ReducedModel, RigidImpact};

/// A robot walking in the sagittal plane with one phase: the emitted full model, its reduced
/// target dynamics, the foot-contact maps and the robot's few geometric facts.
pub trait SagittalRobot<const N: usize>: Clone {
    /// The emitted full model.
    type Full: FullModel<N> + Copy;
    /// The emitted reduced model of the phase.
    type Phase: ReducedModel<N> + Copy;
    /// The same reduced model as the controller evaluates it at each impact: the emitted
    /// `precompute()` form, whose θ-free coefficients are computed once for the parameters (the
    /// same M, G, D and F, regrouped; equal to rounding).
    type Planner: ReducedModel<N> + Copy;
    /// The robot's name (the spec's `[robot] name`).
    fn name(&self) -> &'static str;
    /// The full model with the robot's parameters.
    fn full(&self) -> Self::Full;
    /// The reduced phase with the robot's parameters.
    fn phase(&self) -> Self::Phase;
    /// [`SagittalRobot::phase`] in the controller's form ([`SagittalRobot::Planner`]).
    fn planner(&self) -> Self::Planner;
    /// The same robot with the trunk lean γ set (the gait design's free parameter).
    fn with_gamma(&self, gamma: f64) -> Self;
    /// The robot's trunk lean γ.
    fn gamma(&self) -> f64;
    /// The index of the passive joint (the stance ankle, τ = 0).
    fn passive(&self) -> usize;
    /// l₁: the leg length from the stance foot to the hip (Eq. 43).
    fn leg_length(&self) -> f64;
    /// The joint names in q order.
    fn joint_names(&self) -> [&'static str; N] {
        <Self::Full as FullModel<N>>::JOINTS
    }
    /// The reduced impact maps at θ⁻: (θ⁺, the paper's H_s, the exact gain on the interlock).
    fn impact(&self, theta_minus: f64) -> (f64, f64, f64);
    /// The full rigid impact of the swing foot (with relabelling); `None` if singular.
    fn rigid_impact(&self, q: &[f64; N], qd: &[f64; N]) -> Option<RigidImpact<N>>;
    /// World position of the swing foot.
    fn swing_foot(&self, q: &[f64; N]) -> [f64; 3];
    /// Height of the hip above the stance foot.
    fn hip_height(&self, q: &[f64; N]) -> f64;
    /// The measured θ of a configuration (from the passive joint and the ground slope).
    fn theta_of_q(&self, q: &[f64; N]) -> f64;
}

/// The emitted reference robot `gorilla2_sagittal` (paper Fig. 3).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Gorilla2 {
    /// The emitted parameters (defaults: the URDF's and spec's values).
    pub params: Params,
}

impl SagittalRobot<3> for Gorilla2 {
    type Full = Robot;
    type Phase = PhaseMain;
    type Planner = PhaseMainPrecomputed;
    fn name(&self) -> &'static str {
        "gorilla2_sagittal"
    }
    fn full(&self) -> Robot {
        Robot {
            params: self.params,
        }
    }
    fn phase(&self) -> PhaseMain {
        PhaseMain {
            params: self.params,
        }
    }
    fn planner(&self) -> PhaseMainPrecomputed {
        self.phase().precompute()
    }
    fn with_gamma(&self, gamma: f64) -> Self {
        Gorilla2 {
            params: Params {
                pitch_hip_trunk: gamma,
                ..self.params
            },
        }
    }
    fn gamma(&self) -> f64 {
        self.params.pitch_hip_trunk
    }
    fn passive(&self) -> usize {
        0
    }
    fn leg_length(&self) -> f64 {
        self.params.z_hip_swing
    }
    fn impact(&self, theta_minus: f64) -> (f64, f64, f64) {
        self.phase().impact(theta_minus)
    }
    fn rigid_impact(&self, q: &[f64; 3], qd: &[f64; 3]) -> Option<RigidImpact<3>> {
        self.full().rigid_impact(q, qd)
    }
    fn swing_foot(&self, q: &[f64; 3]) -> [f64; 3] {
        self.full().contact_swing_foot(q)
    }
    fn hip_height(&self, q: &[f64; 3]) -> f64 {
        self.params.z_hip_swing * q[0].cos()
    }
    fn theta_of_q(&self, q: &[f64; 3]) -> f64 {
        q[0] + self.params.beta
    }
}

/// The shipped robots the simulator can walk, by the spec's path or name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shipped {
    /// `robots/gorilla2/sagittal.toml`.
    Gorilla2Sagittal,
    /// `robots/gorilla2`: the folder with both plane models (`sagittal.toml`, `lateral.toml`),
    /// walked in 3-D.
    Gorilla2,
}

impl Shipped {
    /// The robot of a spec path (`robots/gorilla2/sagittal.toml`), a robot folder
    /// (`robots/gorilla2`) or a name (`gorilla2_sagittal`, `gorilla2`); `None` for any other.
    pub fn from_spec(spec: &str) -> Option<Shipped> {
        let s = spec.replace('\\', "/");
        let s = s.trim_end_matches('/');
        if s == "gorilla2_sagittal" || s.ends_with("gorilla2/sagittal.toml") {
            Some(Shipped::Gorilla2Sagittal)
        } else if s == "gorilla2" || s.ends_with("/gorilla2") {
            Some(Shipped::Gorilla2)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_by_path_or_name() {
        assert_eq!(
            Shipped::from_spec("robots/gorilla2/sagittal.toml"),
            Some(Shipped::Gorilla2Sagittal)
        );
        assert_eq!(
            Shipped::from_spec("gorilla2_sagittal"),
            Some(Shipped::Gorilla2Sagittal)
        );
        assert_eq!(Shipped::from_spec("robots/rabbit/rabbit.toml"), None);
        assert_eq!(
            Shipped::from_spec("robots/gorilla2/"),
            Some(Shipped::Gorilla2)
        );
        assert_eq!(Shipped::from_spec("gorilla2"), Some(Shipped::Gorilla2));
        let r = Gorilla2::default();
        assert_eq!(r.joint_names().len(), 3);
        assert!((r.leg_length() - 0.5).abs() < 1e-15);
    }
}
