//! Cubic spline through samples at strictly increasing, not necessarily uniform, times: the C2
//! interpolant a drive file is read through before it is resampled to the control rate.
//! End conditions "not-a-knot" (the first two and the last two intervals are one cubic each), so
//! the interpolation error is O(h^4) up to the ends; a "natural" spline would force zero
//! acceleration at the ends and be O(h^2) there for a file that starts or ends accelerating.

/// Second derivatives at the knots. `t` strictly increasing, `t.len() == y.len() >= 2`.
fn second_derivatives(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    match n {
        2 => return vec![0.0; 2],
        // Not-a-knot through three points: the parabola, constant second derivative.
        3 => return vec![2.0 * (slope[1] - slope[0]) / (h[0] + h[1]); 3],
        _ => {}
    }
    // Rows i = 1..n-1 of h[i-1] m[i-1] + 2 (h[i-1] + h[i]) m[i] + h[i] m[i+1]
    // = 6 (slope[i] - slope[i-1]), with m[0] and m[n-1] eliminated through the not-a-knot
    // conditions (equal third derivatives across knots 1 and n-2).
    let rows = n - 2;
    let (mut sub, mut diag, mut sup, mut rhs) = (
        vec![0.0; rows],
        vec![0.0; rows],
        vec![0.0; rows],
        vec![0.0; rows],
    );
    for r in 0..rows {
        let i = r + 1;
        sub[r] = h[i - 1];
        diag[r] = 2.0 * (h[i - 1] + h[i]);
        sup[r] = h[i];
        rhs[r] = 6.0 * (slope[i] - slope[i - 1]);
    }
    let (h0, h1) = (h[0], h[1]);
    diag[0] = (h0 + h1) * (h0 + 2.0 * h1) / h1;
    sup[0] = (h1 * h1 - h0 * h0) / h1;
    let (a, b) = (h[n - 3], h[n - 2]);
    diag[rows - 1] = (a + b) * (2.0 * a + b) / a;
    sub[rows - 1] = (a * a - b * b) / a;
    // Thomas algorithm.
    for r in 1..rows {
        let w = sub[r] / diag[r - 1];
        diag[r] -= w * sup[r - 1];
        rhs[r] -= w * rhs[r - 1];
    }
    let mut m = vec![0.0; n];
    m[rows] = rhs[rows - 1] / diag[rows - 1];
    for r in (0..rows - 1).rev() {
        m[r + 1] = (rhs[r] - sup[r] * m[r + 2]) / diag[r];
    }
    m[0] = ((h0 + h1) * m[1] - h0 * m[2]) / h1;
    m[n - 1] = ((a + b) * m[n - 2] - b * m[n - 3]) / a;
    m
}

/// The spline through `(t, y)` evaluated at the sorted times `at` (each within `t[0]..=t[n-1]`):
/// value, first and second derivative at each.
pub(crate) fn resample(t: &[f64], y: &[f64], at: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let m = second_derivatives(t, y);
    let (mut x, mut v, mut a) = (
        Vec::with_capacity(at.len()),
        Vec::with_capacity(at.len()),
        Vec::with_capacity(at.len()),
    );
    let mut i = 0;
    for &s in at {
        // `at` is sorted, so the interval index only moves forward.
        while i + 2 < t.len() && s > t[i + 1] {
            i += 1;
        }
        let h = t[i + 1] - t[i];
        let (p, q) = ((t[i + 1] - s) / h, (s - t[i]) / h);
        x.push(
            p * y[i]
                + q * y[i + 1]
                + ((p * p * p - p) * m[i] + (q * q * q - q) * m[i + 1]) * h * h / 6.0,
        );
        v.push(
            (y[i + 1] - y[i]) / h - (3.0 * p * p - 1.0) / 6.0 * h * m[i]
                + (3.0 * q * q - 1.0) / 6.0 * h * m[i + 1],
        );
        a.push(p * m[i] + q * m[i + 1]);
    }
    (x, v, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_knots_and_is_exact_for_a_line() {
        let t = [0.0, 0.3, 0.5, 1.2, 2.0];
        let y: Vec<f64> = t.iter().map(|t| 1.0 - 2.0 * t).collect();
        let at = [0.0, 0.1, 0.3, 0.9, 2.0];
        let (x, v, a) = resample(&t, &y, &at);
        for (k, s) in at.iter().enumerate() {
            assert!((x[k] - (1.0 - 2.0 * s)).abs() < 1e-12);
            assert!((v[k] + 2.0).abs() < 1e-12);
            assert!(a[k].abs() < 1e-12);
        }
    }

    #[test]
    fn is_exact_for_a_cubic_on_uneven_knots() {
        let p = |t: f64| {
            (
                0.3 - t + 2.0 * t * t - 0.7 * t * t * t,
                -1.0 + 4.0 * t - 2.1 * t * t,
                4.0 - 4.2 * t,
            )
        };
        let t = [0.0, 0.1, 0.35, 0.4, 0.8, 1.3, 1.31, 2.0];
        let y: Vec<f64> = t.iter().map(|&s| p(s).0).collect();
        let at: Vec<f64> = (0..=100).map(|i| 0.02 * i as f64).collect();
        let (x, v, a) = resample(&t, &y, &at);
        for (k, &s) in at.iter().enumerate() {
            let (xe, ve, ae) = p(s);
            assert!(
                (x[k] - xe).abs() < 1e-12 && (v[k] - ve).abs() < 1e-10 && (a[k] - ae).abs() < 1e-9,
                "at {s}"
            );
        }
        // Three points: the parabola through them.
        let (x, _, a) = resample(&[0.0, 1.0, 3.0], &[0.0, 1.0, 9.0], &[2.0]);
        assert!((x[0] - 4.0).abs() < 1e-12 && (a[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn follows_a_smooth_curve_to_fourth_order() {
        let n = 41;
        let t: Vec<f64> = (0..n)
            .map(|i| std::f64::consts::PI * i as f64 / (n - 1) as f64)
            .collect();
        let y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let at: Vec<f64> = (0..1000)
            .map(|i| std::f64::consts::PI * i as f64 / 999.0)
            .collect();
        let (x, v, a) = resample(&t, &y, &at);
        for (k, s) in at.iter().enumerate() {
            assert!((x[k] - s.sin()).abs() < 1e-6, "x at {s}");
            assert!((v[k] - s.cos()).abs() < 2e-4, "v at {s}");
            assert!((a[k] + s.sin()).abs() < 5e-3, "a at {s}");
        }
    }
}
