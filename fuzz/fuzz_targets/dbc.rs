//! Fuzzes the DBC reader and the checks that resolve a DBC into the wire protocol: any text
//! resolves or gives an error naming the file; it never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rig_core::protocol::Protocol;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Err(e) = Protocol::from_dbc_str("fuzz.dbc", text) {
        assert!(
            e.to_string().contains("fuzz.dbc"),
            "error does not name the file: {e}"
        );
    }
});
