//! Whether a walk did what it was asked ([`assess`]): the commanded gait reached in the steady
//! state, the servos within their torque limit, no step of zero length in time, with
//! [`Hint`]s at the likely cause when not. The hints name the settings they concern (the
//! command, the design, the servo gains); the command line words them with its flags.

use pdac_runtime::math::Readable;

use crate::plant::FallReason;
use crate::walk::{PlantKind, StepRecord, Walk, WalkOptions};

/// A walk's judgement (see [`assess`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// The last `steady_steps` steps are within 10 % of λᵈ and 5 % of Tᵈ and the walk did not
    /// fall.
    pub reached: bool,
    /// How many final steps were judged (up to 10, after the ramp).
    pub steady_steps: usize,
    /// The largest relative step-length error over those steps.
    pub step_length_error: f64,
    /// The largest relative period error over those steps.
    pub period_error: f64,
    /// The largest servo torque before clipping over the walk (N·m; 0 on the reduced plant).
    pub peak_torque: f64,
    /// The servos' torque limit (N·m; full plant only).
    pub torque_limit: Option<f64>,
    /// Whether a servo asked for more than the limit (its torque was clipped).
    pub saturated: bool,
    /// What went wrong and what to try.
    pub hints: Vec<Hint>,
}

/// What went wrong in a walk and what to try. Its `Display` names the settings of
/// [`WalkOptions`] and [`crate::walk::Command`]; `pdac walk` words it with its flags.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hint {
    /// The walk fell (the advice depends on how).
    Fell(FallReason),
    /// A servo asked for more than the torque limit.
    Saturated {
        /// The largest torque asked for (N·m).
        peak_torque: f64,
        /// The limit (N·m).
        limit: f64,
    },
    /// The first step lasted no time: the start is already past the step angle the stabiliser
    /// chose.
    FirstStepInstant,
    /// The walk ended before the steady state could be judged.
    TooShortToJudge,
    /// The steady steps are off the command.
    GaitNotReached {
        /// The largest relative step-length error of the judged steps.
        step_length_error: f64,
        /// The largest relative period error of the judged steps.
        period_error: f64,
        /// Whether the walk was on the full plant (its servos can be made stiffer).
        full_plant: bool,
    },
}

impl core::fmt::Display for Hint {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Hint::Fell(reason) => f.write_str(&fell_advice(reason)),
            Hint::Saturated { peak_torque, limit } => write!(
                f,
                "the servos hit their torque limit ({} > {} N·m): raise the torque limit or \
                 lower the velocity-servo bandwidth",
                Readable(*peak_torque),
                Readable(*limit)
            ),
            Hint::FirstStepInstant => f.write_str(FIRST_STEP_INSTANT),
            Hint::TooShortToJudge => f.write_str(TOO_SHORT_TO_JUDGE),
            Hint::GaitNotReached {
                step_length_error,
                period_error,
                full_plant,
            } => write!(
                f,
                "the commanded gait is not reached (step length off by {:.1} %, period by \
                 {:.1} %): try designing the free parameter for the command{}",
                100.0 * step_length_error,
                100.0 * period_error,
                if *full_plant {
                    ", or stiffer servos (velocity bandwidth, connection gains)"
                } else {
                    ""
                }
            ),
        }
    }
}

/// [`Hint::FirstStepInstant`]'s message, which names no setting.
const FIRST_STEP_INSTANT: &str = "the first step lasted no time: the start is already past \
    the step angle the stabiliser chose";

/// [`Hint::TooShortToJudge`]'s message, which names no setting.
const TOO_SHORT_TO_JUDGE: &str =
    "the walk is too short to judge the steady state: walk more steps than the ramp";

/// The advice for a fall, in the library's words.
fn fell_advice(f: &FallReason) -> String {
    match f {
        FallReason::StabiliserUnreachable => "the stabiliser found no step angle: the robot has \
            too little or too much energy for any step on the interlock's range; try designing \
            the gait or a shorter commanded step length"
            .into(),
        FallReason::FellBackward { .. } => "the robot fell back: it had too little energy to get \
            over the top of its pendulum; try designing the gait (a periodic gait) or a larger \
            start speed"
            .into(),
        FallReason::ThetaOutOfRange { .. } => "theta left the interlock's range: widen [theta] \
            range in the spec or command a shorter step"
            .into(),
        FallReason::HipTooLow { .. } => "the centre of mass dropped too low: the servos do not \
            hold the interlock (raise the velocity-servo bandwidth) or the gait is not feasible"
            .into(),
        FallReason::ControllerUndefined { .. } => "the servo targets are undefined: a joint left \
            the range where its interlock can be inverted"
            .into(),
        other => format!("the walk ended: {other}"),
    }
}

/// Judge a walk (see [`Assessment`]).
pub fn assess<const N: usize>(w: &Walk<N>, opts: &WalkOptions) -> Assessment {
    let cmd = &w.command;
    let after_ramp: Vec<&StepRecord> = w.steps.iter().filter(|s| s.step > cmd.ramp_steps).collect();
    let k = after_ramp.len().min(10);
    let last = &after_ramp[after_ramp.len() - k..];
    let rel = |x: f64, want: f64| ((x - want) / want).abs();
    let step_length_error = last
        .iter()
        .map(|s| rel(s.step_length, cmd.step_length))
        .fold(0.0, f64::max);
    let period_error = last
        .iter()
        .map(|s| rel(s.period, cmd.period))
        .fold(0.0, f64::max);
    let reached = w.fell.is_none() && k > 0 && step_length_error <= 0.10 && period_error <= 0.05;
    let peak_torque = w.steps.iter().map(|s| s.peak_torque).fold(0.0, f64::max);
    let torque_limit = (w.plant == PlantKind::Full).then_some(opts.full.torque_limit);
    let saturated = torque_limit.is_some_and(|l| peak_torque > l);
    let mut hints = Vec::new();
    if let Some(f) = w.fell {
        hints.push(Hint::Fell(f));
    }
    if saturated {
        hints.push(Hint::Saturated {
            peak_torque,
            limit: opts.full.torque_limit,
        });
    }
    if w.steps.first().is_some_and(|s| s.period <= 1e-9) {
        hints.push(Hint::FirstStepInstant);
    }
    if w.fell.is_none() && !reached {
        hints.push(if k == 0 {
            Hint::TooShortToJudge
        } else {
            Hint::GaitNotReached {
                step_length_error,
                period_error,
                full_plant: w.plant == PlantKind::Full,
            }
        });
    }
    Assessment {
        reached,
        steady_steps: k,
        step_length_error,
        period_error,
        peak_torque,
        torque_limit,
        saturated,
        hints,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every hint the library gives, one a variant and one a way to fall.
    fn every_hint() -> Vec<Hint> {
        let falls = [
            FallReason::FellBackward { theta: 0.1 },
            FallReason::ThetaOutOfRange { theta: 0.1 },
            FallReason::HipTooLow { height: 0.5 },
            FallReason::ControllerUndefined { theta: 0.1 },
            FallReason::Stalled { time: 2.0 },
            FallReason::StabiliserUnreachable,
            FallReason::SingularImpact,
            FallReason::NumericalFailure,
            FallReason::LateralFell { phi: 0.2 },
            FallReason::LateralController("no opening"),
            FallReason::Flight { theta: 0.1 },
            FallReason::StepTooShort { time: 0.01 },
            FallReason::Slipped { ratio: 0.9 },
        ];
        let mut hints: Vec<Hint> = falls.into_iter().map(Hint::Fell).collect();
        hints.extend([
            Hint::Saturated {
                peak_torque: 120.0,
                limit: 100.0,
            },
            Hint::FirstStepInstant,
            Hint::TooShortToJudge,
            Hint::GaitNotReached {
                step_length_error: 0.2,
                period_error: 0.1,
                full_plant: true,
            },
        ]);
        hints
    }

    #[test]
    fn hints_name_settings_not_command_line_flags() {
        for h in every_hint() {
            let text = h.to_string();
            assert!(!text.contains("--"), "{h:?} names a flag: {text}");
            assert!(!text.is_empty() && !text.contains("  "), "{h:?}: {text:?}");
        }
    }
}
