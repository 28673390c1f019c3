//! The particle-swarm loop both MOPSO variants share: initialisation, leader choice from the
//! archive, bounds and velocity limits, synchronous evaluation of the moved swarm, the personal
//! best rule and the archive update. What differs between the variants (the velocity and position
//! equations) is a [`SwarmRule`].
//!
//! Fixed choices, the same for both variants so that a comparison measures only the paper's
//! changes:
//! - positions start uniform in the box, velocities at zero (Coello Coello et al. 2004);
//! - the update is synchronous: every particle moves from the same `x(t)`, then the swarm is
//!   evaluated (in parallel if asked) and consumed in index order;
//! - `r1`, `r2` (Eqs. 14, 21) are drawn per dimension, uniform in `[0, 1)`;
//! - a personal best is replaced when the new position (constrained-)dominates it, kept when it
//!   dominates the new position, and replaced with probability 1/2 when neither dominates
//!   (Coello Coello et al. 2004);
//! - out-of-box positions follow the settings' [`BoundsHandling`]; a component that had to be
//!   brought back has its velocity reversed, so the particle heads back into the box;
//! - the archive is [`Archive`] (crowding-distance truncation), capacity from the settings, and
//!   the leader is its crowding tournament, drawn afresh for each particle each iteration.
//!
//! The settings of this loop are [`SwarmSettings`], one field of each variant's settings.
//!
//! Random numbers are drawn in a fixed order on the calling thread: per particle in index order,
//! the leader's two draws, then `r1` and `r2` for each dimension; after evaluation, the personal
//! best coin flips in index order.

use std::ops::ControlFlow;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::pareto::Archive;
use crate::problem::{
    BoundsHandling, Evaluation, Problem, Solution, constrained_dominates, evaluate_all,
};
use crate::progress::{Control, Outcome, Progress};

/// One particle.
#[derive(Debug, Clone)]
pub(crate) struct Particle {
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub evaluation: Evaluation,
    pub best: Solution,
}

/// How the last move went for one particle, for the rules that adapt to it (Eq. 16).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct MoveRecord {
    /// The personal best before the move dominated the new position.
    pub best_dominated_new: bool,
    /// The personal best was replaced by the new position.
    pub best_replaced: bool,
    /// The position before the move dominated the new position.
    pub previous_dominated_new: bool,
}

/// The equations that move a particle.
pub(crate) trait SwarmRule {
    /// Once per iteration `t` (1-based, of `total`) before any particle moves.
    fn begin_iteration(&mut self, t: usize, total: usize, swarm: &[Particle]);
    /// The new velocity of particle `i` towards `leader`, with this move's `r1`, `r2`.
    fn velocity(&self, i: usize, p: &Particle, leader: &[f64], r1: &[f64], r2: &[f64]) -> Vec<f64>;
    /// The new position of particle `i` from its (limited) new velocity.
    fn position(&self, i: usize, p: &Particle, v_new: &[f64]) -> Vec<f64>;
    /// After the moved swarm was evaluated and the personal bests updated.
    fn end_iteration(&mut self, records: &[MoveRecord], swarm: &[Particle]);
}

/// The settings both swarm variants have: the loop's, not the equations'. Each variant's settings
/// hold one ([`crate::MopsoSettings::swarm`], [`crate::ImprovedMopsoSettings::swarm`]), so a
/// comparison of the two runs them with the same value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwarmSettings {
    /// Particles (the paper's ZDT runs: 100; its suspension run: 200).
    pub population: usize,
    /// Iterations after the initial swarm, `T` of the improved variant's equations (the paper's
    /// ZDT runs: 1000; its suspension run: 100).
    pub iterations: usize,
    /// Most archive members; 0 means "as many as particles".
    pub archive_capacity: usize,
    /// What happens at the box.
    pub bounds_handling: BoundsHandling,
    /// If set, each velocity component is limited to this fraction of its variable's range.
    pub velocity_limit_fraction: Option<f64>,
    /// Evaluate the swarm on the rayon pool (the result does not depend on it).
    pub parallel: bool,
}

impl Default for SwarmSettings {
    /// The paper's ZDT budget (100 particles, 1000 iterations), an archive as large as the swarm,
    /// clamping with velocity reversal, no velocity limit, serial evaluation.
    fn default() -> Self {
        Self {
            population: 100,
            iterations: 1000,
            archive_capacity: 0,
            bounds_handling: BoundsHandling::Clamp,
            velocity_limit_fraction: None,
            parallel: false,
        }
    }
}

impl SwarmSettings {
    /// The archive's capacity: `archive_capacity`, or the population when that is 0.
    pub fn resolved_archive_capacity(&self) -> usize {
        if self.archive_capacity == 0 {
            self.population
        } else {
            self.archive_capacity
        }
    }
}

pub(crate) fn run<P, R, F>(
    problem: &P,
    common: SwarmSettings,
    rule: &mut R,
    seed: u64,
    mut callback: F,
) -> Outcome
where
    P: Problem + ?Sized,
    R: SwarmRule,
    F: FnMut(&Progress<'_>) -> Control,
{
    let bounds = problem.bounds();
    let n = common.population.max(1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);

    let positions: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            bounds
                .iter()
                .map(|b| b.lower + b.width() * rng.random::<f64>())
                .collect()
        })
        .collect();
    let evaluations = evaluate_all(problem, &positions, common.parallel);
    let mut swarm: Vec<Particle> = positions
        .into_iter()
        .zip(evaluations)
        .map(|(x, evaluation)| Particle {
            v: vec![0.0; x.len()],
            best: Solution {
                variables: x.clone(),
                evaluation: evaluation.clone(),
            },
            x,
            evaluation,
        })
        .collect();
    let mut archive = Archive::new(common.resolved_archive_capacity());
    archive.insert_all(swarm.iter().map(|p| &p.best));
    let mut evaluation_count = n;

    let mut report = |iteration: usize, archive: &Archive, evaluations: usize| {
        callback(&Progress {
            iteration,
            iterations: common.iterations,
            evaluations,
            front: archive.members(),
        })
    };
    if let ControlFlow::Break(()) = report(0, &archive, evaluation_count) {
        return outcome(archive, 0, evaluation_count, common.iterations > 0);
    }

    let dims = bounds.len();
    for t in 1..=common.iterations {
        rule.begin_iteration(t, common.iterations, &swarm);
        let mut moves: Vec<(Vec<f64>, Vec<f64>)> = Vec::with_capacity(n);
        for (i, p) in swarm.iter().enumerate() {
            let leader = archive.select_leader(&mut rng).variables.clone();
            let r1: Vec<f64> = (0..dims).map(|_| rng.random::<f64>()).collect();
            let r2: Vec<f64> = (0..dims).map(|_| rng.random::<f64>()).collect();
            let mut v = rule.velocity(i, p, &leader, &r1, &r2);
            if let Some(fraction) = common.velocity_limit_fraction {
                for (vj, b) in v.iter_mut().zip(bounds) {
                    let limit = fraction * b.width();
                    *vj = vj.clamp(-limit, limit);
                }
            }
            let mut x = rule.position(i, p, &v);
            for ((xj, vj), b) in x.iter_mut().zip(v.iter_mut()).zip(bounds) {
                let (inside, moved) = common.bounds_handling.apply(*xj, *b);
                *xj = inside;
                if moved {
                    *vj = -*vj;
                }
            }
            moves.push((v, x));
        }
        let new_positions: Vec<Vec<f64>> = moves.iter().map(|(_, x)| x.clone()).collect();
        let new_evaluations = evaluate_all(problem, &new_positions, common.parallel);
        evaluation_count += n;

        let mut records = Vec::with_capacity(n);
        for (p, ((v, x), e)) in swarm.iter_mut().zip(moves.into_iter().zip(new_evaluations)) {
            let best_dominated_new = constrained_dominates(&p.best.evaluation, &e);
            let new_dominates_best = constrained_dominates(&e, &p.best.evaluation);
            let best_replaced =
                new_dominates_best || (!best_dominated_new && rng.random::<f64>() < 0.5);
            records.push(MoveRecord {
                best_dominated_new,
                best_replaced,
                previous_dominated_new: constrained_dominates(&p.evaluation, &e),
            });
            p.x = x;
            p.v = v;
            p.evaluation = e;
            if best_replaced {
                p.best = Solution {
                    variables: p.x.clone(),
                    evaluation: p.evaluation.clone(),
                };
            }
        }
        rule.end_iteration(&records, &swarm);
        archive.insert_all(
            swarm
                .iter()
                .map(|p| Solution {
                    variables: p.x.clone(),
                    evaluation: p.evaluation.clone(),
                })
                .collect::<Vec<_>>()
                .iter(),
        );

        if let ControlFlow::Break(()) = report(t, &archive, evaluation_count) {
            return outcome(archive, t, evaluation_count, t < common.iterations);
        }
    }
    outcome(archive, common.iterations, evaluation_count, false)
}

fn outcome(
    archive: Archive,
    iterations: usize,
    evaluations: usize,
    stopped_early: bool,
) -> Outcome {
    Outcome {
        front: archive.members().to_vec(),
        iterations,
        evaluations,
        stopped_early,
    }
}
