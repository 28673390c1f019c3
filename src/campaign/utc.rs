//! UTC timestamps as text: RFC 3339 with nanoseconds (`2026-12-13T04:22:34.123456789Z`) for the
//! journal's `t`, and the compact form (`20261213T042234Z`) in campaign folder names.
//!
//! The campaign needs nothing more than these two formats, so they are written here (days from
//! the civil calendar, H. Hinnant's algorithm) rather than pulling in a date library. The parser
//! accepts exactly what [`rfc3339_ns`] writes.

/// Nanoseconds per second.
const NS_PER_S: u64 = 1_000_000_000;

/// `unix_ns` as `YYYY-MM-DDTHH:MM:SS.nnnnnnnnnZ`.
pub fn rfc3339_ns(unix_ns: u64) -> String {
    let (date, secs_of_day, nanos) = split(unix_ns);
    format!(
        "{}T{:02}:{:02}:{:02}.{nanos:09}Z",
        date,
        secs_of_day / 3600,
        secs_of_day / 60 % 60,
        secs_of_day % 60
    )
}

/// `unix_ns` as `YYYYMMDDTHHMMSSZ` (whole seconds), for folder names.
pub fn compact_s(unix_ns: u64) -> String {
    let (date, secs_of_day, _) = split(unix_ns);
    format!(
        "{}T{:02}{:02}{:02}Z",
        date.replace('-', ""),
        secs_of_day / 3600,
        secs_of_day / 60 % 60,
        secs_of_day % 60
    )
}

/// Parses what [`rfc3339_ns`] writes; `None` for anything else.
pub fn parse_rfc3339_ns(text: &str) -> Option<u64> {
    let b = text.as_bytes();
    if b.len() != 30 || b[4] != b'-' || b[7] != b'-' || b[10] != b'T' || b[13] != b':' {
        return None;
    }
    if b[16] != b':' || b[19] != b'.' || b[29] != b'Z' {
        return None;
    }
    let num = |range: std::ops::Range<usize>| -> Option<u64> {
        let s = text.get(range)?;
        if s.bytes().all(|c| c.is_ascii_digit()) {
            s.parse().ok()
        } else {
            None
        }
    };
    let (year, month, day) = (num(0..4)?, num(5..7)?, num(8..10)?);
    let (hour, minute, second) = (num(11..13)?, num(14..16)?, num(17..19)?);
    let nanos = num(20..29)?;
    if !(1..=12).contains(&month) || day < 1 || day > days_in_month(year, month) {
        return None;
    }
    if hour > 23 || minute > 59 || second > 59 || year < 1970 {
        return None;
    }
    let days = days_from_civil(year as i64, month as u32, day as u32);
    let secs = u64::try_from(days).ok()? * 86_400 + hour * 3600 + minute * 60 + second;
    secs.checked_mul(NS_PER_S)?.checked_add(nanos)
}

/// (`YYYY-MM-DD`, seconds into the day, nanoseconds into the second).
fn split(unix_ns: u64) -> (String, u64, u64) {
    let secs = unix_ns / NS_PER_S;
    let nanos = unix_ns % NS_PER_S;
    let days = (secs / 86_400) as i64;
    let (y, m, d) = civil_from_days(days);
    (format!("{y:04}-{m:02}-{d:02}"), secs % 86_400, nanos)
}

fn is_leap(year: u64) -> bool {
    year.is_multiple_of(4) && (!year.is_multiple_of(100) || year.is_multiple_of(400))
}

fn days_in_month(year: u64, month: u64) -> u64 {
    match month {
        2 if is_leap(year) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// Days since 1970-01-01 to (year, month, day), proleptic Gregorian.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

/// (year, month, day) to days since 1970-01-01, proleptic Gregorian.
fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y.rem_euclid(400);
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_instants() {
        assert_eq!(rfc3339_ns(0), "1970-01-01T00:00:00.000000000Z");
        // 2000-02-29 (a leap day of a century leap year) 12:34:56.789 UTC.
        let t = 951_827_696_789_000_000;
        assert_eq!(rfc3339_ns(t), "2000-02-29T12:34:56.789000000Z");
        assert_eq!(compact_s(t), "20000229T123456Z");
        // 2026-12-13T04:22:34Z, from `date -u -d @1797135754`.
        assert_eq!(
            rfc3339_ns(1_797_135_754 * NS_PER_S + 5),
            "2026-12-13T04:22:34.000000005Z"
        );
    }

    #[test]
    fn round_trip_over_the_calendar() {
        // Every day from 1970 to 2200 at a time of day that changes with the day.
        for day in 0..84_000u64 {
            let t = day * 86_400 * NS_PER_S + (day * 7_919_000_000_123) % (86_400 * NS_PER_S);
            let text = rfc3339_ns(t);
            assert_eq!(parse_rfc3339_ns(&text), Some(t), "{text}");
        }
    }

    #[test]
    fn refuses_other_text() {
        for bad in [
            "",
            "2026-12-13T04:22:34Z",
            "2026-12-13 04:22:34.000000000Z",
            "2026-02-30T04:22:34.000000000Z",
            "2025-02-29T00:00:00.000000000Z",
            "2026-13-01T00:00:00.000000000Z",
            "2026-12-13T24:00:00.000000000Z",
            "2026-12-13T04:22:34.00000000+Z",
            "1969-12-31T23:59:59.000000000Z",
        ] {
            assert_eq!(parse_rfc3339_ns(bad), None, "{bad}");
        }
    }
}
