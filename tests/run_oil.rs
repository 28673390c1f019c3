//! The oil-temperature sensor end to end: sim-rig's DAQ sends the model's oil temperature at
//! 10 Hz (invalid when the thermal model is off), rigd records it on `/oil_temperature` and its
//! safety monitor trips on it with the rig config's tiers.

mod support;

use rig_core::config::Action;
use rigd::record::{EventKind, Recording, Topic};
use rigd::run::FailureKind;
use sim_rig::bench::FaultPlan;
use support::run::*;
use support::scratch;

#[tokio::test(start_paused = true)]
async fn a_run_with_the_thermal_model_records_a_rising_oil_temperature() {
    let dir = scratch("oil-rising");
    let mut req = request(&dir, "road", road_spec());
    req.suspension_path = thermal_suspension(&dir, 20.0);
    let run = run_sim(req, FaultPlan::none()).await;
    let summary = run.result.unwrap_or_else(|e| panic!("{e}"));
    assert!(summary.trips.is_empty(), "{:?}", summary.trips);
    let rec = Recording::open(dir.join("road.mcap")).unwrap();
    let oil = &rec.oil_temperatures;
    // 10 Hz over the whole run (14.05 s scheduled): about 140 readings, every one valid.
    assert!(oil.len() >= 130, "{} readings", oil.len());
    assert_eq!(rec.count(Topic::OilTemperature), oil.len());
    let temps: Vec<f64> = oil.iter().map(|o| o.msg.value_c().unwrap()).collect();
    let (first, last) = (temps[0], *temps.last().unwrap());
    eprintln!(
        "oil from {first} to {last} degC over {} readings",
        temps.len()
    );
    assert_eq!(first, 20.0);
    // The road's damping heats the oil by about 0.15 K (12.4 kJ/K of heat capacity); after the
    // excitation it cools towards the 20 C ambient, with a time constant of about an hour.
    let peak = temps.iter().copied().fold(f64::MIN, f64::max);
    assert!(peak >= first + 0.1, "{first} -> {peak}");
    assert!(last >= first + 0.1 && last <= peak, "{temps:?}");
    // Within the excitation it only rises: readings 16 to 115 are 1.6 s to 11.5 s.
    assert!(temps[16..115].windows(2).all(|w| w[1] >= w[0]), "{temps:?}");
}

#[tokio::test(start_paused = true)]
async fn without_the_thermal_model_the_oil_reads_invalid_and_nothing_trips() {
    let dir = scratch("oil-isothermal");
    let run = run_sim(request(&dir, "step", step_spec()), FaultPlan::none()).await;
    let summary = run.result.unwrap_or_else(|e| panic!("{e}"));
    assert!(summary.trips.is_empty(), "{:?}", summary.trips);
    let rec = Recording::open(dir.join("step.mcap")).unwrap();
    assert!(rec.oil_temperatures.len() >= 130);
    assert!(
        rec.oil_temperatures
            .iter()
            .all(|o| o.msg.value_c().is_none() && !o.msg.oil_temperature_valid)
    );
}

#[tokio::test(start_paused = true)]
async fn hot_oil_stops_the_run_and_overheated_oil_e_stops_it() {
    for (initial_c, action, detector) in [
        (85.0, Action::StopRun, "oil-hot"),
        (105.0, Action::EStop, "oil-overheat"),
    ] {
        let dir = scratch(&format!("oil-hot-{initial_c}"));
        let mut req = request(&dir, "step", step_spec());
        req.suspension_path = thermal_suspension(&dir, initial_c);
        let err = run_sim(req, FaultPlan::none()).await.result.unwrap_err();
        assert_eq!(err.kind, FailureKind::Trip, "{err}");
        let summary = err.summary.as_ref().unwrap();
        let stop = summary
            .trips
            .iter()
            .find(|t| t.detector.as_deref() == Some(detector))
            .unwrap_or_else(|| panic!("no {detector} trip: {:?}", summary.trips));
        // It is the run's first stopping trip (an e-stop is then also reported by the actuator).
        let first_stop = summary.trips.iter().find(|t| t.action >= Action::StopRun);
        assert!(first_stop.is_some_and(|t| t.channel.as_deref() == Some("oil_temperature")));
        assert_eq!(stop.action, action, "{stop:?}");
        assert_eq!(stop.detector.as_deref(), Some(detector), "{stop:?}");
        assert_eq!(stop.channel.as_deref(), Some("oil_temperature"));
        // The first reading after arming: the oil has cooled by a few mK since the start.
        let value = stop.value.unwrap();
        assert!((value - initial_c).abs() < 0.05, "{value}");
        // The warning tier trips with it, at the first reading after arming.
        assert!(
            summary
                .trips
                .iter()
                .any(|t| t.detector.as_deref() == Some("oil-warm") && t.t_s == stop.t_s),
            "{:?}",
            summary.trips
        );
        let rec = Recording::open(err.recording.as_ref().unwrap()).unwrap();
        assert!(rec.is_complete(), "{}", rec.end);
        let trip = rec
            .events
            .iter()
            .find(|e| {
                e.msg.kind == EventKind::Trip
                    && e.msg.channel.as_deref() == Some("oil_temperature")
                    && e.msg.action.as_deref() != Some("indicate")
            })
            .unwrap_or_else(|| panic!("no oil trip in /events: {:?}", rec.events));
        assert_eq!(trip.msg.value, Some(value));
        // The run stopped before the excitation ended: the excitation is 1.55 s to 11.55 s.
        assert!(stop.t_s < 2.0, "{}", stop.t_s);
        assert!(!rec.commands.last().unwrap().msg.enable);
    }
}
