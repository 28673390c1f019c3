//! Fuzzes the bus-log reader (`rig_core::can::log`: candump `-L` and Vector ASC, as `rigd import`
//! and `rigd monitor --file` read them): any text, in either format or detected, gives frames or
//! an error naming a line of the text and a field; what it accepts is in the text's line order.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rig_core::can::log::{LogFormat, read_log};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let lines = text.lines().count();
    for format in [None, Some(LogFormat::Candump), Some(LogFormat::Asc)] {
        match read_log(text, format) {
            Ok((_, log)) => {
                assert!(
                    log.records.windows(2).all(|w| w[0].line < w[1].line),
                    "records out of line order"
                );
                assert!(log.records.iter().all(|r| r.line >= 1 && r.line <= lines));
            }
            Err(e) => {
                assert!(
                    e.line >= 1 && e.line <= lines,
                    "error names line {} of {lines}",
                    e.line
                );
                assert!(!e.field.is_empty() && !e.reason.is_empty());
            }
        }
    }
});
