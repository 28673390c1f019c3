//! The rest that waits for the oil, as a pure decision: given the rest's shortest and latest
//! ends, the plan's `rest_until_oil_c` and the oil's last reading, what the runner does next
//! (read again later, let the run start, or stop the campaign). The runner (`runner`) reads the
//! oil through its executor and sleeps; nothing here knows about the bus or the clock.
//!
//! The rules (`docs/design.md`, "Rests that wait for the oil"):
//! - The rest lasts at least until `min_until` (the plan's `rest_s` after the last run), and
//!   until a reading below `rest_until_oil_c` (strictly: a run does not start at the limit).
//! - An unknown reading (the sensor flagged invalid, implausible, or no message) is not a cool
//!   one: a run does not start on a temperature nobody knows.
//! - At `max_until` (the rest's start plus `rest_max_s`) with the oil still hot or unknown, the
//!   campaign stops with the reason journaled; `rigd campaign resume` continues once the bench
//!   is looked at (a stop, not a pause: an unattended bench that does not cool has a fault,
//!   a cooling fan or the ambient, that waiting longer does not mend).
//! - Between the ends the oil is read every [`READING_EVERY_S`], and at `min_until` itself, so
//!   that a rest whose oil is already cool lasts exactly `rest_s`.

use rig_core::limits;

/// Seconds between two oil readings in a rest (within [`limits::REST_OIL_READING_S`]).
pub const READING_EVERY_S: f64 = 10.0;

const _: () = assert!(
    READING_EVERY_S >= limits::REST_OIL_READING_S.min
        && READING_EVERY_S <= limits::REST_OIL_READING_S.max
);

/// One rest that waits for the oil, on the campaign clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OilRest {
    /// The rest's shortest end, ns.
    pub min_until_ns: u64,
    /// The rest's latest end, ns.
    pub max_until_ns: u64,
    /// The plan's `rest_until_oil_c`: a run starts only with the oil below it, degC.
    pub limit_c: f64,
}

/// What the runner does next in the rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RestStep {
    /// Sleep until this time (campaign clock, ns), then read the oil again.
    ReadAt(u64),
    /// The rest is over: the run may start.
    Done,
    /// The latest end has come with the oil hot (or unknown): stop the campaign.
    TooHot,
}

impl OilRest {
    /// Whether `oil_c` lets a run start.
    pub fn is_cool(&self, oil_c: Option<f64>) -> bool {
        oil_c.is_some_and(|c| c < self.limit_c)
    }

    /// The next step at `now_ns` with the last reading `oil_c` (taken now).
    pub fn next(&self, now_ns: u64, oil_c: Option<f64>) -> RestStep {
        if now_ns >= self.min_until_ns && self.is_cool(oil_c) {
            return RestStep::Done;
        }
        if now_ns >= self.max_until_ns {
            return RestStep::TooHot;
        }
        let every_ns = super::resume::secs_to_ns(READING_EVERY_S);
        let mut at = now_ns.saturating_add(every_ns).min(self.max_until_ns);
        if now_ns < self.min_until_ns {
            at = at.min(self.min_until_ns);
        }
        RestStep::ReadAt(at)
    }

    /// Why the campaign stops at the latest end, for the journal and the technician.
    pub fn too_hot_reason(&self, oil_c: Option<f64>, rest_max_s: f64, why_unknown: &str) -> String {
        let oil = match oil_c {
            Some(c) => format!("the oil reads {c:.2} C"),
            None if why_unknown.is_empty() => "the oil temperature is unknown".to_string(),
            None => format!("the oil temperature is unknown ({why_unknown})"),
        };
        format!(
            "{oil} after the longest rest (rest_max_s = {rest_max_s} s), not below \
             rest_until_oil_c = {} C: a run does not start hot; look at the bench's cooling, \
             then `rigd campaign resume` continues",
            self.limit_c
        )
    }
}

/// The time a rest that waits for the oil is expected to take, s, for the campaign's ETA: the
/// mean of the rests taken so far in this process (`taken_s`), at least `rest_s` and at most
/// `rest_max_s`; `rest_s` before the first.
pub fn expected_rest_s(taken_s: &[f64], rest_s: f64, rest_max_s: f64) -> f64 {
    if taken_s.is_empty() {
        return rest_s;
    }
    let mean = taken_s.iter().sum::<f64>() / taken_s.len() as f64;
    mean.clamp(rest_s, rest_max_s.max(rest_s))
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    fn rest() -> OilRest {
        OilRest {
            min_until_ns: 60 * S,
            max_until_ns: 600 * S,
            limit_c: 40.0,
        }
    }

    #[test]
    fn a_cool_oil_ends_the_rest_at_rest_s_exactly() {
        let r = rest();
        // Cool from the start: read again at min_until, not later, and done there.
        assert_eq!(r.next(0, Some(30.0)), RestStep::ReadAt(10 * S));
        assert_eq!(r.next(55 * S, Some(30.0)), RestStep::ReadAt(60 * S));
        assert_eq!(r.next(60 * S, Some(30.0)), RestStep::Done);
    }

    #[test]
    fn a_hot_or_unknown_oil_keeps_the_rest_going_then_stops_it() {
        let r = rest();
        assert_eq!(r.next(60 * S, Some(40.0)), RestStep::ReadAt(70 * S));
        assert_eq!(r.next(60 * S, None), RestStep::ReadAt(70 * S));
        assert_eq!(r.next(595 * S, Some(41.0)), RestStep::ReadAt(600 * S));
        assert_eq!(r.next(600 * S, Some(41.0)), RestStep::TooHot);
        assert_eq!(r.next(600 * S, None), RestStep::TooHot);
        // Cool at the very end still lets the run go.
        assert_eq!(r.next(600 * S, Some(39.99)), RestStep::Done);
        let why = r.too_hot_reason(Some(41.0), 540.0, "");
        assert!(
            why.contains("41.00 C") && why.contains("rest_max_s = 540 s"),
            "{why}"
        );
    }

    #[test]
    fn the_eta_counts_the_rests_taken() {
        assert_eq!(expected_rest_s(&[], 60.0, 600.0), 60.0);
        assert_eq!(expected_rest_s(&[100.0, 200.0], 60.0, 600.0), 150.0);
        assert_eq!(expected_rest_s(&[10.0], 60.0, 600.0), 60.0);
        assert_eq!(expected_rest_s(&[900.0], 60.0, 600.0), 600.0);
    }
}
