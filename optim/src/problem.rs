//! The optimization problem: what an optimizer is handed (bounds per decision variable, the
//! number of objectives, an evaluation of one point), the constrained-dominance order between two
//! evaluations, the bounds handling the algorithms apply, and the population evaluator (serial or
//! parallel, always consumed in index order).
//!
//! Every objective is minimised. A constraint is reported as a violation (`0` = feasible, larger =
//! further from feasible), never as NaN, so the order of Deb's NSGA-II applies to any point.

use rayon::prelude::*;

/// The closed range a decision variable may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest value allowed.
    pub lower: f64,
    /// Largest value allowed.
    pub upper: f64,
}

impl Bounds {
    /// A range; `lower <= upper` is the caller's to keep.
    pub const fn new(lower: f64, upper: f64) -> Self {
        Self { lower, upper }
    }

    /// `upper - lower`.
    pub fn width(&self) -> f64 {
        self.upper - self.lower
    }
}

/// The result of evaluating one point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluation {
    /// Objective values, all minimised, `Problem::objective_count` of them.
    pub objectives: Vec<f64>,
    /// Total constraint violation: `0.0` means feasible; otherwise a positive measure of how far
    /// the point is from feasible (e.g. a sum of normalised overshoots).
    pub constraint_violation: f64,
}

impl Evaluation {
    /// A feasible evaluation.
    pub fn feasible(objectives: Vec<f64>) -> Self {
        Self {
            objectives,
            constraint_violation: 0.0,
        }
    }

    /// Whether the point satisfies every constraint.
    pub fn is_feasible(&self) -> bool {
        self.constraint_violation <= 0.0
    }
}

/// A multi-objective minimisation problem over a box.
///
/// `Sync` because a population may be evaluated on several threads at once.
pub trait Problem: Sync {
    /// One range per decision variable; its length is the number of variables.
    fn bounds(&self) -> &[Bounds];

    /// How many objectives `evaluate` returns.
    fn objective_count(&self) -> usize;

    /// Evaluates one point (`x.len() == bounds().len()`, each inside its bounds).
    fn evaluate(&self, x: &[f64]) -> Evaluation;
}

/// One evaluated point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Solution {
    /// The decision variables.
    pub variables: Vec<f64>,
    /// What the problem said of them.
    pub evaluation: Evaluation,
}

impl Solution {
    /// The objective values.
    pub fn objectives(&self) -> &[f64] {
        &self.evaluation.objectives
    }
}

/// Pareto dominance between two objective vectors (minimisation): `a` is no worse in every
/// objective and strictly better in at least one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut strictly_better = false;
    for (&ai, &bi) in a.iter().zip(b) {
        if ai > bi {
            return false;
        }
        if ai < bi {
            strictly_better = true;
        }
    }
    strictly_better
}

/// Constrained dominance as in Deb's NSGA-II (Deb et al. 2002, section VI): a feasible point
/// beats an infeasible one; of two infeasible points the one with the lower violation wins; two
/// feasible points compare by Pareto dominance.
pub fn constrained_dominates(a: &Evaluation, b: &Evaluation) -> bool {
    match (a.is_feasible(), b.is_feasible()) {
        (true, true) => dominates(&a.objectives, &b.objectives),
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.constraint_violation < b.constraint_violation,
    }
}

/// How a position that left its box is brought back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundsHandling {
    /// Put the variable on the bound it crossed. The swarms use this (with the velocity
    /// component reversed, as in Coello Coello et al.'s MOPSO, 2004): a particle that overshoots
    /// stops on the wall instead of bouncing back into the box, so optima on a bound (ZDT's
    /// `x2..xn = 0`) stay reachable, and the reversed velocity sends it back in next step.
    Clamp,
    /// Mirror the overshoot back inside the box (repeatedly if it is wider than the box). Offered
    /// for problems whose optima lie inside the box, where piling particles on a wall wastes them.
    Reflect,
}

impl BoundsHandling {
    /// Brings `value` inside `bounds`; returns it and whether it had to move (a swarm reverses
    /// the velocity component when it did).
    pub fn apply(self, value: f64, bounds: Bounds) -> (f64, bool) {
        if value >= bounds.lower && value <= bounds.upper {
            return (value, false);
        }
        let width = bounds.width();
        let inside = match self {
            Self::Clamp => value.clamp(bounds.lower, bounds.upper),
            Self::Reflect if width <= 0.0 || !value.is_finite() => {
                value.clamp(bounds.lower, bounds.upper)
            }
            Self::Reflect => {
                // Unfold onto a period of twice the width: [0, w] forwards, [w, 2w] mirrored.
                let offset = (value - bounds.lower).rem_euclid(2.0 * width);
                let folded = if offset <= width {
                    offset
                } else {
                    2.0 * width - offset
                };
                (bounds.lower + folded).clamp(bounds.lower, bounds.upper)
            }
        };
        (inside, true)
    }
}

/// Evaluates every point of a population, on the rayon pool when `parallel`.
///
/// The results come back in the order of `points` whatever the thread count, and evaluation uses
/// no randomness, so a seeded run gives the same front on one thread or many.
pub fn evaluate_all<P: Problem + ?Sized>(
    problem: &P,
    points: &[Vec<f64>],
    parallel: bool,
) -> Vec<Evaluation> {
    if parallel {
        points.par_iter().map(|x| problem.evaluate(x)).collect()
    } else {
        points.iter().map(|x| problem.evaluate(x)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn infeasible(objectives: Vec<f64>, violation: f64) -> Evaluation {
        Evaluation {
            objectives,
            constraint_violation: violation,
        }
    }

    #[test]
    fn pareto_dominance_needs_no_worse_everywhere_and_better_somewhere() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(dominates(&[0.5, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]), "equal points");
        assert!(!dominates(&[1.0, 4.0], &[2.0, 3.0]), "a trade-off");
        assert!(!dominates(&[2.0, 3.0], &[1.0, 4.0]));
    }

    #[test]
    fn constrained_dominance_feasible_first_then_lower_violation() {
        let good = Evaluation::feasible(vec![5.0, 5.0]);
        let bad_small = infeasible(vec![0.0, 0.0], 0.1);
        let bad_large = infeasible(vec![0.0, 0.0], 2.0);
        assert!(
            constrained_dominates(&good, &bad_small),
            "feasible beats infeasible"
        );
        assert!(!constrained_dominates(&bad_small, &good));
        assert!(
            constrained_dominates(&bad_small, &bad_large),
            "lower violation wins"
        );
        assert!(!constrained_dominates(&bad_large, &bad_small));
        assert!(
            !constrained_dominates(&bad_small, &bad_small.clone()),
            "a tie is no win"
        );
        let better = Evaluation::feasible(vec![4.0, 5.0]);
        assert!(
            constrained_dominates(&better, &good),
            "both feasible: Pareto"
        );
        assert!(!constrained_dominates(&good, &better));
    }

    #[test]
    fn clamp_puts_on_the_bound_and_reflect_mirrors() {
        let b = Bounds::new(0.0, 1.0);
        assert_eq!(BoundsHandling::Clamp.apply(0.3, b), (0.3, false));
        assert_eq!(BoundsHandling::Clamp.apply(-0.2, b), (0.0, true));
        assert_eq!(BoundsHandling::Clamp.apply(1.7, b), (1.0, true));
        let (r, moved) = BoundsHandling::Reflect.apply(-0.25, b);
        assert!(moved && (r - 0.25).abs() < 1e-15);
        let (r, _) = BoundsHandling::Reflect.apply(1.25, b);
        assert!((r - 0.75).abs() < 1e-15);
        // Wider than the box: 2.25 -> unfold 0.25 forward.
        let (r, _) = BoundsHandling::Reflect.apply(2.25, b);
        assert!((r - 0.25).abs() < 1e-15);
        let (r, _) = BoundsHandling::Reflect.apply(f64::INFINITY, b);
        assert_eq!(r, 1.0);
    }
}
