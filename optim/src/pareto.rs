//! Pareto machinery shared by the algorithms: non-dominated sorting (Deb's fast sort, under
//! constrained dominance), crowding distance, and the bounded external archive of the swarms.
//!
//! **Archive rule: crowding-distance truncation** (as in MOPSO-CD, Raquel & Naval 2005, and
//! NSGA-II's survival), not Coello's adaptive grid. A candidate enters when no member
//! (constrained-)dominates it and no member has the same objectives and violation; the members it
//! dominates leave. While the archive holds more than its capacity, the member with the smallest
//! crowding distance is removed and the distances are recomputed (one at a time, so removing one
//! of two close neighbours protects the other). The extremes have infinite distance and stay.
//! Crowding needs no grid resolution parameter, and it is the same density measure NSGA-II uses,
//! so the comparison between the algorithms is about their search, not their archives.
//!
//! All ties break on the lower index, so every operation is deterministic.

use rand::RngExt;

use crate::problem::{Evaluation, Solution, constrained_dominates};

/// Fronts of a population under constrained dominance, best first: `fronts[0]` holds the indices
/// of the points no other point dominates, `fronts[1]` those dominated only by `fronts[0]`, and
/// so on. Indices within a front are ascending. (Deb et al. 2002, fast non-dominated sort.)
pub fn non_dominated_sort(evaluations: &[&Evaluation]) -> Vec<Vec<usize>> {
    let n = evaluations.len();
    let mut dominated_by_me: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut domination_count = vec![0usize; n];
    for p in 0..n {
        for q in (p + 1)..n {
            if constrained_dominates(evaluations[p], evaluations[q]) {
                dominated_by_me[p].push(q);
                domination_count[q] += 1;
            } else if constrained_dominates(evaluations[q], evaluations[p]) {
                dominated_by_me[q].push(p);
                domination_count[p] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&p| domination_count[p] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &p in &current {
            for &q in &dominated_by_me[p] {
                domination_count[q] -= 1;
                if domination_count[q] == 0 {
                    next.push(q);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// The indices of the non-dominated points (the first front), ascending.
pub fn non_dominated_indices(evaluations: &[&Evaluation]) -> Vec<usize> {
    (0..evaluations.len())
        .filter(|&i| {
            !evaluations
                .iter()
                .any(|other| constrained_dominates(other, evaluations[i]))
        })
        .collect()
}

/// Crowding distance of each point of one front (Deb et al. 2002): per objective, the points are
/// sorted, the two extremes get infinity, and each other point adds the gap between its two
/// neighbours divided by that objective's range. An objective with zero range adds nothing.
/// Sets of one or two points are all extremes.
pub fn crowding_distances(objectives: &[&[f64]]) -> Vec<f64> {
    let n = objectives.len();
    let mut distance = vec![0.0; n];
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = objectives[0].len();
    let mut order: Vec<usize> = (0..n).collect();
    // `k` is the objective: it indexes inside every point, not one slice.
    #[allow(clippy::needless_range_loop)]
    for k in 0..m {
        // Stable sort: equal values keep index order.
        order.sort_by(|&a, &b| objectives[a][k].total_cmp(&objectives[b][k]));
        let low = objectives[order[0]][k];
        let high = objectives[order[n - 1]][k];
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        let range = high - low;
        if range <= 0.0 || !range.is_finite() {
            continue;
        }
        for w in 1..(n - 1) {
            let gap = objectives[order[w + 1]][k] - objectives[order[w - 1]][k];
            distance[order[w]] += gap / range;
        }
    }
    distance
}

/// The bounded external archive of non-dominated solutions (see the module doc for its rule).
#[derive(Debug, Clone)]
pub struct Archive {
    capacity: usize,
    members: Vec<Solution>,
    /// Crowding distance of each member, kept current by [`Archive::insert_all`].
    crowding: Vec<f64>,
}

impl Archive {
    /// An empty archive that keeps at most `capacity` members (at least 1).
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(1),
            members: Vec::new(),
            crowding: Vec::new(),
        }
    }

    /// The most members kept.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The members, in the order they entered (survivors keep their relative order).
    pub fn members(&self) -> &[Solution] {
        &self.members
    }

    /// How many members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Whether no solution has entered yet.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// Crowding distance of each member, in member order.
    pub fn crowding(&self) -> &[f64] {
        &self.crowding
    }

    /// Offers one candidate; returns whether it entered. Does not truncate: call
    /// [`Archive::insert_all`] for a batch, which truncates once at the end.
    fn offer(&mut self, candidate: &Solution) -> bool {
        let e = &candidate.evaluation;
        let rejected = self.members.iter().any(|m| {
            constrained_dominates(&m.evaluation, e)
                || (m.evaluation.objectives == e.objectives
                    && m.evaluation.constraint_violation == e.constraint_violation)
        });
        if rejected {
            return false;
        }
        self.members
            .retain(|m| !constrained_dominates(e, &m.evaluation));
        self.members.push(candidate.clone());
        true
    }

    /// Offers each candidate in order, then truncates to the capacity by crowding distance and
    /// refreshes the distances. Returns how many candidates entered (some may have been
    /// truncated away again).
    pub fn insert_all<'a, I: IntoIterator<Item = &'a Solution>>(&mut self, candidates: I) -> usize {
        let entered = candidates.into_iter().filter(|c| self.offer(c)).count();
        self.truncate();
        entered
    }

    /// Removes the most crowded member until the archive fits; refreshes the crowding distances.
    fn truncate(&mut self) {
        loop {
            self.crowding = {
                let objectives: Vec<&[f64]> = self.members.iter().map(|m| m.objectives()).collect();
                crowding_distances(&objectives)
            };
            if self.members.len() <= self.capacity {
                return;
            }
            let most_crowded = self
                .crowding
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(b.1).then(a.0.cmp(&b.0)))
                .map(|(i, _)| i)
                .expect("an archive over capacity is not empty");
            self.members.remove(most_crowded);
        }
    }

    /// The leader (`gb` of Eqs. 14 and 21) for one particle: a binary tournament on crowding
    /// distance. Two members are drawn uniformly (with replacement); the less crowded one leads,
    /// the first drawn on a tie. This favours sparse regions of the front (spreading the swarm
    /// along it) without always sending every particle to the same extreme.
    ///
    /// # Panics
    /// On an empty archive.
    pub fn select_leader<R: RngExt + ?Sized>(&self, rng: &mut R) -> &Solution {
        let n = self.members.len();
        assert!(n > 0, "select_leader on an empty archive");
        let a = rng.random_range(0..n);
        let b = rng.random_range(0..n);
        if self.crowding[b] > self.crowding[a] {
            &self.members[b]
        } else {
            &self.members[a]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Evaluation;

    fn sol(f: &[f64]) -> Solution {
        Solution {
            variables: vec![],
            evaluation: Evaluation::feasible(f.to_vec()),
        }
    }

    fn evals(points: &[&[f64]]) -> Vec<Evaluation> {
        points
            .iter()
            .map(|p| Evaluation::feasible(p.to_vec()))
            .collect()
    }

    #[test]
    fn sort_splits_into_fronts() {
        // Front 0: (1,4), (2,2), (4,1); front 1: (3,3), (2,5); front 2: (4,5).
        let e = evals(&[
            &[3.0, 3.0],
            &[1.0, 4.0],
            &[4.0, 5.0],
            &[2.0, 2.0],
            &[4.0, 1.0],
            &[2.0, 5.0],
        ]);
        let refs: Vec<&Evaluation> = e.iter().collect();
        assert_eq!(
            non_dominated_sort(&refs),
            vec![vec![1, 3, 4], vec![0, 5], vec![2]]
        );
        assert_eq!(non_dominated_indices(&refs), vec![1, 3, 4]);
    }

    #[test]
    fn sort_puts_infeasible_behind_feasible_by_violation() {
        let e = [
            Evaluation {
                objectives: vec![0.0, 0.0],
                constraint_violation: 1.0,
            },
            Evaluation::feasible(vec![9.0, 9.0]),
            Evaluation {
                objectives: vec![0.0, 0.0],
                constraint_violation: 0.5,
            },
        ];
        let refs: Vec<&Evaluation> = e.iter().collect();
        assert_eq!(non_dominated_sort(&refs), vec![vec![1], vec![2], vec![0]]);
    }

    #[test]
    fn crowding_by_hand() {
        // Sorted by f1: a(0,4) b(1,2) c(3,1) d(4,0). Ranges 4 and 4.
        // b: (3-0)/4 + (4-1)/4 = 1.5; c: (4-1)/4 + (2-0)/4 = 1.25.
        let pts: [&[f64]; 4] = [&[3.0, 1.0], &[0.0, 4.0], &[4.0, 0.0], &[1.0, 2.0]];
        let d = crowding_distances(&pts);
        assert_eq!(d[1], f64::INFINITY);
        assert_eq!(d[2], f64::INFINITY);
        assert!((d[3] - 1.5).abs() < 1e-15);
        assert!((d[0] - 1.25).abs() < 1e-15);
        assert_eq!(
            crowding_distances(&[&[1.0, 2.0], &[2.0, 1.0]]),
            vec![f64::INFINITY; 2]
        );
    }

    #[test]
    fn archive_keeps_non_dominated_and_drops_duplicates() {
        let mut a = Archive::new(10);
        let entered = a.insert_all(&[
            sol(&[2.0, 2.0]),
            sol(&[3.0, 3.0]),
            sol(&[2.0, 2.0]),
            sol(&[1.0, 3.0]),
        ]);
        assert_eq!(entered, 2, "(3,3) dominated, second (2,2) a duplicate");
        assert_eq!(a.len(), 2);
        a.insert_all(&[sol(&[1.0, 1.0])]);
        assert_eq!(
            a.members(),
            &[sol(&[1.0, 1.0])],
            "dominates both: they leave"
        );
    }

    #[test]
    fn archive_truncates_the_most_crowded_one_at_a_time() {
        // On the line f2 = 4 - f1: 0, 1, 1.1, 1.2, 4. Capacity 3.
        // Distances (range 4 each objective, both add the same): 1 -> 2*(1.1-0)/4 = 0.55,
        // 1.1 -> 2*0.2/4 = 0.1, 1.2 -> 2*2.9/4 = 1.45. Remove 1.1; then 1 -> 2*1.2/4 = 0.6,
        // 1.2 -> 2*3/4 = 1.5: remove 1. Left: 0, 1.2, 4.
        let pts: Vec<Solution> = [0.0, 1.0, 1.1, 1.2, 4.0]
            .iter()
            .map(|&x| sol(&[x, 4.0 - x]))
            .collect();
        let mut a = Archive::new(3);
        a.insert_all(&pts);
        let kept: Vec<f64> = a.members().iter().map(|m| m.objectives()[0]).collect();
        assert_eq!(kept, vec![0.0, 1.2, 4.0]);
        // The middle one: (4 - 0) / 4 in each objective.
        assert_eq!(a.crowding(), &[f64::INFINITY, 2.0, f64::INFINITY]);
    }

    #[test]
    fn leader_is_the_less_crowded_of_two() {
        use rand::SeedableRng;
        let pts: Vec<Solution> = [0.0, 1.0, 1.1, 4.0]
            .iter()
            .map(|&x| sol(&[x, 4.0 - x]))
            .collect();
        let mut a = Archive::new(10);
        a.insert_all(&pts);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        // Distances: 0 and 4 infinite, 1.0 -> 2*1.1/4 = 0.55, 1.1 -> 2*3/4 = 1.5. The most
        // crowded (1.0) beats nobody, so it leads only when drawn twice: P = 1/16.
        let mut counts = [0usize; 4];
        for _ in 0..4000 {
            let l = a.select_leader(&mut rng).objectives()[0];
            let i = [0.0, 1.0, 1.1, 4.0].iter().position(|&x| x == l).unwrap();
            counts[i] += 1;
        }
        assert!(
            (counts[1] as f64 / 4000.0 - 1.0 / 16.0).abs() < 0.02,
            "{counts:?}"
        );
    }
}
