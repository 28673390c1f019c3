//! Natural cubic spline through samples at strictly increasing, not necessarily uniform, times:
//! the C2 interpolant a drive file is read through before it is resampled to the control rate.
//! "Natural": zero second derivative at both ends (a drive file starts and ends at rest).

/// Second derivatives at the knots, from the tridiagonal system of a natural spline (Thomas
/// algorithm, O(n)). `t` strictly increasing, `t.len() == y.len() >= 2`.
fn second_derivatives(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // Forward sweep over the interior rows i = 1..n-1:
    // h[i-1] m[i-1] + 2 (h[i-1] + h[i]) m[i] + h[i] m[i+1] = 6 (slope[i] - slope[i-1]).
    let mut diag = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    for i in 1..n - 1 {
        let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        let r = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
        let (mut d, mut b) = (2.0 * (h0 + h1), r);
        if i > 1 {
            let w = h0 / diag[i - 1];
            d -= w * h0;
            b -= w * rhs[i - 1];
        }
        diag[i] = d;
        rhs[i] = b;
    }
    for i in (1..n - 1).rev() {
        let h1 = t[i + 1] - t[i];
        m[i] = (rhs[i] - h1 * m[i + 1]) / diag[i];
    }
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
        x.push(p * y[i] + q * y[i + 1] + ((p * p * p - p) * m[i] + (q * q * q - q) * m[i + 1]) * h * h / 6.0);
        v.push((y[i + 1] - y[i]) / h - (3.0 * p * p - 1.0) / 6.0 * h * m[i] + (3.0 * q * q - 1.0) / 6.0 * h * m[i + 1]);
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
    fn follows_a_smooth_curve_to_fourth_order() {
        // sin on [0, pi] has zero curvature at both ends, like a natural spline.
        let n = 41;
        let t: Vec<f64> = (0..n).map(|i| std::f64::consts::PI * i as f64 / (n - 1) as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let at: Vec<f64> = (0..1000).map(|i| std::f64::consts::PI * i as f64 / 999.0).collect();
        let (x, v, a) = resample(&t, &y, &at);
        for (k, s) in at.iter().enumerate() {
            assert!((x[k] - s.sin()).abs() < 1e-6, "x at {s}");
            assert!((v[k] - s.cos()).abs() < 2e-4, "v at {s}");
            assert!((a[k] + s.sin()).abs() < 5e-3, "a at {s}");
        }
    }
}
