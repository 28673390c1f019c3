//! Fuzzes the recording reader (MCAP, the project's channels and metadata): any bytes give a
//! recording or a read error naming the file; it never panics or allocates without bound.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rigd::record::Recording;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = Recording::from_bytes(data, "fuzz.mcap") {
        assert!(
            e.to_string().contains("fuzz.mcap"),
            "error does not name the file: {e}"
        );
    }
});
