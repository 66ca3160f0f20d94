//! A logged lap's speed: what the car did, to lay beside what the model says it could do
//! (thesis §3.4, fig. 3-10). Pure data; reading it is [`crate::input::log_csv`].

/// Logged speed against distance (and time, where the log has it).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedLog {
    /// Where the log came from, for labels.
    pub source: String,
    /// Distance along the track, m, increasing (as the log gives it).
    pub distance_m: Vec<f64>,
    /// Speed, m/s.
    pub speed_mps: Vec<f64>,
    /// Time, s: the log's own, or distance over speed from the first sample where it has
    /// none.
    pub time_s: Vec<f64>,
}

impl SpeedLog {
    /// Build from distance and speed samples (same length, distance increasing), with the
    /// log's times or, without them, times integrated from distance over average speed.
    pub fn new(
        source: String,
        distance_m: Vec<f64>,
        speed_mps: Vec<f64>,
        time_s: Option<Vec<f64>>,
    ) -> Self {
        let time_s = time_s.unwrap_or_else(|| {
            let mut t = 0.0;
            let mut out = Vec::with_capacity(distance_m.len());
            for i in 0..distance_m.len() {
                if i > 0 {
                    let v = 0.5 * (speed_mps[i] + speed_mps[i - 1]);
                    if v > 0.0 {
                        t += (distance_m[i] - distance_m[i - 1]) / v;
                    }
                }
                out.push(t);
            }
            out
        });
        SpeedLog {
            source,
            distance_m,
            speed_mps,
            time_s,
        }
    }

    /// The same samples for the line driven the other way: each at the log's length less
    /// its distance, in order, with time running back from the last. On a circuit that
    /// keeps its start (`closing_m`: the gap from its last sample back to its first), the
    /// first sample stays first and the others follow it from across that gap.
    pub fn reversed(&self, closing_m: Option<f64>) -> SpeedLog {
        let total_m = self.distance_m.last().copied().unwrap_or(0.0);
        let end_s = self.time_s.last().copied().unwrap_or(0.0);
        let mut order: Vec<usize> = (0..self.len()).rev().collect();
        let mut distance_m: Vec<f64> = order
            .iter()
            .map(|&i| total_m - self.distance_m[i])
            .collect();
        let mut time_s: Vec<f64> = order.iter().map(|&i| end_s - self.time_s[i]).collect();
        if let (Some(c), true) = (closing_m, self.len() > 1) {
            order.rotate_right(1);
            distance_m = std::iter::once(0.0)
                .chain(distance_m[..distance_m.len() - 1].iter().map(|d| d + c))
                .collect();
            time_s.rotate_right(1);
        }
        SpeedLog {
            source: self.source.clone(),
            distance_m,
            speed_mps: order.iter().map(|&i| self.speed_mps[i]).collect(),
            time_s,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.distance_m.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.distance_m.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reversed_log_keeps_each_speed_where_it_was_logged() {
        // Samples at 0, 1 and 3 m of a circuit whose last sample is 2 m short of its start
        // (a 5 m loop). Driven the other way from the same start: the first sample stays at
        // 0, the last comes 2 m on, the middle one 2 + (3 − 1) = 4 m on.
        let log = SpeedLog::new(
            "l".into(),
            vec![0.0, 1.0, 3.0],
            vec![10.0, 11.0, 12.0],
            None,
        );
        let back = log.reversed(Some(2.0));
        assert_eq!(back.distance_m, vec![0.0, 2.0, 4.0]);
        assert_eq!(back.speed_mps, vec![10.0, 12.0, 11.0]);
        // An open line: each at its length less its distance, in order.
        let open = log.reversed(None);
        assert_eq!(open.distance_m, vec![0.0, 2.0, 3.0]);
        assert_eq!(open.speed_mps, vec![12.0, 11.0, 10.0]);
        assert!(
            open.time_s.windows(2).all(|w| w[1] >= w[0]),
            "{:?}",
            open.time_s
        );
    }
}
