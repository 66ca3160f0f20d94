//! Track stage for distance–curvature profiles (the form other simulators and data tools
//! export, and OptimumLap / OpenLAP segment tables reduce to): elements built from the
//! curvature itself, not from points, so two simulators run on identical geometry.

use super::{Element, Track, MAX_ELEMENTS};
use crate::error::{Error, Result};
use nalgebra::Point2;

impl Track {
    /// Elements of about `element_length_m` along a profile of signed curvature
    /// `curvature_1pm` sampled at `distance_m` (increasing from 0, linear between samples;
    /// on a circuit the last sample joins the first at `length_m`). Each element takes the
    /// profile's mean over it, its own turning over its length (MODEL.md §3); positions
    /// (for plots) come from integrating the heading exactly along each arc, and on a
    /// circuit whose profile does not quite close (a logged channel's) the gap is spread
    /// along the lap in proportion to distance, so its plotted line closes.
    pub fn from_curvature(
        name: &str,
        distance_m: &[f64],
        curvature_1pm: &[f64],
        length_m: f64,
        closed: bool,
        element_length_m: f64,
    ) -> Result<Track> {
        let fail = |message: String| Error::Track {
            source_name: name.to_string(),
            message,
        };
        if distance_m.len() != curvature_1pm.len() || distance_m.len() < 2 {
            return Err(fail(format!(
                "a curvature profile needs at least 2 samples (has {})",
                distance_m.len().min(curvature_1pm.len())
            )));
        }
        if let Some(i) = (0..distance_m.len())
            .find(|&i| !distance_m[i].is_finite() || !curvature_1pm[i].is_finite())
        {
            return Err(fail(format!("sample {} is not a finite number", i + 1)));
        }
        if let Some(i) = (1..distance_m.len()).find(|&i| distance_m[i] <= distance_m[i - 1]) {
            return Err(fail(format!(
                "distance must increase: sample {} ({} m) is not past sample {} ({} m)",
                i + 1,
                distance_m[i],
                i,
                distance_m[i - 1]
            )));
        }
        let last = distance_m[distance_m.len() - 1];
        if !(length_m.is_finite() && length_m >= last && length_m > 0.0) {
            return Err(fail(format!(
                "the length {length_m} m must reach the last sample ({last} m)"
            )));
        }
        let n = (length_m / element_length_m).round().max(1.0);
        if n > MAX_ELEMENTS as f64 {
            return Err(fail(format!(
                "{n} elements is more than the limit of {MAX_ELEMENTS}"
            )));
        }
        // Element boundaries: the breaks (a step in curvature written as a ramp much
        // shorter than an element, as segment tables are), and between them whole elements
        // of about the element length.
        let mut bounds = vec![0.0];
        for k in 1..distance_m.len() {
            let (s0, s1) = (distance_m[k - 1], distance_m[k]);
            let mid = 0.5 * (s0 + s1);
            if s1 - s0 < 0.05 * element_length_m
                && super::curvature_jumps(curvature_1pm[k - 1], curvature_1pm[k])
                && mid > bounds[bounds.len() - 1] + 1e-9
                && mid < length_m - 1e-9
            {
                bounds.push(mid);
            }
        }
        bounds.push(length_m);
        let spans: Vec<(f64, usize)> = bounds
            .windows(2)
            .map(|w| {
                (
                    w[0],
                    ((w[1] - w[0]) / element_length_m).round().max(1.0) as usize,
                )
            })
            .collect();
        let n: usize = spans.iter().map(|&(_, count)| count).sum();
        if n > MAX_ELEMENTS {
            return Err(fail(format!(
                "{n} elements is more than the limit of {MAX_ELEMENTS}"
            )));
        }
        let ends_m: Vec<f64> = spans
            .iter()
            .zip(bounds.iter().skip(1))
            .flat_map(|(&(start, count), &end)| {
                let step = (end - start) / count as f64;
                (1..=count).map(move |k| {
                    if k == count {
                        end
                    } else {
                        start + k as f64 * step
                    }
                })
            })
            .collect();
        let first = distance_m[0];
        let kappa_at = |s: f64, seg: &mut usize| -> f64 {
            while *seg + 1 < distance_m.len() && distance_m[*seg + 1] < s {
                *seg += 1;
            }
            if s <= first {
                return curvature_1pm[0];
            }
            if *seg + 1 < distance_m.len() {
                let (s0, s1) = (distance_m[*seg], distance_m[*seg + 1]);
                let t = (s - s0) / (s1 - s0);
                curvature_1pm[*seg] + t * (curvature_1pm[*seg + 1] - curvature_1pm[*seg])
            } else if closed && length_m > last {
                // Wrap: from the last sample back to the first at `length_m`.
                let t = (s - last) / (length_m - last + first);
                let k_last = curvature_1pm[curvature_1pm.len() - 1];
                k_last + t.min(1.0) * (curvature_1pm[0] - k_last)
            } else {
                curvature_1pm[curvature_1pm.len() - 1]
            }
        };
        // The profile is linear between its samples, so its mean over an element is the
        // trapezoid rule over the pieces the samples cut the element into: exact.
        let mut seg = 0;
        let mut next_sample = 0;
        let mut mean_over = |s_a: f64, s_b: f64| -> f64 {
            let mut area = 0.0;
            let (mut x0, mut k0) = (s_a, kappa_at(s_a, &mut seg));
            while next_sample < distance_m.len() && distance_m[next_sample] <= s_a {
                next_sample += 1;
            }
            while next_sample < distance_m.len() && distance_m[next_sample] < s_b {
                let x1 = distance_m[next_sample];
                let k1 = kappa_at(x1, &mut seg);
                area += 0.5 * (k0 + k1) * (x1 - x0);
                (x0, k0) = (x1, k1);
                next_sample += 1;
            }
            let k1 = kappa_at(s_b, &mut seg);
            area += 0.5 * (k0 + k1) * (s_b - x0);
            area / (s_b - s_a)
        };
        let (mut x, mut y, mut heading) = (0.0f64, 0.0f64, 0.0f64);
        let mut elements = Vec::with_capacity(n);
        let mut s_start = 0.0;
        for &s_end in &ends_m {
            let step = s_end - s_start;
            // The element's own turning over its length (MODEL.md §3), not a sample.
            let k = mean_over(s_start, s_end);
            let k = if k.abs() < 1e-9 { 0.0 } else { k };
            let turn = k * step;
            if turn.abs() > std::f64::consts::FRAC_PI_2 {
                return Err(fail(format!(
                    "curvature {k} 1/m at {s_end:.2} m turns more than 90° in one {step:.3} m element"
                )));
            }
            // Exact arc: chord of length 2 sin(Δθ/2)/κ at the mean heading.
            let chord = if turn.abs() < 1e-12 {
                step
            } else {
                2.0 * (0.5 * turn).sin() / k
            };
            let mid = heading + 0.5 * turn;
            x += chord * mid.cos();
            y += chord * mid.sin();
            heading += turn;
            elements.push(Element {
                length_m: step,
                curvature_1pm: k,
                end_distance_m: s_end,
                end: Point2::new(x, y),
                road: crate::track::Road::FLAT,
            });
            s_start = s_end;
        }
        if closed {
            let gap = Point2::new(x, y).coords;
            for e in &mut elements {
                e.end -= gap * (e.end_distance_m / length_m);
            }
        }
        Ok(Track {
            name: name.to_string(),
            closed,
            start: Point2::new(0.0, 0.0),
            elements,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_curvature_profile_is_a_circle_that_closes() {
        let r = 25.0;
        let length = std::f64::consts::TAU * r;
        let d: Vec<f64> = (0..100).map(|i| i as f64 * length / 100.0).collect();
        let k = vec![1.0 / r; 100];
        let t = Track::from_curvature("c", &d, &k, length, true, 0.5).unwrap();
        assert!((t.length_m() - length).abs() < 1e-9);
        assert!(t.elements.iter().all(|e| (e.radius_m() - r).abs() < 1e-9));
        let end = t.elements.last().unwrap().end;
        assert!(end.coords.norm() < 1e-6, "closes: {end}");
    }

    #[test]
    fn a_circuit_that_does_not_quite_close_is_closed_by_spreading_its_gap() {
        // A circle's curvature 1 % high turns 363.6°: integrated, it ends 1.6 m from where
        // it began. Spread along the lap, the line ends at its start, and no point moves
        // by more than the gap.
        let r = 25.0;
        let length = std::f64::consts::TAU * r;
        let d: Vec<f64> = (0..100).map(|i| i as f64 * length / 100.0).collect();
        let k = vec![1.01 / r; 100];
        let open = Track::from_curvature("c", &d, &k, length, false, 0.5).unwrap();
        let closed = Track::from_curvature("c", &d, &k, length, true, 0.5).unwrap();
        let gap = open.elements.last().unwrap().end.coords.norm();
        assert!(gap > 1.0, "{gap}");
        assert!(closed.elements.last().unwrap().end.coords.norm() < 1e-9);
        for (a, b) in open.elements.iter().zip(&closed.elements) {
            assert!((a.end - b.end).norm() <= gap + 1e-9);
            assert_eq!(a.curvature_1pm, b.curvature_1pm);
        }
    }

    #[test]
    fn bad_profiles_are_refused() {
        let err = Track::from_curvature("p", &[0.0, 0.0], &[0.0, 0.0], 1.0, false, 0.5)
            .unwrap_err()
            .to_string();
        assert!(err.contains("distance must increase"), "{err}");
        let err = Track::from_curvature("p", &[0.0, 1.0], &[0.0, 10.0], 1.0, false, 0.5)
            .unwrap_err()
            .to_string();
        assert!(err.contains("more than 90°"), "{err}");
    }
}
