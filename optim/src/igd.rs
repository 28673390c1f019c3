//! The inverted generational distance of the paper's Eq. 25: the mean, over the points of a
//! sampling of the true Pareto front, of the Euclidean distance from each to the nearest point of
//! the obtained set. Small is good: it needs the obtained set both near the front (convergence)
//! and spread along all of it (distribution). Objectives are used as they are, not normalised
//! (as in the paper and pymoo's `IGD`).

/// IGD of `obtained` against the reference front `reference` (Eq. 25):
/// `sum_i min_j |r_i - a_j| / |reference|`.
///
/// An empty `obtained` set is infinitely far; an empty `reference` gives NaN (no mean exists).
pub fn igd<R: AsRef<[f64]>, A: AsRef<[f64]>>(reference: &[R], obtained: &[A]) -> f64 {
    if reference.is_empty() {
        return f64::NAN;
    }
    if obtained.is_empty() {
        return f64::INFINITY;
    }
    let total: f64 = reference
        .iter()
        .map(|r| {
            obtained
                .iter()
                .map(|a| squared_distance(r.as_ref(), a.as_ref()))
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .sum();
    total / reference.len() as f64
}

fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        // Reference (0,1), (1,0); obtained (0,1) exactly and (1,1): distances 0 and 1 -> 0.5.
        let reference = [[0.0, 1.0], [1.0, 0.0]];
        assert_eq!(igd(&reference, &[[0.0, 1.0], [1.0, 1.0]]), 0.5);
        // One obtained point (0.5, 0.5): both at sqrt(0.5).
        let d = 0.5f64.sqrt();
        assert!((igd(&reference, &[[0.5, 0.5]]) - d).abs() < 1e-15);
        // A 3-4-5 triangle: reference (3,4) and (0,0) against obtained (0,0): (5 + 0) / 2.
        assert_eq!(igd(&[[3.0, 4.0], [0.0, 0.0]], &[[0.0, 0.0]]), 2.5);
    }

    #[test]
    fn the_front_itself_scores_zero_and_extra_points_never_hurt() {
        let reference = [[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]];
        assert_eq!(igd(&reference, &reference), 0.0);
        let some = [[0.1, 0.9]];
        let more = [[0.1, 0.9], [5.0, 5.0]];
        assert_eq!(igd(&reference, &some), igd(&reference, &more));
    }

    #[test]
    fn empty_sets() {
        let reference = [[0.0, 1.0]];
        assert_eq!(igd(&reference, &[] as &[[f64; 2]]), f64::INFINITY);
        assert!(igd(&[] as &[[f64; 2]], &reference).is_nan());
    }
}
