//! Reading the strut's oil temperature between runs: rigd listens on the bus for the DAQ's
//! `DaqOilTemperature` (sent all the time, at `oil_temperature.period_ms`) and takes the first
//! one. This is how a campaign's rest knows whether the oil has cooled: on the real bench over
//! SocketCAN, on the simulated bench over a virtual bus to the same emulated DAQ (`run::sim`),
//! the same function either way.

use rig_core::can::{Bus, BusEvent};
use rig_core::config::OilTemperatureSensor;
use rig_core::protocol::{Decoded, Protocol};

/// One reading of the oil sensor between runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OilReading {
    /// A valid reading inside the sensor's plausible range, degC.
    Valid(f64),
    /// The DAQ flagged the reading invalid (open wire, no sensor fitted, the emulated bench
    /// without its thermal model), or it lies outside the plausible range: the oil's temperature
    /// is not known.
    Unknown,
}

impl OilReading {
    /// The temperature, degC, when known.
    pub fn oil_c(self) -> Option<f64> {
        match self {
            OilReading::Valid(c) => Some(c),
            OilReading::Unknown => None,
        }
    }
}

/// Waits on `bus` for the next `DaqOilTemperature` and judges it against `sensor`'s plausible
/// range; other frames are passed over. Gives up after the sensor's `timeout_ms` (the time the
/// in-run check also allows without a message): an error naming the wait.
pub async fn read_oil(
    bus: &mut Bus,
    protocol: &Protocol,
    sensor: &OilTemperatureSensor,
) -> Result<OilReading, String> {
    let timeout = std::time::Duration::from_millis(u64::from(sensor.timeout_ms));
    let wait = async {
        loop {
            let received = bus
                .recv()
                .await
                .map_err(|e| format!("the bus failed: {e}"))?;
            let BusEvent::Frame(frame) = received.event else {
                continue;
            };
            if let Ok(Decoded::OilTemperature(o)) = protocol.decode(&frame) {
                return Ok(match o.temperature_c.filter(|c| c.is_finite()) {
                    Some(c) if sensor.plausible_range_c.contains(c) => OilReading::Valid(c),
                    _ => OilReading::Unknown,
                });
            }
        }
    };
    match tokio::time::timeout(timeout, wait).await {
        Ok(result) => result,
        Err(_) => Err(format!(
            "no oil-temperature message (DaqOilTemperature) in {} ms (oil_temperature.timeout_ms)",
            sensor.timeout_ms
        )),
    }
}
