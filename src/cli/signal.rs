//! `rigd signal <kind> [options]`: builds one excitation from the command line exactly as a
//! campaign plan would (the options are the TOML keys in kebab case, and go through the same
//! spec, defaults and validation), writes it as CSV at a rate, prints its figures, and checks it
//! against actuator limits if they are given.
//!
//! `rigd signal road --class D --speed-mps 3 --duration-s 10 --seed 1 --rate-hz 1000 --out d.csv --stats`

use clap::{Args, Subcommand};
use rig_core::excitation::{
    ActuatorLimits, BuildContext, Excitation, ExcitationError, ExcitationSpec, FeasibilityError,
    FitError, RoadClass, Samples, Signal, SignalStats, check_feasibility, fit_road, sample,
};
use serde::{Deserialize, Serialize};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Write an excitation signal as CSV, print its figures, check it against actuator limits.
#[derive(Args, Debug)]
pub struct SignalArgs {
    /// The signal kind and its own options.
    #[command(subcommand)]
    pub kind: KindArgs,
    /// Write the signal to this CSV file: t_s,displacement_m,velocity_mps,acceleration_mps2
    #[arg(long, global = true)]
    pub out: Option<PathBuf>,
    /// Sample rate of the CSV and of the figures, Hz
    #[arg(long, global = true, default_value_t = 1000.0)]
    pub rate_hz: f64,
    /// Print RMS, peaks, peak velocity and acceleration; for roads the fitted class and Gd(n0)
    #[arg(long, global = true)]
    pub stats: bool,
    /// Print the figures and the limits check as one JSON object (schema: docs/cli-json.md,
    /// `SignalReport`) instead of text
    #[arg(long, global = true)]
    pub json: bool,
    /// Raised-cosine fade-in, s
    #[arg(long, global = true)]
    pub fade_in_s: Option<f64>,
    /// Raised-cosine fade-out, s
    #[arg(long, global = true)]
    pub fade_out_s: Option<f64>,
    /// Actuator stroke, mm (with the three other limits: check the signal before writing it)
    #[arg(long, global = true)]
    pub stroke_mm: Option<f64>,
    /// Home position within the stroke, mm from the retracted end
    #[arg(long, global = true)]
    pub home_mm: Option<f64>,
    /// Actuator velocity limit, m/s
    #[arg(long, global = true)]
    pub max_velocity_mps: Option<f64>,
    /// Actuator acceleration limit, m/s^2
    #[arg(long, global = true)]
    pub max_acceleration_mps2: Option<f64>,
}

/// The signal kinds; each option is the TOML key of the same name (see rig_core::excitation).
#[derive(Subcommand, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum KindArgs {
    /// Raised-cosine step from a hold level
    Step(StepArgs),
    /// Sine of constant amplitude and frequency
    Sine(SineArgs),
    /// ISO 8608 road profile at a vehicle speed
    Road(RoadArgs),
    /// Linear or logarithmic sine sweep
    Sweep(SweepArgs),
    /// Drive file (CSV t_s,displacement_m) resampled to the rate
    Replay(ReplayArgs),
}

/// Options of `rigd signal step`: the TOML keys of a step excitation.
#[derive(Args, Debug, Serialize)]
#[command(allow_negative_numbers = true)]
pub struct StepArgs {
    /// Height of the step, m (negative: downwards)
    #[arg(long)]
    height_m: f64,
    /// Level before the step [default: 0]
    #[arg(long)]
    hold_m: Option<f64>,
    /// [default: 1.0]
    #[arg(long)]
    start_s: Option<f64>,
    /// [default: 0.05]
    #[arg(long)]
    rise_time_s: Option<f64>,
    /// [default: 10]
    #[arg(long)]
    duration_s: Option<f64>,
}

/// Options of `rigd signal sine`: the TOML keys of a sine excitation.
#[derive(Args, Debug, Serialize)]
#[command(allow_negative_numbers = true)]
pub struct SineArgs {
    /// Amplitude, m
    #[arg(long)]
    amplitude_m: f64,
    /// Frequency, Hz
    #[arg(long)]
    frequency_hz: f64,
    /// [default: 0]
    #[arg(long)]
    phase_deg: Option<f64>,
    /// [default: 10]
    #[arg(long)]
    duration_s: Option<f64>,
}

/// Options of `rigd signal road`: the TOML keys of an ISO 8608 road excitation.
#[derive(Args, Debug, Serialize)]
#[command(allow_negative_numbers = true)]
pub struct RoadArgs {
    /// ISO 8608 class, A to H
    #[arg(long)]
    class: String,
    /// Vehicle speed, m/s
    #[arg(long)]
    speed_mps: f64,
    /// [default: 10]
    #[arg(long)]
    duration_s: Option<f64>,
    /// Seed of the random phases (same seed, same profile) [default: 0]
    #[arg(long)]
    seed: Option<u64>,
    /// [default: 0.011]
    #[arg(long)]
    band_min_cycles_per_m: Option<f64>,
    /// [default: 2.83]
    #[arg(long)]
    band_max_cycles_per_m: Option<f64>,
    /// harmonic or filtered-noise [default: harmonic]
    #[arg(long)]
    method: Option<String>,
}

/// Options of `rigd signal sweep`: the TOML keys of a sine-sweep excitation.
#[derive(Args, Debug, Serialize)]
#[command(allow_negative_numbers = true)]
pub struct SweepArgs {
    /// Amplitude, m
    #[arg(long)]
    amplitude_m: f64,
    /// Instantaneous frequency at the start, Hz
    #[arg(long)]
    start_frequency_hz: f64,
    /// Instantaneous frequency at the end, Hz
    #[arg(long)]
    end_frequency_hz: f64,
    /// Length of the sweep, s
    #[arg(long)]
    duration_s: f64,
    /// linear or logarithmic (log) [default: logarithmic]
    #[arg(long)]
    law: Option<String>,
}

/// Options of `rigd signal replay`: the TOML keys of a drive-file excitation.
#[derive(Args, Debug, Serialize)]
#[command(allow_negative_numbers = true)]
pub struct ReplayArgs {
    /// Drive file, CSV t_s,displacement_m
    #[arg(long)]
    file: PathBuf,
    /// Gain on the file's displacement [default: 1]
    #[arg(long)]
    scale: Option<f64>,
    /// Offset added after scaling, m [default: 0]
    #[arg(long)]
    offset_m: Option<f64>,
}

/// Why `rigd signal` failed.
#[derive(Debug, thiserror::Error)]
pub enum SignalCliError {
    /// Neither `--out`, `--stats` nor actuator limits were given.
    #[error("nothing to do: give --out FILE, --stats, or actuator limits to check against")]
    NothingToDo,
    /// The options do not make an excitation spec, or would write too many samples.
    #[error("{0}")]
    Options(String),
    /// The excitation spec does not build into a signal.
    #[error(transparent)]
    Build(#[from] ExcitationError),
    /// Some of the four actuator-limit options were given, not all; the missing ones, named.
    #[error(
        "actuator limits: give all of --stroke-mm, --home-mm, --max-velocity-mps and \
         --max-acceleration-mps2 (missing: {0})"
    )]
    PartialLimits(String),
    /// The actuator limits given do not check (the field and why).
    #[error("actuator limits: {0}")]
    Limits(String),
    /// The signal leaves the actuator's stroke, velocity or acceleration limits.
    #[error("the actuator cannot follow this signal: {0}")]
    Infeasible(FeasibilityError),
    /// A sample of the signal is not a finite number (nothing is written).
    #[error(
        "the signal is not finite at t = {t_s} s ({quantity} = {value}): nothing written; \
         lower the amplitude or the frequency"
    )]
    NotFinite {
        /// When, s.
        t_s: f64,
        /// `displacement_m`, `velocity_mps` or `acceleration_mps2`.
        quantity: &'static str,
        /// The value.
        value: f64,
    },
    /// `--stats` could not fit an ISO 8608 class to a road profile.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// The CSV or the report could not be written.
    #[error("writing {}: {source}", .path.display())]
    Write {
        /// The file (`<stdout>` for the report).
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
}

impl SignalArgs {
    /// The excitation spec these options declare, as the TOML of a plan would.
    pub fn spec(&self) -> Result<ExcitationSpec, SignalCliError> {
        let options = |e: serde_json::Error| SignalCliError::Options(e.to_string());
        let mut value = serde_json::to_value(&self.kind).map_err(options)?;
        let table = value
            .as_object_mut()
            .expect("an internally tagged enum serialises to an object");
        // Unset options take the spec's defaults, defined once, there.
        table.retain(|_, v| !v.is_null());
        if let Some(class) = table.get_mut("class") {
            *class = class.as_str().map(str::to_uppercase).into();
        }
        for (key, fade) in [
            ("fade_in_s", self.fade_in_s),
            ("fade_out_s", self.fade_out_s),
        ] {
            if let Some(s) = fade {
                table.insert(key.into(), s.into());
            }
        }
        serde_json::from_value(value).map_err(options)
    }

    /// The actuator limits, if given (all four or none).
    fn limits(&self) -> Result<Option<ActuatorLimits>, SignalCliError> {
        let given = [
            ("--stroke-mm", self.stroke_mm),
            ("--home-mm", self.home_mm),
            ("--max-velocity-mps", self.max_velocity_mps),
            ("--max-acceleration-mps2", self.max_acceleration_mps2),
        ];
        let missing: Vec<&str> = given
            .iter()
            .filter(|(_, v)| v.is_none())
            .map(|(k, _)| *k)
            .collect();
        match missing.len() {
            4 => return Ok(None),
            0 => {}
            _ => return Err(SignalCliError::PartialLimits(missing.join(", "))),
        }
        let limits = ActuatorLimits {
            stroke_mm: given[0].1.unwrap_or_default(),
            home_mm: given[1].1.unwrap_or_default(),
            max_velocity_mps: given[2].1.unwrap_or_default(),
            max_acceleration_mps2: given[3].1.unwrap_or_default(),
        };
        let mut issues = Vec::new();
        rig_core::config::Validate::validate(&limits, "", &mut issues);
        if let Some(issue) = issues.first() {
            return Err(SignalCliError::Limits(format!(
                "{}: {}",
                issue.field, issue.message
            )));
        }
        Ok(Some(limits))
    }
}

/// `rigd signal` as a command: [`run`] on the process's stdout, its error on stderr, the exit code.
pub fn main(args: &SignalArgs) -> std::process::ExitCode {
    match run(args, &mut rig_core::stdout::stdout()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rigd signal: {e}");
            std::process::ExitCode::from(crate::cli::exit::of_signal_error(&e))
        }
    }
}

/// `rigd signal --json`: the CSV written, the limits check (when limits are given) and the
/// figures (always). Read and written by this type (docs/cli-json.md); fields are only ever added.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignalReport {
    /// The CSV written (`--out`).
    pub csv: Option<PathBuf>,
    /// The check against the actuator limits given (all four limits).
    pub feasibility: Option<Feasibility>,
    /// The signal's figures (`--stats`; always with `--json`).
    pub stats: Option<SignalFigures>,
}

/// The signal's envelope against the actuator's limits, in [`SignalReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Feasibility {
    /// Lowest displacement, m.
    pub min_displacement_m: f64,
    /// Highest displacement, m.
    pub max_displacement_m: f64,
    /// The stroke's retracted end relative to home, m.
    pub retract_m: f64,
    /// The stroke's extended end relative to home, m.
    pub extend_m: f64,
    /// Peak absolute velocity, m/s.
    pub peak_velocity_mps: f64,
    /// The actuator's velocity limit, m/s.
    pub max_velocity_mps: f64,
    /// Peak absolute acceleration, m/s^2.
    pub peak_acceleration_mps2: f64,
    /// The actuator's acceleration limit, m/s^2.
    pub max_acceleration_mps2: f64,
}

/// A signal's figures, in [`SignalReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignalFigures {
    /// The excitation kind (`step`, `sine`, `road`, `sweep`, `replay`).
    pub kind: String,
    /// Their rate, Hz.
    pub rate_hz: f64,
    /// The signal's length, s.
    pub duration_s: f64,
    /// The figures themselves (their fields at this level: `samples`, `rms_displacement_m`,
    /// `peak_displacement_m`, `min_displacement_m`, `max_displacement_m`, `peak_velocity_mps`,
    /// `peak_acceleration_mps2`).
    #[serde(flatten)]
    pub figures: SignalStats,
    /// For a road: its class and the ISO 8608 fit of the profile as synthesised.
    pub road: Option<RoadFigures>,
}

/// A road profile's ISO 8608 fit, in [`SignalFigures`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoadFigures {
    /// The class the spec asks for, `A` to `H`.
    pub class: RoadClass,
    /// The seed of its random phases.
    pub seed: u64,
    /// The class's mean Gd(n0), m^3.
    pub class_gd_n0_m3: f64,
    /// Gd(n0) fitted to the profile, m^3.
    pub fitted_gd_n0_m3: f64,
    /// The class the fitted Gd(n0) falls in; `None` outside classes A to H.
    pub fitted_class: Option<RoadClass>,
    /// PSD bins the fit is over.
    pub bins: usize,
    /// The fit's band, cycles/m.
    pub fitted_from_cycles_per_m: f64,
    /// See `fitted_from_cycles_per_m`.
    pub fitted_to_cycles_per_m: f64,
}

/// Runs `rigd signal`; the figures and the check's verdict go to `report`.
pub fn run(args: &SignalArgs, report: &mut dyn Write) -> Result<(), SignalCliError> {
    let limits = args.limits()?;
    if args.out.is_none() && !args.stats && limits.is_none() && !args.json {
        return Err(SignalCliError::NothingToDo);
    }
    let spec = args.spec()?;
    let ctx = BuildContext {
        seed: 0,
        rate_hz: args.rate_hz,
        base_dir: PathBuf::from("."),
    };
    let signal = spec.build(&ctx)?;
    let count = (signal.duration_s() * args.rate_hz).floor() + 1.0;
    let samples = rig_core::limits::SIGNAL_SAMPLES;
    if !samples.contains(count) {
        return Err(SignalCliError::Options(format!(
            "{} s at {} Hz: {}",
            signal.duration_s(),
            args.rate_hz,
            samples.refusal(count)
        )));
    }
    let feasibility = match limits {
        Some(limits) => {
            let envelope = check_feasibility(&signal, &limits, args.rate_hz)
                .map_err(SignalCliError::Infeasible)?;
            Some(Feasibility {
                min_displacement_m: envelope.min_displacement_m.value,
                max_displacement_m: envelope.max_displacement_m.value,
                retract_m: limits.retract_m(),
                extend_m: limits.extend_m(),
                peak_velocity_mps: envelope.peak_velocity_mps.value.abs(),
                max_velocity_mps: limits.max_velocity_mps,
                peak_acceleration_mps2: envelope.peak_acceleration_mps2.value.abs(),
                max_acceleration_mps2: limits.max_acceleration_mps2,
            })
        }
        None => None,
    };
    let samples = sample(&signal, args.rate_hz);
    check_finite(&samples)?;
    if let Some(path) = &args.out {
        write_csv(path, &samples).map_err(|source| SignalCliError::Write {
            path: path.clone(),
            source,
        })?;
    }
    let stats = if args.stats || args.json {
        Some(figures(&spec, &signal, &samples).map_err(SignalCliError::Fit)?)
    } else {
        None
    };
    let result = SignalReport {
        csv: args.out.clone(),
        feasibility,
        stats,
    };
    let text = if args.json {
        crate::cli::json::document(&result)
    } else {
        let mut text = result
            .feasibility
            .as_ref()
            .map(feasibility_text)
            .unwrap_or_default();
        if args.stats {
            text.push_str(&result.stats.as_ref().map(stats_text).unwrap_or_default());
        }
        text
    };
    report
        .write_all(text.as_bytes())
        .map_err(|source| SignalCliError::Write {
            path: PathBuf::from("<stdout>"),
            source,
        })
}

/// The first sample that is not finite, as an error: a CSV of NaN would replay as nothing.
fn check_finite(s: &Samples) -> Result<(), SignalCliError> {
    let columns = [
        ("displacement_m", &s.displacement_m),
        ("velocity_mps", &s.velocity_mps),
        ("acceleration_mps2", &s.acceleration_mps2),
    ];
    for k in 0..s.len() {
        for (quantity, column) in columns {
            if !column[k].is_finite() {
                return Err(SignalCliError::NotFinite {
                    t_s: s.t_s[k],
                    quantity,
                    value: column[k],
                });
            }
        }
    }
    Ok(())
}

fn write_csv(path: &Path, s: &Samples) -> io::Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "t_s,displacement_m,velocity_mps,acceleration_mps2")?;
    for k in 0..s.len() {
        // `{}` prints the shortest text that reads back to the same f64.
        writeln!(
            w,
            "{},{},{},{}",
            s.t_s[k], s.displacement_m[k], s.velocity_mps[k], s.acceleration_mps2[k]
        )?;
    }
    w.flush()
}

/// The figures of `samples` of `signal` (and, for a road, the fit of its profile).
fn figures(
    spec: &ExcitationSpec,
    signal: &Excitation,
    samples: &Samples,
) -> Result<SignalFigures, FitError> {
    let road = match signal.road() {
        Some(road) => {
            // Fit the profile as synthesised: fades would lower its PSD.
            let profile = sample(road, samples.rate_hz).displacement_m;
            let spacing_m = road.speed_mps() / samples.rate_hz;
            let fit = fit_road(&profile, spacing_m, road.band())?;
            Some(RoadFigures {
                class: road.class(),
                seed: road.seed(),
                class_gd_n0_m3: road.class().gd_n0_m3(),
                fitted_gd_n0_m3: fit.gd_n0_m3,
                fitted_class: fit.class,
                bins: fit.bins,
                fitted_from_cycles_per_m: fit.fitted_from_cycles_per_m,
                fitted_to_cycles_per_m: fit.fitted_to_cycles_per_m,
            })
        }
        None => None,
    };
    Ok(SignalFigures {
        kind: spec.kind().to_string(),
        rate_hz: samples.rate_hz,
        duration_s: signal.duration_s(),
        figures: SignalStats::of(samples),
        road,
    })
}

/// The limits check's verdict as a line.
fn feasibility_text(f: &Feasibility) -> String {
    format!(
        "feasible: displacement {:+.4}..{:+.4} m within {:+.4}..{:+.4} m, peak velocity \
         {:.3} of {:.3} m/s, peak acceleration {:.2} of {:.2} m/s^2\n",
        f.min_displacement_m,
        f.max_displacement_m,
        f.retract_m,
        f.extend_m,
        f.peak_velocity_mps,
        f.max_velocity_mps,
        f.peak_acceleration_mps2,
        f.max_acceleration_mps2
    )
}

/// The figures as `--stats` prints them.
fn stats_text(st: &SignalFigures) -> String {
    use std::fmt::Write as _;
    let mm = |m: f64| 1000.0 * m;
    let mut out = String::new();
    let _ = writeln!(out, "kind          {}", st.kind);
    let _ = writeln!(
        out,
        "samples       {} at {} Hz ({:.3} s)",
        st.figures.samples, st.rate_hz, st.duration_s
    );
    let _ = writeln!(
        out,
        "displacement  rms {:.3} mm, peak {:.3} mm (min {:.3}, max {:.3} mm)",
        mm(st.figures.rms_displacement_m),
        mm(st.figures.peak_displacement_m),
        mm(st.figures.min_displacement_m),
        mm(st.figures.max_displacement_m)
    );
    let _ = writeln!(
        out,
        "velocity      peak {:.4} m/s",
        st.figures.peak_velocity_mps
    );
    let _ = writeln!(
        out,
        "acceleration  peak {:.3} m/s^2",
        st.figures.peak_acceleration_mps2
    );
    if let Some(road) = &st.road {
        let class = match road.fitted_class {
            Some(c) => {
                let (lo, hi) = c.bounds_m3();
                format!("class {c} ({:.0}e-6..{:.0}e-6 m^3)", lo * 1e6, hi * 1e6)
            }
            None => "outside classes A to H".to_string(),
        };
        let _ = writeln!(
            out,
            "road          class {}, seed {}",
            road.class, road.seed
        );
        let _ = writeln!(
            out,
            "road fit      Gd(n0) = {:.1}e-6 m^3 -> {class}; class {} mean is {:.0}e-6 \
             ({} PSD bins, {:.3}..{:.3} cycles/m)",
            road.fitted_gd_n0_m3 * 1e6,
            road.class,
            road.class_gd_n0_m3 * 1e6,
            road.bins,
            road.fitted_from_cycles_per_m,
            road.fitted_to_cycles_per_m
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(subcommand)]
        command: Command,
    }

    #[derive(Subcommand)]
    enum Command {
        Signal(SignalArgs),
    }

    fn parse(line: &str) -> SignalArgs {
        let Command::Signal(args) = Cli::try_parse_from(line.split_whitespace())
            .unwrap_or_else(|e| panic!("{line}: {e}"))
            .command;
        args
    }

    fn run_to_string(args: &SignalArgs) -> Result<String, SignalCliError> {
        let mut out = Vec::new();
        run(args, &mut out)?;
        Ok(String::from_utf8(out).unwrap())
    }

    #[test]
    fn options_map_to_the_same_spec_as_toml() {
        let args = parse(
            "rigd signal road --class d --speed-mps 3 --duration-s 10 --seed 1 --fade-in-s 0.5",
        );
        let toml_spec: ExcitationSpec = toml::from_str(
            "kind = \"road\"\nclass = \"D\"\nspeed_mps = 3.0\nduration_s = 10.0\nseed = 1\nfade_in_s = 0.5",
        )
        .unwrap();
        assert_eq!(args.spec().unwrap(), toml_spec);
        let step = parse("rigd signal step --height-m -0.05 --stats")
            .spec()
            .unwrap();
        let toml_step: ExcitationSpec =
            toml::from_str("kind = \"step\"\nheight_m = -0.05").unwrap();
        assert_eq!(step, toml_step);
    }

    #[test]
    fn the_issue_s_example_writes_a_class_d_road_and_fits_it() {
        let dir = std::env::temp_dir().join(format!("rigd-signal-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("road.csv");
        let line = format!(
            "rigd signal road --class D --speed-mps 3 --duration-s 10 --seed 1 --rate-hz 1000 \
             --out {} --stats",
            out.display()
        );
        let report = run_to_string(&parse(&line)).unwrap();
        assert!(
            report.contains("samples       10001 at 1000 Hz (10.000 s)"),
            "{report}"
        );
        assert!(
            report.contains("-> class D (512e-6..2048e-6 m^3)"),
            "{report}"
        );
        let csv = std::fs::read_to_string(&out).unwrap();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("t_s,displacement_m,velocity_mps,acceleration_mps2")
        );
        assert_eq!(lines.clone().count(), 10_001);
        // The file replays to the same signal: the CSV round-trips exactly.
        let replayed = ExcitationSpec::Replay(rig_core::excitation::ReplaySpec::new(&out))
            .build(&BuildContext {
                seed: 0,
                rate_hz: 1000.0,
                base_dir: PathBuf::from("."),
            })
            .unwrap();
        let road = parse(&line).spec().unwrap().build(&BuildContext {
            seed: 0,
            rate_hz: 1000.0,
            base_dir: PathBuf::from("."),
        });
        let road = road.unwrap();
        for k in (0..=10_000).step_by(37) {
            let t = k as f64 / 1000.0;
            let (a, b) = (replayed.displacement_m(t), road.displacement_m(t));
            assert!((a - b).abs() < 1e-15, "t = {t}: {a} vs {b}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn limits_check_the_signal_and_refuse_with_the_reason() {
        let ok = run_to_string(&parse(
            "rigd signal sine --amplitude-m 0.05 --frequency-hz 3 --fade-in-s 1 --fade-out-s 1 \
             --stroke-mm 600 --home-mm 300 --max-velocity-mps 1 --max-acceleration-mps2 50",
        ))
        .unwrap();
        assert!(ok.starts_with("feasible: displacement"), "{ok}");
        let err = run_to_string(&parse(
            "rigd signal step --height-m 0.5 --rise-time-s 1 --stroke-mm 600 --home-mm 300 \
             --max-velocity-mps 1 --max-acceleration-mps2 50",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            err.starts_with("the actuator cannot follow this signal: displacement +0.500 m"),
            "{err}"
        );
        let err = run_to_string(&parse(
            "rigd signal sine --amplitude-m 0.05 --frequency-hz 3 --stroke-mm 600",
        ))
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("missing: --home-mm, --max-velocity-mps, --max-acceleration-mps2"),
            "{err}"
        );
    }

    #[test]
    fn bad_options_are_refused_with_what_was_wrong() {
        let err = |line: &str| run_to_string(&parse(line)).unwrap_err().to_string();
        assert!(
            err("rigd signal road --class Z --speed-mps 3 --stats").contains("unknown variant `Z`")
        );
        assert_eq!(
            err("rigd signal step --height-m 0.05 --rise-time-s 0 --stats"),
            "invalid excitation: rise_time_s: must be positive, got 0"
        );
        assert_eq!(
            err("rigd signal step --height-m 0.05 --rate-hz 1e9 --stats"),
            "10 s at 1000000000 Hz: 10000000001 samples: must be 1 to 10000000"
        );
        assert_eq!(
            err("rigd signal step --height-m 0.05"),
            "nothing to do: give --out FILE, --stats, or actuator limits to check against"
        );
        assert!(err("rigd signal sweep --amplitude-m 0.01 --start-frequency-hz 1 --end-frequency-hz 20 --duration-s 5 --law cubic --stats")
            .contains("unknown variant `cubic`"));
        // Issue 15, finding 5: non-finite samples are refused, not written.
        assert_eq!(
            err("rigd signal sine --amplitude-m 1e308 --frequency-hz 10 --stats"),
            "the signal is not finite at t = 0 s (velocity_mps = inf): nothing written; lower \
             the amplitude or the frequency"
        );
    }
}
