//! Fuzzes the rig config loader: any text either loads as a rig (against the project's DBC,
//! named relative to `rig-configs/`) or gives a located error; it never panics or hangs.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use rig_core::config::Rig;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../rig-configs"));
    if let Err(e) = Rig::from_str("fuzz.toml", text, dir) {
        assert!(
            e.to_string().contains("fuzz.toml"),
            "error does not name the file: {e}"
        );
    }
});
