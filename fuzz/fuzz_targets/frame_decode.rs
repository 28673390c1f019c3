//! Fuzzes what a frame from the bus goes through: the raw `struct can_frame` decoder, then the
//! typed decoder and the signal decoder of the project's DBC. Whatever arrives, each gives a
//! value or an error, never a panic; a typed decode succeeds only if the signal decode does.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use rig_core::can::{BusEvent, raw};
use rig_core::protocol::Protocol;

fn protocol() -> &'static Protocol {
    static PROTOCOL: OnceLock<Protocol> = OnceLock::new();
    PROTOCOL.get_or_init(|| {
        let dbc = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../rig-configs/3wpg-3000.dbc"
        ));
        Protocol::load(dbc).expect("the project's DBC loads")
    })
}

fuzz_target!(|data: &[u8]| {
    let mut frame_bytes = [0u8; raw::CAN_MTU];
    let n = data.len().min(raw::CAN_MTU);
    frame_bytes[..n].copy_from_slice(&data[..n]);
    // The fuzzer's bytes as the kernel would hand them over, and also as they are (wrong sizes).
    let _ = raw::decode(data);
    let Ok(BusEvent::Frame(frame)) = raw::decode(&frame_bytes) else {
        return;
    };
    let protocol = protocol();
    let typed = protocol.decode(&frame);
    let signals = protocol.decode_signals(&frame);
    if typed.is_ok() {
        assert!(
            signals.is_ok(),
            "typed decode of {frame:?} passed but signal decode failed"
        );
    }
});
