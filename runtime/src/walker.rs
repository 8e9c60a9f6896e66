//! The robot contract: everything the PDAC controller and the simulator's plants need of a
//! walking robot, derived by the compiler from the URDF and the interlocking spec and never
//! written by hand. Emitted code implements [`Walker`] for every spec with one phase, the
//! contacts `stance_foot` and `swing_foot` and a `[relabel]` (the emitted module says why when
//! it does not); the compiler's tapes implement it too, for specs that are not compiled in.
//!
//! A walker is a value: its parameters (the URDF's numbers and the spec's runtime parameters)
//! are read and set by name ([`Walker::parameter`], [`Walker::set_parameter`]), so gait design,
//! studies and a command line can change any of them without knowing the robot's fields.

use core::fmt;

use crate::model::{FullModel, ReducedModel, RigidImpact};

/// The reduced foot-contact maps at θ⁻ (paper Eqs. 36-40).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactMaps {
    /// θ⁺ after the impact and the relabelling.
    pub theta_plus: f64,
    /// The paper's gain H_s = θ̇⁺/θ̇⁻ (Eqs. 36-39, the pendulums from each foot to the centre
    /// of mass).
    pub paper_gain: f64,
    /// The exact gain on the interlock (angular momentum about the new contact conserved, the
    /// velocities before and after on the interlock).
    pub exact_gain: f64,
}

/// Why a parameter could not be set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterError {
    /// The robot has no parameter of that name.
    Unknown,
    /// The value is NaN or infinite.
    NotFinite,
    /// The robot's D(θ) is a Chebyshev expansion tabulated at the compiled parameters (the
    /// interlock's M·G has no closed-form antiderivative), so changing a parameter would make D
    /// disagree with M and G: recompile the spec with the new value instead.
    Tabulated,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ParameterError::Unknown => "the robot has no parameter of that name",
            ParameterError::NotFinite => "a parameter's value must be a finite number",
            ParameterError::Tabulated => {
                "the robot's D(theta) is a Chebyshev expansion tabulated at the compiled \
                 parameters: recompile the spec with the new value instead"
            }
        })
    }
}

impl core::error::Error for ParameterError {}

/// A walking robot as the compiler derived it: its full model, its reduced phase, the impact
/// maps, its contacts, θ of a configuration and its parameters by name. `N` is the number of
/// joints.
pub trait Walker<const N: usize>: Clone {
    /// The full model (M, G, C; paper Eq. 3).
    type Full: FullModel<N> + Clone;
    /// The reduced target dynamics of the phase (Eqs. 7-12).
    type Phase: ReducedModel<N> + Clone;
    /// The same reduced model as the controller evaluates it at each impact: its θ-free
    /// coefficients computed once for the parameters (equal to [`Walker::Phase`] to rounding).
    type Planner: ReducedModel<N> + Clone;

    /// The robot's name (the spec's `[robot] name`).
    fn name(&self) -> &str;
    /// The index in q of the passive joint (the stance ankle, τ = 0, Eq. 1).
    fn passive(&self) -> usize;
    /// The full model with the current parameters.
    fn full(&self) -> Self::Full;
    /// The reduced phase with the current parameters.
    fn phase(&self) -> Self::Phase;
    /// [`Walker::phase`] in the controller's form.
    fn planner(&self) -> Self::Planner;
    /// The reduced impact maps at θ⁻ = `theta_minus` (Eqs. 36-40).
    fn impact(&self, theta_minus: f64) -> ImpactMaps;
    /// The full rigid impact of the swing foot with relabelling; `None` if the contact system
    /// is singular.
    fn rigid_impact(&self, q: &[f64; N], qd: &[f64; N]) -> Option<RigidImpact<N>>;
    /// World position of the stance contact (`stance_foot`).
    fn stance_contact(&self, q: &[f64; N]) -> [f64; 3];
    /// World position of the swing contact (`swing_foot`).
    fn swing_contact(&self, q: &[f64; N]) -> [f64; 3];
    /// ∂/∂q of the swing contact's position (rows x, y, z).
    fn swing_contact_jacobian(&self, q: &[f64; N]) -> [[f64; N]; 3];
    /// World position of the whole robot's centre of mass.
    fn center_of_mass(&self, q: &[f64; N]) -> [f64; 3];
    /// ∂/∂q of the centre of mass (rows x, y, z).
    fn center_of_mass_jacobian(&self, q: &[f64; N]) -> [[f64; N]; 3];
    /// θ of a measured configuration: the inverse of the passive joint's interlock
    /// θ_p = aθ + b (affine, as the impact maps require), θ = (q_p − b)/a with the current
    /// parameters (e.g. the slope β).
    fn theta_of_q(&self, q: &[f64; N]) -> f64;
    /// The number of parameters.
    fn parameter_count(&self) -> usize;
    /// The name of parameter `i` (declaration order: the URDF's numbers, then the spec's).
    fn parameter_name(&self, i: usize) -> Option<&str>;
    /// The value of a parameter by name.
    fn parameter(&self, name: &str) -> Option<f64>;
    /// Set a parameter by name.
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ParameterError>;

    /// The joint names in q order.
    fn joint_names(&self) -> [&str; N];

    /// The spec's `[gait]`: the parameter that gait design solves for by default and the
    /// interval it is searched on; `None` if the spec names none.
    fn design_parameter(&self) -> Option<(&str, (f64, f64))>;

    /// The step length of a configuration: the swing contact's horizontal (x) offset from the
    /// stance contact, the step length at touchdown.
    fn step_length(&self, q: &[f64; N]) -> f64 {
        self.swing_contact(q)[0] - self.stance_contact(q)[0]
    }

    /// The height of the swing contact above the stance contact (z), for clearance and
    /// touchdown checks.
    fn swing_height(&self, q: &[f64; N]) -> f64 {
        self.swing_contact(q)[2] - self.stance_contact(q)[2]
    }

    /// The step length on the interlock at θ: [`Walker::step_length`] of q = f(θ).
    fn step_length_at(&self, theta: f64) -> f64 {
        self.step_length(&self.phase().q(theta))
    }
}
