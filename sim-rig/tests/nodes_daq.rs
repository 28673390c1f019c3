//! The emulated DAQ over the virtual bus, under paused time: continuous sample counter at the
//! configured rate, heartbeats and DAQ status on their periods, sensors zeroed at rest, noise and
//! quantisation as configured, and the sensors following the model when the actuator moves.

mod nodes_support;

use nodes_support::*;
use rig_core::config::SensorRole;
use rig_core::protocol::{DaqState, NodeState, Protocol};
use sim_rig::bench::{BenchOptions, SensorNoise};
use sim_rig::model::{Form, QuarterCar};

fn values(seen: &Observed, p: &Protocol, channel: usize) -> Vec<f64> {
    seen.channel(p, channel)
        .into_iter()
        .map(|(_, _, v)| v.expect("valid"))
        .collect()
}

#[tokio::test(start_paused = true)]
async fn samples_are_continuous_at_the_configured_rate() {
    let (mut h, mut ctl, mut seen) = started(BenchOptions::default());
    drive(&mut h, &mut ctl, &mut seen, 0.0, 2.0, |_| Send::Nothing).await;
    let frames = h.protocol.daq_frames().len();
    assert_eq!(frames, 2);
    for frame in 0..frames {
        let of_frame: Vec<_> = seen
            .samples
            .iter()
            .filter(|(_, s)| s.frame == frame)
            .collect();
        // Samples 0 to 2000: t = n / 1 kHz.
        assert_eq!(of_frame.len(), 2001);
        for (n, (t, s)) in of_frame.iter().enumerate() {
            assert_eq!(s.sample_counter, n as u32);
            assert!((t - n as f64 * 1e-3).abs() < 1e-9, "sample {n} at {t} s");
        }
    }
    // Heartbeats of both nodes every 100 ms, the first a boot-up; DAQ status every 100 ms.
    let ids = [h.rig.config.nodes.actuator, h.rig.config.nodes.daq];
    for id in ids {
        let hb: Vec<_> = seen
            .heartbeats
            .iter()
            .filter(|(_, b)| b.node == id)
            .collect();
        assert_eq!(hb.len(), 21);
        assert_eq!(hb[0].1.state, NodeState::BootUp);
        for (k, (t, b)) in hb.iter().enumerate().skip(1) {
            assert!((t - k as f64 * 0.1).abs() < 1e-9);
            assert_eq!(b.state, NodeState::Operational);
        }
    }
    assert_eq!(seen.daq_status.len(), 21);
    assert!(
        seen.daq_status
            .iter()
            .all(|(_, s)| s.state == DaqState::Sampling && s.dropped_samples == 0)
    );
    assert_eq!(seen.undecodable, 0);
    // The oil temperature every 100 ms, invalid: the shipped suspension's thermal model is off.
    assert_eq!(seen.oil.len(), 21);
    for (k, (t, o)) in seen.oil.iter().enumerate() {
        assert!((t - k as f64 * 0.1).abs() < 1e-9);
        assert_eq!(o.temperature_c, None);
    }
    let report = finish(h).await;
    assert_eq!(report.samples, 2001);
    assert_eq!(report.frames.daq_samples, 4002);
    assert_eq!(report.frames.oil_temperature, 21);
    assert_eq!(report.frames.sent, 4002 + 2001 + 42 + 21 + 21);
}

#[tokio::test(start_paused = true)]
async fn without_noise_every_sensor_reads_zero_at_rest() {
    for form in [Form::Physical, Form::Paper] {
        let (mut h, mut ctl, mut seen) = started(BenchOptions {
            form,
            noise: SensorNoise::NONE,
            ..BenchOptions::default()
        });
        drive(&mut h, &mut ctl, &mut seen, 0.0, 1.0, |_| Send::Nothing).await;
        for (_, s) in &seen.samples {
            for r in &s.readings {
                assert_eq!(r.value, Some(0.0), "{form:?}: {s:?}");
            }
        }
        finish(h).await;
    }
}

#[tokio::test(start_paused = true)]
async fn noise_has_the_configured_rms_and_is_quantised_to_the_dbc_resolution() {
    let noise = SensorNoise {
        displacement_mm_rms: 0.05,
        acceleration_mps2_rms: 0.02,
    };
    let (mut h, mut ctl, mut seen) = started(BenchOptions {
        noise,
        noise_seed: 7,
        ..BenchOptions::default()
    });
    drive(&mut h, &mut ctl, &mut seen, 0.0, 4.0, |_| Send::Nothing).await;
    for role in SensorRole::ALL {
        let (rms, step) = match role {
            SensorRole::BodyAcceleration => (noise.acceleration_mps2_rms, 0.001),
            _ => (noise.displacement_mm_rms, 0.01),
        };
        let v = values(&seen, &h.protocol, channel_of(&h, role));
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        // 4001 samples: the mean within 4 standard errors of 0, the SD within 5 % (about 4.5
        // of its standard errors) of sqrt(rms^2 + step^2 / 12), the quantised noise's SD.
        assert!(mean.abs() < 4.0 * rms / n.sqrt(), "{role:?}: mean {mean}");
        let expected = (rms * rms + step * step / 12.0).sqrt();
        assert!(
            (sd / expected - 1.0).abs() < 0.05,
            "{role:?}: sd {sd}, expected {expected}"
        );
        for x in &v {
            let k = x / step;
            assert!(
                (k - k.round()).abs() < 1e-6,
                "{role:?}: {x} is not a multiple of {step}"
            );
        }
    }
    // The same seed gives the same frames; another seed others.
    let frames_of = |seen: &Observed| {
        seen.sample_frames
            .iter()
            .map(|(_, f)| *f)
            .collect::<Vec<_>>()
    };
    let first = frames_of(&seen);
    finish(h).await;
    for (seed, same) in [(7, true), (8, false)] {
        let (mut h, mut ctl, mut again) = started(BenchOptions {
            noise,
            noise_seed: seed,
            ..BenchOptions::default()
        });
        drive(&mut h, &mut ctl, &mut again, 0.0, 4.0, |_| Send::Nothing).await;
        assert_eq!(frames_of(&again) == first, same, "seed {seed}");
        finish(h).await;
    }
}

#[tokio::test(start_paused = true)]
async fn the_sensors_follow_the_model_as_the_actuator_moves() {
    let (mut h, mut ctl, mut seen) = started(BenchOptions {
        noise: SensorNoise::NONE,
        ..BenchOptions::default()
    });
    let t1 = enable(&mut h, &mut ctl, &mut seen, 0.0).await;
    // Raise the actuator 50 mm at the rig's ramp speed (20 mm/s), then hold for 6 s.
    drive(&mut h, &mut ctl, &mut seen, t1, t1 + 8.5, |t| {
        Send::Cmd(Cmd::enabled((20.0 * (t - t1)).min(50.0)))
    })
    .await;
    let p = h.protocol.clone();
    let ch = SensorRole::ALL.map(|r| channel_of(&h, r));
    let report = finish(h).await;
    assert!(
        report.faults.is_empty() && report.model_error.is_none(),
        "{report:?}"
    );
    let ch_of = |role: SensorRole| ch[SensorRole::ALL.iter().position(|r| *r == role).unwrap()];

    // The same model offline, driven by the rod positions the actuator reported (1 um
    // resolution; velocities by central differences), must give the same sensor readings to
    // within the quantisation and the position resolution.
    let params = original();
    let mut car = QuarterCar::new(&params, Form::Physical, QuarterCar::DEFAULT_MAX_STEP_S).unwrap();
    car.reset_at_rest(0.0, Default::default()).unwrap();
    let w: Vec<f64> = seen
        .status
        .iter()
        .map(|(_, s)| s.measured_position_mm * 1e-3)
        .collect();
    let sprung = values(&seen, &p, ch_of(SensorRole::SprungDisplacement));
    let tire = values(&seen, &p, ch_of(SensorRole::TireDeflection));
    let mut worst_sprung = 0.0f64;
    let mut worst_tire = 0.0f64;
    for n in 1..w.len() - 1 {
        let v = (w[n + 1] - w[n - 1]) / 2e-3;
        car.step(1e-3, w[n], v).unwrap();
        let s = car.sensors();
        worst_sprung = worst_sprung.max((s.sprung_displacement_m * 1e3 - sprung[n]).abs());
        worst_tire = worst_tire.max((s.tire_deflection_m * 1e3 - tire[n]).abs());
    }
    assert!(
        worst_sprung < 0.02,
        "sprung displacement off by {worst_sprung} mm"
    );
    assert!(worst_tire < 0.02, "tire deflection off by {worst_tire} mm");

    // Around rest on the raised actuator: everything 50 mm up, no deflection. The body still
    // swings (at low speed the strut's damping is only its laminar term, about 500 N s/m, a
    // damping ratio of 0.03), so average over the last two body periods (0.618 Hz).
    let mean_last = |role| {
        let v = values(&seen, &p, ch_of(role));
        let k = (2.0 / 0.618 * 1000.0) as usize;
        v[v.len() - k..].iter().sum::<f64>() / k as f64
    };
    let sprung_mean = mean_last(SensorRole::SprungDisplacement);
    assert!((sprung_mean - 50.0).abs() < 0.3, "{sprung_mean}");
    assert!(mean_last(SensorRole::SuspensionDeflection).abs() < 0.3);
    assert!(mean_last(SensorRole::TireDeflection).abs() < 0.05);
    assert!(mean_last(SensorRole::BodyAcceleration).abs() < 0.01);
}

/// A campaign's bench passes each session the strut's temperatures from the last one
/// (`BenchOptions::warm`); on the isothermal strut (the shipped files) there are none to carry,
/// and a session given some anyway is the cold bench, frame for frame.
#[tokio::test(start_paused = true)]
async fn a_warm_strut_on_the_isothermal_bench_changes_no_frame() {
    let warm = sim_rig::bench::WarmStrut {
        temperatures: sim_rig::model::Temperatures {
            oil_k: 330.0,
            gas_k: 325.0,
        },
        stood_s: 120.0,
    };
    let mut frames = Vec::new();
    for warm in [None, Some(warm)] {
        let (mut h, mut ctl, mut seen) = started(BenchOptions {
            noise_seed: 5,
            warm,
            ..BenchOptions::default()
        });
        drive(&mut h, &mut ctl, &mut seen, 0.0, 0.5, |_| Send::Nothing).await;
        let report = finish(h).await;
        assert_eq!(report.end_temperatures, None);
        frames.push(seen.frames);
    }
    assert!(frames[0].len() > 1000);
    assert_eq!(frames[0], frames[1]);
}
