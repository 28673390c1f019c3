//! The run's metrics computed at the end from the samples it acquired, through the very
//! functions the report applies to the recording (`series::run_metrics_of`) with the
//! metadata the run records: a preview the operator sees at once, and figures the campaign
//! journals that the report's recomputation from the file must match exactly.

use rig_core::metrics::RunMetrics;

use crate::record::{RunMetadata, SensorSample};
use crate::series::run_metrics_of;

/// The metrics over the excitation window, or why there are none (a gap or an invalid value in
/// the pre-roll or the window, as the report would say of the recording).
pub fn preview(samples: &[SensorSample], metadata: &RunMetadata) -> Result<RunMetrics, String> {
    run_metrics_of(samples, metadata)
        .map(|(_, _, metrics)| metrics)
        .map_err(|e| e.to_string())
}
