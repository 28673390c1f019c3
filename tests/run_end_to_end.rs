//! Whole runs against the emulated bench under paused time: a 10 s step and a class D road run
//! complete, and their recordings hold every sample of the run without a counter gap, with the
//! metadata and attachments a report needs; a run whose tire leaves the ground completes with a
//! warning saying so.

mod support;

use rigd::record::{EventKind, Recording, Severity, SoftwareInfo};
use rigd::run::prepare::{ATTACHMENT_DBC, ATTACHMENT_RIG_CONFIG, ATTACHMENT_SUSPENSION};
use support::run::*;
use support::scratch;

fn check_recording(summary: &rigd::run::RunSummary) -> Recording {
    let path = summary.out_path.as_ref().unwrap();
    assert!(path.extension().is_some_and(|e| e == "mcap"), "{path:?}");
    let rec = Recording::open(path).unwrap();
    assert!(rec.is_complete(), "{}", rec.end);
    // Every sample, from the first received to the last, one per counter value.
    let first = rec.sensors.first().unwrap().msg.counter;
    let last = rec.sensors.last().unwrap().msg.counter;
    assert_eq!(rec.sensors.len() as u64, last - first + 1);
    for w in rec.sensors.windows(2) {
        assert_eq!(w[1].msg.counter, w[0].msg.counter + 1);
        assert!((w[1].msg.t_s - w[0].msg.t_s - 0.001).abs() < 1e-9);
    }
    // Exactly 10 s of 1 kHz samples inside the excitation window.
    let (start, end) = rec.metadata.excitation.window_s();
    let in_window = rec
        .sensors
        .iter()
        .filter(|s| s.msg.t_s >= start && s.msg.t_s < end)
        .count();
    assert_eq!(in_window, 10_000);
    assert!(rec.sensors.iter().all(|s| s.msg.is_whole()));
    assert_eq!(summary.acquisition.gap_samples, 0);
    assert_eq!(summary.acquisition.partial_samples, 0);
    assert_eq!(summary.counters.recorder_dropped, 0);
    // Metadata and attachments.
    let m = &rec.metadata;
    assert_eq!(m.rig.name, "3wpg-3000");
    assert_eq!(m.rig.tire_stiffness_n_per_m, 650_000.0);
    assert_eq!(m.variant.name, "original");
    assert_eq!(m.variant.parameters["masses.sprung_mass_kg"], "2400.0");
    assert_eq!(m.run.repeat_index, 1);
    assert_eq!(m.run.campaign, "test");
    assert_eq!(m.software, SoftwareInfo::current());
    assert_eq!(
        rec.attachment(ATTACHMENT_RIG_CONFIG).unwrap().data,
        std::fs::read(RIG).unwrap()
    );
    assert!(rec.attachment(ATTACHMENT_DBC).is_some());
    assert_eq!(
        rec.attachment(ATTACHMENT_SUSPENSION).unwrap().data,
        std::fs::read(ORIGINAL).unwrap()
    );
    // Commands and status at the control rate; the last command disables.
    assert!(rec.commands.len() > 10_000);
    assert!(!rec.commands.last().unwrap().msg.enable);
    assert!(rec.statuses.len() > 10_000);
    assert!(rec.diagnostics.len() >= 10);
    assert!(
        rec.events
            .iter()
            .any(|e| e.msg.kind == EventKind::StateChange
                && e.msg.state.as_deref() == Some("excitation"))
    );
    assert!(
        rec.events
            .iter()
            .all(|e| e.msg.kind != EventKind::Trip || e.msg.action.as_deref() == Some("indicate"))
    );
    rec
}

#[tokio::test(start_paused = true)]
async fn a_ten_second_step_run_completes_with_every_sample() {
    let dir = scratch("e2e-step");
    let run = run_sim(request(&dir, "step-0.05m", step_spec()), Default::default()).await;
    let summary = run.result.unwrap();
    let bench = run.bench.unwrap();
    eprintln!("{bench:?}");
    let rec = check_recording(&summary);
    assert_eq!(rec.metadata.excitation.kind, "step");
    assert_eq!(rec.metadata.excitation.duration_s, 10.0);
    assert_eq!(rec.metadata.excitation.parameters["spec.height_m"], "0.05");
    let preview = summary.preview.unwrap();
    assert_eq!(preview.samples, 10_000);
    // The sprung mass ends 50 mm up: the step was applied.
    let last = rec
        .sensors
        .iter()
        .rfind(|s| s.msg.t_s < rec.metadata.excitation.window_s().1)
        .unwrap();
    let x = last.msg.values[rig_core::config::SensorRole::SprungDisplacement].unwrap();
    assert!((x - 0.05).abs() < 0.002, "{x}");
    // The step is applied 1 s into the excitation; the report finds its response figures.
    let (start, _) = rec.metadata.excitation.window_s();
    assert_eq!(rec.metadata.excitation.step_start_s, Some(start + 1.0));
    assert_eq!(rec.metadata.excitation.pre_roll_s, 1.0);
    let (_, _, report) = rigd::series::run_metrics_of(&rec.sensors, &rec.metadata).unwrap();
    let step = report.step.unwrap();
    assert_eq!(preview.step, Some(step));
    eprintln!("step response: {step:?}");
}

#[tokio::test(start_paused = true)]
async fn a_class_d_road_run_completes_with_every_sample() {
    let dir = scratch("e2e-road");
    let run = run_sim(
        request(&dir, "road-class-d", road_spec()),
        Default::default(),
    )
    .await;
    let summary = run.result.unwrap();
    let rec = check_recording(&summary);
    assert_eq!(rec.metadata.excitation.kind, "road");
    assert_eq!(rec.metadata.excitation.seed, Some(1));
    assert_eq!(rec.metadata.excitation.parameters["spec.class"], "D");
    let preview = summary.preview.unwrap();
    assert!(preview.body_acceleration_rms_mps2 > 0.1, "{preview:?}");
    // The report, from the recording alone, gets the same figures as the run's preview, to the
    // last bit: the same samples through the same extraction.
    let (_, _, report) = rigd::series::run_metrics_of(&rec.sensors, &rec.metadata).unwrap();
    assert_eq!(report, preview);
    assert_eq!(
        rec.metadata.rig.static_tire_load_n,
        (2400.0 + 470.0) * 9.80665
    );
}

#[tokio::test(start_paused = true)]
async fn a_run_whose_tire_leaves_the_ground_completes_with_a_warning() {
    // Issue 15, finding 10. A 28 mm sine at 3 Hz, near the body-on-tire resonance: the tire
    // spring extends by about 50 mm, past its 43.3 mm static compression under the original's
    // 2870 kg, and compresses by as much, short of the 60 mm overload limit.
    let dir = scratch("e2e-lift-off");
    let sine: rig_core::excitation::ExcitationSpec = toml::from_str(
        "kind = \"sine\"\namplitude_m = 0.028\nfrequency_hz = 3.0\nduration_s = 6.0\n\
         fade_in_s = 1.0\nfade_out_s = 1.0\n",
    )
    .unwrap();
    let run = run_sim(request(&dir, "sine-lift-off", sine), Default::default()).await;
    let summary = run.result.unwrap();
    let lift: Vec<_> = summary
        .trips
        .iter()
        .filter(|t| t.kind == rigd::safety::TripKind::TireLiftOff)
        .collect();
    assert_eq!(lift.len(), 1, "{:?}", summary.trips);
    let threshold_m = (2400.0 + 470.0) * 9.80665 / 650_000.0;
    assert!(lift[0].value.unwrap() > threshold_m, "{:?}", lift[0]);
    assert_eq!(lift[0].threshold, Some(threshold_m));
    let rec = Recording::open(summary.out_path.as_ref().unwrap()).unwrap();
    assert!(rec.is_complete(), "{}", rec.end);
    let events: Vec<_> = rec
        .events
        .iter()
        .filter(|e| e.msg.text.starts_with("the tire leaves the ground"))
        .collect();
    assert_eq!(events.len(), 1, "{:?}", rec.events);
    let e = &events[0].msg;
    assert_eq!(
        (e.kind, e.severity, e.action.as_deref()),
        (EventKind::Trip, Severity::Warning, Some("indicate"))
    );
    // It happened inside the excitation, where the recorded tire deflection first exceeds the
    // static compression.
    let (start, end) = rec.metadata.excitation.window_s();
    assert!(
        e.t_s > start && e.t_s < end,
        "{} not in {start}..{end}",
        e.t_s
    );
    let first = rec
        .sensors
        .iter()
        .find(|s| {
            s.msg.values[rig_core::config::SensorRole::TireDeflection]
                .is_some_and(|x| x > threshold_m)
        })
        .unwrap();
    assert_eq!(first.msg.t_s, e.t_s);
}
