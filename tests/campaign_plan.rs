//! Campaign plans: the paper's protocol as shipped, defaults from the rig config, every kind of
//! bad plan refused with its file:line:column, and the frozen copy resolving to the same plan.

mod support;

use std::path::{Path, PathBuf};

use rig_core::excitation::ExcitationSpec;
use rigd::campaign::folder::{self, PLAN_FILE};
use rigd::campaign::plan::spec_duration_s;
use rigd::campaign::{FailurePolicy, load_plan};
use support::campaign::plan;
use support::{repo, scratch};

/// A plan file in `dir` with the repo's rig and its original suspension, `campaign_extra` on
/// line 5 (after the seed), the variant on lines 6-8 and `body` from line 10 on.
fn write_plan(dir: &Path, campaign_extra: &str, body: &str) -> PathBuf {
    plan("t")
        .settings(&format!("seed = 1\n{campaign_extra}"))
        .variants(&["original"])
        .excitations(body)
        .write(dir.join("plan.toml"))
}

const STEP: &str = "[excitations.s]\nkind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n";

fn problems(path: &Path) -> String {
    load_plan(path).unwrap_err().to_string()
}

#[test]
fn the_paper_protocol_as_shipped() {
    let plan = load_plan(&repo().join("rig-configs/campaigns/paper-protocol.toml")).unwrap();
    assert_eq!(plan.name, "paper-protocol");
    assert_eq!(plan.repeats, 20);
    assert_eq!(plan.rest_s, 60.0);
    assert_eq!(plan.on_failure, FailurePolicy::Retry);
    assert!(plan.confirm);
    let variants: Vec<&str> = plan.variants.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(variants, ["original", "optimized"]);
    assert_eq!(plan.variants[1].params.variant.name, "optimized");
    // The file's order, not the alphabetical one.
    let excitations: Vec<&str> = plan.excitations.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(excitations, ["step-0.05m", "road-class-d"]);
    for e in &plan.excitations {
        assert_eq!(spec_duration_s(&e.spec), Some(10.0), "{}", e.name);
    }
    let ExcitationSpec::Road(road) = &plan.excitations[1].spec else {
        panic!("road-class-d is a road")
    };
    assert_eq!((road.speed_mps, road.seed), (3.0, Some(8608)));
    let runs = plan.runs();
    assert_eq!(runs.len(), 80);
    assert_eq!(runs[0].id, "original/step-0.05m/run-01");
    assert_eq!(runs[20].id, "original/road-class-d/run-01");
    assert_eq!(runs[40].id, "optimized/step-0.05m/run-01");
    assert_eq!(runs[79].id, "optimized/road-class-d/run-20");
}

#[test]
fn defaults_come_from_the_rig_and_explicit_durations_win() {
    let dir = scratch("defaults");
    let body = format!(
        "{STEP}\n[excitations.long]\nkind = \"step\"\nheight_m = 0.02\nrise_time_s = 0.1\nduration_s = 4.0\n"
    );
    let plan = load_plan(&write_plan(&dir, "", &body)).unwrap();
    // rig-configs/3wpg-3000.toml: test_protocol = 10 s, 20 repeats, 60 s rest.
    assert_eq!((plan.repeats, plan.rest_s), (20, 60.0));
    assert_eq!(spec_duration_s(&plan.excitations[0].spec), Some(10.0));
    assert_eq!(spec_duration_s(&plan.excitations[1].spec), Some(4.0));
    assert_eq!(plan.on_failure, FailurePolicy::Stop);

    let plan = load_plan(&write_plan(
        &dir,
        "repeats = 3\nrest_s = 0.5\nexcitation_s = 2.5",
        &body,
    ))
    .unwrap();
    assert_eq!((plan.repeats, plan.rest_s), (3, 0.5));
    assert_eq!(spec_duration_s(&plan.excitations[0].spec), Some(2.5));
    assert_eq!(spec_duration_s(&plan.excitations[1].spec), Some(4.0));
    assert_eq!(plan.runs().len(), 6);
}

#[test]
fn bad_plans_say_where_and_what() {
    let dir = scratch("bad");
    let cases: &[(&str, &str, &[&str])] = &[
        ("colour = 3", STEP, &["plan.toml:5:1", "colour"]),
        ("repeats = 0", STEP, &["campaign.repeats", "0 repeats"]),
        ("rest_s = -1.0", STEP, &["campaign.rest_s"]),
        ("rest_s = 7200.0", STEP, &["campaign.rest_s"]),
        // Rests that wait for the oil: both keys or neither, each within its bound, the
        // longest rest at least rest_s, the limit one the rig's sensor can read.
        (
            "rest_until_oil_c = 40.0",
            STEP,
            &["campaign.rest_max_s", "needs rest_max_s"],
        ),
        (
            "rest_max_s = 100.0",
            STEP,
            &[
                "plan.toml:5:1: campaign.rest_max_s",
                "set rest_until_oil_c too",
            ],
        ),
        (
            "rest_until_oil_c = 200.0\nrest_max_s = 100.0",
            STEP,
            &["plan.toml:5:1: campaign.rest_until_oil_c"],
        ),
        (
            "rest_until_oil_c = 40.0\nrest_max_s = 50000.0",
            STEP,
            &["plan.toml:6:1: campaign.rest_max_s", "43200"],
        ),
        (
            "rest_s = 60.0\nrest_until_oil_c = 40.0\nrest_max_s = 30.0",
            STEP,
            &["plan.toml:7:1: campaign.rest_max_s", "shorter than rest_s"],
        ),
        (
            "rest_until_oil_c = -35.0\nrest_max_s = 100.0",
            STEP,
            &[
                "plan.toml:5:1: campaign.rest_until_oil_c",
                "plausible range",
            ],
        ),
        (
            "on_failure = \"retry\"",
            STEP,
            &["campaign.max_retries", "needs max_retries"],
        ),
        (
            "on_failure = \"sometimes\"",
            STEP,
            &["on_failure", "sometimes"],
        ),
        ("", "", &["excitations", "at least one"]),
        (
            "",
            "[excitations.\"a b\"]\nkind = \"step\"\nheight_m = 0.05\n",
            &["`a b`", "letters, digits"],
        ),
        // A name with a dot is one key: the problem is found at its own line, not the header's.
        (
            "",
            "[excitations.\"step-0.05m\"]\nkind = \"step\"\nheight_m = 0.05\nrise_time_s = -1.0\n",
            &["plan.toml:13:1: excitations.\"step-0.05m\".rise_time_s"],
        ),
        // The default 0.05 s rise needs 1.57 m/s for 0.05 m; the actuator does 1 m/s.
        (
            "",
            "[excitations.s]\nkind = \"step\"\nheight_m = 0.05\n",
            &[
                "plan.toml:10:14: excitations.s",
                "cannot follow",
                "velocity",
            ],
        ),
        (
            "",
            "[excitations.r]\nkind = \"road\"\nclass = \"D\"\nspeed_mps = 3.0\n",
            &["excitations.r", "own `seed`"],
        ),
        (
            "",
            "[excitations.s]\nkind = \"step\"\nheight_m = -1e400\n",
            &["height_m"],
        ),
        (
            "",
            "[excitations.r]\nkind = \"road\"\nclass = \"D\"\nspeed_mps = 300.0\nseed = 1\n",
            &["excitations.r", "Nyquist"],
        ),
    ];
    for (extra, body, expected) in cases {
        let text = problems(&write_plan(&dir, extra, body));
        for e in *expected {
            assert!(
                text.contains(e),
                "{extra:?} / {body:?}: `{e}` not in:\n{text}"
            );
        }
    }
}

#[test]
fn files_that_cannot_be_loaded_are_problems_at_their_field() {
    let dir = scratch("files");
    let path = write_plan(&dir, "", STEP);
    let text = std::fs::read_to_string(&path).unwrap();

    std::fs::write(&path, text.replace("3wpg-3000.toml", "no-such-rig.toml")).unwrap();
    let p = problems(&path);
    assert!(
        p.contains("plan.toml:3:1: campaign.rig: cannot load") && p.contains("no-such-rig"),
        "{p}"
    );

    std::fs::write(&path, text.replace("original.toml", "optimized.toml")).unwrap();
    let p = problems(&path);
    assert!(
        p.contains("variants[0].name") && p.contains("describes variant `optimized`"),
        "{p}"
    );

    std::fs::write(&path, text.replace("original.toml", "missing.toml")).unwrap();
    let p = problems(&path);
    assert!(p.contains("variants[0].suspension: cannot load"), "{p}");

    let twice = format!("{text}\n[[variants]]\nname = \"original\"\nsuspension = \"x.toml\"\n");
    std::fs::write(&path, twice).unwrap();
    assert!(problems(&path).contains("listed twice"));

    let p = problems(&dir.join("absent.toml"));
    assert!(
        p.contains("absent.toml") && p.contains("cannot read"),
        "{p}"
    );
}

#[test]
fn a_rest_that_waits_for_the_oil_needs_the_rigs_oil_sensor_and_is_frozen_as_written() {
    let dir = scratch("oil-rest");
    let path = write_plan(
        &dir,
        "rest_s = 60.0\nrest_until_oil_c = 40.0\nrest_max_s = 1800.0\n",
        STEP,
    );
    let source = load_plan(&path).unwrap();
    assert_eq!(
        (source.rest_s, source.rest_until_oil_c, source.rest_max_s),
        (60.0, Some(40.0), 1800.0)
    );
    let frozen_dir = dir.join("frozen");
    std::fs::create_dir_all(&frozen_dir).unwrap();
    folder::freeze(&source, &frozen_dir).unwrap();
    let again = load_plan(&frozen_dir.join(PLAN_FILE)).unwrap();
    assert_eq!(
        (again.rest_until_oil_c, again.rest_max_s),
        (Some(40.0), 1800.0)
    );
    // Without the keys, the longest rest is rest_s and the oil is not read.
    let plain = load_plan(&write_plan(&dir, "rest_s = 5.0\n", STEP)).unwrap();
    assert_eq!((plain.rest_until_oil_c, plain.rest_max_s), (None, 5.0));

    // A rig without the sensor cannot wait for the oil.
    let configs = dir.join("configs");
    std::fs::create_dir_all(configs.join("suspensions")).unwrap();
    let rig = std::fs::read_to_string(support::rig_configs().join("3wpg-3000.toml")).unwrap();
    let (before, _) = rig.split_once("\n[oil_temperature]\n").unwrap();
    std::fs::write(configs.join("3wpg-3000.toml"), before).unwrap();
    for file in ["3wpg-3000.dbc", "suspensions/original.toml"] {
        std::fs::copy(support::rig_configs().join(file), configs.join(file)).unwrap();
    }
    let path = plan("t")
        .settings("seed = 1\nrest_until_oil_c = 40.0\nrest_max_s = 100.0\n")
        .variants(&["original"])
        .configs(&configs)
        .excitations(STEP)
        .write(dir.join("no-sensor.toml"));
    let text = problems(&path);
    assert!(
        text.contains("no-sensor.toml:5:1: campaign.rest_until_oil_c")
            && text.contains("no [oil_temperature] sensor"),
        "{text}"
    );
}

#[test]
fn the_frozen_plan_resolves_to_the_same_campaign() {
    let dir = scratch("freeze");
    let source = load_plan(&repo().join("rig-configs/campaigns/paper-protocol.toml")).unwrap();
    let frozen = folder::freeze(&source, &dir).unwrap();
    let again = load_plan(&dir.join(PLAN_FILE)).unwrap();
    assert_eq!(again.name, source.name);
    assert_eq!(
        (again.repeats, again.rest_s, again.seed),
        (source.repeats, source.rest_s, source.seed)
    );
    assert_eq!(
        (again.confirm, again.on_failure, again.max_retries),
        (source.confirm, source.on_failure, source.max_retries)
    );
    assert_eq!(*again.rig, *source.rig);
    for (a, b) in again.variants.iter().zip(&source.variants) {
        assert_eq!((&a.name, &a.params), (&b.name, &b.params));
        assert!(
            a.suspension_path.starts_with(&dir),
            "{}",
            a.suspension_path.display()
        );
    }
    let names = |p: &rigd::campaign::Plan| {
        p.excitations
            .iter()
            .map(|e| (e.name.clone(), e.spec.clone()))
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&again), names(&source));
    assert_eq!(again.runs(), source.runs());
    assert!(again.rig_path.starts_with(&dir));
    // Every input is copied byte for byte, with its checksum.
    assert_eq!(frozen.inputs.len(), 4, "{:?}", frozen.inputs.keys());
    for (rel, sha) in &frozen.inputs {
        let bytes = std::fs::read(dir.join(rel)).unwrap();
        assert_eq!(&folder::sha256_hex(&bytes), sha, "{rel}");
    }
    let original = std::fs::read(repo().join("rig-configs/suspensions/original.toml")).unwrap();
    assert_eq!(
        std::fs::read(dir.join("inputs/suspensions/original.toml")).unwrap(),
        original
    );
    let plan_bytes = std::fs::read(dir.join(PLAN_FILE)).unwrap();
    assert_eq!(folder::sha256_hex(&plan_bytes), frozen.plan_sha256);
    // The folder can be moved: the frozen plan names its inputs relative to itself.
    let moved = scratch("freeze-moved");
    std::fs::remove_dir(&moved).unwrap();
    std::fs::rename(&dir, &moved).unwrap();
    let from_moved = load_plan(&moved.join(PLAN_FILE)).unwrap();
    assert_eq!(from_moved.runs(), source.runs());
}

/// Loads `plan` on another thread: a loader that blocks (on a FIFO, say) fails the test at the
/// liveness limit instead of hanging it.
fn load_within_liveness_limit(plan: PathBuf) -> String {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(load_plan(&plan).map(|_| ()).map_err(|e| e.to_string()));
    });
    rx.recv_timeout(std::time::Duration::from_secs(60))
        .expect("the plan loader returns (liveness limit): it must not block on the file")
        .expect_err("the plan must be refused")
}

#[test]
fn a_plan_naming_a_fifo_or_a_device_is_refused_at_once_without_reading_it() {
    // Issue 15, finding 1: a FIFO blocked the loader (and the daemon's state lock with it) until
    // a writer came; /dev/zero was read until memory ran out.
    let dir = scratch("fifo-plan");
    let configs = dir.join("configs");
    std::fs::create_dir_all(configs.join("suspensions")).unwrap();
    for file in ["3wpg-3000.toml", "3wpg-3000.dbc"] {
        std::fs::copy(repo().join("rig-configs").join(file), configs.join(file)).unwrap();
    }
    let fifo = configs.join("suspensions/original.toml");
    nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::S_IRWXU).unwrap();
    let plan_path = plan("t")
        .settings("seed = 1")
        .variants(&["original"])
        .excitations(STEP)
        .configs(&configs)
        .write(dir.join("plan.toml"));
    let err = load_within_liveness_limit(plan_path);
    assert!(
        err.contains("original.toml") && err.contains("(a FIFO)"),
        "{err}"
    );

    let text = std::fs::read_to_string(dir.join("plan.toml"))
        .unwrap()
        .replace(
            &configs.join("3wpg-3000.toml").display().to_string(),
            "/dev/zero",
        );
    let plan_path = dir.join("zero.toml");
    std::fs::write(&plan_path, text).unwrap();
    let err = load_within_liveness_limit(plan_path);
    assert!(
        err.contains("/dev/zero") && err.contains("(a character device)"),
        "{err}"
    );
}
