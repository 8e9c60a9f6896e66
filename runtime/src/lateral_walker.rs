//! The lateral robot contract: what the 3-D walk needs of a lateral model in the form of the
//! Collision Inverted Pendulum Model (paper Sec. 3.2, Figs. 5-7), emitted by the compiler for
//! every spec of that form — two joints, the passive angle φ of the pendulum about its foot and
//! the length l of the pendulum, two phases `A` (falling away from the foot, Eqs. 50-53) and `B`
//! (swinging up toward it, Eqs. 54-56) whose interlocks l = f(φ) depend on the step's run-time
//! parameters `phi0`, `phi1`, `phi2`, `phi3` and `dl` (a [`Step`]), and the nominal length `l0`.

use crate::lateral::Step;
use crate::model::{FullModel, ReducedModel};

/// A reduced phase model with an equivalent form whose θ-free coefficients are computed once
/// (the emitted `Phase…::precompute()`): the same M, G, D and F, equal to rounding.
pub trait Precompute<const N: usize> {
    /// The precomputed form.
    type Out: ReducedModel<N>;
    /// Computes the coefficients.
    fn precompute(&self) -> Self::Out;
}

/// A lateral robot in the CIPM form (see the module doc). q = (φ, l).
pub trait LateralWalker: Clone {
    /// The full 2-DOF model in (φ, l).
    type Full: FullModel<2>;
    /// Phase A's reduced model.
    type PhaseA: ReducedModel<2> + Precompute<2>;
    /// Phase B's reduced model.
    type PhaseB: ReducedModel<2> + Precompute<2>;

    /// The robot's name.
    fn name(&self) -> &str;
    /// The full model with the robot's parameters.
    fn full(&self) -> Self::Full;
    /// The two phases' reduced models for the step `s` (its φ₀…φ₃ and Δl set, every other
    /// parameter the robot's).
    fn phases(&self, s: &Step) -> (Self::PhaseA, Self::PhaseB);
    /// The step of the robot's own parameters (the spec's defaults).
    fn step(&self) -> Step;
    /// The nominal pendulum length l₀ (m).
    fn nominal_length(&self) -> f64;
}
