//! Stale channels: when each sensor last delivered a valid value (by receive time, the host's
//! clock, since staleness is about the DAQ falling silent), and which have not for longer than
//! the sensor timeout.

use rig_core::config::SensorRole;

use super::assembler::Acquired;

/// Last valid value of each channel, in [`SensorRole::ALL`] order.
#[derive(Debug, Clone, Default)]
pub struct StaleTracker {
    last_valid_rx_s: [Option<f64>; 4],
}

impl StaleTracker {
    /// Counts the valid values of `sample`.
    pub fn update(&mut self, acquired: &Acquired) {
        for role in SensorRole::ALL {
            if acquired.sample.value(role).is_some() {
                self.last_valid_rx_s[role.index()] = Some(acquired.rx_t_s);
            }
        }
    }

    /// When the channel last had a valid value, on the run time base.
    pub fn last_valid_s(&self, role: SensorRole) -> Option<f64> {
        self.last_valid_rx_s[role.index()]
    }

    /// The channels with no valid value in the `timeout_s` up to `now_s`, with the time since
    /// their last one (`None`: never had one). A channel that never had a value is stale once
    /// `now_s` is past `since_s + timeout_s` (the time acquisition started).
    pub fn stale(
        &self,
        now_s: f64,
        since_s: f64,
        timeout_s: f64,
    ) -> Vec<(SensorRole, Option<f64>)> {
        SensorRole::ALL
            .iter()
            .zip(self.last_valid_rx_s)
            .filter_map(|(role, last)| {
                let reference = last.unwrap_or(since_s);
                // A microsecond of slack: times are sums of f64 seconds, and a reading exactly
                // one timeout old is not stale yet.
                (now_s - reference > timeout_s + 1e-6).then(|| (*role, last.map(|t| now_s - t)))
            })
            .collect()
    }
}
