//! Fuzzes the campaign journal parser (`journal.jsonl`, read at every resume and by the
//! report): any bytes parse (a torn last line is tolerated) or give an error naming the file.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use rigd::campaign::journal;

fuzz_target!(|data: &[u8]| {
    if let Err(e) = journal::parse(data, Path::new("fuzz-journal.jsonl")) {
        assert!(
            e.to_string().contains("fuzz-journal.jsonl"),
            "error does not name the file: {e}"
        );
    }
});
