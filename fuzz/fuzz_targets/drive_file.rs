//! Fuzzes the drive-file (CSV) parser: any text gives samples or an error naming the file;
//! what it accepts is finite and strictly increasing in time.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use rig_core::excitation::parse_drive_csv;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_drive_csv(text, Path::new("fuzz-drive.csv")) {
        Ok(samples) => {
            assert!(
                samples
                    .t_s
                    .iter()
                    .chain(&samples.displacement_m)
                    .all(|v| v.is_finite())
            );
            assert!(
                samples.t_s.windows(2).all(|w| w[0] < w[1]),
                "times not increasing"
            );
        }
        Err(e) => {
            assert!(
                e.to_string().contains("fuzz-drive.csv"),
                "error does not name the file: {e}"
            );
        }
    }
});
