//! The standard MOPSO the paper improves on (its Eqs. 14-15): fixed inertia, fixed learning
//! factors `c1 = c2 = 2`, the leader `gb` drawn from the external archive.
//!
//! - Inertia `w = 0.4`, fixed. The paper gives no value; 0.4 is Coello Coello, Pulido & Lechuga's
//!   (2004) MOPSO value, and it is the paper's own `w_min`, so the improved variant starts from
//!   the same floor.
//! - Leader: a binary tournament on crowding distance in the archive (see
//!   [`crate::pareto::Archive::select_leader`]); archive bounded by crowding-distance truncation.
//! - No mutation operator: Eqs. 14-15 have none (Coello's MOPSO adds one; the paper's does not).
//! - Velocity limit: none by default (the paper states none); bounds handling is clamp with
//!   velocity reversal (see [`crate::problem::BoundsHandling::Clamp`]). Both are settings.

use crate::problem::Problem;
use crate::progress::{Control, Outcome, Progress};
use crate::swarm::{self, MoveRecord, Particle, SwarmRule, SwarmSettings};

/// Settings of the standard MOPSO.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MopsoSettings {
    /// The swarm loop's settings: population, iterations, archive, bounds, velocity limit,
    /// parallel evaluation.
    pub swarm: SwarmSettings,
    /// Inertia weight `w` of Eq. 14.
    pub inertia: f64,
    /// Individual learning factor `c1` of Eq. 14.
    pub c1: f64,
    /// Social learning factor `c2` of Eq. 14.
    pub c2: f64,
}

impl Default for MopsoSettings {
    fn default() -> Self {
        Self {
            swarm: SwarmSettings::default(),
            inertia: 0.4,
            c1: 2.0,
            c2: 2.0,
        }
    }
}

/// Eq. 14 for one component: `w v + c1 r1 (pb - x) + c2 r2 (gb - x)`.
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

struct Standard {
    settings: MopsoSettings,
}

impl SwarmRule for Standard {
    fn begin_iteration(&mut self, _t: usize, _total: usize, _swarm: &[Particle]) {}

    fn velocity(
        &self,
        _i: usize,
        p: &Particle,
        leader: &[f64],
        r1: &[f64],
        r2: &[f64],
    ) -> Vec<f64> {
        let s = &self.settings;
        (0..p.x.len())
            .map(|j| {
                velocity_component(
                    s.inertia,
                    p.v[j],
                    s.c1,
                    r1[j],
                    p.best.variables[j],
                    s.c2,
                    r2[j],
                    leader[j],
                    p.x[j],
                )
            })
            .collect()
    }

    /// Eq. 15: `x + v`.
    fn position(&self, _i: usize, p: &Particle, v_new: &[f64]) -> Vec<f64> {
        p.x.iter().zip(v_new).map(|(x, v)| x + v).collect()
    }

    fn end_iteration(&mut self, _records: &[MoveRecord], _swarm: &[Particle]) {}
}

/// Runs the standard MOPSO on `problem` from `seed`; `callback` sees every iteration and may stop
/// the run.
pub fn run<P, F>(problem: &P, settings: &MopsoSettings, seed: u64, callback: F) -> Outcome
where
    P: Problem + ?Sized,
    F: FnMut(&Progress<'_>) -> Control,
{
    let mut rule = Standard {
        settings: *settings,
    };
    swarm::run(problem, settings.swarm, &mut rule, seed, callback)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_14_by_hand() {
        // 0.4*1 + 2*0.5*(3-1) + 2*0.25*(5-1) = 0.4 + 2 + 2 = 4.4
        assert!(
            (velocity_component(0.4, 1.0, 2.0, 0.5, 3.0, 2.0, 0.25, 5.0, 1.0) - 4.4).abs() < 1e-15
        );
    }
}
