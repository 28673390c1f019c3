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

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::time::Duration;

    use rig_core::can::{VirtualBus, VirtualBusConfig};
    use rig_core::config::Rig;
    use rig_core::protocol::{Heartbeat, NodeState, OilTemperature};

    use super::*;

    /// The DAQ's side: after `delay_ms`, a heartbeat (passed over) and then the oil message.
    async fn daq_sends(rig: &Rig, daq: rig_core::can::Bus, delay_ms: u64, oil_c: Option<f64>) {
        tokio::time::sleep(Duration::from_millis(delay_ms)).await;
        let hb = Heartbeat {
            node: rig.config.nodes.daq,
            state: NodeState::Operational,
        };
        daq.send(&hb.encode(&rig.protocol).unwrap()).await.unwrap();
        let oil = OilTemperature {
            temperature_c: oil_c,
        };
        daq.send(&oil.encode(&rig.protocol).unwrap()).await.unwrap();
    }

    async fn reading_after(delay_ms: u64, oil_c: Option<f64>) -> Result<OilReading, String> {
        let rig = Rig::load(Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let vbus = VirtualBus::new(VirtualBusConfig::default());
        let mut rigd = vbus.connect("rigd").unwrap();
        let daq = vbus.connect("daq").unwrap();
        let sensor = rig.config.oil_temperature.clone().unwrap();
        let protocol = rig.protocol.clone();
        let sending = daq_sends(&rig, daq, delay_ms, oil_c);
        let (reading, ()) = tokio::join!(read_oil(&mut rigd, &protocol, &sensor), sending);
        reading
    }

    #[tokio::test(start_paused = true)]
    async fn the_next_oil_message_is_the_reading() {
        assert_eq!(
            reading_after(50, Some(41.25)).await,
            Ok(OilReading::Valid(41.25))
        );
        // Flagged invalid by the DAQ, or outside the plausible -30..150 C: not known.
        assert_eq!(reading_after(50, None).await, Ok(OilReading::Unknown));
        assert_eq!(
            reading_after(50, Some(-35.0)).await,
            Ok(OilReading::Unknown)
        );
        assert_eq!(OilReading::Unknown.oil_c(), None);
    }

    #[tokio::test(start_paused = true)]
    async fn no_oil_message_within_the_sensors_timeout_is_an_error() {
        // The shipped sensor's timeout is 1000 ms.
        let e = reading_after(1500, Some(41.0)).await.unwrap_err();
        assert!(
            e.contains("1000 ms") && e.contains("DaqOilTemperature"),
            "{e}"
        );
    }
}
