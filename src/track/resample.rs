//! Uniform resampling of a polyline (MODEL.md §2): every source is resampled to one
//! element length so that accuracy does not depend on how the source was sampled.

use nalgebra::Point2;

/// Length of the polyline through `points`, m (closing back to the first on a circuit).
pub fn length_m(points: &[Point2<f64>], closed: bool) -> f64 {
    let open: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    match (closed, points.first(), points.last()) {
        (true, Some(a), Some(b)) => open + (a - b).norm(),
        _ => open,
    }
}

/// Points spaced evenly along `points` (linear between them), as close to
/// `element_length_m` apart as divides the length into a whole number of elements.
/// Open lines keep both ends; on a closed line the first point is not repeated at the end.
/// Returns the input unchanged when it has no length.
pub fn resample(points: &[Point2<f64>], closed: bool, element_length_m: f64) -> Vec<Point2<f64>> {
    let mut path: Vec<Point2<f64>> = points.to_vec();
    if closed && !points.is_empty() {
        path.push(points[0]);
    }
    let mut cumulative = Vec::with_capacity(path.len());
    let mut total = 0.0;
    cumulative.push(0.0);
    for w in path.windows(2) {
        total += (w[1] - w[0]).norm();
        cumulative.push(total);
    }
    if total <= 0.0 || !total.is_finite() {
        return points.to_vec();
    }
    let n = ((total / element_length_m).round() as usize).max(1);
    let step = total / n as f64;
    let count = if closed { n } else { n + 1 };
    let mut out = Vec::with_capacity(count);
    let mut seg = 0;
    for k in 0..count {
        let s = (k as f64 * step).min(total);
        while seg + 2 < cumulative.len() && cumulative[seg + 1] < s {
            seg += 1;
        }
        let (s0, s1) = (cumulative[seg], cumulative[seg + 1]);
        let t = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
        out.push(path[seg] + (path[seg + 1] - path[seg]) * t);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_l_shape_is_resampled_to_equal_steps_keeping_its_ends() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(10.0, 0.0),
            Point2::new(10.0, 5.0),
        ];
        let out = resample(&pts, false, 0.5);
        assert_eq!(out.len(), 31);
        assert_eq!(out[0], pts[0]);
        assert!((out[30] - pts[2]).norm() < 1e-12);
        assert!((out[20] - pts[1]).norm() < 1e-12);
    }

    #[test]
    fn a_closed_square_does_not_repeat_its_first_point() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(4.0, 0.0),
            Point2::new(4.0, 4.0),
            Point2::new(0.0, 4.0),
        ];
        let out = resample(&pts, true, 1.0);
        assert_eq!(out.len(), 16);
        assert!((out[4] - pts[1]).norm() < 1e-12);
    }
}
