//! The bound of every duration, rate and count a user gives rigd or sim-rig, in one table.
//!
//! Each [`Bound`] is a constant here, and the validation that enforces it uses that constant
//! ([`Bound::check`]), so the numbers exist once. [`TABLE`] lists them all; `docs/limits.md` is
//! [`markdown_table`]'s output, and a test (`rig-core/tests/limits_doc.rs`) fails when the two
//! differ, so the documentation cannot drift from the code.
//!
//! Why the bounds: a value far outside them is a typo or a wrong unit (a heartbeat timeout of
//! 4 000 000 000 ms, a 1e-12 m/s ramp), and each of them either makes a run that never ends, a
//! recording no disk holds, or a check that runs for hours before it answers. Lower bounds keep a
//! value away from zero where a division by it, or a period of it, would do the same.

use std::fmt::Write as _;

use crate::config::Issue;

/// What a bounded value counts or measures, for messages and the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A physical quantity in this unit (`Hz`, `ms`, `m/s`).
    Unit(&'static str),
    /// A count of these things (`repeats`, `runs`).
    Count(&'static str),
}

/// Where a bounded value is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Source {
    /// A rig config (`rig-configs/*.toml`).
    RigConfig,
    /// A campaign plan (`rig-configs/campaigns/*.toml`).
    Plan,
    /// An excitation spec (in a plan, an `--excitation` file, `rigd signal`, `sim-rig`).
    Excitation,
    /// A run as scheduled: checked before it starts (`rigd run`, every campaign run).
    Run,
    /// A file a user names, as it is read.
    InputFile,
    /// A command-line flag.
    Flag,
    /// A campaign journal as rigd writes it.
    Journal,
    /// A suspension file (`rig-configs/suspensions/*.toml`).
    Suspension,
}

impl Source {
    /// The name in the table's first column.
    pub fn name(self) -> &'static str {
        match self {
            Source::RigConfig => "rig config",
            Source::Plan => "campaign plan",
            Source::Excitation => "excitation",
            Source::Run => "run",
            Source::InputFile => "input file",
            Source::Flag => "command line",
            Source::Journal => "campaign journal",
            Source::Suspension => "suspension file",
        }
    }
}

/// The interval a value must lie in: `min` to `max`, `max` included, `min` included unless
/// `min_included` is false ("above 0").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// Where the value is written.
    pub source: Source,
    /// The field, key or flag (several when they share the bound) as the user writes it, keys in
    /// backticks: the table's second column.
    pub field: &'static str,
    /// Least value accepted (see `min_included`).
    pub min: f64,
    /// Whether `min` itself is accepted.
    pub min_included: bool,
    /// Largest value accepted.
    pub max: f64,
    /// What the value measures or counts.
    pub quantity: Quantity,
    /// Why the bound is where it is; other rules the value obeys (relative to other fields).
    pub why: &'static str,
}

impl Bound {
    /// Whether `value` is within the bound (never for NaN).
    pub fn contains(&self, value: f64) -> bool {
        let above_min = if self.min_included {
            value >= self.min
        } else {
            value > self.min
        };
        above_min && value <= self.max
    }

    /// The bound as words: `10 to 10000 Hz`, `above 0 s, at most 1800 s`, `1 to 999`, `at least
    /// 0.01 s` (no upper bound).
    pub fn range_text(&self) -> String {
        let unit = match self.quantity {
            Quantity::Unit(u) => format!(" {u}"),
            Quantity::Count(_) => String::new(),
        };
        if self.max == f64::INFINITY {
            let least = if self.min_included {
                "at least"
            } else {
                "above"
            };
            format!("{least} {}{unit}", self.min)
        } else if self.min_included {
            format!("{} to {}{unit}", self.min, self.max)
        } else {
            format!("above {}{unit}, at most {}{unit}", self.min, self.max)
        }
    }

    /// `value` with its unit or noun: `4000000000 ms`, `1000 repeats`.
    pub fn value_text(&self, value: f64) -> String {
        match self.quantity {
            Quantity::Unit(u) | Quantity::Count(u) => format!("{value} {u}"),
        }
    }

    /// The refusal of `value`: `4000000000 ms: must be 2 to 60000 ms`.
    pub fn refusal(&self, value: f64) -> String {
        format!("{}: must be {}", self.value_text(value), self.range_text())
    }

    /// Pushes an issue at `field` when `value` is outside the bound; returns whether it is
    /// inside.
    pub fn check(&self, issues: &mut Vec<Issue>, field: impl Into<String>, value: f64) -> bool {
        let inside = self.contains(value);
        if !inside {
            issues.push(Issue::new(field, self.refusal(value)));
        }
        inside
    }
}

const fn bound(
    source: Source,
    field: &'static str,
    min: f64,
    max: f64,
    quantity: Quantity,
    why: &'static str,
) -> Bound {
    Bound {
        source,
        field,
        min,
        min_included: true,
        max,
        quantity,
        why,
    }
}

/// A bound that excludes its minimum (durations and rates "above 0").
const fn above(
    source: Source,
    field: &'static str,
    min: f64,
    max: f64,
    quantity: Quantity,
    why: &'static str,
) -> Bound {
    Bound {
        min_included: false,
        ..bound(source, field, min, max, quantity, why)
    }
}

use Quantity::{Count, Unit};
use Source::{Excitation, Flag, InputFile, Journal, Plan, RigConfig, Run, Suspension};

// The rig config.

/// `can.bitrate_bps`.
pub const BITRATE_BPS: Bound = bound(
    RigConfig,
    "`can.bitrate_bps`",
    1.0,
    1_000_000.0,
    Unit("bit/s"),
    "classic CAN's range; the worst-case bus load at it must also stay within 70 %",
);

/// `timing.control_rate_hz`.
pub const CONTROL_RATE_HZ: Bound = bound(
    RigConfig,
    "`timing.control_rate_hz`",
    10.0,
    10_000.0,
    Unit("Hz"),
    "a command and a status per period; a drive file is resampled to it, so it sets a \
     replay's size; the worst-case bus load must stay within 70 %",
);

/// `timing.sample_rate_hz`.
pub const SAMPLE_RATE_HZ: Bound = bound(
    RigConfig,
    "`timing.sample_rate_hz`",
    10.0,
    10_000.0,
    Unit("Hz"),
    "every sample is recorded; the worst-case bus load must stay within 70 %",
);

/// `timing.heartbeat_period_ms` and `timing.daq_status_period_ms`.
pub const STATUS_PERIOD_MS: Bound = bound(
    RigConfig,
    "`timing.heartbeat_period_ms`, `timing.daq_status_period_ms`",
    1.0,
    10_000.0,
    Unit("ms"),
    "a node silent for longer is taken as gone",
);

/// `timing.heartbeat_timeout_ms`.
pub const HEARTBEAT_TIMEOUT_MS: Bound = bound(
    RigConfig,
    "`timing.heartbeat_timeout_ms`",
    2.0,
    60_000.0,
    Unit("ms"),
    "preflight listens this long before every run; more than heartbeat_period_ms",
);

/// `timing.sensor_timeout_ms`.
pub const SENSOR_TIMEOUT_MS: Bound = bound(
    RigConfig,
    "`timing.sensor_timeout_ms`",
    1.0,
    60_000.0,
    Unit("ms"),
    "a sensor silent this long is stale and stops the run; more than a sample period",
);

/// `actuator.max_velocity_mps`.
pub const MAX_VELOCITY_MPS: Bound = above(
    RigConfig,
    "`actuator.max_velocity_mps`",
    0.0,
    10.0,
    Unit("m/s"),
    "far above any servo-hydraulic bench actuator (the 3WPG-3000's is 1 m/s)",
);

/// `actuator.max_acceleration_mps2`.
pub const MAX_ACCELERATION_MPS2: Bound = above(
    RigConfig,
    "`actuator.max_acceleration_mps2`",
    0.0,
    1000.0,
    Unit("m/s^2"),
    "about 100 g, far above any bench actuator (the 3WPG-3000's is 30 m/s^2)",
);

/// `actuator.ramp_velocity_mps`.
pub const RAMP_VELOCITY_MPS: Bound = bound(
    RigConfig,
    "`actuator.ramp_velocity_mps`",
    0.001,
    10.0,
    Unit("m/s"),
    "a ramp to the start position and home lasts distance / velocity: at 1 mm/s the 580 mm \
     travel takes 580 s; at most max_velocity_mps",
);

/// `actuator.command_watchdog_ms`.
pub const COMMAND_WATCHDOG_MS: Bound = bound(
    RigConfig,
    "`actuator.command_watchdog_ms`",
    1.0,
    10_000.0,
    Unit("ms"),
    "the actuator holds a setpoint this long without commands; more than two control periods",
);

/// `actuator.enable_timeout_ms`.
pub const ENABLE_TIMEOUT_MS: Bound = bound(
    RigConfig,
    "`actuator.enable_timeout_ms`",
    1.0,
    60_000.0,
    Unit("ms"),
    "the run's enable phase lasts this long; a servo drive enables within 200 ms; more than \
     two control periods",
);

/// `preflight.min_free_disk_mb`.
pub const MIN_FREE_DISK_MB: Bound = bound(
    RigConfig,
    "`preflight.min_free_disk_mb`",
    1.0,
    1_000_000.0,
    Unit("MB"),
    "kept free after the recording: a run needs its recording's expected size plus this",
);

/// `oil_temperature.period_ms`.
pub const OIL_PERIOD_MS: Bound = bound(
    RigConfig,
    "`oil_temperature.period_ms`",
    10.0,
    10_000.0,
    Unit("ms"),
    "the strut's oil warms over minutes (its cooling time constant is about an hour): faster \
     than 100 Hz only loads the bus, slower than every 10 s misses a hot run; the DBC's \
     GenMsgCycleTime of DaqOilTemperature",
);

/// `oil_temperature.timeout_ms`.
pub const OIL_TIMEOUT_MS: Bound = bound(
    RigConfig,
    "`oil_temperature.timeout_ms`",
    1.0,
    600_000.0,
    Unit("ms"),
    "ten minutes: the oil cannot overheat unseen in less; no oil-temperature message this long \
     is a warning (the over-temperature check is blind); more than `oil_temperature.period_ms`",
);

/// The ends of `oil_temperature.plausible_range_c`.
pub const OIL_SENSOR_C: Bound = bound(
    RigConfig,
    "`oil_temperature.plausible_range_c` (`min`, `max`)",
    -60.0,
    250.0,
    Unit("C"),
    "beyond what a mineral oil sees in a strut (pour point about -30 C, flash point above \
     200 C); the DBC signal carries -327.68 to 327.67 C; detector thresholds lie inside the range",
);

// The test protocol: the rig config's defaults and the plan's values share the bounds.

/// Every excitation's length: `duration_s`, a drive file's length, the defaults.
pub const EXCITATION_S: Bound = above(
    Excitation,
    "`duration_s` (every kind), a drive file's last `t_s`, `campaign.excitation_s`, \
     `test_protocol.excitation_s`",
    0.0,
    1800.0,
    Unit("s"),
    "half an hour; the feasibility check and the recording grow with it (the paper's runs \
     are 10 s)",
);

/// `repeats` of a plan and of the rig config's test protocol.
pub const REPEATS: Bound = bound(
    Plan,
    "`campaign.repeats`, `test_protocol.repeats`",
    1.0,
    999.0,
    Count("repeats"),
    "run folders are numbered run-NN; the paper's protocol repeats 20 times",
);

/// `rest_s` of a plan and of the rig config's test protocol.
pub const REST_S: Bound = bound(
    Plan,
    "`campaign.rest_s`, `test_protocol.rest_s`",
    0.0,
    3600.0,
    Unit("s"),
    "an hour; the paper rests 60 s between runs",
);

/// `campaign.rest_until_oil_c`.
pub const REST_UNTIL_OIL_C: Bound = bound(
    Plan,
    "`campaign.rest_until_oil_c`",
    -40.0,
    150.0,
    Unit("C"),
    "the oil temperatures a mineral hydraulic oil and the thermal model know (as \
     `thermal.initial_temperature_c`); also inside the rig's `oil_temperature.plausible_range_c`, \
     or no reading could ever end the rest",
);

/// `campaign.rest_max_s`.
pub const REST_MAX_S: Bound = bound(
    Plan,
    "`campaign.rest_max_s`",
    0.0,
    43_200.0,
    Unit("s"),
    "twelve hours: a strut that cools with its hour's time constant is at the ambient within \
     five; at least the plan's `rest_s`; past it with the oil still hot, the campaign stops",
);

/// Readings of the oil sensor during a rest that waits for the oil, s between two.
pub const REST_OIL_READING_S: Bound = bound(
    Plan,
    "between two oil readings in a rest (fixed, `campaign::oil_rest`)",
    1.0,
    60.0,
    Unit("s"),
    "the oil cools by a fraction of a kelvin a minute: 10 s shows the countdown's temperature \
     fresh and costs the simulated bench a short session each",
);

/// `campaign.max_retries`.
pub const MAX_RETRIES: Bound = bound(
    Plan,
    "`campaign.max_retries`",
    0.0,
    10.0,
    Count("retries"),
    "a run that failed ten times will not pass on the eleventh; at least 1 with on_failure = \
     \"retry\"",
);

/// The number of `[[variants]]` in a plan.
pub const VARIANTS: Bound = bound(
    Plan,
    "`[[variants]]` tables",
    1.0,
    32.0,
    Count("variants"),
    "each variant is a hardware swap the technician confirms",
);

/// The number of `[excitations.<name>]` in a plan.
pub const EXCITATIONS: Bound = bound(
    Plan,
    "`[excitations.<name>]` tables",
    1.0,
    32.0,
    Count("excitations"),
    "each is built and checked against the actuator when the plan is loaded",
);

/// The runs of a plan: variants x excitations x repeats.
pub const CAMPAIGN_RUNS: Bound = bound(
    Plan,
    "runs: variants x excitations x repeats",
    1.0,
    10_000.0,
    Count("runs"),
    "the journal and the report hold every run (the paper's protocol is 80)",
);

/// A road's synthesis grid.
pub const ROAD_GRID_POINTS: Bound = bound(
    Excitation,
    "a road's synthesis grid (`speed_mps` x `duration_s` over the band)",
    1.0,
    (1u64 << 24) as f64,
    Count("points"),
    "about 370 km of ISO-band road; the grid is held in memory",
);

/// Control ticks a drive file is resampled to.
pub const REPLAY_TICKS: Bound = bound(
    Excitation,
    "a replay's control ticks (the drive file's length x the control rate)",
    1.0,
    (1u64 << 22) as f64,
    Count("control ticks"),
    "the resampled file is held in memory (about 100 MB); 1800 s at up to 2.3 kHz",
);

// A run, as scheduled.

/// A run's scheduled length, preflight to the end of the disable phase.
pub const RUN_S: Bound = above(
    Run,
    "its scheduled length: preflight to the end of the disable phase",
    0.0,
    3600.0,
    Unit("s"),
    "an hour; checked before the bus is touched, with each phase's share in the refusal",
);

/// The upper estimate of a run's recording (messages before compression).
pub const RECORDING_MB: Bound = above(
    Run,
    "its recording's expected size (every message, before compression)",
    0.0,
    4000.0,
    Unit("MB"),
    "under the 4 GiB of a recording rigd report reads back; the disk where it goes must hold \
     it plus preflight.min_free_disk_mb",
);

// A recording rigd writes must be one rigd reads back.
const _: () = assert!(RECORDING_MB.max * 1e6 <= RECORDING_FILE_BYTES.max);

// Files a user names.

/// A rig config, plan, suspension file or DBC.
pub const CONFIG_FILE_BYTES: Bound = bound(
    InputFile,
    "rig config, plan, suspension file, DBC, token file",
    0.0,
    crate::input_file::CONFIG_MAX_BYTES as f64,
    Unit("bytes"),
    "4 MiB; the bench's rig config is 6 KB, its DBC 7 KB",
);

/// A drive file.
pub const DRIVE_FILE_BYTES: Bound = bound(
    InputFile,
    "drive file (`t_s,displacement_m` CSV)",
    0.0,
    crate::input_file::DRIVE_FILE_MAX_BYTES as f64,
    Unit("bytes"),
    "64 MiB, about 2.5 million samples",
);

/// A run recording.
pub const RECORDING_FILE_BYTES: Bound = bound(
    InputFile,
    "run recording (`.mcap`)",
    0.0,
    crate::input_file::RECORDING_MAX_BYTES as f64,
    Unit("bytes"),
    "4 GiB; a 10 s run is about 3.4 MB",
);

/// A campaign journal.
pub const JOURNAL_FILE_BYTES: Bound = bound(
    InputFile,
    "campaign journal (`journal.jsonl`)",
    0.0,
    crate::input_file::JOURNAL_MAX_BYTES as f64,
    Unit("bytes"),
    "256 MiB; a line is under 2 KB",
);

/// A bus log read by `rigd import` and `rigd monitor --file`.
pub const LOG_FILE_BYTES: Bound = bound(
    InputFile,
    "bus log (candump `-L`, Vector ASC) for `rigd import`, `rigd monitor --file`",
    0.0,
    crate::input_file::LOG_MAX_BYTES as f64,
    Unit("bytes"),
    "512 MiB; the bench's bus is about 175 kB/s as a candump log (a 10 s run 1.75 MB), so about 50 minutes of bus",
);

// Command-line flags.

/// `rigd signal`: samples written.
pub const SIGNAL_SAMPLES: Bound = bound(
    Flag,
    "`rigd signal`: samples (duration x `--rate-hz`)",
    1.0,
    1e7,
    Count("samples"),
    "about 600 MB of CSV",
);

/// `--duration-s` of the commands that otherwise run until stopped.
pub const OPEN_ENDED_S: Bound = above(
    Flag,
    "`rigd monitor --duration-s`, `sim-rig run --duration-s`",
    0.0,
    604_800.0,
    Unit("s"),
    "a week; without the flag the command runs until Ctrl-C",
);

/// Pause and resume lines one run may add to a campaign journal.
pub const PAUSE_LINES_PER_RUN: Bound = bound(
    Journal,
    "operator pause and resume lines per run",
    0.0,
    8.0,
    Count("lines"),
    "past it, requests are not journaled one by one: the pause in effect is journaled when \
     it takes effect, so a client toggling pause cannot grow the journal without end",
);

// A suspension file's `[thermal]` section.

/// `thermal.ambient_temperature_c`.
pub const AMBIENT_TEMPERATURE_C: Bound = bound(
    Suspension,
    "`thermal.ambient_temperature_c`",
    -40.0,
    60.0,
    Unit("C"),
    "the air a bench stands in, from an unheated hall in winter to a hot day in the sun",
);

/// `thermal.initial_temperature_c`, and the oil's temperature during a run.
pub const OIL_TEMPERATURE_C: Bound = bound(
    Suspension,
    "`thermal.initial_temperature_c`; the oil during a run",
    -40.0,
    150.0,
    Unit("C"),
    "where the viscosity law (ASTM D341) is used for a mineral hydraulic oil: below -40 C a \
     VG 46 oil is near its pour point, above 150 C it oxidises fast and its viscosity (about \
     3 mm^2/s) nears the law's 2 mm^2/s limit; a run whose oil leaves it stops with a model error",
);

/// `thermal.oil_volume_l`.
pub const OIL_VOLUME_L: Bound = above(
    Suspension,
    "`thermal.oil_volume_l`",
    0.0,
    100.0,
    Unit("L"),
    "a strut's oil is litres; 100 L is a whole hydraulic power unit",
);

/// `thermal.oil_specific_heat_j_per_kg_k`.
pub const OIL_SPECIFIC_HEAT_J_PER_KG_K: Bound = bound(
    Suspension,
    "`thermal.oil_specific_heat_j_per_kg_k`",
    1000.0,
    3000.0,
    Unit("J/(kg K)"),
    "mineral and synthetic hydraulic oils are 1.7-2.3 kJ/(kg K); outside 1-3 the unit is wrong",
);

/// `thermal.wall_heat_capacity_j_per_k`.
pub const WALL_HEAT_CAPACITY_J_PER_K: Bound = bound(
    Suspension,
    "`thermal.wall_heat_capacity_j_per_k`",
    0.0,
    1.0e6,
    Unit("J/K"),
    "0 leaves the steel out; 1 MJ/K is two tonnes of steel, no strut",
);

/// `thermal.heat_transfer_coefficient_w_per_m2_k`.
pub const HEAT_TRANSFER_COEFFICIENT_W_PER_M2_K: Bound = bound(
    Suspension,
    "`thermal.heat_transfer_coefficient_w_per_m2_k`",
    0.0,
    1000.0,
    Unit("W/(m^2 K)"),
    "0 is an insulated strut; free convection in air is 2-25, forced air up to a few hundred",
);

/// `thermal.surface_area_m2`.
pub const SURFACE_AREA_M2: Bound = above(
    Suspension,
    "`thermal.surface_area_m2`",
    0.0,
    10.0,
    Unit("m^2"),
    "a strut and its accumulator are a fraction of a square metre",
);

/// `thermal.oil_expansion_per_k`.
pub const OIL_EXPANSION_PER_K: Bound = bound(
    Suspension,
    "`thermal.oil_expansion_per_k`",
    0.0,
    0.002,
    Unit("1/K"),
    "mineral oils expand 6-8e-4 per kelvin; 0 leaves the expansion out",
);

/// `thermal.oil_viscosity_100c_mm2_s`.
pub const OIL_VISCOSITY_100C_MM2_S: Bound = bound(
    Suspension,
    "`thermal.oil_viscosity_100c_mm2_s`",
    2.0,
    1000.0,
    Unit("mm^2/s"),
    "ASTM D341's simple form holds above 2 mm^2/s; it must also be below the 40 C viscosity \
     (`[oil]` dynamic viscosity over density): an oil thins as it warms",
);

/// `thermal.gas_time_constant_s`.
pub const GAS_TIME_CONSTANT_S: Bound = bound(
    Suspension,
    "`thermal.gas_time_constant_s`",
    0.01,
    86_400.0,
    Unit("s"),
    "ten RK4 substeps of 1 ms at least, so that the integration stays stable; a day is an \
     accumulator that never exchanges heat",
);

/// The oil's cooling time constant, heat capacity over `h A` (from the fields above).
pub const COOLING_TIME_CONSTANT_S: Bound = bound(
    Suspension,
    "the oil's cooling time constant (heat capacity over h A)",
    0.01,
    f64::INFINITY,
    Unit("s"),
    "ten RK4 substeps of 1 ms at least, so that the integration stays stable; infinite (h = 0) \
     is an insulated strut",
);

/// Every bound, in the order of the documentation's table.
pub const TABLE: &[&Bound] = &[
    &BITRATE_BPS,
    &CONTROL_RATE_HZ,
    &SAMPLE_RATE_HZ,
    &STATUS_PERIOD_MS,
    &HEARTBEAT_TIMEOUT_MS,
    &SENSOR_TIMEOUT_MS,
    &MAX_VELOCITY_MPS,
    &MAX_ACCELERATION_MPS2,
    &RAMP_VELOCITY_MPS,
    &COMMAND_WATCHDOG_MS,
    &ENABLE_TIMEOUT_MS,
    &MIN_FREE_DISK_MB,
    &OIL_PERIOD_MS,
    &OIL_TIMEOUT_MS,
    &OIL_SENSOR_C,
    &EXCITATION_S,
    &ROAD_GRID_POINTS,
    &REPLAY_TICKS,
    &REPEATS,
    &REST_S,
    &REST_UNTIL_OIL_C,
    &REST_MAX_S,
    &REST_OIL_READING_S,
    &MAX_RETRIES,
    &VARIANTS,
    &EXCITATIONS,
    &CAMPAIGN_RUNS,
    &RUN_S,
    &RECORDING_MB,
    &PAUSE_LINES_PER_RUN,
    &CONFIG_FILE_BYTES,
    &DRIVE_FILE_BYTES,
    &RECORDING_FILE_BYTES,
    &JOURNAL_FILE_BYTES,
    &LOG_FILE_BYTES,
    &SIGNAL_SAMPLES,
    &OPEN_ENDED_S,
    &AMBIENT_TEMPERATURE_C,
    &OIL_TEMPERATURE_C,
    &OIL_VOLUME_L,
    &OIL_SPECIFIC_HEAT_J_PER_KG_K,
    &WALL_HEAT_CAPACITY_J_PER_K,
    &HEAT_TRANSFER_COEFFICIENT_W_PER_M2_K,
    &SURFACE_AREA_M2,
    &OIL_EXPANSION_PER_K,
    &OIL_VISCOSITY_100C_MM2_S,
    &GAS_TIME_CONSTANT_S,
    &COOLING_TIME_CONSTANT_S,
];

/// The table of `docs/limits.md`: one row per bound of [`TABLE`].
pub fn markdown_table() -> String {
    let mut out = String::from("| where | what | bound | why |\n|---|---|---|---|\n");
    for b in TABLE {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            b.source.name(),
            b.field,
            b.range_text(),
            b.why
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_includes_its_ends_unless_it_says_above() {
        assert!(CONTROL_RATE_HZ.contains(10.0) && CONTROL_RATE_HZ.contains(10_000.0));
        assert!(!CONTROL_RATE_HZ.contains(9.99) && !CONTROL_RATE_HZ.contains(10_000.5));
        assert!(!CONTROL_RATE_HZ.contains(f64::NAN));
        assert!(!EXCITATION_S.contains(0.0) && EXCITATION_S.contains(1800.0));
        assert_eq!(
            HEARTBEAT_TIMEOUT_MS.refusal(4e9),
            "4000000000 ms: must be 2 to 60000 ms"
        );
        assert_eq!(
            EXCITATION_S.refusal(1e7),
            "10000000 s: must be above 0 s, at most 1800 s"
        );
        assert_eq!(REPEATS.refusal(1000.0), "1000 repeats: must be 1 to 999");
    }
}
