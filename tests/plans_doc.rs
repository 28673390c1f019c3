//! docs/plans.md is true (issue 17 item 10): every TOML example on it loads as a plan with rigd's own
//! loader, a whole plan as written and each `[excitations.<name>]` example inside the smallest plan
//! around it; every key the page's tables name is a key the plan types accept; and a plan with
//! several problems gets all of them at once.

mod support;

use std::path::Path;

use rigd::campaign::plan_load::load_plan_text;
use support::scratch;

/// The ```toml blocks of `text`: (line of the opening fence, 1-based; the block).
fn toml_blocks(text: &str) -> Vec<(usize, String)> {
    let mut blocks = Vec::new();
    let mut open: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        match (&mut open, line.trim_end()) {
            (None, "```toml") => open = Some((i + 1, String::new())),
            (Some(_), "```") => blocks.push(open.take().unwrap()),
            (Some((_, block)), _) => {
                block.push_str(line);
                block.push('\n');
            }
            (None, _) => {}
        }
    }
    assert!(open.is_none(), "an unclosed ```toml block");
    blocks
}

/// A folder laid out as `rig-configs/` is, so that the examples' paths (`../3wpg-3000.toml`,
/// `../suspensions/...`, `drives/...` beside the plan) resolve: the folder plans are in.
fn plans_folder(dir: &Path) -> std::path::PathBuf {
    let configs = support::repo().join("rig-configs");
    for name in ["3wpg-3000.toml", "3wpg-3000.dbc", "suspensions"] {
        std::os::unix::fs::symlink(configs.join(name), dir.join(name)).unwrap();
    }
    let plans = dir.join("campaigns");
    std::fs::create_dir_all(plans.join("drives")).unwrap();
    // A 5 s drive file, 1 Hz at 10 mm, for the replay example.
    let mut csv = String::from("t_s,displacement_m\n");
    for i in 0..=500 {
        let t_s = f64::from(i) * 0.01;
        let x = 0.01 * (2.0 * std::f64::consts::PI * t_s).sin();
        csv.push_str(&format!("{t_s},{x}\n"));
    }
    std::fs::write(plans.join("drives/field-capture.csv"), csv).unwrap();
    plans
}

const SMALLEST_PLAN: &str = "[campaign]\nname = \"doc\"\nrig = \"../3wpg-3000.toml\"\nseed = 1\n\n\
     [[variants]]\nname = \"original\"\nsuspension = \"../suspensions/original.toml\"\n\n";

#[test]
fn every_example_of_the_plans_page_loads() {
    let page = support::repo().join("docs/plans.md");
    let text = std::fs::read_to_string(&page).unwrap();
    let blocks = toml_blocks(&text);
    // A whole plan and one example per excitation kind: a block removed is noticed.
    assert!(blocks.len() >= 6, "{} TOML examples", blocks.len());
    let dir = scratch("plans-doc");
    let plans = plans_folder(&dir);
    let mut kinds = Vec::new();
    for (line, block) in &blocks {
        let whole = block.contains("[campaign]");
        let plan = if whole {
            block.clone()
        } else {
            format!("{SMALLEST_PLAN}{block}")
        };
        let source = format!("docs/plans.md, the example at line {line}, as plan.toml");
        let loaded = load_plan_text(&plan, &source, &plans)
            .unwrap_or_else(|e| panic!("{source} does not load:\n{e}"));
        for e in &loaded.excitations {
            kinds.push(e.spec.kind().to_string());
        }
    }
    kinds.sort();
    kinds.dedup();
    assert_eq!(kinds, ["replay", "road", "sine", "step", "sweep"]);
}

#[test]
fn every_key_the_tables_name_is_accepted() {
    let text = std::fs::read_to_string(support::repo().join("docs/plans.md")).unwrap();
    let dir = scratch("plans-doc-keys");
    let plans = plans_folder(&dir);
    // The first cell of every table row under a `kind = "..."` heading is a key of that kind.
    let mut kind: Option<String> = None;
    let mut checked = 0;
    for line in text.lines() {
        if let Some(k) = line
            .strip_prefix("### `kind = \"")
            .and_then(|r| r.strip_suffix("\"`"))
        {
            kind = Some(k.to_string());
            continue;
        }
        if line.starts_with("## ") {
            kind = None;
        }
        let (Some(kind), Some(row)) = (&kind, line.strip_prefix("| `")) else {
            continue;
        };
        let key = row.split('`').next().unwrap();
        // A plan whose only problem, if any, is this key: an unknown key is a parse error.
        let plan = format!(
            "{SMALLEST_PLAN}[excitations.x]\nkind = \"{kind}\"\n{key} = {}\n",
            if key == "file" || key == "class" || key == "method" || key == "law" {
                "\"?\"".to_string()
            } else {
                "1".to_string()
            }
        );
        if let Err(e) = load_plan_text(&plan, "keys.toml", &plans) {
            assert!(
                !e.to_string().contains("unknown field"),
                "docs/plans.md names `{key}` for kind {kind}, which the plan refuses:\n{e}"
            );
        }
        checked += 1;
    }
    // Step 5, sine 4, road 7, sweep 5, replay 3.
    assert!(checked >= 24, "{checked} keys checked");
}

#[test]
fn a_plan_with_several_problems_gets_all_of_them_at_once() {
    let dir = scratch("plans-doc-errors");
    let plans = plans_folder(&dir);
    let plan = "[campaign]\nname = \"bad\"\nrig = \"../3wpg-3000.toml\"\nrepeats = 0\n\
                rest_s = -5.0\nseed = 1\n\n\
                [[variants]]\nname = \"original\"\nsuspension = \"../suspensions/optimized.toml\"\n\n\
                [excitations.tall]\nkind = \"step\"\nheight_m = 0.9\n\n\
                [excitations.empty]\nkind = \"sine\"\namplitude_m = -1.0\nfrequency_hz = 1.0\n";
    let err = load_plan_text(plan, "bad.toml", &plans)
        .unwrap_err()
        .to_string();
    let lines: Vec<&str> = err.lines().collect();
    for (line, field, words) in [
        (4, "campaign.repeats", "must be 1 to 999"),
        (5, "campaign.rest_s", "must be 0 to 3600 s"),
        (9, "variants[0].name", "a mix-up of files?"),
        (12, "excitations.tall", "cannot follow it"),
        (18, "excitations.empty.amplitude_m", "must not be negative"),
    ] {
        assert!(
            lines
                .iter()
                .any(|l| l.starts_with(&format!("bad.toml:{line}:"))
                    && l.contains(&format!(": {field}: "))
                    && l.contains(words)),
            "no `bad.toml:{line}:..: {field}: ...{words}` in:\n{err}"
        );
    }
    // The invalid sine is not also built and refused a second time, and the run count, whose
    // repeats are refused, is not refused on top.
    assert_eq!(lines.len(), 5, "{err}");
}
