//! Seeded fronts pinned bit for bit: each algorithm, with its default settings and with every
//! shared swarm setting moved off its default, on ZDT1 (10 variables) and a constrained ZDT2, from
//! fixed seeds, must give exactly the front recorded here (an FNV-1a digest of the bits of every
//! variable, objective and violation, in front order).
//!
//! A refactoring must leave these digests alone; a deliberate change of an algorithm (another
//! draw order, another rule) changes them, and the commit that does says so and records the new
//! ones (the failure message prints them). They hold on one platform: `f64::exp` and `powf` come
//! from the platform's libm, which may round differently elsewhere (the CI runs on the same
//! kind of x86-64 Linux machine as the team).

use rig_optim::improved_mopso::{Form, NonEvolution, PositionCondition};
use rig_optim::{
    BoundsHandling, Evaluation, ImprovedMopsoSettings, MopsoSettings, Nsga2Settings, Outcome,
    Problem, SwarmSettings, Zdt, ZdtFunction, improved_mopso, keep_going, mopso, nsga2,
};

/// FNV-1a over the little-endian bytes of every number of the front.
fn digest(outcome: &Outcome) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for s in &outcome.front {
        for v in s
            .variables
            .iter()
            .chain(s.objectives())
            .chain(std::iter::once(&s.evaluation.constraint_violation))
        {
            for byte in v.to_bits().to_le_bytes() {
                h ^= u64::from(byte);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    h
}

/// ZDT2 with `x1 >= 0.3` (violation `0.3 - x1` below it), so the constrained-dominance paths run.
struct ConstrainedZdt2(Zdt);

impl Problem for ConstrainedZdt2 {
    fn bounds(&self) -> &[rig_optim::Bounds] {
        self.0.bounds()
    }
    fn objective_count(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation {
            objectives: ZdtFunction::Zdt2.objectives(x).to_vec(),
            constraint_violation: (0.3 - x[0]).max(0.0),
        }
    }
}

const POPULATION: usize = 20;
const ITERATIONS: usize = 40;

fn swarm(changed: bool) -> SwarmSettings {
    if changed {
        SwarmSettings {
            population: POPULATION,
            iterations: ITERATIONS,
            archive_capacity: 12,
            bounds_handling: BoundsHandling::Reflect,
            velocity_limit_fraction: Some(0.2),
            parallel: true,
        }
    } else {
        SwarmSettings {
            population: POPULATION,
            iterations: ITERATIONS,
            ..SwarmSettings::default()
        }
    }
}

fn improved(changed: bool) -> ImprovedMopsoSettings {
    let mut s = ImprovedMopsoSettings {
        swarm: swarm(changed),
        ..ImprovedMopsoSettings::default()
    };
    if changed {
        s.non_evolution = NonEvolution::PreviousParticleBest;
        s.inertia_form = Form::PerDimension;
        s.learning_form = Form::PerDimension;
        s.position_condition = PositionCondition::Fitness;
        s.c10 = 1.5;
    }
    s
}

fn standard(changed: bool) -> MopsoSettings {
    let mut s = MopsoSettings {
        swarm: swarm(changed),
        ..MopsoSettings::default()
    };
    if changed {
        s.inertia = 0.5;
        s.c2 = 1.5;
    }
    s
}

fn digests() -> Vec<(String, u64)> {
    let zdt1 = Zdt::with_variables(ZdtFunction::Zdt1, 10);
    let zdt2 = ConstrainedZdt2(Zdt::with_variables(ZdtFunction::Zdt2, 10));
    let problems: [(&str, &dyn Problem); 2] = [("zdt1", &zdt1), ("constrained zdt2", &zdt2)];
    let mut out = Vec::new();
    for (name, problem) in problems {
        for changed in [false, true] {
            let label = |algorithm: &str| {
                format!(
                    "{algorithm} on {name}, {} settings",
                    if changed { "changed" } else { "default" }
                )
            };
            let o = improved_mopso::run(problem, &improved(changed), 11, keep_going);
            out.push((label("improved-mopso"), digest(&o)));
            let o = mopso::run(problem, &standard(changed), 11, keep_going);
            out.push((label("mopso"), digest(&o)));
        }
        let s = Nsga2Settings {
            population: POPULATION,
            iterations: ITERATIONS,
            ..Nsga2Settings::default()
        };
        let o = nsga2::run(problem, &s, 11, keep_going);
        out.push((format!("nsga2 on {name}"), digest(&o)));
    }
    out
}

/// Recorded before the swarm settings were factored into [`SwarmSettings`] (the code then built
/// each variant's six shared fields on its own).
const PINNED: [(&str, u64); 10] = [
    (
        "improved-mopso on zdt1, default settings",
        0x0f5921f42c937fca,
    ),
    ("mopso on zdt1, default settings", 0x6316658779f60a2b),
    (
        "improved-mopso on zdt1, changed settings",
        0xdd52b3bcdf85970d,
    ),
    ("mopso on zdt1, changed settings", 0x933ef9c9d1be3c07),
    ("nsga2 on zdt1", 0x177b0e5937b74f99),
    (
        "improved-mopso on constrained zdt2, default settings",
        0xcf092294959f5c90,
    ),
    (
        "mopso on constrained zdt2, default settings",
        0x51c2805713590273,
    ),
    (
        "improved-mopso on constrained zdt2, changed settings",
        0x41f955793d968f73,
    ),
    (
        "mopso on constrained zdt2, changed settings",
        0xaefa408795eb363e,
    ),
    ("nsga2 on constrained zdt2", 0x7388d0022e15f84a),
];

#[test]
fn seeded_fronts_are_the_pinned_ones() {
    let got = digests();
    let expected: Vec<(String, u64)> = PINNED.iter().map(|(n, d)| (n.to_string(), *d)).collect();
    let listing: String = got
        .iter()
        .map(|(n, d)| format!("    (\"{n}\", {d:#018x}),\n"))
        .collect();
    assert_eq!(got, expected, "the fronts now digest to:\n{listing}");
}
