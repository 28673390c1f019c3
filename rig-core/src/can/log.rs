//! Bus logs as text: can-utils' candump `-L` log (`(1700000000.123456) can0 123#DEADBEEF`, what
//! `rigd export --candump`, `candump -L` and python-can's `CanutilsLogWriter` write) and Vector's
//! ASC (what CANoe, can-utils' `log2asc` and python-can's `ASCWriter` write), read into frames
//! and error frames with their times. Pure: text in, [`Log`] or a [`LogError`] naming the line
//! and the field out; the caller reads the file (`input_file`, bounded by
//! [`LOG_MAX_BYTES`](crate::input_file::LOG_MAX_BYTES)).
//!
//! What is read, in both formats: standard and extended ids; error frames (candump: the id with
//! SocketCAN's `CAN_ERR_FLAG`, as candump and `rigd export` write them, the class bits and eight
//! detail bytes; ASC: `ErrorFrame`, which carries no class: it reads as an error frame with no
//! class bits); the direction (candump's optional ` R`/` T` suffix, ASC's `Rx`/`Tx`); the
//! interface or channel. Skipped with a count, never silently: remote frames (a [`CanFrame`] has
//! no RTR bit and rigd's protocol sends none), CAN FD frames (candump `##`, ASC `CANFD`: rigd's
//! bus is classic CAN), and ASC event lines that are not frames (`Start of measurement`, bus
//! statistics). Blank lines, candump `#` comments, ASC `//` comments and header lines are passed
//! over.
//!
//! ASC times: `timestamps absolute` are seconds from the measurement's start, `relative` from the
//! previous event; the `date` line (English names, as CANoe, python-can and log2asc write it, read
//! as UTC: ASC has no time zone) gives the start's wall-clock time, when it parses, and a
//! `Begin Triggerblock` line's date, when it parses, overrides it (python-can dates the file when
//! it is written and the block at its first frame, the time its offsets count from). Times are
//! kept to the nanosecond the text gives (candump writes microseconds).

use super::frame::{CanFrame, MAX_EXTENDED_ID, MAX_STANDARD_ID};
use super::raw::{CAN_EFF_FLAG, CAN_ERR_FLAG, CAN_ERR_MASK};
use super::{BusEvent, ErrorClass, ErrorFrame};

/// A log's text format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// can-utils' candump `-L` log.
    Candump,
    /// Vector ASC.
    Asc,
}

impl LogFormat {
    /// `candump` or `asc`.
    pub fn name(self) -> &'static str {
        match self {
            LogFormat::Candump => "candump",
            LogFormat::Asc => "asc",
        }
    }

    /// The format of `text`, by its first line that is not blank or a comment: a candump line
    /// starts with `(`; anything else is taken as ASC (whose files start with `date`, `base` or
    /// a `//` comment).
    pub fn detect(text: &str) -> LogFormat {
        let first = text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#') && !l.starts_with("//"));
        match first {
            Some(l) if l.starts_with('(') => LogFormat::Candump,
            Some(_) => LogFormat::Asc,
            None => LogFormat::Candump,
        }
    }
}

/// Who sent a frame, as the log says it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogDirection {
    /// Received by the logging node (candump ` R`, ASC `Rx`).
    Rx,
    /// Sent by the logging node (candump ` T`, ASC `Tx`).
    Tx,
}

/// One frame or error frame of a log.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// 1-based line number in the log.
    pub line: usize,
    /// Its time, ns: since the Unix epoch for candump; for ASC the measurement's start (the
    /// `date` line, or the epoch when it does not parse) plus the line's offset.
    pub time_ns: u64,
    /// The interface (candump) or channel number (ASC), as written.
    pub channel: String,
    /// The frame or error frame.
    pub event: BusEvent,
    /// The direction, when the log gives it.
    pub direction: Option<LogDirection>,
}

/// What one line is.
#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    /// A frame or error frame.
    Record(LogRecord),
    /// A line that is not a frame and is passed over (blank, comment, header).
    Nothing,
    /// A line skipped and counted.
    Skipped(Skip),
}

/// Why a line was skipped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Skip {
    /// A remote (RTR) frame.
    Remote,
    /// A CAN FD frame.
    Fd,
    /// An ASC event that is not a frame (`Start of measurement`, statistics, ...).
    OtherEvent,
}

/// A line that is not what its format says, by line and field.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {field}: {reason}")]
pub struct LogError {
    /// 1-based line number.
    pub line: usize,
    /// The field (`timestamp`, `interface`, `id`, `data`, `dlc`, `direction`, `date`, ...).
    pub field: &'static str,
    /// What is wrong, with the text found.
    pub reason: String,
}

/// A log, read.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Log {
    /// The frames and error frames, in the log's order.
    pub records: Vec<LogRecord>,
    /// Remote frames skipped.
    pub skipped_remote: u64,
    /// CAN FD frames skipped.
    pub skipped_fd: u64,
    /// ASC events that are not frames, skipped.
    pub skipped_other: u64,
    /// ASC: the measurement's start from the `date` line, ns since the Unix epoch, when it parsed.
    pub start_unix_ns: Option<u64>,
}

/// Reads a whole log in `format` (or the detected one).
pub fn read_log(text: &str, format: Option<LogFormat>) -> Result<(LogFormat, Log), LogError> {
    let format = format.unwrap_or_else(|| LogFormat::detect(text));
    let mut log = Log::default();
    let mut asc = AscState::default();
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let parsed = match format {
            LogFormat::Candump => parse_candump_line(n, raw)?,
            LogFormat::Asc => asc.parse_line(n, raw)?,
        };
        match parsed {
            Line::Record(r) => log.records.push(r),
            Line::Nothing => {}
            Line::Skipped(Skip::Remote) => log.skipped_remote += 1,
            Line::Skipped(Skip::Fd) => log.skipped_fd += 1,
            Line::Skipped(Skip::OtherEvent) => log.skipped_other += 1,
        }
    }
    log.start_unix_ns = asc.start_unix_ns;
    Ok((format, log))
}

fn err(line: usize, field: &'static str, reason: impl Into<String>) -> LogError {
    LogError {
        line,
        field,
        reason: reason.into(),
    }
}

/// At most this many characters of a bad field are quoted in an error.
fn quote(text: &str) -> String {
    let short: String = text.chars().take(40).collect();
    format!("`{short}`")
}

/// `secs.fraction` (1 to 9 fraction digits, or none) as ns.
fn seconds_ns(line: usize, text: &str) -> Result<u64, LogError> {
    let bad = || {
        err(
            line,
            "timestamp",
            format!("{} is not seconds (digits, a point, digits)", quote(text)),
        )
    };
    let (secs, frac) = text.split_once('.').unwrap_or((text, ""));
    if secs.is_empty()
        || frac.len() > 9
        || !secs.bytes().all(|b| b.is_ascii_digit())
        || !frac.bytes().all(|b| b.is_ascii_digit())
    {
        return Err(bad());
    }
    let secs: u64 = secs.parse().map_err(|_| bad())?;
    let frac_ns: u64 = if frac.is_empty() {
        0
    } else {
        frac.parse::<u64>().map_err(|_| bad())? * 10u64.pow(9 - frac.len() as u32)
    };
    secs.checked_mul(1_000_000_000)
        .and_then(|ns| ns.checked_add(frac_ns))
        .ok_or_else(|| err(line, "timestamp", format!("{} is too large", quote(text))))
}

fn hex_bytes(line: usize, text: &str) -> Result<Vec<u8>, LogError> {
    if !text.len().is_multiple_of(2) || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(err(
            line,
            "data",
            format!("{} is not whole bytes of hex digits", quote(text)),
        ));
    }
    let bytes: Vec<u8> = (0..text.len() / 2)
        .map(|i| u8::from_str_radix(&text[2 * i..2 * i + 2], 16).unwrap_or(0))
        .collect();
    if bytes.len() > 8 {
        return Err(err(
            line,
            "data",
            format!("{} bytes: classic CAN carries at most 8", bytes.len()),
        ));
    }
    Ok(bytes)
}

/// One line of a candump `-L` log: `(secs.usecs) iface id#data [R|T]`, `id#R[len]` for a remote
/// frame, `id##flags data` for CAN FD. `line` is its 1-based number, for errors.
pub fn parse_candump_line(line: usize, text: &str) -> Result<Line, LogError> {
    let text = text.trim();
    if text.is_empty() || text.starts_with('#') {
        return Ok(Line::Nothing);
    }
    let mut fields = text.split_whitespace();
    let stamp = fields.next().unwrap_or_default();
    let Some(stamp) = stamp.strip_prefix('(').and_then(|s| s.strip_suffix(')')) else {
        return Err(err(
            line,
            "timestamp",
            format!("{} is not `(seconds.micros)`", quote(stamp)),
        ));
    };
    let time_ns = seconds_ns(line, stamp)?;
    let channel = fields
        .next()
        .ok_or_else(|| err(line, "interface", "missing"))?
        .to_string();
    let frame = fields.next().ok_or_else(|| err(line, "frame", "missing"))?;
    let direction = match fields.next() {
        None => None,
        Some("R") => Some(LogDirection::Rx),
        Some("T") => Some(LogDirection::Tx),
        Some(other) => {
            return Err(err(
                line,
                "direction",
                format!("{} is neither R nor T", quote(other)),
            ));
        }
    };
    if let Some(extra) = fields.next() {
        return Err(err(
            line,
            "end of line",
            format!("unexpected {}", quote(extra)),
        ));
    }
    let Some((id_text, data)) = frame.split_once('#') else {
        return Err(err(
            line,
            "frame",
            format!("{} has no `#` between id and data", quote(frame)),
        ));
    };
    if data.starts_with('#') {
        return Ok(Line::Skipped(Skip::Fd));
    }
    if !id_text.bytes().all(|b| b.is_ascii_hexdigit()) || id_text.is_empty() || id_text.len() > 8 {
        return Err(err(
            line,
            "id",
            format!("{} is not 3 or 8 hex digits", quote(id_text)),
        ));
    }
    let raw_id = u32::from_str_radix(id_text, 16)
        .map_err(|_| err(line, "id", format!("{} is not hex", quote(id_text))))?;
    if data.starts_with('R') || data.starts_with('r') {
        return Ok(Line::Skipped(Skip::Remote));
    }
    let bytes = hex_bytes(line, data)?;
    let event = if raw_id & CAN_ERR_FLAG != 0 {
        let mut detail = [0u8; 8];
        detail[..bytes.len()].copy_from_slice(&bytes);
        BusEvent::Error(ErrorFrame::new(
            ErrorClass::from_bits(raw_id & CAN_ERR_MASK),
            detail,
        ))
    } else {
        // candump prints 3 digits for a standard id and 8 for an extended one.
        let extended = id_text.len() > 3 || raw_id & CAN_EFF_FLAG != 0;
        let id = raw_id & !CAN_EFF_FLAG;
        let max = if extended {
            MAX_EXTENDED_ID
        } else {
            MAX_STANDARD_ID
        };
        if id > max {
            return Err(err(
                line,
                "id",
                format!(
                    "{id:#x} does not fit in {} bits",
                    if extended { 29 } else { 11 }
                ),
            ));
        }
        let frame =
            CanFrame::new(id, extended, &bytes).map_err(|e| err(line, "frame", e.to_string()))?;
        BusEvent::Frame(frame)
    };
    Ok(Line::Record(LogRecord {
        line,
        time_ns,
        channel,
        event,
        direction,
    }))
}

/// What an ASC file's header has set so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AscState {
    /// `base hex` (the default) or `base dec`: how ids are written.
    pub hex: bool,
    /// `timestamps relative`: each time is from the previous event.
    pub relative: bool,
    /// The last event's offset from the start, ns.
    pub last_ns: u64,
    /// From the `date` line, when it parsed.
    pub start_unix_ns: Option<u64>,
}

impl Default for AscState {
    fn default() -> Self {
        Self {
            hex: true,
            relative: false,
            last_ns: 0,
            start_unix_ns: None,
        }
    }
}

impl AscState {
    /// One line of an ASC file: header lines update the state; a frame line is
    /// `time channel id[x] Rx|Tx d dlc bytes... [more fields]`, `time channel id Rx|Tx r [dlc]`
    /// for a remote frame, `time channel ErrorFrame ...`, `time CANFD ...`.
    pub fn parse_line(&mut self, line: usize, text: &str) -> Result<Line, LogError> {
        let text = text.trim();
        if text.is_empty() || text.starts_with("//") {
            return Ok(Line::Nothing);
        }
        let words: Vec<&str> = text.split_whitespace().collect();
        let first = words[0];
        let lower = first.to_ascii_lowercase();
        match lower.as_str() {
            "date" => {
                self.start_unix_ns = parse_asc_date(&words[1..]);
                return Ok(Line::Nothing);
            }
            "base" => {
                self.hex = match words.get(1).copied() {
                    Some("hex") => true,
                    Some("dec") => false,
                    other => {
                        return Err(err(
                            line,
                            "base",
                            format!("{} is neither hex nor dec", quote(other.unwrap_or(""))),
                        ));
                    }
                };
                if let Some(i) = words.iter().position(|w| *w == "timestamps") {
                    self.relative = match words.get(i + 1).copied() {
                        Some("absolute") => false,
                        Some("relative") => true,
                        other => {
                            return Err(err(
                                line,
                                "timestamps",
                                format!(
                                    "{} is neither absolute nor relative",
                                    quote(other.unwrap_or(""))
                                ),
                            ));
                        }
                    };
                }
                return Ok(Line::Nothing);
            }
            // python-can dates the file when it is written and the trigger block at its first
            // frame, whose time its offsets are from: the block's date wins.
            "begin" => {
                if words
                    .get(1)
                    .is_some_and(|w| w.eq_ignore_ascii_case("triggerblock"))
                    && let Some(start) = parse_asc_date(&words[2..])
                {
                    self.start_unix_ns = Some(start);
                }
                return Ok(Line::Nothing);
            }
            "internal" | "no" | "end" => return Ok(Line::Nothing),
            _ => {}
        }
        if !first.bytes().next().is_some_and(|b| b.is_ascii_digit()) {
            // Header lines of other writers (`// version`, `Begin Triggerblock`) are above; a
            // line that starts with neither a keyword nor a time is not ASC.
            return Err(err(
                line,
                "timestamp",
                format!("{} is neither a time nor a header keyword", quote(first)),
            ));
        }
        let offset = seconds_ns(line, first)?;
        let offset = if self.relative {
            self.last_ns.saturating_add(offset)
        } else {
            offset
        };
        self.last_ns = offset;
        let time_ns = self.start_unix_ns.unwrap_or(0).saturating_add(offset);
        let Some(&channel) = words.get(1) else {
            return Err(err(line, "channel", "missing"));
        };
        if channel.eq_ignore_ascii_case("CANFD") {
            return Ok(Line::Skipped(Skip::Fd));
        }
        if !channel.bytes().all(|b| b.is_ascii_digit()) {
            return Ok(Line::Skipped(Skip::OtherEvent));
        }
        let Some(&id_text) = words.get(2) else {
            return Err(err(line, "id", "missing"));
        };
        if id_text.eq_ignore_ascii_case("ErrorFrame") {
            return Ok(Line::Record(LogRecord {
                line,
                time_ns,
                channel: channel.to_string(),
                event: BusEvent::Error(ErrorFrame::new(ErrorClass::from_bits(0), [0; 8])),
                direction: None,
            }));
        }
        let (digits, extended) = match id_text.strip_suffix(['x', 'X']) {
            Some(d) => (d, true),
            None => (id_text, false),
        };
        let id = if self.hex {
            u32::from_str_radix(digits, 16)
        } else {
            digits.parse()
        };
        let Ok(id) = id else {
            // `1 Statistic: ...`, `1 Status: chip status error active`: an event on the channel.
            return Ok(Line::Skipped(Skip::OtherEvent));
        };
        let direction = match words.get(3).copied() {
            Some(d) if d.eq_ignore_ascii_case("Rx") => Some(LogDirection::Rx),
            Some(d) if d.eq_ignore_ascii_case("Tx") => Some(LogDirection::Tx),
            other => {
                return Err(err(
                    line,
                    "direction",
                    format!("{} is neither Rx nor Tx", quote(other.unwrap_or(""))),
                ));
            }
        };
        match words.get(4).copied() {
            Some("r") | Some("R") => return Ok(Line::Skipped(Skip::Remote)),
            Some("d") | Some("D") => {}
            other => {
                return Err(err(
                    line,
                    "type",
                    format!(
                        "{} is neither d (data) nor r (remote)",
                        quote(other.unwrap_or(""))
                    ),
                ));
            }
        }
        let dlc_text = words.get(5).copied().unwrap_or("");
        let dlc = u8::from_str_radix(dlc_text, 16)
            .ok()
            .filter(|&d| d <= 8)
            .ok_or_else(|| {
                err(
                    line,
                    "dlc",
                    format!("{} is not a length of 0 to 8", quote(dlc_text)),
                )
            })?;
        let mut bytes = Vec::with_capacity(usize::from(dlc));
        for k in 0..usize::from(dlc) {
            let b = words.get(6 + k).copied().unwrap_or("");
            let v = (b.len() <= 2)
                .then(|| u8::from_str_radix(b, 16).ok())
                .flatten()
                .ok_or_else(|| {
                    err(
                        line,
                        "data",
                        format!("byte {} of {dlc}: {} is not a hex byte", k + 1, quote(b)),
                    )
                })?;
            bytes.push(v);
        }
        let frame =
            CanFrame::new(id, extended, &bytes).map_err(|e| err(line, "id", e.to_string()))?;
        Ok(Line::Record(LogRecord {
            line,
            time_ns,
            channel: channel.to_string(),
            event: BusEvent::Frame(frame),
            direction,
        }))
    }
}

/// The `date` line's words after `date`: `Fri Dec 18 04:55:23.123 pm 2026` (python-can, log2asc)
/// or `Fri Dec 18 16:55:23.123 2026` (CANoe), English names, read as UTC. `None` when it does not
/// parse (a localised date, say).
pub fn parse_asc_date(words: &[&str]) -> Option<u64> {
    const MONTHS: [&str; 12] = [
        "jan", "feb", "mar", "apr", "may", "jun", "jul", "aug", "sep", "oct", "nov", "dec",
    ];
    // The weekday is not needed.
    let words = match words.first() {
        Some(w) if w.chars().all(char::is_alphabetic) && words.len() >= 4 => &words[1..],
        _ => words,
    };
    let month_word = words.first()?.to_ascii_lowercase();
    let month = MONTHS.iter().position(|m| month_word.starts_with(m))? as u32 + 1;
    let day: u32 = words.get(1)?.parse().ok()?;
    let clock = *words.get(2)?;
    let (ampm, year) = match words.get(3)?.to_ascii_lowercase().as_str() {
        "am" => (Some(false), words.get(4)?),
        "pm" => (Some(true), words.get(4)?),
        _ => (None, words.get(3)?),
    };
    // Four digits: a log is no older than the epoch, and the day count cannot overflow.
    let year: i64 = year.parse().ok().filter(|y| (1970..=9999).contains(y))?;
    let mut parts = clock.split(':');
    let mut hour: u64 = parts.next()?.parse().ok()?;
    let minute: u64 = parts.next()?.parse().ok()?;
    let sec_text = parts.next()?;
    let (whole, frac) = sec_text.split_once('.').unwrap_or((sec_text, ""));
    let second: u64 = whole.parse().ok()?;
    if frac.len() > 9 || !frac.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let frac_ns: u64 = if frac.is_empty() {
        0
    } else {
        frac.parse::<u64>().ok()? * 10u64.pow(9 - frac.len() as u32)
    };
    match ampm {
        Some(pm) if (1..=12).contains(&hour) => hour = hour % 12 + if pm { 12 } else { 0 },
        Some(_) => return None,
        None => {}
    }
    if !(1..=31).contains(&day) || hour > 23 || minute > 59 || second > 60 {
        return None;
    }
    let days = days_from_civil(year, month, day);
    if days < 0 {
        return None;
    }
    let secs = days as u64 * 86_400 + hour * 3600 + minute * 60 + second;
    secs.checked_mul(1_000_000_000)?.checked_add(frac_ns)
}

/// Days from 1970-01-01 to a proleptic Gregorian date (Howard Hinnant's algorithm).
fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(line: Line) -> LogRecord {
        match line {
            Line::Record(r) => r,
            other => panic!("not a record: {other:?}"),
        }
    }

    #[test]
    fn candump_lines() {
        let r = record(parse_candump_line(1, "(1700000000.123456) can0 123#DEADBEEF").unwrap());
        assert_eq!(r.time_ns, 1_700_000_000_123_456_000);
        assert_eq!(r.channel, "can0");
        assert_eq!(
            r.event,
            BusEvent::Frame(CanFrame::new_standard(0x123, &[0xDE, 0xAD, 0xBE, 0xEF]).unwrap())
        );
        assert_eq!(r.direction, None);
        let r = record(parse_candump_line(2, "(0000000005.000001) vcan0 00123456#0102 T").unwrap());
        assert_eq!(r.time_ns, 5_000_001_000);
        assert_eq!(
            r.event,
            BusEvent::Frame(CanFrame::new_extended(0x12_3456, &[1, 2]).unwrap())
        );
        assert_eq!(r.direction, Some(LogDirection::Tx));
        let r = record(parse_candump_line(3, "(1.5) can0 007# R").unwrap());
        assert_eq!(r.time_ns, 1_500_000_000);
        assert_eq!(r.direction, Some(LogDirection::Rx));
        let r = record(
            parse_candump_line(4, "(1700000000.000000) can0 20000044#0000000000000000").unwrap(),
        );
        let BusEvent::Error(e) = r.event else {
            panic!("not an error frame")
        };
        assert_eq!(e.class().bits(), 0x44);
        assert!(e.is_bus_off());
        assert_eq!(
            parse_candump_line(5, "(1.0) can0 123#R").unwrap(),
            Line::Skipped(Skip::Remote)
        );
        assert_eq!(
            parse_candump_line(6, "(1.0) can0 123##1DEAD").unwrap(),
            Line::Skipped(Skip::Fd)
        );
        assert_eq!(parse_candump_line(7, "  ").unwrap(), Line::Nothing);
        assert_eq!(parse_candump_line(8, "# comment").unwrap(), Line::Nothing);
    }

    #[test]
    fn candump_errors_name_line_and_field() {
        let e = |t: &str| parse_candump_line(9, t).unwrap_err();
        assert_eq!(e("1.0 can0 123#00").field, "timestamp");
        assert_eq!(e("(1.x) can0 123#00").field, "timestamp");
        assert_eq!(e("(1.0)").field, "interface");
        assert_eq!(e("(1.0) can0 123-00").field, "frame");
        assert_eq!(e("(1.0) can0 12G#00").field, "id");
        assert_eq!(e("(1.0) can0 800#00").field, "id");
        assert_eq!(e("(1.0) can0 123#0").field, "data");
        assert_eq!(e("(1.0) can0 123#000102030405060708").field, "data");
        assert_eq!(e("(1.0) can0 123#00 X").field, "direction");
        let err = e("(1.0) can0 123#00 R extra");
        assert_eq!(err.to_string(), "line 9: end of line: unexpected `extra`");
    }

    #[test]
    fn asc_files() {
        let text = "date Fri Dec 18 04:55:23.123 pm 2026\n\
                    base hex  timestamps absolute\n\
                    internal events logged\n\
                    // version 9.0.0\n\
                    Begin Triggerblock Fri Dec 18 04:55:23.123 pm 2026\n\
                    \x20  0.000000 Start of measurement\n\
                    \x20  0.001234 1  123             Rx   d 4 DE AD BE EF\n\
                    \x20  0.002000 2  12345678x       Tx   d 2 01 02  Length = 0 BitCount = 0\n\
                    \x20  0.003000 1  ErrorFrame\n\
                    \x20  0.004000 1  123             Rx   r\n\
                    \x20  0.005000 CANFD   1 Rx        123  1 0 8  8 00 00 00 00 00 00 00 00\n\
                    \x20  0.006000 1  Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%\n\
                    End TriggerBlock\n";
        let (format, log) = read_log(text, None).unwrap();
        assert_eq!(format, LogFormat::Asc);
        let start = 1_797_612_923_123_000_000; // 2026-12-18 16:55:23.123 UTC
        assert_eq!(log.start_unix_ns, Some(start));
        assert_eq!(log.records.len(), 3);
        assert_eq!(log.records[0].time_ns, start + 1_234_000);
        assert_eq!(log.records[0].line, 7);
        assert_eq!(log.records[0].direction, Some(LogDirection::Rx));
        assert_eq!(
            log.records[1].event,
            BusEvent::Frame(CanFrame::new_extended(0x1234_5678, &[1, 2]).unwrap())
        );
        assert_eq!(log.records[1].channel, "2");
        assert!(matches!(log.records[2].event, BusEvent::Error(_)));
        assert_eq!(
            (log.skipped_remote, log.skipped_fd, log.skipped_other),
            (1, 1, 2)
        );
    }

    #[test]
    fn asc_relative_and_decimal() {
        let text = "base dec timestamps relative\n0.5 1 291 Rx d 1 0A\n0.25 1 291 Rx d 0\n";
        let (_, log) = read_log(text, Some(LogFormat::Asc)).unwrap();
        assert_eq!(log.records[0].time_ns, 500_000_000);
        assert_eq!(log.records[1].time_ns, 750_000_000);
        assert_eq!(
            log.records[0].event,
            BusEvent::Frame(CanFrame::new_standard(0x123, &[0x0A]).unwrap())
        );
        assert_eq!(log.start_unix_ns, None);
    }

    #[test]
    fn asc_errors_name_line_and_field() {
        let e = |t: &str| read_log(t, Some(LogFormat::Asc)).unwrap_err();
        assert_eq!(e("base oct").field, "base");
        assert_eq!(e("1.0 1 123 Up d 1 00").field, "direction");
        assert_eq!(e("1.0 1 123 Rx q 1 00").field, "type");
        assert_eq!(e("1.0 1 123 Rx d 9 00").field, "dlc");
        let err = e("\n1.0 1 123 Rx d 2 00");
        assert_eq!(err.line, 2);
        assert_eq!(err.field, "data");
        assert_eq!(e("1.0 1 800 Rx d 0").field, "id");
        assert_eq!(e("hello").field, "timestamp");
    }

    #[test]
    fn dates() {
        let d = |t: &str| parse_asc_date(&t.split_whitespace().collect::<Vec<_>>());
        assert_eq!(d("Thu Jan 1 12:00:00 am 1970"), Some(0));
        assert_eq!(d("Thu Jan 01 00:00:01.5 1970"), Some(1_500_000_000));
        assert_eq!(
            d("Fri Dec 18 04:55:23.123 pm 2026"),
            Some(1_797_612_923_123_000_000)
        );
        assert_eq!(d("Fr Dez 18 16:55:23 2026"), None);
        assert_eq!(d("Fri Dec 18 16:55:23 922337203685477580"), None);
        assert_eq!(d("Fri Dec 18 13:55:23 pm 2026"), None);
    }

    #[test]
    fn detection() {
        assert_eq!(LogFormat::detect("\n(1.0) can0 123#\n"), LogFormat::Candump);
        assert_eq!(LogFormat::detect("date Mon\n"), LogFormat::Asc);
        assert_eq!(
            LogFormat::detect("// x\n   0.1 1 123 Rx d 0\n"),
            LogFormat::Asc
        );
    }
}
