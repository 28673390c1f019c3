//! The config loader fed arbitrary TOML (and arbitrary damage to the bench config) returns a
//! value or an error, never panics, and every error line is `file:line:col: ...`.

use std::path::Path;

use proptest::prelude::*;
use rig_core::config::{ConfigError, Rig, RigConfig, from_toml_str};

const BENCH: &str = include_str!("../../rig-configs/3wpg-3000.toml");

fn dir() -> &'static Path {
    Path::new("../rig-configs")
}

fn check_error_shape(err: &ConfigError) -> Result<(), TestCaseError> {
    if let ConfigError::Invalid(problems) = err {
        prop_assert!(!problems.is_empty());
        for p in problems {
            prop_assert!(p.line >= 1 && p.column >= 1);
            let text = p.to_string();
            prop_assert!(
                text.starts_with(&format!("x.toml:{}:{}: ", p.line, p.column)),
                "{}",
                text
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
        if let Err(e) = from_toml_str::<RigConfig>("x.toml", &text) {
            check_error_shape(&e)?;
        }
        if let Err(e) = Rig::from_str("x.toml", &text, dir()) {
            check_error_shape(&e)?;
        }
    }

    #[test]
    fn toml_like_text_never_panics(text in "([a-z_]{1,8}( ?= ?([0-9.e+-]{1,6}|\"[a-z ]{0,5}\"|\\[[0-9, ]{0,6}\\]|\\{ ?[a-z]{1,3} ?= ?[0-9]{1,2} ?\\}|true))?\n|\\[{1,2}[a-z_.]{1,10}\\]{1,2}\n|#.*\n){0,20}") {
        if let Err(e) = from_toml_str::<RigConfig>("x.toml", &text) {
            check_error_shape(&e)?;
        }
    }

    #[test]
    fn a_damaged_bench_config_never_panics(cut in 0usize..BENCH.len(), len in 0usize..40, insert in "[\\[\\]{}=\"., a-z0-9\n-]{0,6}") {
        let mut text = String::new();
        let start = (0..=cut).rev().find(|&i| BENCH.is_char_boundary(i)).unwrap_or(0);
        let end = (start + len..=BENCH.len()).find(|&i| BENCH.is_char_boundary(i)).unwrap_or(BENCH.len());
        text.push_str(&BENCH[..start]);
        text.push_str(&insert);
        text.push_str(&BENCH[end..]);
        match Rig::from_str("x.toml", &text, dir()) {
            Ok(rig) => prop_assert_eq!(rig.config.sensors.len(), 4),
            Err(e) => check_error_shape(&e)?,
        }
    }

    #[test]
    fn a_number_changed_anywhere_never_panics(which in any::<prop::sample::Index>(), value in prop_oneof![any::<f64>().prop_map(|v| format!("{v:?}")), any::<i64>().prop_map(|v| v.to_string()), Just("nan".to_string()), Just("-inf".to_string())]) {
        // Replace one numeric literal of the bench config.
        let numbers: Vec<(usize, usize)> = regex_lite_numbers(BENCH);
        let (a, b) = numbers[which.index(numbers.len())];
        let text = format!("{}{}{}", &BENCH[..a], value, &BENCH[b..]);
        if let Err(e) = Rig::from_str("x.toml", &text, dir()) {
            check_error_shape(&e)?;
        }
    }
}

/// Byte ranges of the numeric values (after `= ` or `min = `/`max = `) in the text.
fn regex_lite_numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'=' {
            let mut j = i + 1;
            while j < bytes.len() && bytes[j] == b' ' {
                j += 1;
            }
            let start = j;
            while j < bytes.len() && (bytes[j].is_ascii_digit() || b"+-._e".contains(&bytes[j])) {
                j += 1;
            }
            if j > start && bytes[start..j].iter().any(u8::is_ascii_digit) {
                out.push((start, j));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}
