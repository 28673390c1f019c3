//! Cross-check against pymoo (`python3 -m pip install pymoo`; CI installs it): the ZDT functions,
//! their true fronts and the IGD indicator must agree with pymoo's, and this crate's NSGA-II must
//! reach on ZDT1 an IGD comparable to pymoo's NSGA-II at the same budget. Skips, saying so, when
//! python3 or pymoo is missing.
//!
//! Tolerances:
//! - objectives at random points: 1e-12 absolute;
//! - fronts: IGD of one 1000-point sampling against the other below 1e-3 both ways (the samplings
//!   differ in spacing, e.g. ZDT3's points per piece, not in the curve: a wrong curve or piece
//!   gives 1e-2 or more);
//! - IGD of the same sets against the same reference: 1e-12 relative;
//! - NSGA-II on ZDT1, population 100, 200 generations, seeds 1-5: the median final IGD within a
//!   factor 1.5 of pymoo's median (a statistical comparison of two implementations of one
//!   algorithm; no timing).

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use rand::{RngExt, SeedableRng};
use rig_optim::{Nsga2Settings, Zdt, ZdtFunction, igd, keep_going, nsga2};

const POPULATION: usize = 100;
const GENERATIONS: usize = 200;
const SEEDS: u64 = 5;

fn pymoo_available() -> bool {
    Command::new("python3")
        .args(["-c", "import pymoo"])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn csv(rows: impl IntoIterator<Item = Vec<f64>>) -> String {
    let mut s = String::new();
    for row in rows {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
        writeln!(s, "{}", cells.join(",")).unwrap();
    }
    s
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn zdt_fronts_igd_and_nsga2_agree_with_pymoo() {
    if !pymoo_available() {
        eprintln!(
            "SKIPPED pymoo cross-check: python3 with pymoo not found (python3 -m pip install pymoo)"
        );
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("pymoo-cross-check");
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut my_igd = Vec::new();
    for f in ZdtFunction::ALL {
        let problem_n = f.standard_variable_count();
        let x: Vec<Vec<f64>> = (0..50)
            .map(|_| (0..problem_n).map(|_| rng.random::<f64>()).collect())
            .collect();
        let objectives = x.iter().map(|p| f.objectives(p).to_vec());
        std::fs::write(dir.join(format!("x_{}.csv", f.name())), csv(x.clone())).unwrap();
        std::fs::write(dir.join(format!("f_{}.csv", f.name())), csv(objectives)).unwrap();
        let front = f.true_front(1000);
        std::fs::write(
            dir.join(format!("front_{}.csv", f.name())),
            csv(front.iter().map(|p| p.to_vec())),
        )
        .unwrap();
        // An obtained set: every 37th front point lifted by 0.05 in f2, and two far points.
        let set: Vec<[f64; 2]> = front
            .iter()
            .step_by(37)
            .map(|p| [p[0], p[1] + 0.05])
            .chain([[0.5, 2.0], [1.5, 1.5]])
            .collect();
        std::fs::write(
            dir.join(format!("set_{}.csv", f.name())),
            csv(set.iter().map(|p| p.to_vec())),
        )
        .unwrap();
        my_igd.push((f, igd(&front, &set)));
    }
    std::fs::write(
        dir.join("budget.txt"),
        format!("{POPULATION} {GENERATIONS} {SEEDS}"),
    )
    .unwrap();

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/pymoo_check.py");
    let status = Command::new("python3")
        .arg(&script)
        .arg(&dir)
        .status()
        .unwrap();
    assert!(status.success(), "pymoo_check.py failed");
    let results = std::fs::read_to_string(dir.join("pymoo_results.txt")).unwrap();
    let value = |key: &str| -> f64 {
        results
            .lines()
            .find_map(|l| l.strip_prefix(key)?.strip_prefix(' ')?.parse().ok())
            .unwrap_or_else(|| panic!("no {key} in pymoo's results"))
    };

    for (f, mine) in &my_igd {
        let name = f.name();
        let eval = value(&format!("eval_{name}"));
        assert!(
            eval < 1e-12,
            "{name}: objectives differ from pymoo's by {eval}"
        );
        let (there, back) = (
            value(&format!("front_{name}")),
            value(&format!("back_{name}")),
        );
        assert!(
            there < 1e-3 && back < 1e-3,
            "{name}: fronts differ: IGD {there}, {back}"
        );
        let theirs = value(&format!("igd_{name}"));
        assert!(
            (mine - theirs).abs() <= 1e-12 * theirs,
            "{name}: IGD {mine} vs pymoo {theirs}"
        );
        eprintln!(
            "{name}: front IGD vs pymoo's {there:.2e} / {back:.2e}; IGD {mine:.6} = pymoo {theirs:.6}"
        );
    }

    let problem = Zdt::new(ZdtFunction::Zdt1);
    let reference = ZdtFunction::Zdt1.true_front(1000);
    let settings = Nsga2Settings {
        population: POPULATION,
        iterations: GENERATIONS,
        ..Default::default()
    };
    let ours: Vec<f64> = (1..=SEEDS)
        .map(|seed| {
            let outcome = nsga2::run(&problem, &settings, seed, keep_going);
            let o: Vec<&[f64]> = outcome.front.iter().map(|s| s.objectives()).collect();
            igd(&reference, &o)
        })
        .collect();
    let theirs: Vec<f64> = (1..=SEEDS)
        .map(|k| value(&format!("nsga2_seed{k}")))
        .collect();
    let (ours_median, theirs_median) = (median(ours.clone()), median(theirs.clone()));
    eprintln!(
        "NSGA-II on ZDT1 ({POPULATION} x {GENERATIONS}): ours {ours:.5?} median {ours_median:.5}; \
         pymoo {theirs:.5?} median {theirs_median:.5}"
    );
    let ratio = ours_median / theirs_median;
    assert!(
        (1.0 / 1.5..=1.5).contains(&ratio),
        "NSGA-II median IGD {ours_median} vs pymoo's {theirs_median} (ratio {ratio})"
    );
}
