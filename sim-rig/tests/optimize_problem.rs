//! The suspension design problem (issue 14 part 3): the original design's objectives are
//! `sim-rig simulate`'s figures for the same road, infeasible designs get a positive finite
//! violation, and evaluation is deterministic (serial or parallel).

mod model_support;

use std::path::PathBuf;

use clap::Parser;
use model_support::settings_10s as settings;
use rig_optim::Problem;
use rig_optim::problem::evaluate_all;
use sim_rig::cli::{Cli, Command};
use sim_rig::model::params::PrechargeMode;
use sim_rig::model::{Form, SuspensionParams};
use sim_rig::optimize::{Design, SuspensionProblem, paper_protocol_road};

fn original_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../rig-configs/suspensions/original.toml")
}

fn problem(base: SuspensionParams, form: Form) -> SuspensionProblem {
    SuspensionProblem::new(base, paper_protocol_road(), 8608, settings(form)).unwrap()
}

/// `sim-rig simulate --json` on the plan's road-class-d, parsed.
fn simulate_json(form: &str) -> serde_json::Value {
    let path = original_path();
    let cli = Cli::try_parse_from([
        "sim-rig",
        "simulate",
        "--suspension",
        path.to_str().unwrap(),
        "--excitation",
        "road",
        "--class",
        "D",
        "--speed-mps",
        "3",
        "--seed",
        "8608",
        "--fade-in-s",
        "0.5",
        "--fade-out-s",
        "0.5",
        "--form",
        form,
        "--json",
    ])
    .unwrap();
    let Command::Simulate(args) = cli.command else {
        panic!("not simulate")
    };
    let mut out = Vec::new();
    sim_rig::cli::simulate::run(&args, &mut out).unwrap();
    serde_json::from_slice(&out).unwrap()
}

#[test]
fn the_original_objectives_are_simulates_figures_in_both_forms() {
    for (form, name) in [(Form::Paper, "paper"), (Form::Physical, "physical")] {
        let base = SuspensionParams::load(&original_path()).unwrap();
        let p = problem(base.clone(), form);
        let x = Design::of(&base).to_vector();
        let e = p.evaluate(&x);
        assert_eq!(
            e.constraint_violation, 0.0,
            "{name}: the original is feasible"
        );
        let json = simulate_json(name);
        let m = &json["metrics"];
        let rms = |key: &str| m[key]["rms"].as_f64().unwrap();
        assert_eq!(
            e.objectives,
            vec![
                rms("body_acceleration_mps2"),
                rms("suspension_deflection_m"),
                rms("tire_deflection_m")
            ],
            "{name} form"
        );
    }
}

#[test]
fn a_rod_too_close_to_the_bore_is_infeasible_and_finite() {
    let base = SuspensionParams::load(&original_path()).unwrap();
    let p = problem(base, Form::Paper);
    // 55 mm bore, 50 mm rod: 5 mm, below the 10 mm wall.
    let e = p.evaluate(&[55.0, 50.0, 4.0, 4.0, 2.5]);
    assert!(e.constraint_violation >= 3.0, "{e:?}");
    assert!(e.objectives.iter().all(|v| v.is_finite()));
    // A closer rod is further from feasible.
    let worse = p.evaluate(&[55.0, 52.0, 4.0, 4.0, 2.5]);
    assert!(worse.constraint_violation > e.constraint_violation);
    // With a 5 mm wall the same point is buildable.
    let base = SuspensionParams::load(&original_path()).unwrap();
    let relaxed = problem(base, Form::Paper).with_min_bore_rod_gap_mm(5.0);
    assert!(
        relaxed
            .evaluate(&[55.0, 50.0, 4.0, 4.0, 2.5])
            .constraint_violation
            < 3.0
    );
}

#[test]
fn no_static_equilibrium_is_a_tier_two_violation() {
    // With the precharge as given (12 MPa) the sprung weight cannot compress the gas below V0.
    let mut base = SuspensionParams::load(&original_path()).unwrap();
    base.gas.precharge_mode = PrechargeMode::AsGiven;
    let p = problem(base.clone(), Form::Physical);
    let a = p.assess(&Design::of(&base));
    assert!(
        (2.0..3.0).contains(&a.violation),
        "{:?} {:?}",
        a.violation,
        a.reasons
    );
    assert!(a.metrics.is_empty());
    assert!(
        a.reasons[0].contains("no static equilibrium"),
        "{:?}",
        a.reasons
    );
}

#[test]
fn evaluation_is_deterministic_serial_or_parallel() {
    let base = SuspensionParams::load(&original_path()).unwrap();
    let p = problem(base, Form::Paper);
    let points: Vec<Vec<f64>> = vec![
        vec![63.0, 35.0, 4.0, 4.0, 2.5],
        vec![80.0, 30.0, 6.5, 3.0, 5.0],
        vec![56.0, 45.0, 2.0, 9.0, 2.0],
        vec![90.0, 20.0, 9.0, 2.0, 7.0],
    ];
    let serial = evaluate_all(&p, &points, false);
    let parallel = evaluate_all(&p, &points, true);
    assert_eq!(serial, parallel);
    assert_eq!(serial, evaluate_all(&p, &points, false));
    for e in &serial {
        assert!(e.objectives.iter().all(|v| v.is_finite()));
        assert!(e.constraint_violation.is_finite() && e.constraint_violation >= 0.0);
    }
}

#[test]
fn the_choice_is_comfort_first_then_handling_with_the_tire_no_worse() {
    use rig_optim::{Evaluation, Solution};
    use sim_rig::optimize::{RoundingSteps, choose_design};
    let base = SuspensionParams::load(&original_path()).unwrap();
    let p = problem(base.clone(), Form::Paper);
    let x = Design::of(&base).to_vector().to_vec();
    let tire = p.evaluate(&x).objectives[2];
    // Made-up figures on the original's (manufacturable) variables, so rounding re-evaluates to
    // the original, whose tire deflection is exactly the limit.
    let point = |objectives: [f64; 3], violation: f64| Solution {
        variables: x.clone(),
        evaluation: Evaluation {
            objectives: objectives.to_vec(),
            constraint_violation: violation,
        },
    };
    let front = vec![
        point([0.500, 0.010, tire], 0.0), // best comfort among the candidates
        point([0.504, 0.008, tire * 0.9], 0.0), // within 1 %: less suspension deflection
        point([0.300, 0.005, tire * 1.1], 0.0), // better everywhere but the tire: excluded
        point([0.100, 0.001, tire * 0.5], 0.5), // infeasible: excluded
    ];
    let steps = RoundingSteps::default();
    let c = choose_design(&p, &front, &steps, 0.01).unwrap();
    assert_eq!(c.front_index, 1);
    assert_eq!(c.candidates, 2);
    assert_eq!(c.rounded, Design::of(&base));
    let c = choose_design(&p, &front, &steps, 0.0).unwrap();
    assert_eq!(c.front_index, 0, "no tolerance: comfort alone");
    // Nothing with the tire no worse: no choice.
    assert!(choose_design(&p, &front[2..], &steps, 0.01).is_err());
}

#[test]
fn several_roads_average_the_runs_figures() {
    use rig_core::excitation::ExcitationSpec;
    let base = SuspensionParams::load(&original_path()).unwrap();
    let road = |seed: u64| {
        let ExcitationSpec::Road(mut r) = paper_protocol_road() else {
            unreachable!()
        };
        r.seed = Some(seed);
        ExcitationSpec::Road(r)
    };
    let x = Design::of(&base).to_vector();
    let one = |seed| {
        problem_on(base.clone(), vec![road(seed)])
            .evaluate(&x)
            .objectives
    };
    let both = problem_on(base.clone(), vec![road(8608), road(8609)]).evaluate(&x);
    let (a, b) = (one(8608), one(8609));
    for k in 0..3 {
        assert!((both.objectives[k] - (a[k] + b[k]) / 2.0).abs() <= 1e-15 * a[k].abs().max(1.0));
    }
    assert_ne!(a, b, "two seeds, two roads");
}

fn problem_on(
    base: SuspensionParams,
    specs: Vec<rig_core::excitation::ExcitationSpec>,
) -> SuspensionProblem {
    SuspensionProblem::with_excitations(base, specs, 1, settings(Form::Paper)).unwrap()
}

fn rig_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../rig-configs/3wpg-3000.toml")
}

fn rig() -> rig_core::config::RigConfig {
    rig_core::config::Rig::load(&rig_path()).unwrap().config
}

fn the_step() -> rig_core::excitation::StepSpec {
    rig_core::excitation::StepSpec {
        rise_time_s: 0.1,
        ..rig_core::excitation::StepSpec::new(0.05)
    }
}

/// The bench limits: the 3WPG-3000's bands in SI from its detectors and plausible ranges, the
/// original inside them on the road and the step, and a design beyond a limit (the same design
/// on a rig whose suspension-travel stop-run detector sits below its peak deflection) reported
/// as a tier-0 violation naming the detector.
#[test]
fn a_design_beyond_a_bench_limit_violates_it() {
    use sim_rig::optimize::BenchLimits;
    let limits = BenchLimits::of(&rig()).unwrap();
    let band = |name: &str| limits.bands.iter().find(|b| b.sensor == name).unwrap();
    // Suspension deflection: stop-run at +-260 mm (tighter than the e-stop at 290 and the
    // plausible 310).
    let s = band("suspension_deflection");
    assert_eq!((s.upper.value_si, s.lower.value_si), (0.26, -0.26));
    assert!(s.upper.source.contains("suspension-travel-limit"), "{s:?}");
    // Tire deflection: no stop-run above (lift-off only indicates): the plausible 100 mm; below,
    // the tire-overload stop-run at -60 mm.
    let t = band("tire_deflection");
    assert_eq!(t.upper.source, "plausible range");
    assert!((t.upper.value_si - 0.1).abs() < 1e-15);
    assert!((t.lower.value_si + 0.06).abs() < 1e-15, "{t:?}");
    assert_eq!(band("body_acceleration").upper.value_si, 20.0);

    let base = SuspensionParams::load(&original_path()).unwrap();
    let design = Design::of(&base);
    let on_bench = |rig: rig_core::config::RigConfig| {
        problem(base.clone(), Form::Physical)
            .with_step(the_step(), None)
            .unwrap()
            .with_bench_limits(BenchLimits::of(&rig).unwrap())
            .unwrap()
    };
    let free = problem(base.clone(), Form::Physical).assess(&design);
    let a = on_bench(rig()).assess(&design);
    assert_eq!(a.violation, 0.0, "{:?}", a.reasons);
    assert_eq!(a.objectives, free.objectives, "the limits change no figure");
    assert!(
        a.step_overshoot_pct.is_some(),
        "the bench test drives the step too"
    );

    // The original's peak suspension deflection on this road, and a stop-run just below it.
    let peak_m = free.metrics[0].suspension_deflection_m.peak;
    let mut tight = rig();
    let sensor = tight
        .sensors
        .iter_mut()
        .find(|s| s.name == "suspension_deflection")
        .unwrap();
    let detector = sensor
        .detectors
        .iter_mut()
        .find(|d| d.name == "suspension-travel-limit")
        .unwrap();
    let limit_mm = (peak_m * 1e3 * 0.9).max(0.1);
    detector.above = Some(limit_mm);
    detector.below = Some(-limit_mm);
    let a = on_bench(tight).assess(&design);
    assert!(
        a.violation > 0.0 && a.violation < 1.0,
        "tier 0: {}",
        a.violation
    );
    assert!(
        a.reasons
            .iter()
            .any(|r| r.contains("suspension_deflection") && r.contains("suspension-travel-limit")),
        "{:?}",
        a.reasons
    );
    // It is the same design, with the same figures: only the limit changed.
    assert_eq!(a.objectives, free.objectives);
}

#[test]
fn a_rig_with_another_tire_or_an_actuator_that_cannot_drive_the_road_is_refused() {
    use sim_rig::optimize::BenchLimits;
    let base = SuspensionParams::load(&original_path()).unwrap();
    let mut other_tire = rig();
    other_tire.tire.stiffness_n_per_m = 700_000.0;
    let e = problem(base.clone(), Form::Paper)
        .with_bench_limits(BenchLimits::of(&other_tire).unwrap())
        .unwrap_err();
    assert!(e.contains("700000") && e.contains("650000"), "{e}");
    // 1 mm/s of actuator velocity: no class D road at 3 m/s stays below it.
    let mut slow = rig();
    slow.actuator.max_velocity_mps = 0.001;
    let e = problem(base, Form::Paper)
        .with_bench_limits(BenchLimits::of(&slow).unwrap())
        .unwrap_err();
    assert!(e.contains("cannot drive road 1 of 1"), "{e}");
}

/// The step overshoot: the sprung displacement's overshoot over its final value (mean of the
/// last second) from the step's start, recomputed here from the trace, and a limit below it a
/// tier-0 violation, above it none.
#[test]
fn the_step_overshoot_is_the_traces_and_a_limit_below_it_is_violated() {
    use rig_core::excitation::{BuildContext, ExcitationSpec};
    use sim_rig::model::simulate;
    let base = SuspensionParams::load(&original_path()).unwrap();
    let design = Design::of(&base);
    let p = problem(base.clone(), Form::Physical)
        .with_step(the_step(), None)
        .unwrap();
    let pct = p.step_overshoot_pct(&design).unwrap().unwrap();

    let signal = ExcitationSpec::Step(the_step())
        .build(&BuildContext {
            seed: 0,
            rate_hz: 1000.0,
            base_dir: PathBuf::from("."),
        })
        .unwrap();
    let run = simulate(&base, &signal, &settings(Form::Physical)).unwrap();
    let x = &run.trace.sprung_displacement_m;
    let final_m = x[x.len() - 1000..].iter().sum::<f64>() / 1000.0;
    let high = x[1000..].iter().copied().fold(f64::MIN, f64::max);
    let by_hand = 100.0 * (high - final_m) / final_m;
    assert!((pct - by_hand).abs() < 1e-9, "{pct} vs {by_hand}");
    assert!(pct > 1.0, "the original overshoots: {pct} %");

    // Unconstrained, the problem does not drive the step at all.
    assert_eq!(p.assess(&design).step_overshoot_pct, None);
    let limited = |max_pct: f64| {
        problem(base.clone(), Form::Physical)
            .with_step(the_step(), Some(max_pct))
            .unwrap()
            .assess(&design)
    };
    let below = limited(pct - 5.0);
    assert!(below.violation > 0.0 && below.violation < 1.0, "{below:?}");
    assert!(
        below.reasons[0].contains("step overshoot"),
        "{:?}",
        below.reasons
    );
    assert_eq!(below.step_overshoot_pct, Some(pct));
    let above = limited(pct + 5.0);
    assert_eq!(above.violation, 0.0);
    assert_eq!(
        above.objectives, below.objectives,
        "the step enters no objective"
    );
}
