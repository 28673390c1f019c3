//! NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002), the paper's classical baseline, written here:
//! binary tournament on (rank, crowding distance), simulated binary crossover (SBX) and polynomial
//! mutation in Deb's bounded forms, and elitist survival of the best `N` of parents plus
//! offspring by non-dominated rank, the last front cut by crowding distance. Constraints enter
//! through constrained dominance in the sort (Deb 2002, section VI).
//!
//! - SBX: probability 0.9 per pair, each variable crossed with probability 1/2 and the two
//!   children's values swapped with probability 1/2 (Deb's reference code), distribution index
//!   `eta_c = 15`, pymoo's default, so the cross-check against pymoo's NSGA-II compares like with
//!   like (Deb 2002 used 20; it is a setting).
//! - Polynomial mutation: each variable with probability `1/n`, `eta_m = 20`.
//! - Bounds: the bounded SBX and mutation formulas keep children inside the box by construction
//!   (the spread is scaled by the distance to each bound); a final clamp only removes floating
//!   round-off. Reflection is not needed and would distort the distributions.
//! - Tournament: two members drawn uniformly with replacement; lower rank wins, then larger
//!   crowding distance, then a coin flip. (pymoo's tournament compares by dominance first; on an
//!   elitist population the difference is small.)
//! - The front reported (callback and result) is the population's first front.
//!
//! Random numbers: drawn on the calling thread, in a fixed order per offspring pair (two
//! tournaments, crossover, mutation of each child).

use std::ops::ControlFlow;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::pareto::{crowding_distances, non_dominated_sort};
use crate::problem::{Bounds, Evaluation, Problem, Solution, evaluate_all};
use crate::progress::{Control, Outcome, Progress};

/// Settings of NSGA-II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nsga2Settings {
    /// Population size `N` (an odd size makes one child less than asked; use an even one).
    pub population: usize,
    /// Generations after the initial population.
    pub iterations: usize,
    /// Probability that a pair of parents is crossed: 0.9.
    pub crossover_probability: f64,
    /// SBX distribution index `eta_c`: 15.
    pub crossover_eta: f64,
    /// Per-variable mutation probability; `None` means `1 / n`.
    pub mutation_probability: Option<f64>,
    /// Polynomial mutation distribution index `eta_m`: 20.
    pub mutation_eta: f64,
    /// Evaluate the offspring on the rayon pool (the result does not depend on it).
    pub parallel: bool,
}

impl Default for Nsga2Settings {
    fn default() -> Self {
        Self {
            population: 100,
            iterations: 1000,
            crossover_probability: 0.9,
            crossover_eta: 15.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            parallel: false,
        }
    }
}

/// Below this gap between two parents' values SBX leaves the variable alone (Deb's code).
const SBX_MIN_GAP: f64 = 1e-14;

/// The SBX spread factor `beta_q` for one uniform draw `u` and one side's `alpha` (Deb's bounded
/// SBX).
fn sbx_beta_q(u: f64, alpha: f64, eta: f64) -> f64 {
    let exponent = 1.0 / (eta + 1.0);
    if u <= 1.0 / alpha {
        (u * alpha).powf(exponent)
    } else {
        (1.0 / (2.0 - u * alpha)).powf(exponent)
    }
}

/// Bounded SBX of one variable's parent values `(p1, p2)` with uniform draw `u`: the two child
/// values, lower first, each inside `bounds`.
pub fn sbx_pair(p1: f64, p2: f64, bounds: Bounds, eta: f64, u: f64) -> (f64, f64) {
    let (y1, y2) = if p1 < p2 { (p1, p2) } else { (p2, p1) };
    let gap = y2 - y1;
    let lower_beta = 1.0 + 2.0 * (y1 - bounds.lower) / gap;
    let lower_alpha = 2.0 - lower_beta.powf(-(eta + 1.0));
    let c1 = 0.5 * ((y1 + y2) - sbx_beta_q(u, lower_alpha, eta) * gap);
    let upper_beta = 1.0 + 2.0 * (bounds.upper - y2) / gap;
    let upper_alpha = 2.0 - upper_beta.powf(-(eta + 1.0));
    let c2 = 0.5 * ((y1 + y2) + sbx_beta_q(u, upper_alpha, eta) * gap);
    (
        c1.clamp(bounds.lower, bounds.upper),
        c2.clamp(bounds.lower, bounds.upper),
    )
}

/// Deb's bounded polynomial mutation of value `y` with uniform draw `u`.
pub fn polynomial_mutation(y: f64, bounds: Bounds, eta: f64, u: f64) -> f64 {
    let width = bounds.width();
    if width <= 0.0 {
        return y;
    }
    let delta1 = (y - bounds.lower) / width;
    let delta2 = (bounds.upper - y) / width;
    let power = 1.0 / (eta + 1.0);
    let delta_q = if u <= 0.5 {
        let xy = 1.0 - delta1;
        let val = 2.0 * u + (1.0 - 2.0 * u) * xy.powf(eta + 1.0);
        val.powf(power) - 1.0
    } else {
        let xy = 1.0 - delta2;
        let val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * xy.powf(eta + 1.0);
        1.0 - val.powf(power)
    };
    (y + delta_q * width).clamp(bounds.lower, bounds.upper)
}

/// Rank (0 = first front) and crowding distance (within its front) of each member.
fn rank_and_crowding(population: &[Solution]) -> (Vec<usize>, Vec<f64>, Vec<Vec<usize>>) {
    let evaluations: Vec<&Evaluation> = population.iter().map(|s| &s.evaluation).collect();
    let fronts = non_dominated_sort(&evaluations);
    let mut rank = vec![0; population.len()];
    let mut crowding = vec![0.0; population.len()];
    for (r, front) in fronts.iter().enumerate() {
        let objectives: Vec<&[f64]> = front.iter().map(|&i| population[i].objectives()).collect();
        for (&i, d) in front.iter().zip(crowding_distances(&objectives)) {
            rank[i] = r;
            crowding[i] = d;
        }
    }
    (rank, crowding, fronts)
}

struct Nsga2<'a, R> {
    s: &'a Nsga2Settings,
    bounds: &'a [Bounds],
    rng: R,
}

impl<R: RngExt> Nsga2<'_, R> {
    fn tournament(&mut self, rank: &[usize], crowding: &[f64]) -> usize {
        let n = rank.len();
        let a = self.rng.random_range(0..n);
        let b = self.rng.random_range(0..n);
        if rank[a] != rank[b] {
            return if rank[a] < rank[b] { a } else { b };
        }
        if crowding[a] != crowding[b] {
            return if crowding[a] > crowding[b] { a } else { b };
        }
        if self.rng.random::<f64>() < 0.5 { a } else { b }
    }

    fn crossover(&mut self, p1: &[f64], p2: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut c1 = p1.to_vec();
        let mut c2 = p2.to_vec();
        if self.rng.random::<f64>() > self.s.crossover_probability {
            return (c1, c2);
        }
        for j in 0..p1.len() {
            if self.rng.random::<f64>() > 0.5 || (p1[j] - p2[j]).abs() <= SBX_MIN_GAP {
                continue;
            }
            let u = self.rng.random::<f64>();
            let (low, high) = sbx_pair(p1[j], p2[j], self.bounds[j], self.s.crossover_eta, u);
            if self.rng.random::<f64>() < 0.5 {
                (c1[j], c2[j]) = (high, low);
            } else {
                (c1[j], c2[j]) = (low, high);
            }
        }
        (c1, c2)
    }

    fn mutate(&mut self, x: &mut [f64]) {
        let probability = self.s.mutation_probability.unwrap_or(1.0 / x.len() as f64);
        for (xj, b) in x.iter_mut().zip(self.bounds) {
            if self.rng.random::<f64>() < probability {
                let u = self.rng.random::<f64>();
                *xj = polynomial_mutation(*xj, *b, self.s.mutation_eta, u);
            }
        }
    }
}

fn first_front(population: &[Solution], fronts: &[Vec<usize>]) -> Vec<Solution> {
    fronts
        .first()
        .map(|f| f.iter().map(|&i| population[i].clone()).collect())
        .unwrap_or_default()
}

fn progress(
    iteration: usize,
    iterations: usize,
    evaluations: usize,
    front: &[Solution],
) -> Progress<'_> {
    Progress {
        iteration,
        iterations,
        evaluations,
        front,
    }
}

/// Runs NSGA-II on `problem` from `seed`; `callback` sees every generation and may stop the run.
pub fn run<P, F>(problem: &P, settings: &Nsga2Settings, seed: u64, mut callback: F) -> Outcome
where
    P: Problem + ?Sized,
    F: FnMut(&Progress<'_>) -> Control,
{
    let bounds = problem.bounds();
    let n = settings.population.max(2);
    let mut ga = Nsga2 {
        s: settings,
        bounds,
        rng: ChaCha8Rng::seed_from_u64(seed),
    };
    let positions: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            bounds
                .iter()
                .map(|b| b.lower + b.width() * ga.rng.random::<f64>())
                .collect()
        })
        .collect();
    let evaluations = evaluate_all(problem, &positions, settings.parallel);
    let mut population: Vec<Solution> = positions
        .into_iter()
        .zip(evaluations)
        .map(|(variables, evaluation)| Solution {
            variables,
            evaluation,
        })
        .collect();
    let mut evaluation_count = n;
    let (mut rank, mut crowding, mut fronts) = rank_and_crowding(&population);

    let mut front = first_front(&population, &fronts);
    if let ControlFlow::Break(()) =
        callback(&progress(0, settings.iterations, evaluation_count, &front))
    {
        return Outcome {
            front,
            iterations: 0,
            evaluations: evaluation_count,
            stopped_early: settings.iterations > 0,
        };
    }

    for generation in 1..=settings.iterations {
        let mut children: Vec<Vec<f64>> = Vec::with_capacity(n);
        while children.len() < n {
            let a = ga.tournament(&rank, &crowding);
            let b = ga.tournament(&rank, &crowding);
            let (mut c1, mut c2) = ga.crossover(&population[a].variables, &population[b].variables);
            ga.mutate(&mut c1);
            ga.mutate(&mut c2);
            children.push(c1);
            if children.len() < n {
                children.push(c2);
            }
        }
        let child_evaluations = evaluate_all(problem, &children, settings.parallel);
        evaluation_count += children.len();
        population.extend(children.into_iter().zip(child_evaluations).map(
            |(variables, evaluation)| Solution {
                variables,
                evaluation,
            },
        ));

        // Survival: whole fronts while they fit, then the last one by crowding distance.
        let (_, combined_crowding, combined_fronts) = rank_and_crowding(&population);
        let mut survivors: Vec<usize> = Vec::with_capacity(n);
        for f in &combined_fronts {
            if survivors.len() + f.len() <= n {
                survivors.extend(f);
            } else {
                let mut last = f.clone();
                // Most spread first; equal distances keep index order (stable sort).
                last.sort_by(|&i, &j| combined_crowding[j].total_cmp(&combined_crowding[i]));
                survivors.extend(&last[..n - survivors.len()]);
            }
            if survivors.len() == n {
                break;
            }
        }
        survivors.sort_unstable();
        let mut old = std::mem::take(&mut population);
        population = survivors
            .iter()
            .map(|&i| std::mem::take(&mut old[i]))
            .collect();
        (rank, crowding, fronts) = rank_and_crowding(&population);

        front = first_front(&population, &fronts);
        if let ControlFlow::Break(()) = callback(&progress(
            generation,
            settings.iterations,
            evaluation_count,
            &front,
        )) {
            return Outcome {
                front,
                iterations: generation,
                evaluations: evaluation_count,
                stopped_early: generation < settings.iterations,
            };
        }
    }
    Outcome {
        front,
        iterations: settings.iterations,
        evaluations: evaluation_count,
        stopped_early: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sbx_keeps_the_mean_and_the_bounds() {
        let b = Bounds::new(0.0, 1.0);
        // u in [0, 1), as the generator draws it.
        for k in 0..100 {
            let u = k as f64 / 100.0;
            let (c1, c2) = sbx_pair(0.3, 0.6, b, 15.0, u);
            assert!((0.0..=1.0).contains(&c1) && (0.0..=1.0).contains(&c2));
            assert!(c1 <= c2);
            // Far from the bounds both sides spread alike: children symmetric about the mean.
            let (c1, c2) = sbx_pair(0.3, 0.6, Bounds::new(-1e9, 1e9), 15.0, u);
            assert!(((c1 + c2) / 2.0 - 0.45).abs() < 1e-9, "u {u}: {c1} {c2}");
        }
        // u = 1/alpha gives beta_q = 1: the children are the parents (lower side).
        let beta: f64 = 1.0 + 2.0 * 0.3 / 0.3;
        let alpha = 2.0 - beta.powf(-16.0);
        let (c1, _) = sbx_pair(0.3, 0.6, b, 15.0, 1.0 / alpha);
        assert!((c1 - 0.3).abs() < 1e-12);
    }

    #[test]
    fn polynomial_mutation_by_hand() {
        let b = Bounds::new(0.0, 1.0);
        // u = 0.5 makes delta_q = 0 on either branch.
        assert!((polynomial_mutation(0.4, b, 20.0, 0.5) - 0.4).abs() < 1e-15);
        // u = 0 reaches the lower bound, u = 1 the upper (the bounded form's ends).
        assert!(polynomial_mutation(0.4, b, 20.0, 0.0).abs() < 1e-12);
        assert!((polynomial_mutation(0.4, b, 20.0, 1.0) - 1.0).abs() < 1e-12);
        // u = 0.25, y = 0.5: val = 0.5 + 0.5 * 0.5^21, delta_q = val^(1/21) - 1.
        let val: f64 = 0.5 + 0.5 * 0.5f64.powi(21);
        let expected = 0.5 + (val.powf(1.0 / 21.0) - 1.0);
        assert!((polynomial_mutation(0.5, b, 20.0, 0.25) - expected).abs() < 1e-15);
    }
}
