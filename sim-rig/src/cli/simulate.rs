//! `sim-rig simulate`: one offline run of a suspension file under a step, sine or ISO 8608 road
//! excitation (rig-core's excitation library), printing the paper's RMS figures and peaks as text
//! or JSON, and optionally writing the sampled trace as CSV.
//!
//! The excitation options map one to one onto the keys of a campaign plan's excitation table
//! (`--height-m` is `height_m`, ...), and the table is built and validated by rig-core exactly as
//! a plan's would be, so an offline run and a bench run of the same excitation are the same signal.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use rig_core::excitation::{BuildContext, ExcitationError, ExcitationSpec};
use rig_core::metrics::LiftOff;
use serde::{Deserialize, Serialize};

use crate::model::{
    ConfigError, Form, ModelError, QuarterCar, RunMetrics, RunSettings, RunTemperatures,
    StaticEquilibrium, SuspensionParams, simulate,
};

/// The `--excitation` kinds: each takes its options under its own help heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExcitationKind {
    /// Raised-cosine step; options --height-m, --start-s, --rise-time-s.
    Step,
    /// Sine; options --amplitude-m, --frequency-hz.
    Sine,
    /// ISO 8608 road profile; options --class, --speed-mps, --seed.
    Road,
}

/// `--form`: which equations the model integrates ([`Form`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormArg {
    /// Eq. 13 with the state-dependent coefficients, no gravity.
    Paper,
    /// Full nonlinear forces, gravity, computed static equilibrium.
    Physical,
}

impl From<FormArg> for Form {
    fn from(f: FormArg) -> Self {
        match f {
            FormArg::Paper => Form::Paper,
            FormArg::Physical => Form::Physical,
        }
    }
}

/// Arguments of `sim-rig simulate`. Excitation options left out take rig-core's defaults.
/// Numbers may be negative (a downward step), so that rig-core's validation, not the parser, judges them.
#[derive(Debug, Clone, Args)]
pub struct SimulateArgs {
    /// Suspension file, e.g. rig-configs/suspensions/original.toml.
    #[arg(long)]
    pub suspension: PathBuf,
    /// Excitation kind.
    #[arg(long)]
    pub excitation: ExcitationKind,
    /// Model form.
    #[arg(long, value_enum, default_value = "paper")]
    pub form: FormArg,
    /// Run length, s (the RMS window).
    #[arg(long, allow_negative_numbers = true, default_value_t = 10.0)]
    pub duration_s: f64,
    /// Output sample rate, Hz.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1000.0)]
    pub rate_hz: f64,
    /// Longest RK4 substep, ms.
    #[arg(long, allow_negative_numbers = true, default_value_t = QuarterCar::DEFAULT_MAX_STEP_S * 1e3)]
    pub max_step_ms: f64,

    /// Step: height, m.
    #[arg(long, allow_negative_numbers = true, help_heading = "Step")]
    pub height_m: Option<f64>,
    /// Step: time the rise starts, s.
    #[arg(long, allow_negative_numbers = true, help_heading = "Step")]
    pub start_s: Option<f64>,
    /// Step: rise time, s.
    #[arg(long, allow_negative_numbers = true, help_heading = "Step")]
    pub rise_time_s: Option<f64>,

    /// Sine: amplitude, m.
    #[arg(long, allow_negative_numbers = true, help_heading = "Sine")]
    pub amplitude_m: Option<f64>,
    /// Sine: frequency, Hz.
    #[arg(long, allow_negative_numbers = true, help_heading = "Sine")]
    pub frequency_hz: Option<f64>,

    /// Road: ISO 8608 class, A to H.
    #[arg(long, help_heading = "Road")]
    pub class: Option<String>,
    /// Road: vehicle speed, m/s.
    #[arg(long, allow_negative_numbers = true, help_heading = "Road")]
    pub speed_mps: Option<f64>,
    /// Road: seed of the random phases.
    #[arg(long, help_heading = "Road", default_value_t = 1)]
    pub seed: u64,

    /// Any excitation: cosine fade-in, s.
    #[arg(long, allow_negative_numbers = true)]
    pub fade_in_s: Option<f64>,
    /// Any excitation: cosine fade-out, s.
    #[arg(long, allow_negative_numbers = true)]
    pub fade_out_s: Option<f64>,

    /// Write the sampled trace to this CSV file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Why a simulation could not be run.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The suspension file could not be loaded.
    #[error(transparent)]
    Suspension(#[from] ConfigError),
    /// An option does not apply to the chosen excitation kind (`--class` for a step...).
    #[error("{0}")]
    Option(String),
    /// The excitation built from the options is invalid.
    #[error("excitation: {0}")]
    Excitation(#[from] ExcitationError),
    /// The options do not make an excitation table (a missing required key, a bad class...).
    #[error("excitation options: {0}")]
    ExcitationOptions(String),
    /// The model could not be built or advanced.
    #[error("simulation: {0}")]
    Model(#[from] ModelError),
    /// The `--out` CSV could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The path given.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The report could not be written to the output.
    #[error("cannot write the output: {0}")]
    Output(#[from] std::io::Error),
}

/// What `--json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The variant's name, from the suspension file.
    pub variant: String,
    /// The suspension file, as given.
    pub suspension_file: PathBuf,
    /// Which equations were integrated.
    pub form: Form,
    /// The excitation, as the table the options made.
    pub excitation: ExcitationSpec,
    /// Length of the run, s.
    pub duration_s: f64,
    /// Output sample rate, Hz.
    pub rate_hz: f64,
    /// Longest RK4 substep, s.
    pub max_step_s: f64,
    /// The physical form's static equilibrium; absent in the paper form.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equilibrium: Option<StaticEquilibrium>,
    /// RMS and peak figures of the run.
    pub metrics: RunMetrics,
    /// Whether, when and how often the tire left the ground (its dynamic load unloading more
    /// than the static load), and the peak dynamic load over the static.
    pub tire_lift_off: LiftOff,
    /// The oil's and the gas's temperatures at the start and end; absent when the suspension
    /// file's thermal model is off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thermal: Option<RunTemperatures>,
}

/// Runs `sim-rig simulate`, printing to `out`.
pub fn run(args: &SimulateArgs, out: &mut impl Write) -> Result<(), SimulateError> {
    let params = SuspensionParams::load(&args.suspension)?;
    let spec = excitation_spec(args)?;
    let context = BuildContext {
        seed: args.seed,
        rate_hz: args.rate_hz,
        base_dir: PathBuf::from("."),
    };
    let signal = spec.build(&context)?;
    let settings = RunSettings {
        form: args.form.into(),
        duration_s: args.duration_s,
        rate_hz: args.rate_hz,
        max_step_s: args.max_step_ms * 1e-3,
    };
    let run = simulate(&params, &signal, &settings)?;
    if let Some(path) = &args.out {
        write_trace(path, &run.trace)?;
    }
    let equilibrium = match settings.form {
        Form::Paper => None,
        Form::Physical => QuarterCar::new(&params, Form::Physical, settings.max_step_s)?
            .equilibrium()
            .copied(),
    };
    let report = Report {
        variant: params.variant.name.clone(),
        suspension_file: args.suspension.clone(),
        form: settings.form,
        excitation: spec,
        duration_s: settings.duration_s,
        rate_hz: settings.rate_hz,
        max_step_s: settings.max_step_s,
        equilibrium,
        metrics: run.metrics,
        tire_lift_off: run.lift_off,
        thermal: run.thermal,
    };
    if args.json {
        serde_json::to_writer_pretty(&mut *out, &report).map_err(std::io::Error::other)?;
        writeln!(out)?;
    } else {
        write_text(out, &report)?;
    }
    Ok(())
}

/// The excitation table a campaign plan would declare for these options, parsed by rig-core.
pub fn excitation_spec(args: &SimulateArgs) -> Result<ExcitationSpec, SimulateError> {
    let (kind, own): (&str, &[&str]) = match args.excitation {
        ExcitationKind::Step => ("step", &["height_m", "start_s", "rise_time_s"]),
        ExcitationKind::Sine => ("sine", &["amplitude_m", "frequency_hz"]),
        ExcitationKind::Road => ("road", &["speed_mps"]),
    };
    let applies = |key: &str| own.contains(&key) || key.starts_with("fade_");
    let mut table = toml::Table::new();
    table.insert("kind".into(), kind.into());
    table.insert("duration_s".into(), args.duration_s.into());
    // (key, option value, default): the paper's values where rig-core has none of its own, a
    // 0.05 m step, the 0.05 m / 3 Hz sine of section 2.1.2, the campaign plans' 3 m/s road.
    let numbers = [
        ("height_m", args.height_m, Some(0.05)),
        ("start_s", args.start_s, None),
        ("rise_time_s", args.rise_time_s, None),
        ("amplitude_m", args.amplitude_m, Some(0.05)),
        ("frequency_hz", args.frequency_hz, Some(3.0)),
        ("speed_mps", args.speed_mps, Some(3.0)),
        ("fade_in_s", args.fade_in_s, None),
        ("fade_out_s", args.fade_out_s, None),
    ];
    for (key, value, default) in numbers {
        match (value.or(default), applies(key)) {
            (Some(v), true) => {
                table.insert(key.into(), v.into());
            }
            (Some(v), false) if value.is_some() => {
                return Err(SimulateError::Option(format!(
                    "--{} does not apply to --excitation {kind} (value {v})",
                    key.replace('_', "-")
                )));
            }
            _ => {}
        }
    }
    match (&args.class, args.excitation) {
        (Some(class), ExcitationKind::Road) => {
            table.insert("class".into(), class.clone().into());
        }
        (None, ExcitationKind::Road) => {
            table.insert("class".into(), "D".into());
        }
        (Some(class), _) => {
            return Err(SimulateError::Option(format!(
                "--class does not apply to --excitation {kind} (value {class})"
            )));
        }
        (None, _) => {}
    }
    ExcitationSpec::deserialize(table)
        .map_err(|e| SimulateError::ExcitationOptions(e.to_string().trim_end().to_string()))
}

fn write_trace(path: &Path, trace: &crate::model::Trace) -> Result<(), SimulateError> {
    let write = || -> std::io::Result<()> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        trace.write_csv(&mut file)?;
        file.flush()
    };
    write().map_err(|source| SimulateError::Write {
        path: path.to_path_buf(),
        source,
    })
}

fn write_text(out: &mut impl Write, r: &Report) -> std::io::Result<()> {
    let m = &r.metrics;
    writeln!(
        out,
        "{} ({:?} form), {} excitation, {} s at {} Hz",
        r.variant,
        r.form,
        r.excitation.kind(),
        r.duration_s,
        r.rate_hz
    )?;
    if let Some(eq) = &r.equilibrium {
        writeln!(
            out,
            "  at rest: {:.2} MPa, {:.3} L of gas, precharge {:.2} MPa",
            eq.static_pressure_pa * 1e-6,
            eq.gas_volume_m3 * 1e3,
            eq.precharge_pa * 1e-6
        )?;
    }
    if let Some(t) = &r.thermal {
        writeln!(
            out,
            "  thermal model: oil {:.3} -> {:.3} C, gas {:.3} -> {:.3} C",
            t.oil_start_c, t.oil_end_c, t.gas_start_c, t.gas_end_c
        )?;
    }
    writeln!(out, "  {:<28} {:>12} {:>12}", "", "RMS", "peak")?;
    let rows = [
        ("body acceleration, m/s^2", m.body_acceleration_mps2),
        ("suspension deflection, m", m.suspension_deflection_m),
        ("tire deflection, m", m.tire_deflection_m),
        ("tire dynamic load, N", m.tire_dynamic_load_n),
        ("sprung displacement, m", m.sprung_displacement_m),
    ];
    for (name, f) in rows {
        writeln!(out, "  {:<28} {:>12.5e} {:>12.5e}", name, f.rms, f.peak)?;
    }
    let l = &r.tire_lift_off;
    match l.first_lift_off_s {
        Some(t_s) => writeln!(
            out,
            "  warning: the tire leaves the ground: first at {t_s:.3} s, {:.1} % of the run; peak \
             dynamic load {:.0} N, {:.2} times the {:.0} N static load",
            100.0 * l.lifted_off_fraction,
            l.peak_dynamic_load_n,
            l.peak_over_static,
            l.static_load_n
        )?,
        None => writeln!(
            out,
            "  tire on the ground throughout: peak dynamic load {:.2} times the {:.0} N static load",
            l.peak_over_static, l.static_load_n
        )?,
    }
    Ok(())
}
