//! `sim-rig zdt`: the paper's ZDT check (section 4.1, Table 4, Figure 12) of `rig-optim` as one
//! command (it was the crate's `zdt` example): each algorithm on each
//! ZDT function, `--repeats` seeded runs, the IGD (Eq. 25) of the archive (or NSGA-II's first
//! front) against a dense sampling of the true front after every iteration.
//!
//! Writes to `--out`: per function `<f>_igd.csv` (IGD per iteration, one column per algorithm and
//! repeat), `<f>_convergence.svg` (the best repeat of each algorithm, log-scale IGD, like
//! Figure 12) and `<f>_front_<algorithm>.csv` (the best repeat's final front); and `table.md`,
//! the final IGD best / median / spread of the repeats beside the paper's Table 4.
//!
//! The runs (function x algorithm x repeat) are spread over the cores; each run is sequential and
//! seeded (`--seed` + repeat index, the same seeds for every algorithm), so the figures do not
//! depend on the number of cores.
//!
//! ```text
//! sim-rig zdt --algorithm all --function all \
//!     --population 100 --iterations 1000 --repeats 5 --seed 1 --out zdt-out
//! ```

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use plotters::prelude::*;
use rayon::prelude::*;
use rig_optim::improved_mopso::{Form, NonEvolution, PositionCondition};
use rig_optim::{
    ImprovedMopsoSettings, MopsoSettings, Nsga2Settings, Solution, SwarmSettings, Zdt, ZdtFunction,
    improved_mopso, keep_going, mopso, nsga2,
};

/// The ZDT check of the paper's Table 4: IGD per iteration, final IGD table, convergence plots.
#[derive(Debug, Args)]
pub struct ZdtArgs {
    /// Which algorithm to run (`all`: the three).
    #[arg(long, value_enum, default_value = "all")]
    algorithm: AlgorithmChoice,
    /// Which ZDT function (`all`: ZDT1, ZDT2, ZDT3, ZDT6).
    #[arg(long, value_enum, default_value = "all")]
    function: FunctionChoice,
    /// Population (particles / individuals); the archive holds as many. The paper: 100.
    #[arg(long, default_value_t = 100)]
    population: usize,
    /// Iterations (generations) after the initial population. The paper: 1000.
    #[arg(long, default_value_t = 1000)]
    iterations: usize,
    /// Seeded runs per algorithm and function; the paper keeps the best of 5.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Seed of the first repeat; repeat k uses seed + k.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Points of the true front's sampling the IGD is measured against.
    #[arg(long, default_value_t = 1000)]
    front_points: usize,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Improved MOPSO, Eq. 16: which event counts as "did not evolve" (see the crate's
    /// `improved_mopso` docs; default = the reading of the printed text).
    #[arg(long, value_enum, default_value = "best-dominates-new")]
    non_evolution: NonEvolutionChoice,
    /// Improved MOPSO, Eq. 18: the squared distances as vector norms or per dimension.
    #[arg(long, value_enum, default_value = "vector")]
    inertia_form: FormChoice,
    /// Improved MOPSO, Eq. 20: the differences as vector norms or signed per dimension.
    #[arg(long, value_enum, default_value = "vector")]
    learning_form: FormChoice,
    /// Improved MOPSO, Eq. 22: compare positions (the printed formula) or fitness (the text).
    #[arg(long, value_enum, default_value = "positions")]
    position_condition: PositionConditionChoice,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum NonEvolutionChoice {
    BestDominatesNew,
    BestUnchanged,
    PreviousPositionDominatesNew,
    PreviousParticleBest,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormChoice {
    Vector,
    PerDimension,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum PositionConditionChoice {
    Positions,
    Fitness,
}

fn form(choice: FormChoice) -> Form {
    match choice {
        FormChoice::Vector => Form::Vector,
        FormChoice::PerDimension => Form::PerDimension,
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum AlgorithmChoice {
    ImprovedMopso,
    Mopso,
    Nsga2,
    All,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FunctionChoice {
    Zdt1,
    Zdt2,
    Zdt3,
    Zdt6,
    All,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Algorithm {
    ImprovedMopso,
    Mopso,
    Nsga2,
}

impl Algorithm {
    const ALL: [Self; 3] = [Self::ImprovedMopso, Self::Mopso, Self::Nsga2];

    fn name(self) -> &'static str {
        match self {
            Self::ImprovedMopso => "improved-mopso",
            Self::Mopso => "mopso",
            Self::Nsga2 => "nsga2",
        }
    }
}

/// The paper's Table 4 (final IGD, best of 5): (MOPSO, improved MOPSO). No NSGA-II column.
fn table_4(function: ZdtFunction) -> (f64, f64) {
    match function {
        ZdtFunction::Zdt1 => (0.0517, 0.0169),
        ZdtFunction::Zdt2 => (0.258, 0.011),
        ZdtFunction::Zdt3 => (0.0480, 0.0199),
        ZdtFunction::Zdt6 => (0.348, 0.05),
    }
}

struct RunResult {
    function: ZdtFunction,
    algorithm: Algorithm,
    repeat: usize,
    /// IGD after iterations 0..=T.
    history: Vec<f64>,
    front: Vec<Solution>,
    seconds: f64,
}

fn run_one(
    args: &ZdtArgs,
    function: ZdtFunction,
    algorithm: Algorithm,
    repeat: usize,
    reference: &[[f64; 2]],
) -> RunResult {
    let problem = Zdt::new(function);
    let seed = args.seed + repeat as u64;
    let mut history = Vec::with_capacity(args.iterations + 1);
    let started = Instant::now();
    let record = |p: &rig_optim::Progress<'_>| {
        let obtained: Vec<&[f64]> = p.front.iter().map(|s| s.objectives()).collect();
        history.push(rig_optim::igd(reference, &obtained));
        keep_going(p)
    };
    let outcome = match algorithm {
        Algorithm::ImprovedMopso => {
            let settings = ImprovedMopsoSettings {
                swarm: SwarmSettings {
                    population: args.population,
                    iterations: args.iterations,
                    ..SwarmSettings::default()
                },
                non_evolution: match args.non_evolution {
                    NonEvolutionChoice::BestDominatesNew => NonEvolution::BestDominatesNew,
                    NonEvolutionChoice::BestUnchanged => NonEvolution::BestUnchanged,
                    NonEvolutionChoice::PreviousPositionDominatesNew => {
                        NonEvolution::PreviousPositionDominatesNew
                    }
                    NonEvolutionChoice::PreviousParticleBest => NonEvolution::PreviousParticleBest,
                },
                inertia_form: form(args.inertia_form),
                learning_form: form(args.learning_form),
                position_condition: match args.position_condition {
                    PositionConditionChoice::Positions => PositionCondition::Positions,
                    PositionConditionChoice::Fitness => PositionCondition::Fitness,
                },
                ..Default::default()
            };
            improved_mopso::run(&problem, &settings, seed, record)
        }
        Algorithm::Mopso => {
            let settings = MopsoSettings {
                swarm: SwarmSettings {
                    population: args.population,
                    iterations: args.iterations,
                    ..SwarmSettings::default()
                },
                ..Default::default()
            };
            mopso::run(&problem, &settings, seed, record)
        }
        Algorithm::Nsga2 => {
            let settings = Nsga2Settings {
                population: args.population,
                iterations: args.iterations,
                ..Default::default()
            };
            nsga2::run(&problem, &settings, seed, record)
        }
    };
    RunResult {
        function,
        algorithm,
        repeat,
        history,
        front: outcome.front,
        seconds: started.elapsed().as_secs_f64(),
    }
}

fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

fn convergence_svg(
    function: ZdtFunction,
    series: &[(Algorithm, &[f64])],
) -> Result<String, Box<dyn std::error::Error>> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (880, 440)).into_drawing_area();
        root.fill(&WHITE)?;
        let finite = series
            .iter()
            .flat_map(|(_, h)| h.iter().copied())
            .filter(|v| v.is_finite() && *v > 0.0);
        let (low, high) = finite.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
        let low = 10f64.powf(low.log10().floor());
        let high = 10f64.powf(high.log10().ceil());
        let last = series
            .iter()
            .map(|(_, h)| h.len())
            .max()
            .unwrap_or(1)
            .max(2)
            - 1;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{}: IGD per iteration (best of the repeats)",
                    function.name().to_uppercase()
                ),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..last as f64, (low..high).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("iteration")
            .y_desc("IGD")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        let colours = [
            RGBColor(214, 39, 40),
            RGBColor(31, 119, 180),
            RGBColor(44, 160, 44),
        ];
        for (k, (algorithm, history)) in series.iter().enumerate() {
            let colour = colours[k % colours.len()];
            chart
                .draw_series(LineSeries::new(
                    history
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| v.is_finite() && **v > 0.0)
                        .map(|(i, &v)| (i as f64, v)),
                    colour.stroke_width(2),
                ))?
                .label(algorithm.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}

/// Runs `sim-rig zdt`: the runs, the table and the plots into `--out`.
pub fn run(args: &ZdtArgs) -> Result<(), Box<dyn std::error::Error>> {
    let functions: Vec<ZdtFunction> = match args.function {
        FunctionChoice::Zdt1 => vec![ZdtFunction::Zdt1],
        FunctionChoice::Zdt2 => vec![ZdtFunction::Zdt2],
        FunctionChoice::Zdt3 => vec![ZdtFunction::Zdt3],
        FunctionChoice::Zdt6 => vec![ZdtFunction::Zdt6],
        FunctionChoice::All => ZdtFunction::ALL.to_vec(),
    };
    let algorithms: Vec<Algorithm> = match args.algorithm {
        AlgorithmChoice::ImprovedMopso => vec![Algorithm::ImprovedMopso],
        AlgorithmChoice::Mopso => vec![Algorithm::Mopso],
        AlgorithmChoice::Nsga2 => vec![Algorithm::Nsga2],
        AlgorithmChoice::All => Algorithm::ALL.to_vec(),
    };
    std::fs::create_dir_all(&args.out)?;
    let references: Vec<Vec<[f64; 2]>> = functions
        .iter()
        .map(|f| f.true_front(args.front_points))
        .collect();

    let jobs: Vec<(usize, Algorithm, usize)> = (0..functions.len())
        .flat_map(|fi| {
            algorithms
                .iter()
                .flat_map(move |&a| (0..args.repeats).map(move |r| (fi, a, r)))
        })
        .collect();
    let started = Instant::now();
    let total = jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<RunResult> = jobs
        .par_iter()
        .map(|&(fi, algorithm, repeat)| {
            let result = run_one(args, functions[fi], algorithm, repeat, &references[fi]);
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            eprintln!(
                "[{n}/{total}] {} {} repeat {}: final IGD {:.3e} ({:.1} s)",
                functions[fi].name(),
                algorithm.name(),
                repeat,
                result.history.last().copied().unwrap_or(f64::NAN),
                result.seconds
            );
            result
        })
        .collect();
    let wall_seconds = started.elapsed().as_secs_f64();
    let cpu_seconds: f64 = results.iter().map(|r| r.seconds).sum();

    let mut table = String::new();
    writeln!(
        table,
        "# ZDT check: final IGD (Eq. 25) beside the paper's Table 4\n\n\
         Population {}, {} iterations, {} repeats (seeds {}..={}), IGD against {} points of the \
         true front, objectives not normalised. Best = smallest final IGD of the repeats (the \
         paper's \"best one\"); spread = largest minus smallest. Table 4 gives MOPSO and improved \
         MOPSO only. Improved MOPSO readings: Eq. 16 {:?}, Eq. 18 {:?}, Eq. 20 {:?}, Eq. 22 \
         {:?}.\n",
        args.population,
        args.iterations,
        args.repeats,
        args.seed,
        args.seed + args.repeats.saturating_sub(1) as u64,
        args.front_points,
        args.non_evolution,
        args.inertia_form,
        args.learning_form,
        args.position_condition
    )?;
    writeln!(
        table,
        "| function | algorithm | best | median | spread | Table 4 |\n|---|---|---|---|---|---|"
    )?;
    let mut winners = String::new();
    for (fi, &function) in functions.iter().enumerate() {
        let mut csv_header = String::from("iteration");
        let mut columns: Vec<&[f64]> = Vec::new();
        let mut best_series: Vec<(Algorithm, &[f64])> = Vec::new();
        let mut medians: Vec<(Algorithm, f64, f64)> = Vec::new();
        for &algorithm in &algorithms {
            let mut runs: Vec<&RunResult> = results
                .iter()
                .filter(|r| r.function == function && r.algorithm == algorithm)
                .collect();
            runs.sort_by_key(|r| r.repeat);
            for r in &runs {
                write!(
                    csv_header,
                    ",{}_seed{}",
                    algorithm.name(),
                    args.seed + r.repeat as u64
                )?;
                columns.push(&r.history);
            }
            let finals: Vec<f64> = runs.iter().map(|r| *r.history.last().unwrap()).collect();
            let mut sorted = finals.clone();
            sorted.sort_by(f64::total_cmp);
            let best_run = runs
                .iter()
                .min_by(|a, b| {
                    a.history
                        .last()
                        .unwrap()
                        .total_cmp(b.history.last().unwrap())
                })
                .unwrap();
            best_series.push((algorithm, &best_run.history));
            let paper = match algorithm {
                Algorithm::Mopso => format!("{}", table_4(function).0),
                Algorithm::ImprovedMopso => format!("{}", table_4(function).1),
                Algorithm::Nsga2 => "-".to_string(),
            };
            let (best, med, spread) = (
                sorted[0],
                median(&sorted),
                sorted[sorted.len() - 1] - sorted[0],
            );
            medians.push((algorithm, med, best));
            writeln!(
                table,
                "| {} | {} | {:.4} | {:.4} | {:.4} | {} |",
                function.name().to_uppercase(),
                algorithm.name(),
                best,
                med,
                spread,
                paper
            )?;
            let mut front_csv = String::from("f1,f2\n");
            let mut front: Vec<&Solution> = best_run.front.iter().collect();
            front.sort_by(|a, b| a.objectives()[0].total_cmp(&b.objectives()[0]));
            for s in front {
                writeln!(front_csv, "{},{}", s.objectives()[0], s.objectives()[1])?;
            }
            std::fs::write(
                args.out.join(format!(
                    "{}_front_{}.csv",
                    function.name(),
                    algorithm.name()
                )),
                front_csv,
            )?;
        }
        let mut csv = csv_header + "\n";
        for i in 0..=args.iterations {
            write!(csv, "{i}")?;
            for c in &columns {
                write!(csv, ",{}", c.get(i).copied().unwrap_or(f64::NAN))?;
            }
            csv.push('\n');
        }
        std::fs::write(args.out.join(format!("{}_igd.csv", function.name())), csv)?;
        std::fs::write(
            args.out
                .join(format!("{}_convergence.svg", function.name())),
            convergence_svg(function, &best_series)?,
        )?;
        let by_median = medians.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        let by_best = medians.iter().min_by(|a, b| a.2.total_cmp(&b.2)).unwrap();
        let improved_vs_standard = match (
            medians.iter().find(|m| m.0 == Algorithm::ImprovedMopso),
            medians.iter().find(|m| m.0 == Algorithm::Mopso),
        ) {
            (Some(i), Some(s)) => format!(
                "; improved MOPSO {} the standard MOPSO (median {:.4} vs {:.4})",
                if i.1 < s.1 { "beats" } else { "does not beat" },
                i.1,
                s.1
            ),
            _ => String::new(),
        };
        writeln!(
            winners,
            "- {}: lowest median IGD {}, lowest best IGD {}{}",
            function.name().to_uppercase(),
            by_median.0.name(),
            by_best.0.name(),
            improved_vs_standard
        )?;
        let _ = fi;
    }
    writeln!(table, "\n{winners}")?;
    writeln!(
        table,
        "Wall time {wall_seconds:.1} s on {} threads ({cpu_seconds:.1} s of runs added up).",
        rayon::current_num_threads()
    )?;
    std::fs::write(args.out.join("table.md"), &table)?;
    print!("{table}");
    Ok(())
}
