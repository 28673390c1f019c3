//! The ZDT test problems (Zitzler, Deb & Thiele 2000) used in the paper's section 4.1: ZDT1, ZDT2,
//! ZDT3 and ZDT6 as [`Problem`]s, and a dense sampling of each analytic Pareto front for the IGD
//! indicator.
//!
//! On every front `g = 1` (ZDT1-3: `x2..xn = 0`; ZDT6: the same), so the fronts are curves in
//! `(f1, f2)`:
//! - ZDT1: `f2 = 1 - sqrt(f1)`, `f1` in `[0, 1]` (convex);
//! - ZDT2: `f2 = 1 - f1^2`, `f1` in `[0, 1]` (concave);
//! - ZDT3: the non-dominated part of `f2 = 1 - sqrt(f1) - f1 sin(10 pi f1)`: five disjoint pieces,
//!   computed here from the curve itself (local minima and the crossings of the running minimum),
//!   not copied from a table;
//! - ZDT6: `f2 = 1 - f1^2`, `f1` in `[f1_min, 1]`, with `f1_min` the minimum of
//!   `1 - exp(-4 x1) sin^6(6 pi x1)`, at `x1 = atan(9 pi) / (6 pi)`.

use std::f64::consts::PI;

use crate::problem::{Bounds, Evaluation, Problem};

/// Which ZDT function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ZdtFunction {
    /// Convex front.
    Zdt1,
    /// Concave front.
    Zdt2,
    /// Disconnected front.
    Zdt3,
    /// Non-uniform density, concave front.
    Zdt6,
}

impl ZdtFunction {
    /// The four, in the paper's order.
    pub const ALL: [Self; 4] = [Self::Zdt1, Self::Zdt2, Self::Zdt3, Self::Zdt6];

    /// Lower-case name: `zdt1`, ...
    pub fn name(self) -> &'static str {
        match self {
            Self::Zdt1 => "zdt1",
            Self::Zdt2 => "zdt2",
            Self::Zdt3 => "zdt3",
            Self::Zdt6 => "zdt6",
        }
    }

    /// The usual number of decision variables: 30 for ZDT1-3, 10 for ZDT6.
    pub fn standard_variable_count(self) -> usize {
        match self {
            Self::Zdt6 => 10,
            _ => 30,
        }
    }

    /// `(f1, f2)` of a point in `[0, 1]^n`, `n >= 2`.
    pub fn objectives(self, x: &[f64]) -> [f64; 2] {
        let n = x.len();
        let tail_mean = x[1..].iter().sum::<f64>() / (n - 1) as f64;
        match self {
            Self::Zdt1 | Self::Zdt2 | Self::Zdt3 => {
                let f1 = x[0];
                let g = 1.0 + 9.0 * tail_mean;
                let r = f1 / g;
                let h = match self {
                    Self::Zdt1 => 1.0 - r.sqrt(),
                    Self::Zdt2 => 1.0 - r * r,
                    _ => 1.0 - r.sqrt() - r * (10.0 * PI * f1).sin(),
                };
                [f1, g * h]
            }
            Self::Zdt6 => {
                let f1 = 1.0 - (-4.0 * x[0]).exp() * (6.0 * PI * x[0]).sin().powi(6);
                let g = 1.0 + 9.0 * tail_mean.powf(0.25);
                let r = f1 / g;
                [f1, g * (1.0 - r * r)]
            }
        }
    }

    /// `f2` on the front (`g = 1`) as a function of `f1` (ZDT3: the whole curve, dominated
    /// parts included).
    pub fn front_curve(self, f1: f64) -> f64 {
        match self {
            Self::Zdt1 => 1.0 - f1.sqrt(),
            Self::Zdt2 | Self::Zdt6 => 1.0 - f1 * f1,
            Self::Zdt3 => zdt3_curve(f1),
        }
    }

    /// The `f1` intervals the Pareto front covers, ascending.
    pub fn front_segments(self) -> Vec<(f64, f64)> {
        match self {
            Self::Zdt1 | Self::Zdt2 => vec![(0.0, 1.0)],
            Self::Zdt3 => zdt3_segments(),
            Self::Zdt6 => vec![(zdt6_f1_min(), 1.0)],
        }
    }

    /// `points` (at least 2 per segment) points of the true front, evenly spaced in `f1` over
    /// its segments, each segment's ends included; ascending in `f1`.
    pub fn true_front(self, points: usize) -> Vec<[f64; 2]> {
        let segments = self.front_segments();
        let counts = apportion(points.max(2 * segments.len()), &segments);
        let mut front = Vec::with_capacity(points);
        for (&(a, b), &count) in segments.iter().zip(&counts) {
            for k in 0..count {
                let f1 = a + (b - a) * k as f64 / (count - 1) as f64;
                front.push([f1, self.front_curve(f1)]);
            }
        }
        front
    }
}

/// Splits `total` points among segments in proportion to their lengths (largest remainder, at
/// least 2 each), so the spacing is nearly the same everywhere and the total is exact.
fn apportion(total: usize, segments: &[(f64, f64)]) -> Vec<usize> {
    let spare = total - 2 * segments.len();
    let length: f64 = segments.iter().map(|(a, b)| b - a).sum();
    let shares: Vec<f64> = segments
        .iter()
        .map(|(a, b)| spare as f64 * (b - a) / length)
        .collect();
    let mut counts: Vec<usize> = shares.iter().map(|s| s.floor() as usize).collect();
    let mut left = spare - counts.iter().sum::<usize>();
    let mut by_remainder: Vec<usize> = (0..segments.len()).collect();
    by_remainder.sort_by(|&i, &j| {
        (shares[j] - shares[j].floor()).total_cmp(&(shares[i] - shares[i].floor()))
    });
    for &i in &by_remainder {
        if left == 0 {
            break;
        }
        counts[i] += 1;
        left -= 1;
    }
    counts.iter().map(|c| c + 2).collect()
}

fn zdt3_curve(f1: f64) -> f64 {
    1.0 - f1.sqrt() - f1 * (10.0 * PI * f1).sin()
}

/// Minimum of a unimodal stretch of `f` in `[a, b]` by golden-section search, to ~1e-15.
fn golden_minimum(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        if b - a < 1e-15 {
            break;
        }
        let c = b - ratio * (b - a);
        let d = a + ratio * (b - a);
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// The root of `f(x) = level` in `[a, b]` where `f` decreases through it, by bisection.
fn falling_crossing(f: impl Fn(f64) -> f64, level: f64, mut a: f64, mut b: f64) -> f64 {
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if f(m) > level {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The pieces of the ZDT3 curve no other piece dominates. Each piece after the first is, strictly,
/// half-open: its start has the same `f2` as the previous piece's end (the running minimum) and
/// is weakly dominated by it; the closed interval is returned so a sampling includes the end
/// points, which changes no distance by more than rounding. Along increasing `f1` a point is
/// non-dominated iff its `f2` is below every `f2` to its left, so each piece runs from where the
/// curve falls below the running minimum to the next local minimum that sets a new one.
fn zdt3_segments() -> Vec<(f64, f64)> {
    // Local minima: on a grid fine enough to separate them (the period in f1 is 0.2), then
    // refined. The curve falls from f1 = 0, so 0 starts the first piece.
    const GRID: usize = 20_000;
    let at = |k: usize| k as f64 / GRID as f64;
    let mut minima = Vec::new();
    let mut maxima = Vec::new();
    for k in 1..GRID {
        let (l, c, r) = (
            zdt3_curve(at(k - 1)),
            zdt3_curve(at(k)),
            zdt3_curve(at(k + 1)),
        );
        if c <= l && c < r {
            minima.push(golden_minimum(zdt3_curve, at(k - 1), at(k + 1)));
        } else if c >= l && c > r {
            maxima.push(golden_minimum(|x| -zdt3_curve(x), at(k - 1), at(k + 1)));
        }
    }
    // The box end counts as a minimum if the curve still falls there.
    if zdt3_curve(1.0) < zdt3_curve(at(GRID - 1)) {
        minima.push(1.0);
    }
    let mut segments = Vec::new();
    let mut running_min = f64::INFINITY;
    for &m in &minima {
        let value = zdt3_curve(m);
        if value >= running_min {
            continue;
        }
        let start = if running_min.is_infinite() {
            0.0
        } else {
            // The curve falls from the last maximum before m through the running minimum.
            let peak = maxima
                .iter()
                .copied()
                .filter(|&p| p < m)
                .fold(0.0, f64::max);
            falling_crossing(zdt3_curve, running_min, peak, m)
        };
        segments.push((start, m));
        running_min = value;
    }
    segments
}

/// The smallest `f1` of ZDT6: where `exp(-4 x) sin^6(6 pi x)` peaks, `tan(6 pi x) = 9 pi`
/// (its derivative's zero), first peak.
fn zdt6_f1_min() -> f64 {
    let x = (9.0 * PI).atan() / (6.0 * PI);
    1.0 - (-4.0 * x).exp() * (6.0 * PI * x).sin().powi(6)
}

/// A ZDT function as an optimization problem over `[0, 1]^n`.
#[derive(Debug, Clone)]
pub struct Zdt {
    function: ZdtFunction,
    bounds: Vec<Bounds>,
}

impl Zdt {
    /// With the usual number of variables (30, or 10 for ZDT6).
    pub fn new(function: ZdtFunction) -> Self {
        Self::with_variables(function, function.standard_variable_count())
    }

    /// With `variables` decision variables (at least 2).
    pub fn with_variables(function: ZdtFunction, variables: usize) -> Self {
        assert!(variables >= 2, "a ZDT function needs at least 2 variables");
        Self {
            function,
            bounds: vec![Bounds::new(0.0, 1.0); variables],
        }
    }

    /// Which function.
    pub fn function(&self) -> ZdtFunction {
        self.function
    }
}

impl Problem for Zdt {
    fn bounds(&self) -> &[Bounds] {
        &self.bounds
    }

    fn objective_count(&self) -> usize {
        2
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        Evaluation::feasible(self.function.objectives(x).to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn closed_forms_at_hand_points() {
        let mut x = vec![0.0; 30];
        x[0] = 0.25;
        // g = 1 on the front.
        assert_eq!(ZdtFunction::Zdt1.objectives(&x), [0.25, 0.5]);
        assert_eq!(ZdtFunction::Zdt2.objectives(&x), [0.25, 1.0 - 0.0625]);
        // ZDT3 at f1 = 0.25: sin(2.5 pi) = 1 -> 1 - 0.5 - 0.25.
        assert!(close(ZdtFunction::Zdt3.objectives(&x)[1], 0.25, 1e-15));
        // All tail variables 1: g = 10. ZDT1: f2 = 10 (1 - sqrt(0.025)).
        let x: Vec<f64> = std::iter::once(0.25)
            .chain(std::iter::repeat_n(1.0, 29))
            .collect();
        assert!(close(
            ZdtFunction::Zdt1.objectives(&x)[1],
            10.0 * (1.0 - 0.025f64.sqrt()),
            1e-13
        ));
        assert!(close(
            ZdtFunction::Zdt2.objectives(&x)[1],
            10.0 * (1.0 - 0.025 * 0.025),
            1e-13
        ));
        // ZDT6 at x1 = 1/12: sin(pi/2) = 1, f1 = 1 - exp(-1/3); tail = 1: g = 10.
        let mut x6 = vec![1.0; 10];
        x6[0] = 1.0 / 12.0;
        let f1 = 1.0 - (-1.0f64 / 3.0).exp();
        let [a, b] = ZdtFunction::Zdt6.objectives(&x6);
        assert!(close(a, f1, 1e-15));
        assert!(close(b, 10.0 * (1.0 - (f1 / 10.0).powi(2)), 1e-13));
        // ZDT6 tail 0.0625 everywhere: mean^0.25 = 0.5, g = 5.5.
        x6[1..].fill(0.0625);
        let b = ZdtFunction::Zdt6.objectives(&x6)[1];
        assert!(close(b, 5.5 * (1.0 - (f1 / 5.5).powi(2)), 1e-13));
    }

    #[test]
    fn fronts_lie_on_their_curves_with_g_one() {
        for f in ZdtFunction::ALL {
            let front = f.true_front(1000);
            assert_eq!(front.len(), 1000, "{f:?}");
            for w in front.windows(2) {
                // Equal f2 only where a ZDT3 piece starts at the previous piece's minimum.
                assert!(
                    w[0][0] < w[1][0] && w[0][1] >= w[1][1],
                    "{f:?} not a decreasing front"
                );
            }
            // A decision vector with g = 1 and x1 chosen to hit each front point's f1.
            for p in front.iter().step_by(97) {
                if f == ZdtFunction::Zdt6 {
                    assert!(close(p[1], 1.0 - p[0] * p[0], 1e-15));
                } else {
                    let mut x = vec![0.0; 30];
                    x[0] = p[0];
                    let o = f.objectives(&x);
                    assert!(close(o[0], p[0], 0.0) && close(o[1], p[1], 1e-15), "{f:?}");
                }
            }
        }
    }

    #[test]
    fn zdt6_front_starts_at_the_true_minimum_of_f1() {
        let f1_min = zdt6_f1_min();
        // Brute force over x1.
        let brute = (0..=1_000_000)
            .map(|k| ZdtFunction::Zdt6.objectives(&[k as f64 / 1e6, 0.0])[0])
            .fold(f64::INFINITY, f64::min);
        assert!(
            f1_min <= brute && brute - f1_min < 1e-9,
            "{f1_min} vs {brute}"
        );
        assert!(close(f1_min, 0.280_775_319_1, 1e-9));
    }

    #[test]
    fn zdt3_front_is_the_non_dominated_part_of_its_curve() {
        let segments = ZdtFunction::Zdt3.front_segments();
        // The five pieces of the literature (pymoo's table, 10 digits). pymoo's starts sit up to
        // 5e-8 inside the exact crossing (0.1822287280 here and by scipy's brentq), so starts
        // are compared to 1e-7, ends to 1e-8.
        let expected = [
            (0.0, 0.083_001_534_9),
            (0.182_228_780, 0.257_762_363_4),
            (0.409_313_674_8, 0.453_882_104_1),
            (0.618_396_794_4, 0.652_511_703_8),
            (0.823_331_798_3, 0.851_832_865_4),
        ];
        assert_eq!(segments.len(), 5, "{segments:?}");
        for (s, e) in segments.iter().zip(expected) {
            assert!(
                close(s.0, e.0, 1e-7) && close(s.1, e.1, 1e-8),
                "{s:?} vs {e:?}"
            );
        }
        // Brute force: the non-dominated samples of a fine grid of the curve all fall inside a
        // piece, and every piece's sample is non-dominated.
        let grid: Vec<[f64; 2]> = (0..=200_000)
            .map(|k| k as f64 / 200_000.0)
            .map(|f1| [f1, zdt3_curve(f1)])
            .collect();
        let mut running = f64::INFINITY;
        for p in &grid {
            let non_dominated = p[1] < running;
            running = running.min(p[1]);
            let inside = segments
                .iter()
                .any(|&(a, b)| p[0] >= a - 1e-5 && p[0] <= b + 1e-5);
            let strictly_inside = segments
                .iter()
                .any(|&(a, b)| p[0] > a + 1e-5 && p[0] < b - 1e-5);
            assert!(
                !non_dominated || inside,
                "non-dominated {p:?} outside the pieces"
            );
            assert!(
                !strictly_inside || non_dominated,
                "dominated {p:?} inside a piece"
            );
        }
    }

    #[test]
    fn apportion_is_exact_and_proportional() {
        let counts = apportion(100, &[(0.0, 1.0), (2.0, 2.5), (3.0, 3.5)]);
        assert_eq!(counts.iter().sum::<usize>(), 100);
        assert_eq!(counts, vec![49, 26, 25]);
    }
}
