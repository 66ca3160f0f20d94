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

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.distance_m.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.distance_m.is_empty()
    }
}
