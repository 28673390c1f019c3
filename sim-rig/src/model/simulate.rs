//! Offline simulation: one run of the quarter car under an excitation signal, sampled at an output
//! rate like the bench's DAQ, and the run's RMS and peak figures computed with rig-core's metric
//! functions (the same ones the campaign report uses), and whether the tire left the ground
//! (rig-core's [`lift_off()`], the criterion rigd's run monitor warns on).
//!
//! Samples are taken at `t_k = k / rate_hz` for `k = 0 .. round(duration_s * rate_hz)` (the end
//! excluded), starting at rest with the actuator at the signal's initial position. Between samples
//! the model follows the signal exactly (it is evaluated at every RK4 stage).

use rig_core::excitation::Signal;
use rig_core::metrics::{LiftOff, TireLoad, lift_off, peak_abs, rms};
use serde::Serialize;

use super::params::SuspensionParams;
use super::quarter_car::{ActuatorInput, Form, ModelError, QuarterCar, SensorTruth, StrutState};

/// How a run is sampled and integrated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunSettings {
    /// Which equations to integrate.
    pub form: Form,
    /// Length of the recorded window, s.
    pub duration_s: f64,
    /// Output (DAQ) sample rate, Hz.
    pub rate_hz: f64,
    /// Longest RK4 substep, s.
    pub max_step_s: f64,
}

impl RunSettings {
    /// The bench's 1 kHz DAQ rate and the default RK4 substep
    /// ([`QuarterCar::DEFAULT_MAX_STEP_S`]), integrating `form` over `duration_s`.
    pub fn at_daq_rate(form: Form, duration_s: f64) -> Self {
        Self {
            form,
            duration_s,
            rate_hz: 1000.0,
            max_step_s: QuarterCar::DEFAULT_MAX_STEP_S,
        }
    }
}

/// The sampled run, one column per quantity.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Sample times, s, `k / rate_hz`.
    pub t_s: Vec<f64>,
    /// Actuator displacement w, m from home, positive up.
    pub actuator_m: Vec<f64>,
    /// Sensor 1: x_s, m from static equilibrium, positive up.
    pub sprung_displacement_m: Vec<f64>,
    /// x_u, m from static equilibrium, positive up (not a bench sensor).
    pub unsprung_displacement_m: Vec<f64>,
    /// Sensor 2: x_s'', m/s^2, positive up.
    pub body_acceleration_mps2: Vec<f64>,
    /// Sensor 3: x_s - x_u, m, positive in rebound.
    pub suspension_deflection_m: Vec<f64>,
    /// Sensor 4: x_u - w, m.
    pub tire_deflection_m: Vec<f64>,
    /// Tire dynamic load k_t (x_u - w), N.
    pub tire_load_n: Vec<f64>,
    /// Strut spring force on the body, N (see [`StrutState::spring_force_n`]).
    pub spring_force_n: Vec<f64>,
    /// Strut damping force on the body, N (see [`StrutState::damping_force_n`]).
    pub damping_force_n: Vec<f64>,
    /// Strut stiffness, Eq. 11 where the form evaluates it, N/m.
    pub stiffness_n_per_m: Vec<f64>,
    /// Strut damping coefficient, Eq. 12 where the form evaluates it, N s/m.
    pub damping_coefficient_n_s_per_m: Vec<f64>,
}

impl Trace {
    fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            t_s: v(),
            actuator_m: v(),
            sprung_displacement_m: v(),
            unsprung_displacement_m: v(),
            body_acceleration_mps2: v(),
            suspension_deflection_m: v(),
            tire_deflection_m: v(),
            tire_load_n: v(),
            spring_force_n: v(),
            damping_force_n: v(),
            stiffness_n_per_m: v(),
            damping_coefficient_n_s_per_m: v(),
        }
    }

    fn push(&mut self, t_s: f64, w_m: f64, s: &SensorTruth, strut: &StrutState) {
        self.t_s.push(t_s);
        self.actuator_m.push(w_m);
        self.sprung_displacement_m.push(s.sprung_displacement_m);
        self.unsprung_displacement_m.push(s.unsprung_displacement_m);
        self.body_acceleration_mps2.push(s.body_acceleration_mps2);
        self.suspension_deflection_m.push(s.suspension_deflection_m);
        self.tire_deflection_m.push(s.tire_deflection_m);
        self.tire_load_n.push(s.tire_load_n);
        self.spring_force_n.push(strut.spring_force_n);
        self.damping_force_n.push(strut.damping_force_n);
        self.stiffness_n_per_m.push(strut.stiffness_n_per_m);
        self.damping_coefficient_n_s_per_m
            .push(strut.damping_coefficient_n_s_per_m);
    }

    /// The columns in CSV order, with their header names.
    pub fn columns(&self) -> [(&'static str, &[f64]); 12] {
        [
            ("t_s", &self.t_s),
            ("actuator_m", &self.actuator_m),
            ("sprung_displacement_m", &self.sprung_displacement_m),
            ("unsprung_displacement_m", &self.unsprung_displacement_m),
            ("body_acceleration_mps2", &self.body_acceleration_mps2),
            ("suspension_deflection_m", &self.suspension_deflection_m),
            ("tire_deflection_m", &self.tire_deflection_m),
            ("tire_load_n", &self.tire_load_n),
            ("spring_force_n", &self.spring_force_n),
            ("damping_force_n", &self.damping_force_n),
            ("stiffness_n_per_m", &self.stiffness_n_per_m),
            (
                "damping_coefficient_n_s_per_m",
                &self.damping_coefficient_n_s_per_m,
            ),
        ]
    }

    /// Writes the trace as CSV with a header line.
    pub fn write_csv(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        let columns = self.columns();
        let header: Vec<&str> = columns.iter().map(|(name, _)| *name).collect();
        writeln!(out, "{}", header.join(","))?;
        for i in 0..self.t_s.len() {
            let row: Vec<String> = columns
                .iter()
                .map(|(_, c)| format!("{:.9e}", c[i]))
                .collect();
            writeln!(out, "{}", row.join(","))?;
        }
        Ok(())
    }
}

/// RMS and peak (largest absolute value) of one quantity over the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Figure {
    /// Root mean square, about zero (the static equilibrium), in the quantity's unit.
    pub rms: f64,
    /// Largest absolute value, in the quantity's unit.
    pub peak: f64,
}

impl Figure {
    fn of(samples: &[f64]) -> Self {
        Self {
            rms: rms(samples),
            peak: peak_abs(samples),
        }
    }
}

/// The paper's evaluation indicators (Tables 6 and 7) for one run, plus the sprung displacement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunMetrics {
    /// Body acceleration (sensor 2), m/s^2.
    pub body_acceleration_mps2: Figure,
    /// Suspension dynamic deflection (sensor 3), m.
    pub suspension_deflection_m: Figure,
    /// Tire deflection (sensor 4), m.
    pub tire_deflection_m: Figure,
    /// Tire dynamic load, k_t times the tire deflection, N.
    pub tire_dynamic_load_n: Figure,
    /// Sprung displacement (sensor 1), m.
    pub sprung_displacement_m: Figure,
}

impl RunMetrics {
    /// The figures of every quantity over the whole trace.
    pub fn of(trace: &Trace) -> Self {
        Self {
            body_acceleration_mps2: Figure::of(&trace.body_acceleration_mps2),
            suspension_deflection_m: Figure::of(&trace.suspension_deflection_m),
            tire_deflection_m: Figure::of(&trace.tire_deflection_m),
            tire_dynamic_load_n: Figure::of(&trace.tire_load_n),
            sprung_displacement_m: Figure::of(&trace.sprung_displacement_m),
        }
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    /// The sampled quantities.
    pub trace: Trace,
    /// Their RMS and peak figures.
    pub metrics: RunMetrics,
    /// When and how far the tire deflection left the tire spring unloaded.
    pub lift_off: LiftOff,
    /// The oil's and the gas's temperatures at the run's start and end (thermal model only).
    pub thermal: Option<RunTemperatures>,
}

/// The thermal model's temperatures over a run, C.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunTemperatures {
    /// The oil at the first sample, C.
    pub oil_start_c: f64,
    /// The oil at the last sample, C.
    pub oil_end_c: f64,
    /// The gas at the first sample, C.
    pub gas_start_c: f64,
    /// The gas at the last sample, C.
    pub gas_end_c: f64,
}

/// Simulates one run of `params` under `signal`.
pub fn simulate(
    params: &SuspensionParams,
    signal: &dyn Signal,
    settings: &RunSettings,
) -> Result<Run, ModelError> {
    if !(settings.rate_hz.is_finite() && settings.rate_hz > 0.0) {
        return Err(ModelError::InvalidSettings(format!(
            "output rate {} Hz must be positive and finite",
            settings.rate_hz
        )));
    }
    let samples = (settings.duration_s * settings.rate_hz).round();
    if !(samples.is_finite() && samples >= 1.0) {
        return Err(ModelError::InvalidSettings(format!(
            "duration {} s at {} Hz gives no sample",
            settings.duration_s, settings.rate_hz
        )));
    }
    let samples = samples as usize;
    let mut car = QuarterCar::new(params, settings.form, settings.max_step_s)?;
    let input = |t_s: f64| ActuatorInput {
        w_m: signal.displacement_m(t_s),
        w_dot_mps: signal.velocity_mps(t_s),
    };
    car.reset_at_rest(0.0, input(0.0))?;
    let start = car.temperatures();
    let mut trace = Trace::with_capacity(samples);
    for k in 0..samples {
        let t_s = k as f64 / settings.rate_hz;
        if k > 0 {
            car.advance_to(t_s, input)?;
        }
        trace.push(t_s, car.input().w_m, &car.sensors(), &car.strut());
    }
    let metrics = RunMetrics::of(&trace);
    let tire = TireLoad {
        static_load_n: params.static_tire_load_n(),
        stiffness_n_per_m: params.tire.stiffness_n_per_m,
    };
    let lift_off = lift_off(&tire, &trace.t_s, &trace.tire_deflection_m);
    let thermal = start.zip(car.temperatures()).map(|(a, b)| RunTemperatures {
        oil_start_c: a.oil_c(),
        oil_end_c: b.oil_c(),
        gas_start_c: a.gas_c(),
        gas_end_c: b.gas_c(),
    });
    Ok(Run {
        trace,
        metrics,
        lift_off,
        thermal,
    })
}
