//! The paper's headline result (Tables 6 and 7): on an ISO 8608 class D road the optimized
//! suspension (Table 5) gives a lower RMS body acceleration than the original (Table 2). Checked
//! at the 3 m/s field speed the campaign plans use, over several road seeds, in both forms.

mod model_support;

use model_support::{Road, load};
use sim_rig::model::{Form, RunMetrics, RunSettings, simulate};

fn run(name: &str, road: &Road, form: Form) -> RunMetrics {
    let settings = RunSettings::at_daq_rate(form, 10.0);
    simulate(&load(name), road, &settings).unwrap().metrics
}

#[test]
fn optimized_lowers_rms_body_acceleration_on_a_class_d_road() {
    for form in [Form::Paper, Form::Physical] {
        for seed in 1..=4 {
            let road = Road::class_d(3.0, 10.0, seed);
            let (o, n) = (run("original", &road, form), run("optimized", &road, form));
            let improvement = |a: f64, b: f64| (a - b) / a * 100.0;
            let acc = improvement(o.body_acceleration_mps2.rms, n.body_acceleration_mps2.rms);
            println!(
                "{form:?} seed {seed}: acc {:.3} -> {:.3} m/s^2 ({acc:+.1} %), susp {:.4} -> {:.4} m ({:+.1} %), tire {:.5} -> {:.5} m ({:+.1} %)",
                o.body_acceleration_mps2.rms,
                n.body_acceleration_mps2.rms,
                o.suspension_deflection_m.rms,
                n.suspension_deflection_m.rms,
                improvement(o.suspension_deflection_m.rms, n.suspension_deflection_m.rms),
                o.tire_deflection_m.rms,
                n.tire_deflection_m.rms,
                improvement(o.tire_deflection_m.rms, n.tire_deflection_m.rms),
            );
            assert!(acc > 0.5, "{form:?} seed {seed}: improvement {acc:+.2} %");
        }
    }
}
