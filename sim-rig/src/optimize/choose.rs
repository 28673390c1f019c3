//! Choosing one design from a front (the paper's screening before Table 5, issue 14 part 4):
//! ride comfort first, then handling, with road friendliness no worse than the original; then
//! rounding to manufacturable steps and re-evaluating the rounded design on the same problem.
//!
//! The rule, exactly:
//!
//! 1. keep the feasible front points whose RMS tire deflection is not above the original's;
//! 2. order them: first the points within `comfort_tolerance` (relative, default 1 %) of the
//!    lowest RMS body acceleration among them, by RMS suspension deflection (handling decides
//!    between designs of practically equal comfort); then the rest by body acceleration;
//! 3. take the first point, in that order, whose design rounded to [`RoundingSteps`] (to the
//!    nearest step, kept inside the problem's bounds) is feasible and still has a tire deflection
//!    not above the original's on re-evaluation.

use rig_optim::{Problem, Solution};
use serde::Serialize;

use super::problem::{Assessment, Design, SuspensionProblem};

/// Manufacturable step per decision variable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RoundingSteps {
    /// Bore and rod diameters, mm (default 1).
    pub diameter_mm: f64,
    /// Damping holes, mm (default 0.5).
    pub orifice_mm: f64,
    /// Accumulator charge volume, L (default 0.5).
    pub volume_l: f64,
}

impl Default for RoundingSteps {
    fn default() -> Self {
        Self {
            diameter_mm: 1.0,
            orifice_mm: 0.5,
            volume_l: 0.5,
        }
    }
}

impl RoundingSteps {
    /// The step of each variable, in vector order.
    pub fn per_variable(&self) -> [f64; 5] {
        [
            self.diameter_mm,
            self.diameter_mm,
            self.orifice_mm,
            self.orifice_mm,
            self.volume_l,
        ]
    }
}

/// Rounds `value` to the nearest multiple of `step`, then into `[lower, upper]` by whole steps.
pub fn round_to_step(value: f64, step: f64, lower: f64, upper: f64) -> f64 {
    if !(step > 0.0 && step.is_finite()) {
        return value.clamp(lower, upper);
    }
    let mut r = (value / step).round() * step;
    if r < lower {
        r = (lower / step).ceil() * step;
    }
    if r > upper {
        r = (upper / step).floor() * step;
    }
    r
}

/// The chosen design and how it was reached.
#[derive(Debug, Clone)]
pub struct Choice {
    /// The base file's design.
    pub original: Design,
    /// Its evaluation on the problem.
    pub original_assessment: Assessment,
    /// Index in the front of the point that was rounded.
    pub front_index: usize,
    /// That point's design, as the optimizer left it.
    pub raw: Design,
    /// Its evaluation (the optimizer's figures).
    pub raw_assessment: Assessment,
    /// The rounded design.
    pub rounded: Design,
    /// The rounded design re-evaluated.
    pub rounded_assessment: Assessment,
    /// Front points that passed step 1 of the rule.
    pub candidates: usize,
}

impl Choice {
    /// Change of each objective of the rounded design against the original, per cent (negative
    /// is better).
    pub fn change_percent(&self) -> [f64; 3] {
        let o = self.original_assessment.objectives;
        let r = self.rounded_assessment.objectives;
        [0, 1, 2].map(|i| (r[i] / o[i] - 1.0) * 100.0)
    }
}

/// Why no design could be chosen.
#[derive(Debug, thiserror::Error)]
pub enum ChoiceError {
    /// The base design itself is infeasible on this problem, so there is nothing to compare with.
    #[error("the original design is infeasible on this problem: {0}")]
    OriginalInfeasible(String),
    /// No feasible front point keeps the tire deflection at or below the original's.
    #[error(
        "no feasible point of the front ({front} points) has an RMS tire deflection at or below the original's {original_m:.5e} m"
    )]
    NoCandidate {
        /// Points in the front.
        front: usize,
        /// The original's RMS tire deflection, m.
        original_m: f64,
    },
    /// Every candidate became infeasible or worse on the tire once rounded.
    #[error(
        "none of the {0} candidates stays feasible with a tire deflection no worse than the original's once rounded"
    )]
    NoneSurvivesRounding(usize),
}

/// Applies the rule of the module doc to `front`.
pub fn choose_design(
    problem: &SuspensionProblem,
    front: &[Solution],
    steps: &RoundingSteps,
    comfort_tolerance: f64,
) -> Result<Choice, ChoiceError> {
    let original = Design::of(problem.base());
    let original_assessment = problem.assess(&original);
    if !original_assessment.is_feasible() {
        return Err(ChoiceError::OriginalInfeasible(
            original_assessment.reasons.join("; "),
        ));
    }
    let tire_limit = original_assessment.objectives[2];
    let mut candidates: Vec<usize> = (0..front.len())
        .filter(|&i| front[i].evaluation.is_feasible() && front[i].objectives()[2] <= tire_limit)
        .collect();
    if candidates.is_empty() {
        return Err(ChoiceError::NoCandidate {
            front: front.len(),
            original_m: tire_limit,
        });
    }
    let acc = |i: usize| front[i].objectives()[0];
    let susp = |i: usize| front[i].objectives()[1];
    candidates.sort_by(|&a, &b| acc(a).total_cmp(&acc(b)).then(a.cmp(&b)));
    let band_limit = acc(candidates[0]) * (1.0 + comfort_tolerance.max(0.0));
    let split = candidates.partition_point(|&i| acc(i) <= band_limit);
    candidates[..split].sort_by(|&a, &b| susp(a).total_cmp(&susp(b)).then(a.cmp(&b)));

    let bounds = problem.bounds();
    let step = steps.per_variable();
    for &i in &candidates {
        let x = &front[i].variables;
        let rounded: Vec<f64> = (0..5)
            .map(|k| round_to_step(x[k], step[k], bounds[k].lower, bounds[k].upper))
            .collect();
        let rounded = Design::from_vector(&rounded);
        let rounded_assessment = problem.assess(&rounded);
        if rounded_assessment.is_feasible() && rounded_assessment.objectives[2] <= tire_limit {
            return Ok(Choice {
                original,
                original_assessment,
                front_index: i,
                raw: Design::from_vector(x),
                raw_assessment: problem.assess(&Design::from_vector(x)),
                rounded,
                rounded_assessment,
                candidates: candidates.len(),
            });
        }
    }
    Err(ChoiceError::NoneSurvivesRounding(candidates.len()))
}

#[cfg(test)]
mod tests {
    use super::round_to_step;

    #[test]
    fn rounds_to_the_nearest_step_inside_the_bounds() {
        assert_eq!(round_to_step(63.4, 1.0, 55.0, 90.0), 63.0);
        assert_eq!(round_to_step(63.5, 1.0, 55.0, 90.0), 64.0);
        assert_eq!(round_to_step(4.26, 0.5, 2.0, 9.0), 4.5);
        assert_eq!(round_to_step(4.24, 0.5, 2.0, 9.0), 4.0);
        assert_eq!(round_to_step(2.74, 0.5, 2.0, 7.0), 2.5);
        // A bound that is not a multiple of the step: stay inside by whole steps.
        assert_eq!(round_to_step(2.1, 1.0, 2.5, 9.0), 3.0);
        assert_eq!(round_to_step(8.9, 1.0, 2.0, 8.5), 8.0);
    }
}
