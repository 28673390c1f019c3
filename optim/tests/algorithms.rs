//! The algorithms end to end on ZDT at small budgets: reproducible bit for bit from a seed,
//! independent of the rayon thread count, stoppable from the callback with the front kept, and
//! converging (loose IGD ceilings far above what they reach, so a regression, not noise, fails).

use std::ops::ControlFlow;

use rig_optim::{
    ImprovedMopsoSettings, MopsoSettings, Nsga2Settings, Outcome, Progress, SwarmSettings, Zdt,
    ZdtFunction, igd, improved_mopso, keep_going, mopso, nsga2,
};

#[derive(Clone, Copy, Debug)]
enum Algorithm {
    Improved,
    Standard,
    Nsga2,
}

const ALL: [Algorithm; 3] = [Algorithm::Improved, Algorithm::Standard, Algorithm::Nsga2];

fn run_with<F: FnMut(&Progress<'_>) -> rig_optim::Control>(
    algorithm: Algorithm,
    problem: &Zdt,
    population: usize,
    iterations: usize,
    parallel: bool,
    seed: u64,
    callback: F,
) -> Outcome {
    match algorithm {
        Algorithm::Improved => {
            let s = ImprovedMopsoSettings {
                swarm: SwarmSettings {
                    population,
                    iterations,
                    parallel,
                    ..SwarmSettings::default()
                },
                ..Default::default()
            };
            improved_mopso::run(problem, &s, seed, callback)
        }
        Algorithm::Standard => {
            let s = MopsoSettings {
                swarm: SwarmSettings {
                    population,
                    iterations,
                    parallel,
                    ..SwarmSettings::default()
                },
                ..Default::default()
            };
            mopso::run(problem, &s, seed, callback)
        }
        Algorithm::Nsga2 => {
            let s = Nsga2Settings {
                population,
                iterations,
                parallel,
                ..Default::default()
            };
            nsga2::run(problem, &s, seed, callback)
        }
    }
}

fn run(
    algorithm: Algorithm,
    problem: &Zdt,
    iterations: usize,
    parallel: bool,
    seed: u64,
) -> Outcome {
    run_with(
        algorithm, problem, 20, iterations, parallel, seed, keep_going,
    )
}

#[test]
fn same_seed_same_front_bit_for_bit() {
    let problem = Zdt::new(ZdtFunction::Zdt3);
    for algorithm in ALL {
        let a = run(algorithm, &problem, 30, false, 7);
        let b = run(algorithm, &problem, 30, false, 7);
        let bits = |o: &Outcome| -> Vec<u64> {
            o.front
                .iter()
                .flat_map(|s| {
                    s.variables
                        .iter()
                        .chain(s.objectives())
                        .map(|v| v.to_bits())
                })
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{algorithm:?}");
        assert_eq!(a.evaluations, 20 * 31, "{algorithm:?}");
        let c = run(algorithm, &problem, 30, false, 8);
        assert_ne!(
            bits(&a),
            bits(&c),
            "{algorithm:?}: another seed, another front"
        );
    }
}

#[test]
fn thread_count_changes_nothing() {
    let problem = Zdt::new(ZdtFunction::Zdt1);
    for algorithm in ALL {
        let serial = run(algorithm, &problem, 20, false, 3);
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let parallel = pool.install(|| run(algorithm, &problem, 20, true, 3));
            assert_eq!(serial, parallel, "{algorithm:?} on {threads} threads");
        }
    }
}

#[test]
fn the_callback_sees_every_iteration_and_can_stop_keeping_the_front() {
    let problem = Zdt::new(ZdtFunction::Zdt2);
    for algorithm in ALL {
        let mut seen = Vec::new();
        let outcome = run_with(algorithm, &problem, 20, 50, false, 1, |p| {
            seen.push((p.iteration, p.evaluations, p.front.len()));
            if p.iteration == 5 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        let iterations: Vec<usize> = seen.iter().map(|s| s.0).collect();
        assert_eq!(iterations, vec![0, 1, 2, 3, 4, 5], "{algorithm:?}");
        assert_eq!(seen[5].1, 20 * 6);
        assert!(
            outcome.stopped_early && outcome.iterations == 5,
            "{algorithm:?}"
        );
        assert_eq!(
            outcome.front.len(),
            seen[5].2,
            "{algorithm:?}: the front at the stop"
        );
        assert!(!outcome.front.is_empty());
    }
}

#[test]
fn each_algorithm_converges_on_zdt1() {
    let problem = Zdt::new(ZdtFunction::Zdt1);
    let reference = ZdtFunction::Zdt1.true_front(500);
    let random_igd = {
        let initial = run(Algorithm::Nsga2, &problem, 0, false, 1);
        let o: Vec<&[f64]> = initial.front.iter().map(|s| s.objectives()).collect();
        igd(&reference, &o)
    };
    for (algorithm, ceiling) in [
        (Algorithm::Improved, 0.1),
        (Algorithm::Standard, 1.0),
        (Algorithm::Nsga2, 0.05),
    ] {
        let outcome = run_with(algorithm, &problem, 40, 200, false, 1, keep_going);
        let o: Vec<&[f64]> = outcome.front.iter().map(|s| s.objectives()).collect();
        let value = igd(&reference, &o);
        assert!(
            value < ceiling && value < random_igd,
            "{algorithm:?}: IGD {value} (random {random_igd})"
        );
    }
}

#[test]
fn archive_and_first_front_are_mutually_non_dominated() {
    let problem = Zdt::new(ZdtFunction::Zdt6);
    for algorithm in ALL {
        let outcome = run(algorithm, &problem, 40, false, 2);
        assert!(
            outcome.front.len() <= 20,
            "{algorithm:?}: bounded by the population"
        );
        for a in &outcome.front {
            for b in &outcome.front {
                assert!(!rig_optim::problem::dominates(
                    a.objectives(),
                    b.objectives()
                ));
            }
            assert!(
                a.variables.iter().all(|x| (0.0..=1.0).contains(x)),
                "{algorithm:?} left the box"
            );
        }
    }
}

/// ZDT1 with the constraint `x1 >= 0.5` (violation `0.5 - x1` when below): every algorithm must
/// end with a feasible front, on the constrained part of the true front.
struct ConstrainedZdt1(Zdt);

impl rig_optim::Problem for ConstrainedZdt1 {
    fn bounds(&self) -> &[rig_optim::Bounds] {
        self.0.bounds()
    }
    fn objective_count(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64]) -> rig_optim::Evaluation {
        rig_optim::Evaluation {
            objectives: ZdtFunction::Zdt1.objectives(x).to_vec(),
            constraint_violation: (0.5 - x[0]).max(0.0),
        }
    }
}

#[test]
fn constraints_steer_every_algorithm_to_a_feasible_front() {
    let problem = ConstrainedZdt1(Zdt::with_variables(ZdtFunction::Zdt1, 10));
    let s_improved = ImprovedMopsoSettings {
        swarm: SwarmSettings {
            population: 20,
            iterations: 60,
            ..SwarmSettings::default()
        },
        ..Default::default()
    };
    let s_standard = MopsoSettings {
        swarm: SwarmSettings {
            population: 20,
            iterations: 60,
            ..SwarmSettings::default()
        },
        ..Default::default()
    };
    let s_nsga2 = Nsga2Settings {
        population: 20,
        iterations: 60,
        ..Default::default()
    };
    for (name, outcome) in [
        (
            "improved",
            improved_mopso::run(&problem, &s_improved, 4, keep_going),
        ),
        ("standard", mopso::run(&problem, &s_standard, 4, keep_going)),
        ("nsga2", nsga2::run(&problem, &s_nsga2, 4, keep_going)),
    ] {
        assert!(!outcome.front.is_empty());
        for s in &outcome.front {
            assert!(
                s.evaluation.is_feasible(),
                "{name}: infeasible {:?} in the front",
                s.variables
            );
            assert!(s.objectives()[0] >= 0.5, "{name}");
        }
    }
}
