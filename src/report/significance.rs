//! Whether the difference between two variants' means is larger than their repeat-to-repeat
//! spread (Welch's unequal-variance t-test on the two groups of repeats), and whether a metric
//! drifts over the run order (the least-squares slope and its t-test). Pure functions.
//!
//! With means m_a, m_b, sample standard deviations s_a, s_b over n_a, n_b repeats:
//! se^2 = s_a^2 / n_a + s_b^2 / n_b, t = (m_a - m_b) / se, and the Welch-Satterthwaite degrees of
//! freedom nu = se^4 / ((s_a^2/n_a)^2 / (n_a - 1) + (s_b^2/n_b)^2 / (n_b - 1)). The two-sided
//! p-value is P(|T_nu| >= |t|) = I_{nu / (nu + t^2)}(nu / 2, 1 / 2), taken straight from the
//! incomplete beta function so that a tiny p is not lost to 1 - cdf. The 95 % interval of the
//! difference is (m_a - m_b) +/- t_{0.975, nu} se. Same definitions as
//! `scipy.stats.ttest_ind(a, b, equal_var=False)` and its `confidence_interval(0.95)` (the unit
//! test holds scipy 1.17's figures for two cases).

use rig_core::metrics::student_t::regularized_incomplete_beta;
use rig_core::metrics::{RepeatStats, t_quantile};
use serde::Serialize;

/// The significance level the report calls a difference "larger than the spread" at.
pub const ALPHA: f64 = 0.05;

/// Welch's t-test of a against b.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WelchTest {
    /// m_a - m_b.
    pub difference: f64,
    /// The standard error of the difference, se.
    pub standard_error: f64,
    /// t = difference / se.
    pub t: f64,
    /// Welch-Satterthwaite degrees of freedom (fractional).
    pub degrees_of_freedom: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// 95 % confidence interval of the difference, `(low, high)`.
    pub ci95: (f64, f64),
}

impl WelchTest {
    /// The difference is larger than the repeat-to-repeat spread: p < [`ALPHA`].
    pub fn significant(&self) -> bool {
        self.p_value < ALPHA
    }
}

/// Why two groups cannot be tested.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum NotTested {
    /// A group has a single run: no spread to compare with.
    #[error("a variant has a single run, so there is no spread to compare the difference with")]
    SingleRun,
    /// Every repeat of both groups gave the same value: no spread at all.
    #[error("every repeat of both variants gave the same value, so there is no spread")]
    NoSpread,
}

/// Welch's test of the means of `a` and `b` (their repeats' statistics).
pub fn welch(a: &RepeatStats, b: &RepeatStats) -> Result<WelchTest, NotTested> {
    let (Some(sa), Some(sb)) = (a.std_dev, b.std_dev) else {
        return Err(NotTested::SingleRun);
    };
    let (na, nb) = (a.n as f64, b.n as f64);
    let (va, vb) = (sa * sa / na, sb * sb / nb);
    let se2 = va + vb;
    if se2 <= 0.0 || !se2.is_finite() {
        return Err(NotTested::NoSpread);
    }
    let se = se2.sqrt();
    let difference = a.mean - b.mean;
    let t = difference / se;
    let nu = se2 * se2 / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
    // I_x(nu/2, 1/2) with x = nu / (nu + t^2) is the two-sided tail; both arguments are in range
    // for nu > 0, so the call only fails on NaN input, which the stats never hold.
    let p_value = regularized_incomplete_beta(nu / 2.0, 0.5, nu / (nu + t * t)).unwrap_or(f64::NAN);
    let half = t_quantile(0.975, nu).unwrap_or(f64::NAN) * se;
    Ok(WelchTest {
        difference,
        standard_error: se,
        t,
        degrees_of_freedom: nu,
        p_value,
        ci95: (difference - half, difference + half),
    })
}

/// A least-squares line through a metric against the run order (drift over the repeats) or
/// against another quantity of each run (the oil temperature at its start).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trend {
    /// The slope, metric units per unit of x (per run, per kelvin).
    pub slope: f64,
    /// Its 95 % confidence interval, Student's t with n - 2 degrees of freedom.
    pub ci95: (f64, f64),
    /// Two-sided p-value of "no drift" (slope 0).
    pub p_value: f64,
}

/// The trend of `points` (x, value); `None` for fewer than 3 points, all at one x, or a
/// perfect line (no residual spread to judge the slope by).
pub fn trend(points: &[(f64, f64)]) -> Option<Trend> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let nf = n as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let residual: f64 = points
        .iter()
        .map(|p| (p.1 - my - slope * (p.0 - mx)).powi(2))
        .sum();
    let nu = nf - 2.0;
    let se = (residual / nu / sxx).sqrt();
    if !(se > 0.0 && se.is_finite()) {
        return None;
    }
    let t = slope / se;
    let p_value = regularized_incomplete_beta(nu / 2.0, 0.5, nu / (nu + t * t)).ok()?;
    let half = t_quantile(0.975, nu).ok()? * se;
    Some(Trend {
        slope,
        ci95: (slope - half, slope + half),
        p_value,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_core::metrics::repeat_stats;

    fn close(got: f64, want: f64, rel: f64) {
        assert!(
            (got - want).abs() <= rel * want.abs(),
            "{got} vs {want} (rel {rel})"
        );
    }

    /// Reference values: scipy 1.17.1, `r = scipy.stats.ttest_ind(a, b, equal_var=False)`,
    /// `r.statistic, r.pvalue, r.df`, `r.confidence_interval(0.95)`.
    #[test]
    fn welch_agrees_with_scipy() {
        let cases: [(&[f64], &[f64], [f64; 5]); 2] = [
            (
                &[0.97, 0.9506, 0.9894, 0.9603, 0.985],
                &[0.8181, 0.8019, 0.81, 0.83, 0.79, 0.805],
                [
                    17.555180938575273,
                    1.2472648171229663e-07,
                    7.931339472458943,
                    0.14059534779000502,
                    0.18319131887666143,
                ],
            ),
            (
                &[1.0, 1.1, 0.9],
                &[1.02, 0.97, 1.08, 0.95],
                [
                    -0.07738232325341544,
                    0.9431769630448479,
                    3.0095922878006096,
                    -0.21026107442509678,
                    0.20026107442509655,
                ],
            ),
        ];
        for (a, b, [t, p, df, low, high]) in cases {
            let w = welch(&repeat_stats(a).unwrap(), &repeat_stats(b).unwrap()).unwrap();
            close(w.t, t, 1e-12);
            close(w.degrees_of_freedom, df, 1e-12);
            close(w.p_value, p, 1e-9);
            close(w.ci95.0, low, 1e-9);
            close(w.ci95.1, high, 1e-9);
        }
    }

    /// Reference: scipy 1.17.1, `scipy.stats.linregress(x, y)` (slope, pvalue) and
    /// `slope -+ scipy.stats.t.ppf(0.975, n - 2) * stderr`.
    #[test]
    fn the_trend_agrees_with_scipy_linregress() {
        let y = [0.97, 0.975, 0.972, 0.98, 0.978, 0.985, 0.981, 0.99];
        let points: Vec<(f64, f64)> = y
            .iter()
            .enumerate()
            .map(|(i, &v)| ((i + 1) as f64, v))
            .collect();
        let t = trend(&points).unwrap();
        close(t.slope, 0.0024642857142857166, 1e-12);
        close(t.p_value, 0.0017742658262387902, 1e-9);
        close(t.ci95.0, 0.001333460028765634, 1e-9);
        close(t.ci95.1, 0.0035951113998057994, 1e-9);
        assert_eq!(trend(&points[..2]), None);
        assert_eq!(trend(&[(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]), None);
    }

    #[test]
    fn a_huge_t_keeps_a_tiny_p_and_groups_without_spread_are_not_tested() {
        let a = repeat_stats(&[1.0, 1.001, 0.999, 1.0005]).unwrap();
        let b = repeat_stats(&[0.5, 0.501, 0.499, 0.5005]).unwrap();
        let w = welch(&a, &b).unwrap();
        assert!(w.p_value > 0.0 && w.p_value < 1e-9, "{}", w.p_value);
        assert!(w.significant());
        let one = repeat_stats(&[1.0]).unwrap();
        assert_eq!(welch(&one, &b), Err(NotTested::SingleRun));
        let flat = repeat_stats(&[2.0, 2.0, 2.0]).unwrap();
        assert_eq!(welch(&flat, &flat), Err(NotTested::NoSpread));
    }
}
