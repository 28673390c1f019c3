//! The paper's improved MOPSO (section 2.2.1, "time-varying fusion"), equation by equation:
//! the non-evolution probability `Ps` (Eq. 16), the inertia weights `w1` (Eq. 17) and `w2`
//! (Eq. 18) fused as `w' = max(w1, w2)` (Eq. 19), the adaptive learning factors `c1i`, `c2i`
//! (Eq. 20), the velocity (Eq. 21), and the adaptive position update with its condition `p_i`
//! (Eq. 22), Eq. 23 and its weight `w3` (Eq. 24). Everything else (archive, leader, personal
//! best, bounds) is the standard MOPSO's, shared in the swarm loop, so a comparison with
//! [`crate::mopso`] measures only these equations.
//!
//! # Readings of the printed text
//!
//! Where the paper is ambiguous the reading is stated beside the code; the debatable ones are
//! settings in [`ImprovedMopsoSettings`], whose defaults are the reading of the printed text:
//!
//! 1. **Eq. 16, "when `pb_(i-1)` is better than `pb_i`, `Q(i,t)` is 1"**, introduced as
//!    "comparing the pros and cons of the father and son generations to judge whether evolution
//!    has occurred". Read: the subscript is the generation, not the particle: `Q(i,t) = 1` when
//!    particle `i`'s personal best before the move (the father) dominates the position the move
//!    produced (the son), i.e. the particle did not evolve ([`NonEvolution::BestDominatesNew`]).
//!    A literal "`pb_i(t-1)` better than `pb_i(t)`" never holds (a personal best is never replaced
//!    by something it dominates), so it would pin `Ps` at 0. Options: the best was not replaced
//!    ([`NonEvolution::BestUnchanged`]), the previous position dominates the new one
//!    ([`NonEvolution::PreviousPositionDominatesNew`]), and the literal particle index, `pb` of
//!    particle `i-1` dominates `pb` of particle `i` ([`NonEvolution::PreviousParticleBest`]).
//!    Before the first move there is no history: `Ps(1) = 1` (nothing has evolved yet), so the
//!    first move has `w1 = w_max`, the global search the text asks for early on.
//! 2. **Eq. 18, `(pb_i - x_i(t))^2`**: `x_i` is a vector in the paper (`x_i = (x_i1, ..., x_ij)`)
//!    and `w'` an inertia weight "of the current iteration", so the square is the squared
//!    Euclidean norm and `w2` one number per particle ([`Form::Vector`]). Option: per dimension
//!    ([`Form::PerDimension`]), `w2` and so `w'` per component.
//! 3. **Eq. 20, `(pb_i - x_i(t)) / sqrt((pb_i - x_i(t))^2 + 1)`**: the text says "`c1i`
//!    increases with `t` and `c2i` decreases with `t`", which holds for every particle only if
//!    the fraction is non-negative; and the subscript `i` names the particle. So the difference is
//!    the Euclidean norm `|pb_i - x_i|` and `c1i`, `c2i` are one pair per particle
//!    ([`Form::Vector`]). Option: per dimension with the signed difference ([`Form::PerDimension`],
//!    where a component with `pb < x` has `c1` falling with `t`).
//! 4. **`c10`, `c20`**: not defined in the paper. `exp(0) = 1`, so they are the factors at
//!    `t = 0`; the text's "the values of `c1` and `c2` are usually fixed value 2" gives
//!    `c10 = c20 = 2` (settings). `t` is the iteration being made, 1 to `T`.
//! 5. **Eq. 22, `p_i = exp(mean_k x_k(t)) / exp(x_i(t))`** compares positions, although the
//!    text speaks of fitness ("the ratio of the average value of all particles to particle `i`";
//!    "`p_i < 1`: the current average fitness is better than the fitness of particle `i`").
//!    Default: the formula as printed, on positions. `exp` of a vector is taken per component,
//!    so `p_ij = exp(mean_k x_kj - x_ij)` and Eq. 23 chooses per dimension
//!    ([`PositionCondition::Positions`]). Option: the text's fitness reading
//!    ([`PositionCondition::Fitness`]): one `p_i = exp(mean F - F_i)` per particle, `F` the
//!    particle's objectives normalised to `[0, 1]` by the swarm's range and averaged, plus its
//!    constraint violation (minimised, so `p_i < 1` means worse than average, as the text says).
//!    `p_i = 1` (not covered by Eq. 23) takes the standard branch `x + v`.
//! 6. **Eq. 23, second branch `w3 x + (1 - w3) v`**: mixes a position and a velocity; kept as
//!    printed. (On ZDT, whose optimum is `x2..xn = 0`, the positions reading shrinks
//!    above-average components towards 0 by `w3`, which helps there for reasons unrelated to the
//!    search: worth knowing when reading Table 4.)
//! 7. `r1`, `r2` are per dimension, as in the standard MOPSO.

use crate::problem::{Problem, constrained_dominates};
use crate::progress::{Control, Outcome, Progress};
use crate::swarm::{self, MoveRecord, Particle, SwarmRule, SwarmSettings};

/// Which event counts as "did not evolve" in Eq. 16 (reading 1 of the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonEvolution {
    /// The personal best before the move dominates the new position (default).
    BestDominatesNew,
    /// The personal best was not replaced by the move.
    BestUnchanged,
    /// The position before the move dominates the new one.
    PreviousPositionDominatesNew,
    /// Literal index: particle `i-1`'s personal best dominates particle `i`'s (cyclic: particle 0
    /// compares with the last).
    PreviousParticleBest,
}

/// Whether a squared difference of two positions in Eqs. 18 and 20 is over the whole vector or
/// per component (readings 2 and 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// Euclidean norm: one value per particle (default).
    Vector,
    /// One value per dimension, with the signed component difference in Eq. 20.
    PerDimension,
}

/// What Eq. 22 compares (reading 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PositionCondition {
    /// The printed formula: positions, per dimension (default).
    Positions,
    /// The text's fitness: normalised mean objective plus violation, per particle.
    Fitness,
}

/// Settings of the improved MOPSO; defaults are the paper's values and the readings of the
/// module doc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImprovedMopsoSettings {
    /// The swarm loop's settings (as the standard MOPSO's): population, iterations `T`, archive,
    /// bounds, velocity limit, parallel evaluation.
    pub swarm: SwarmSettings,
    /// `w_max` of Eqs. 17, 18, 24: 0.9.
    pub inertia_max: f64,
    /// `w_min` of Eqs. 17, 24: 0.4.
    pub inertia_min: f64,
    /// `c10` of Eq. 20 (reading 4): 2.
    pub c10: f64,
    /// `c20` of Eq. 20 (reading 4): 2.
    pub c20: f64,
    /// Eq. 16's event (reading 1).
    pub non_evolution: NonEvolution,
    /// Eq. 18's form (reading 2).
    pub inertia_form: Form,
    /// Eq. 20's form (reading 3).
    pub learning_form: Form,
    /// Eq. 22's comparison (reading 5).
    pub position_condition: PositionCondition,
}

impl Default for ImprovedMopsoSettings {
    fn default() -> Self {
        Self {
            swarm: SwarmSettings::default(),
            inertia_max: 0.9,
            inertia_min: 0.4,
            c10: 2.0,
            c20: 2.0,
            non_evolution: NonEvolution::BestDominatesNew,
            inertia_form: Form::Vector,
            learning_form: Form::Vector,
            position_condition: PositionCondition::Positions,
        }
    }
}

/// Eq. 16: `Ps(t) = sum_i Q(i,t) / N`, the share of particles that did not evolve.
pub fn non_evolution_probability(not_evolved: &[bool]) -> f64 {
    if not_evolved.is_empty() {
        return 0.0;
    }
    not_evolved.iter().filter(|&&q| q).count() as f64 / not_evolved.len() as f64
}

/// Eq. 17: `w1(t) = (w_max - w_min) Ps(t) + w_min`.
pub fn inertia_w1(ps: f64, w_max: f64, w_min: f64) -> f64 {
    (w_max - w_min) * ps + w_min
}

/// Eq. 18: `w2 = w_max (1 - sqrt(dpb^2 + 1) / sqrt(dgb^2 + dpb^2 + 1))`, from the squared
/// distances `dpb^2 = (pb_i - x_i)^2` and `dgb^2 = (gb - x_i)^2` (norm or component, per
/// [`Form`]).
pub fn inertia_w2(w_max: f64, pb_distance_squared: f64, gb_distance_squared: f64) -> f64 {
    w_max
        * (1.0
            - (pb_distance_squared + 1.0).sqrt()
                / (gb_distance_squared + pb_distance_squared + 1.0).sqrt())
}

/// Eq. 19: `w' = max(w1, w2)`.
pub fn fused_inertia(w1: f64, w2: f64) -> f64 {
    w1.max(w2)
}

/// Eq. 20: `(c1i, c2i)` at iteration `t` of `total` from `d_pb = pb_i - x_i` and
/// `d_gb = gb - x_i` (norms, or signed components, per [`Form`]):
/// `c1i = c10 exp(t/T d_pb / sqrt(d_pb^2 + 1))`, `c2i = c20 exp(-t/T d_gb / sqrt(d_gb^2 + 1))`.
pub fn learning_factors(
    c10: f64,
    c20: f64,
    t: usize,
    total: usize,
    d_pb: f64,
    d_gb: f64,
) -> (f64, f64) {
    let progress = t as f64 / total.max(1) as f64;
    let c1 = c10 * (progress * d_pb / (d_pb * d_pb + 1.0).sqrt()).exp();
    let c2 = c20 * (-progress * d_gb / (d_gb * d_gb + 1.0).sqrt()).exp();
    (c1, c2)
}

/// Eq. 21 for one component: `w' v + c1i r1 (pb - x) + c2i r2 (gb - x)`.
#[allow(clippy::too_many_arguments)]
pub fn velocity_component(
    w: f64,
    v: f64,
    c1: f64,
    r1: f64,
    pb: f64,
    c2: f64,
    r2: f64,
    gb: f64,
    x: f64,
) -> f64 {
    w * v + c1 * r1 * (pb - x) + c2 * r2 * (gb - x)
}

/// Eq. 22: `p_i = exp(mean) / exp(x_i)`, computed as `exp(mean - x_i)` so that large values of
/// the compared quantity do not overflow.
pub fn position_condition(mean: f64, value: f64) -> f64 {
    (mean - value).exp()
}

/// Eq. 23 for one component: `x + v` when `p_i > 1` (and, not covered by the paper, when
/// `p_i = 1`); `w3 x + (1 - w3) v` when `p_i < 1`.
pub fn adaptive_position(x: f64, v_new: f64, p: f64, w3: f64) -> f64 {
    if p >= 1.0 {
        x + v_new
    } else {
        w3 * x + (1.0 - w3) * v_new
    }
}

/// Eq. 24: `w3 = w_min + (w_max - w_min) t / T`.
pub fn inertia_w3(t: usize, total: usize, w_max: f64, w_min: f64) -> f64 {
    w_min + (w_max - w_min) * t as f64 / total.max(1) as f64
}

struct Improved {
    s: ImprovedMopsoSettings,
    /// `Ps` for the next iteration (from the last move; 1 before any).
    ps: f64,
    t: usize,
    total: usize,
    w1: f64,
    w3: f64,
    /// Per dimension: the swarm's mean position (Eq. 22, positions reading).
    mean_position: Vec<f64>,
    /// Per particle: the fitness `F_i` and the swarm mean (Eq. 22, fitness reading).
    fitness: Vec<f64>,
    mean_fitness: f64,
}

/// The fitness of the [`PositionCondition::Fitness`] reading: per particle, the mean of its
/// objectives normalised by the swarm's range, plus its constraint violation.
fn swarm_fitness(swarm: &[Particle]) -> Vec<f64> {
    let m = swarm.first().map_or(0, |p| p.evaluation.objectives.len());
    let mut low = vec![f64::INFINITY; m];
    let mut high = vec![f64::NEG_INFINITY; m];
    for p in swarm {
        for (k, &f) in p.evaluation.objectives.iter().enumerate() {
            low[k] = low[k].min(f);
            high[k] = high[k].max(f);
        }
    }
    swarm
        .iter()
        .map(|p| {
            let normalised: f64 = p
                .evaluation
                .objectives
                .iter()
                .enumerate()
                .map(|(k, &f)| {
                    let range = high[k] - low[k];
                    if range > 0.0 {
                        (f - low[k]) / range
                    } else {
                        0.0
                    }
                })
                .sum();
            normalised / m.max(1) as f64 + p.evaluation.constraint_violation
        })
        .collect()
}

impl SwarmRule for Improved {
    fn begin_iteration(&mut self, t: usize, total: usize, swarm: &[Particle]) {
        self.t = t;
        self.total = total;
        self.w1 = inertia_w1(self.ps, self.s.inertia_max, self.s.inertia_min);
        self.w3 = inertia_w3(t, total, self.s.inertia_max, self.s.inertia_min);
        match self.s.position_condition {
            PositionCondition::Positions => {
                let dims = swarm[0].x.len();
                self.mean_position = (0..dims)
                    .map(|j| swarm.iter().map(|p| p.x[j]).sum::<f64>() / swarm.len() as f64)
                    .collect();
            }
            PositionCondition::Fitness => {
                self.fitness = swarm_fitness(swarm);
                self.mean_fitness = self.fitness.iter().sum::<f64>() / swarm.len() as f64;
            }
        }
    }

    fn velocity(
        &self,
        _i: usize,
        p: &Particle,
        leader: &[f64],
        r1: &[f64],
        r2: &[f64],
    ) -> Vec<f64> {
        let s = &self.s;
        let pb = &p.best.variables;
        let dims = p.x.len();
        let d_pb: Vec<f64> = (0..dims).map(|j| pb[j] - p.x[j]).collect();
        let d_gb: Vec<f64> = (0..dims).map(|j| leader[j] - p.x[j]).collect();
        let norm_pb_sq: f64 = d_pb.iter().map(|d| d * d).sum();
        let norm_gb_sq: f64 = d_gb.iter().map(|d| d * d).sum();
        let vector_w = fused_inertia(self.w1, inertia_w2(s.inertia_max, norm_pb_sq, norm_gb_sq));
        let vector_c = learning_factors(
            s.c10,
            s.c20,
            self.t,
            self.total,
            norm_pb_sq.sqrt(),
            norm_gb_sq.sqrt(),
        );
        (0..dims)
            .map(|j| {
                let w = match s.inertia_form {
                    Form::Vector => vector_w,
                    Form::PerDimension => fused_inertia(
                        self.w1,
                        inertia_w2(s.inertia_max, d_pb[j] * d_pb[j], d_gb[j] * d_gb[j]),
                    ),
                };
                let (c1, c2) = match s.learning_form {
                    Form::Vector => vector_c,
                    Form::PerDimension => {
                        learning_factors(s.c10, s.c20, self.t, self.total, d_pb[j], d_gb[j])
                    }
                };
                velocity_component(w, p.v[j], c1, r1[j], pb[j], c2, r2[j], leader[j], p.x[j])
            })
            .collect()
    }

    fn position(&self, i: usize, p: &Particle, v_new: &[f64]) -> Vec<f64> {
        (0..p.x.len())
            .map(|j| {
                let condition = match self.s.position_condition {
                    PositionCondition::Positions => {
                        position_condition(self.mean_position[j], p.x[j])
                    }
                    PositionCondition::Fitness => {
                        position_condition(self.mean_fitness, self.fitness[i])
                    }
                };
                adaptive_position(p.x[j], v_new[j], condition, self.w3)
            })
            .collect()
    }

    fn end_iteration(&mut self, records: &[MoveRecord], swarm: &[Particle]) {
        let n = swarm.len();
        let q: Vec<bool> = match self.s.non_evolution {
            NonEvolution::BestDominatesNew => {
                records.iter().map(|r| r.best_dominated_new).collect()
            }
            NonEvolution::BestUnchanged => records.iter().map(|r| !r.best_replaced).collect(),
            NonEvolution::PreviousPositionDominatesNew => {
                records.iter().map(|r| r.previous_dominated_new).collect()
            }
            NonEvolution::PreviousParticleBest => (0..n)
                .map(|i| {
                    let previous = &swarm[(i + n - 1) % n].best.evaluation;
                    constrained_dominates(previous, &swarm[i].best.evaluation)
                })
                .collect(),
        };
        self.ps = non_evolution_probability(&q);
    }
}

/// Runs the improved MOPSO on `problem` from `seed`; `callback` sees every iteration and may stop
/// the run.
pub fn run<P, F>(problem: &P, settings: &ImprovedMopsoSettings, seed: u64, callback: F) -> Outcome
where
    P: Problem + ?Sized,
    F: FnMut(&Progress<'_>) -> Control,
{
    let mut rule = Improved {
        s: *settings,
        ps: 1.0,
        t: 0,
        total: settings.swarm.iterations,
        w1: settings.inertia_max,
        w3: settings.inertia_min,
        mean_position: Vec::new(),
        fitness: Vec::new(),
        mean_fitness: 0.0,
    };
    swarm::run(problem, settings.swarm, &mut rule, seed, callback)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{Evaluation, Solution};

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-14
    }

    #[test]
    fn eq_16_share_of_particles_that_did_not_evolve() {
        assert_eq!(non_evolution_probability(&[true, false, true, true]), 0.75);
        assert_eq!(non_evolution_probability(&[false; 5]), 0.0);
    }

    #[test]
    fn eq_17_w1_between_w_min_and_w_max() {
        assert!(close(inertia_w1(0.75, 0.9, 0.4), 0.775));
        assert!(close(inertia_w1(0.0, 0.9, 0.4), 0.4));
        assert!(close(inertia_w1(1.0, 0.9, 0.4), 0.9));
    }

    #[test]
    fn eq_18_w2_by_hand() {
        // sqrt(3 + 1) / sqrt(12 + 3 + 1) = 2 / 4: w2 = 0.9 * 0.5.
        assert!(close(inertia_w2(0.9, 3.0, 12.0), 0.45));
        // At the leader w2 vanishes.
        assert!(close(inertia_w2(0.9, 3.0, 0.0), 0.0));
    }

    #[test]
    fn eq_19_takes_the_larger() {
        assert_eq!(fused_inertia(0.775, 0.45), 0.775);
        assert_eq!(fused_inertia(0.4, 0.45), 0.45);
    }

    #[test]
    fn eq_20_by_hand() {
        // t/T = 1/2; d_pb = sqrt 3: sqrt3 / 2; d_gb = 1: 1 / sqrt 2.
        let (c1, c2) = learning_factors(2.0, 2.0, 500, 1000, 3f64.sqrt(), 1.0);
        assert!(close(c1, 2.0 * (0.5 * 3f64.sqrt() / 2.0).exp()));
        assert!(close(c2, 2.0 * (-0.5 / 2f64.sqrt()).exp()));
        // t = 0: the initial values c10, c20.
        assert_eq!(learning_factors(2.0, 2.0, 0, 1000, 5.0, 5.0), (2.0, 2.0));
    }

    #[test]
    fn eq_21_by_hand() {
        // 0.775 * 1 + 2.5 * 0.2 * (3 - 1) + 1.5 * 0.4 * (2 - 1) = 0.775 + 1 + 0.6.
        assert!(close(
            velocity_component(0.775, 1.0, 2.5, 0.2, 3.0, 1.5, 0.4, 2.0, 1.0),
            2.375
        ));
    }

    #[test]
    fn eq_22_and_23_by_hand() {
        // Below the mean: p = e^0.3 > 1, standard move.
        let p = position_condition(0.5, 0.2);
        assert!(close(p, 0.3f64.exp()) && p > 1.0);
        assert!(close(adaptive_position(0.2, 0.1, p, 0.65), 0.3));
        // Above: p = e^-0.2 < 1, 0.65 * 0.7 + 0.35 * 0.1.
        let p = position_condition(0.5, 0.7);
        assert!(p < 1.0);
        assert!(close(adaptive_position(0.7, 0.1, p, 0.65), 0.49));
        // Equal: the standard branch.
        assert!(close(
            adaptive_position(0.5, 0.1, position_condition(0.5, 0.5), 0.65),
            0.6
        ));
    }

    #[test]
    fn eq_24_by_hand() {
        assert!(close(inertia_w3(500, 1000, 0.9, 0.4), 0.65));
        assert!(close(inertia_w3(1000, 1000, 0.9, 0.4), 0.9));
    }

    fn particle(x: &[f64], v: &[f64], best: &[f64], f: &[f64]) -> Particle {
        Particle {
            x: x.to_vec(),
            v: v.to_vec(),
            evaluation: Evaluation::feasible(f.to_vec()),
            best: Solution {
                variables: best.to_vec(),
                evaluation: Evaluation::feasible(f.to_vec()),
            },
        }
    }

    fn rule(settings: ImprovedMopsoSettings) -> Improved {
        Improved {
            s: settings,
            ps: 1.0,
            t: 0,
            total: 2,
            w1: 0.0,
            w3: 0.0,
            mean_position: Vec::new(),
            fitness: Vec::new(),
            mean_fitness: 0.0,
        }
    }

    /// One whole step of the rule (vector forms, positions condition), by hand.
    #[test]
    fn one_step_composes_eqs_17_to_24() {
        let swarm = [
            particle(&[0.0; 3], &[1.0, 0.0, 0.0], &[1.0; 3], &[0.0, 1.0]),
            particle(&[1.0; 3], &[0.0; 3], &[1.0; 3], &[1.0, 0.0]),
        ];
        let mut r = rule(ImprovedMopsoSettings::default());
        r.begin_iteration(1, 2, &swarm);
        // Ps = 1 before any move: w1 = 0.9; w3 = 0.4 + 0.5 * 1/2 = 0.65.
        assert!(close(r.w1, 0.9) && close(r.w3, 0.65));
        let leader = [2.0; 3];
        let (r1, r2) = ([0.5; 3], [0.25; 3]);
        let v = r.velocity(0, &swarm[0], &leader, &r1, &r2);
        // |pb - x|^2 = 3, |gb - x|^2 = 12: w2 = 0.45 < w1, w' = 0.9.
        let c1 = 2.0 * (0.5 * 3f64.sqrt() / 2.0).exp();
        let c2 = 2.0 * (-0.5 * 12f64.sqrt() / 13f64.sqrt()).exp();
        let expected = |v0: f64| 0.9 * v0 + c1 * 0.5 * 1.0 + c2 * 0.25 * 2.0;
        assert!(
            close(v[0], expected(1.0)) && close(v[1], expected(0.0)) && close(v[2], expected(0.0))
        );
        // Mean position 0.5: particle 0 (x = 0) moves by x + v; particle 1 (x = 1) by Eq. 23's
        // second branch.
        let x0 = r.position(0, &swarm[0], &v);
        assert!(close(x0[0], v[0]) && close(x0[1], v[1]));
        let x1 = r.position(1, &swarm[1], &[0.1; 3]);
        assert!(close(x1[0], 0.65 * 1.0 + 0.35 * 0.1));
    }

    #[test]
    fn per_dimension_forms_differ_where_components_differ() {
        let swarm = [particle(
            &[0.0, 0.0],
            &[0.0, 0.0],
            &[1.0, -1.0],
            &[0.0, 1.0],
        )];
        let mut settings = ImprovedMopsoSettings {
            learning_form: Form::PerDimension,
            ..Default::default()
        };
        settings.inertia_form = Form::PerDimension;
        let mut r = rule(settings);
        r.begin_iteration(2, 2, &swarm);
        let v = r.velocity(0, &swarm[0], &[0.0, 0.0], &[1.0, 1.0], &[1.0, 1.0]);
        // gb = x: c2 term vanishes, w2 = 0; c1 per component: 2 exp(+-1/sqrt2).
        assert!(close(v[0], 2.0 * (1.0 / 2f64.sqrt()).exp()));
        assert!(close(v[1], -2.0 * (-1.0 / 2f64.sqrt()).exp()));
    }

    #[test]
    fn eq_16_readings_record_the_right_events() {
        let swarm = [
            particle(&[0.0], &[0.0], &[0.0], &[1.0, 1.0]),
            particle(&[0.0], &[0.0], &[0.0], &[2.0, 2.0]),
        ];
        let records = [
            MoveRecord {
                best_dominated_new: true,
                best_replaced: false,
                previous_dominated_new: false,
            },
            MoveRecord {
                best_dominated_new: false,
                best_replaced: false,
                previous_dominated_new: true,
            },
        ];
        let ps = |rule_kind| {
            let mut r = rule(ImprovedMopsoSettings {
                non_evolution: rule_kind,
                ..Default::default()
            });
            r.end_iteration(&records, &swarm);
            r.ps
        };
        assert_eq!(ps(NonEvolution::BestDominatesNew), 0.5);
        assert_eq!(ps(NonEvolution::BestUnchanged), 1.0);
        assert_eq!(ps(NonEvolution::PreviousPositionDominatesNew), 0.5);
        // Particle 0's best (1,1) dominates particle 1's (2,2): Q(1) = 1; Q(0) compares with 1: 0.
        assert_eq!(ps(NonEvolution::PreviousParticleBest), 0.5);
    }
}
