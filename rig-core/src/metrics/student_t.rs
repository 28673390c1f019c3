//! Student's t distribution: tail probability and quantile, for the confidence interval of a mean
//! over a few repeats.
//!
//! The tail is computed from the regularized incomplete beta function,
//! P(T > t) = I_{nu / (nu + t^2)}(nu / 2, 1/2) / 2 (t >= 0), evaluated by its continued fraction
//! (modified Lentz), and the quantile by a bracketed Newton iteration on that tail. The results
//! agree with `scipy.stats.t.ppf` to better than 1e-10 (see `tests/metrics_stats.rs`).

use super::error::{MetricsError, Result, require_positive};

/// ln Gamma(x) for x > 0, Lanczos approximation (g = 7, 9 terms), relative error about 1e-15.
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection keeps the series in its accurate range.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + G + 0.5;
    let series = C[1..]
        .iter()
        .enumerate()
        .fold(C[0], |acc, (i, c)| acc + c / (x + i as f64 + 1.0));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + series.ln()
}

/// Continued fraction for the incomplete beta function (Numerical Recipes' betacf, modified Lentz).
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> Result<f64> {
    const MAX_ITERATIONS: usize = 100_000;
    const EPS: f64 = 1e-16;
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    // Lentz's c and d, kept away from zero; the first d is that of the fraction's first term.
    let tiny_guard = |v: f64| if v.abs() < TINY { TINY } else { v };
    let mut c = 1.0;
    let mut d = 1.0 / tiny_guard(1.0 - qab * x / qap);
    let mut h = d;
    // One Lentz step with the next coefficient: the factor it multiplies h by.
    let mut step = |aa: f64| {
        d = 1.0 / tiny_guard(1.0 + aa * d);
        c = tiny_guard(1.0 + aa / c);
        d * c
    };
    for m in 1..=MAX_ITERATIONS {
        let m = m as f64;
        let m2 = 2.0 * m;
        h *= step(m * (b - m) * x / ((qam + m2) * (a + m2))); // even step
        let delta = step(-(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))); // odd step
        h *= delta;
        if (delta - 1.0).abs() < EPS {
            return Ok(h);
        }
    }
    Err(MetricsError::InvalidParameter {
        what: "incomplete beta argument",
        value: x,
        reason: "the continued fraction did not converge (degrees of freedom too large?)",
    })
}

/// The regularized incomplete beta function I_x(a, b) for a, b > 0 and 0 <= x <= 1.
pub fn regularized_incomplete_beta(a: f64, b: f64, x: f64) -> Result<f64> {
    if !(a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite()) {
        return Err(MetricsError::InvalidParameter {
            what: "incomplete beta shape",
            value: if a > 0.0 && a.is_finite() { b } else { a },
            reason: "shape parameters must be positive and finite",
        });
    }
    if !(0.0..=1.0).contains(&x) {
        return Err(MetricsError::InvalidParameter {
            what: "incomplete beta argument",
            value: x,
            reason: "must lie in 0 ..= 1",
        });
    }
    if x == 0.0 || x == 1.0 {
        return Ok(x);
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    // The continued fraction converges fast for x below the mean a / (a + b) roughly; use the
    // symmetry I_x(a, b) = 1 - I_{1-x}(b, a) above it.
    if x < (a + 1.0) / (a + b + 2.0) {
        Ok(front * beta_continued_fraction(a, b, x)? / a)
    } else {
        Ok(1.0 - front * beta_continued_fraction(b, a, 1.0 - x)? / b)
    }
}

/// Upper tail P(T > t) of Student's t with `degrees_of_freedom`, for t >= 0.
fn upper_tail(t: f64, nu: f64) -> Result<f64> {
    Ok(0.5 * regularized_incomplete_beta(nu / 2.0, 0.5, nu / (nu + t * t))?)
}

/// Probability density of Student's t.
fn density(t: f64, nu: f64) -> f64 {
    let ln_norm =
        ln_gamma((nu + 1.0) / 2.0) - ln_gamma(nu / 2.0) - 0.5 * (nu * std::f64::consts::PI).ln();
    (ln_norm - (nu + 1.0) / 2.0 * (1.0 + t * t / nu).ln()).exp()
}

/// Cumulative distribution P(T <= t) of Student's t with `degrees_of_freedom` (> 0, may be fractional).
pub fn t_cdf(t: f64, degrees_of_freedom: f64) -> Result<f64> {
    require_positive("degrees_of_freedom", degrees_of_freedom)?;
    if t.is_nan() {
        return Err(MetricsError::InvalidParameter {
            what: "t",
            value: t,
            reason: "must be a number",
        });
    }
    let tail = upper_tail(t.abs(), degrees_of_freedom)?;
    Ok(if t >= 0.0 { 1.0 - tail } else { tail })
}

/// The quantile t_p of Student's t with `degrees_of_freedom`: P(T <= t_p) = p, for 0 < p < 1.
/// The two-sided 95 % interval of a mean over n repeats uses `t_quantile(0.975, n - 1)`
/// (2.093 for n = 20).
pub fn t_quantile(p: f64, degrees_of_freedom: f64) -> Result<f64> {
    require_positive("degrees_of_freedom", degrees_of_freedom)?;
    if !(p > 0.0 && p < 1.0) {
        return Err(MetricsError::InvalidParameter {
            what: "probability",
            value: p,
            reason: "must lie strictly between 0 and 1",
        });
    }
    if p == 0.5 {
        return Ok(0.0);
    }
    let nu = degrees_of_freedom;
    // Solve upper_tail(t) = q for t > 0 by symmetry; the tail is monotone decreasing in t.
    let q = if p > 0.5 { 1.0 - p } else { p };
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while upper_tail(hi, nu)? > q {
        lo = hi;
        hi *= 2.0;
        if !hi.is_finite() {
            return Err(MetricsError::InvalidParameter {
                what: "probability",
                value: p,
                reason: "the quantile is too far in the tail to represent",
            });
        }
    }
    let mut t = 0.5 * (lo + hi);
    for _ in 0..200 {
        let f = upper_tail(t, nu)? - q;
        if f > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        // Newton step on the tail (derivative -density), kept inside the bracket, bisection otherwise.
        let newton = t + f / density(t, nu);
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 1e-15 * next.abs().max(1e-300) || hi - lo <= 1e-15 * hi {
            t = next;
            break;
        }
        t = next;
    }
    Ok(if p > 0.5 { t } else { -t })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_matches_factorials_and_root_pi() {
        let mut fact = 1.0_f64;
        for n in 1..20 {
            fact *= n as f64;
            assert!((ln_gamma(n as f64 + 1.0) - fact.ln()).abs() < 1e-12 * fact.ln().max(1.0));
        }
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-14);
    }

    #[test]
    fn incomplete_beta_with_unit_shape_is_a_power() {
        // I_x(a, 1) = x^a.
        for &x in &[0.1, 0.5, 0.9] {
            for &a in &[0.5, 2.0, 7.5] {
                let i = regularized_incomplete_beta(a, 1.0, x).unwrap();
                assert!((i - x.powf(a)).abs() < 1e-13, "a {a} x {x}: {i}");
            }
        }
        assert!(regularized_incomplete_beta(1.0, 1.0, 1.5).is_err());
        assert!(regularized_incomplete_beta(0.0, 1.0, 0.5).is_err());
    }

    #[test]
    fn cdf_inverts_the_quantile() {
        for &nu in &[1.0, 2.5, 7.0, 19.0, 200.0] {
            for &p in &[0.001, 0.1, 0.5, 0.8, 0.975, 0.9999] {
                let t = t_quantile(p, nu).unwrap();
                assert!((t_cdf(t, nu).unwrap() - p).abs() < 1e-13, "nu {nu} p {p}");
            }
        }
    }
}
