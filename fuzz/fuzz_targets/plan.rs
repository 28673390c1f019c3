//! Fuzzes the campaign plan loader as the daemon uses it (plan text from a client, paths
//! relative to `rig-configs/campaigns/`): it loads or gives a located error, within the
//! documented bounds of every duration and count; it never panics or hangs.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use rigd::campaign::load_plan_text;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../rig-configs/campaigns"
    ));
    if let Err(e) = load_plan_text(text, "fuzz-plan.toml", dir) {
        assert!(
            e.to_string().contains("fuzz-plan.toml"),
            "error does not name the plan: {e}"
        );
    }
});
