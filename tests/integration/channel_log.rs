//! Logs without positions (issue 13, item 3): time, speed and a yaw rate or a lateral
//! acceleration, as a MoTeC or AiM logger without GPS exports them. Logs are generated
//! from tracks of known geometry (the shipped autocross and oval, a single left turn),
//! sampled at 20 Hz along the exact track's solved lap; the expectations come from that
//! geometry (its length, its turning, its lap time), never from the import.

use crate::common::{lapsim as lapsim_bin, my20, repo, run_options, temp_dir, Rng};

/// Signed relative error of `a` against `b`.
fn rel(a: f64, b: f64) -> f64 {
    a / b - 1.0
}
use lapsim::input::tracks::{load, TrackOptions};
use lapsim::input::{sniff_csv, CsvKind};
use lapsim::track::Track;
use std::fmt::Write as _;
use std::path::PathBuf;

const G: f64 = 9.806_65;

fn lap_time_s(track: &Track) -> f64 {
    lapsim::simulate(&my20(), track, &run_options(track.closed))
        .unwrap()
        .summary
        .lap_time_s
}

/// Gaussian noise by Box–Muller.
fn gauss(rng: &mut Rng) -> f64 {
    let u = rng.range(1e-12, 1.0);
    let v = rng.range(0.0, 1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Which channel a generated log carries, and in what unit its header and values are.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Channel {
    /// Yaw rate in deg/s, `Yaw Rate` (no unit in the name).
    YawDeg,
    /// Yaw rate in rad/s, `Yaw Rate [rad/s]`.
    YawRadNamed,
    /// Yaw rate in rad/s, `Yaw Rate` (no unit in the name).
    YawRad,
    /// Lateral acceleration in g, `G Force Lat`.
    LatG,
    /// Lateral acceleration in m/s², `Lateral Acc [m/s^2]`.
    LatMps2Named,
    /// Lateral acceleration in m/s², `Lateral Acc` (no unit in the name).
    LatMps2,
}

/// How the log is written.
#[derive(Debug, Clone, Copy)]
struct Log {
    channel: Channel,
    /// The speed column's header and the factor from m/s to its values.
    speed: (&'static str, f64),
    /// White noise on the speed (m/s) and on the channel (deg/s or g), and a constant yaw
    /// bias, deg/s.
    speed_noise_mps: f64,
    channel_noise: f64,
    yaw_bias_degps: f64,
    seed: u64,
}

impl Log {
    fn clean(channel: Channel) -> Log {
        Log {
            channel,
            speed: ("GPS Speed", 3.6),
            speed_noise_mps: 0.0,
            channel_noise: 0.0,
            yaw_bias_degps: 0.0,
            seed: 1,
        }
    }
}

/// The curvature of `track` at distance `d` (its element there), 1/m.
fn curvature_at(track: &Track, d: f64) -> f64 {
    let i = track
        .elements
        .partition_point(|e| e.end_distance_m < d)
        .min(track.elements.len() - 1);
    track.elements[i].curvature_1pm
}

/// Write a 20 Hz log of the exact track's solved lap (an open course from rest, with 2 s
/// standing before and after; a circuit's one flying lap from line to line).
fn write_log(track: &Track, log: Log, dir: &str) -> PathBuf {
    let lap = lapsim::simulate(&my20(), track, &run_options(track.closed)).unwrap();
    let mut times = vec![0.0];
    let mut dists = vec![0.0];
    let mut speeds = vec![lap.elements[0].v_in_mps];
    for e in &lap.elements {
        times.push(e.time_s);
        dists.push(e.distance_m);
        speeds.push(e.v_out_mps);
    }
    let total_s = *times.last().unwrap();
    // Within an element the speed is the solver's: v² linear in distance (constant
    // acceleration), so distance and speed at a time follow from the element's ends.
    let state = |t: f64| -> (f64, f64) {
        if t <= 0.0 {
            return (0.0, speeds[0]);
        }
        if t >= total_s {
            return (dists[dists.len() - 1], speeds[speeds.len() - 1]);
        }
        let i = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
        let (t0, t1) = (times[i - 1], times[i]);
        let (v0, v1) = (speeds[i - 1], speeds[i]);
        let tau = t - t0;
        // Constant acceleration over the element: v = v0 + a τ.
        let a = (v1 - v0) / (t1 - t0).max(1e-12);
        (dists[i - 1] + v0 * tau + 0.5 * a * tau * tau, v0 + a * tau)
    };
    let mut rng = Rng::new(log.seed);
    let (speed_name, speed_factor) = log.speed;
    let channel_name = match log.channel {
        Channel::YawDeg | Channel::YawRad => "Yaw Rate",
        Channel::YawRadNamed => "Yaw Rate [rad/s]",
        Channel::LatG => "G Force Lat",
        Channel::LatMps2Named => "Lateral Acc [m/s^2]",
        Channel::LatMps2 => "Lateral Acc",
    };
    let mut csv = format!("Time,{speed_name},{channel_name}\n");
    let dt = 0.05;
    let (t_from, t_to) = if track.closed {
        (0.0, total_s)
    } else {
        (-2.0, total_s + 2.0)
    };
    let n = ((t_to - t_from) / dt).round() as usize;
    for j in 0..=n {
        let t = if j == n { t_to } else { t_from + j as f64 * dt };
        let (d, v) = if !track.closed && (t < 0.0 || t > total_s) {
            (if t < 0.0 { 0.0 } else { dists[dists.len() - 1] }, 0.0)
        } else {
            state(t)
        };
        let k = curvature_at(track, d);
        let logged_v = (v + log.speed_noise_mps * gauss(&mut rng)).max(0.0);
        let value = match log.channel {
            Channel::YawDeg => {
                (v * k).to_degrees() + log.yaw_bias_degps + log.channel_noise * gauss(&mut rng)
            }
            Channel::YawRad | Channel::YawRadNamed => {
                v * k + (log.yaw_bias_degps + log.channel_noise * gauss(&mut rng)).to_radians()
            }
            Channel::LatG => v * v * k / G + log.channel_noise * gauss(&mut rng),
            Channel::LatMps2Named | Channel::LatMps2 => {
                v * v * k + log.channel_noise * G * gauss(&mut rng)
            }
        };
        let _ = writeln!(
            csv,
            "{:.3},{:.2},{value:.5}",
            t - t_from,
            logged_v * speed_factor
        );
    }
    let file = temp_dir(dir).join("log.csv");
    std::fs::write(&file, csv).unwrap();
    file
}

fn shipped_exact(name: &str) -> Track {
    load(
        &repo(&format!("tracks/{name}.toml")),
        &TrackOptions::default(),
    )
    .unwrap()
    .built
    .track
}

fn read(path: &std::path::Path, closed: Option<bool>) -> lapsim::input::tracks::Loaded {
    load(
        path,
        &TrackOptions {
            closed,
            ..TrackOptions::default()
        },
    )
    .unwrap()
}

/// The signed relative errors of `track`'s length and lap time against the truth's,
/// printed with `label`.
fn errors_against(track: &Track, true_len_m: f64, true_lap_s: f64, label: &str) -> (f64, f64) {
    let (len_err, lap_err) = (
        rel(track.length_m(), true_len_m),
        rel(lap_time_s(track), true_lap_s),
    );
    eprintln!(
        "{label}: length {:+.3} %, lap {:+.3} %",
        100.0 * len_err,
        100.0 * lap_err
    );
    (len_err, lap_err)
}

/// Total turning of a track, rad: Σ κ l.
fn turning_rad(track: &Track) -> f64 {
    track
        .elements
        .iter()
        .map(|e| e.curvature_1pm * e.length_m)
        .sum()
}

/// The autocross logged by every channel and unit, clean and noisy: a log without
/// positions is read as its curvature profile, its length within 0.5 % and its lap time
/// within 1 % of the exact track's.
#[test]
fn channel_logs_without_positions_give_the_track() {
    let truth = shipped_exact("autocross");
    let (true_len, true_lap) = (truth.length_m(), lap_time_s(&truth));
    let noisy = |mut l: Log, noise: f64, seed: u64| {
        l.speed_noise_mps = 0.1;
        l.channel_noise = noise;
        l.seed = seed;
        l
    };
    let cases = [
        ("yaw deg/s", Log::clean(Channel::YawDeg)),
        ("yaw rad/s named", Log::clean(Channel::YawRadNamed)),
        ("yaw rad/s unnamed", Log::clean(Channel::YawRad)),
        ("lateral g", Log::clean(Channel::LatG)),
        ("lateral m/s² named", Log::clean(Channel::LatMps2Named)),
        ("lateral m/s² unnamed", Log::clean(Channel::LatMps2)),
        (
            "yaw deg/s noisy",
            noisy(Log::clean(Channel::YawDeg), 0.5, 7),
        ),
        ("lateral g noisy", noisy(Log::clean(Channel::LatG), 0.05, 8)),
        (
            "yaw speed in m/s",
            Log {
                speed: ("Speed", 1.0),
                ..Log::clean(Channel::YawDeg)
            },
        ),
    ];
    for (what, log) in cases {
        let path = write_log(&truth, log, "channel_log_autocross");
        assert_eq!(sniff_csv(&path).unwrap(), CsvKind::Channels, "{what}");
        let loaded = read(&path, None);
        let t = &loaded.built.track;
        assert!(!t.closed, "{what}: open by default");
        let len_err = rel(t.length_m(), true_len);
        let lap = lap_time_s(t);
        let lap_err = rel(lap, true_lap);
        eprintln!(
            "{what}: length {:.1} m ({:+.3} %), lap {lap:.3} s vs {true_lap:.3} s ({:+.3} %)",
            t.length_m(),
            100.0 * len_err,
            100.0 * lap_err
        );
        assert!(len_err.abs() < 0.005, "{what}: length {len_err:+.4}");
        assert!(lap_err.abs() < 0.01, "{what}: lap {lap_err:+.4}");
        // The turning is the exact track's (sign included), to the samples' resolution:
        // each end of a corner is placed within half a sample spacing (up to 0.5 m in a
        // R 6 m hairpin at 20 Hz: 0.04 rad), over some twenty corners.
        let (turn, true_turn) = (turning_rad(t), turning_rad(&truth));
        assert!(
            (turn - true_turn).abs() < 0.25,
            "{what}: turning {turn:.3} rad against {true_turn:.3}"
        );
        let notes = loaded.built.notes.join("\n");
        assert!(
            notes.contains("no positions in the log") && notes.contains(" m long"),
            "{what}: {notes}"
        );
    }
}

/// Speed column and factor from m/s, channel column and its value from the curvature.
type Case = (&'static str, f64, &'static str, Box<dyn Fn(f64) -> f64>);

/// A single left turn (30 m, 90° of R 20 m, 30 m): the curvature in the turn is positive
/// (left) at 1/R, the heading turns by +π/2, in every unit the header names or the values
/// imply; a header's unit is honoured where the values alone would say otherwise (a slow
/// log in km/h, whose values are under 40).
#[test]
fn channel_log_left_turn_is_positive_and_units_are_honoured() {
    let r_m = 20.0;
    let v = 8.0; // m/s: 28.8 km/h, under the 40 a unit-less speed is taken as km/h above
    let (l1, arc, l2) = (30.0, std::f64::consts::FRAC_PI_2 * r_m, 30.0);
    let total = l1 + arc + l2;
    let kappa = |d: f64| {
        if d > l1 && d < l1 + arc {
            1.0 / r_m
        } else {
            0.0
        }
    };
    let write =
        |speed_name: &str, speed_factor: f64, channel_name: &str, f: &dyn Fn(f64) -> f64| {
            let mut csv = format!("Time,{speed_name},{channel_name}\n");
            let dt = 0.05;
            let n = (total / v / dt).round() as usize;
            for j in 0..=n {
                let t = (j as f64 * dt).min(total / v);
                let d = v * t;
                let _ = writeln!(csv, "{t:.3},{:.3},{:.6}", v * speed_factor, f(kappa(d)));
            }
            let p = temp_dir("channel_log_left").join("left.csv");
            std::fs::write(&p, csv).unwrap();
            p
        };
    let cases: [Case; 5] = [
        (
            "Speed [km/h]",
            3.6,
            "Yaw Rate [deg/s]",
            Box::new(move |k| (v * k).to_degrees()),
        ),
        (
            "GPS Speed (m/s)",
            1.0,
            "Yaw Rate [rad/s]",
            Box::new(move |k| v * k),
        ),
        ("Speed_mps", 1.0, "Yaw Rate", Box::new(move |k| v * k)),
        (
            "Speed (km/h)",
            3.6,
            "Lateral Acc [g]",
            Box::new(move |k| v * v * k / G),
        ),
        (
            "Speed (km/h)",
            3.6,
            "accel y (m/s²)",
            Box::new(move |k| v * v * k),
        ),
    ];
    for (speed_name, sf, channel_name, f) in cases {
        let p = write(speed_name, sf, channel_name, &*f);
        let what = format!("{speed_name} / {channel_name}");
        let loaded = read(&p, None);
        let t = &loaded.built.track;
        assert!(
            rel(t.length_m(), total).abs() < 0.005,
            "{what}: length {} against {total}",
            t.length_m()
        );
        let turn = turning_rad(t);
        assert!(
            (turn - std::f64::consts::FRAC_PI_2).abs() < 0.03,
            "{what}: turning {turn} rad"
        );
        // Mid-turn: left, 1/R.
        let mid = curvature_at(t, l1 + 0.5 * arc);
        assert!(
            (mid * r_m - 1.0).abs() < 0.02,
            "{what}: curvature mid-turn {mid} against {}",
            1.0 / r_m
        );
        assert!(curvature_at(t, 0.5 * l1).abs() < 1e-3, "{what}: straight");
    }
}

/// A MoTeC-style export: quoted names and a units row under them (`s`, `km/h`, `deg/s`).
/// The units row is honoured: the speed is km/h though its values (under 40) alone would
/// be taken as m/s; the length and the turning are the course's (60 m, 90° left of R 20 m).
#[test]
fn channel_log_units_row_is_honoured() {
    let (r_m, v) = (20.0, 8.0);
    let (l1, arc, l2) = (30.0, std::f64::consts::FRAC_PI_2 * r_m, 30.0);
    let total = l1 + arc + l2;
    let mut csv =
        String::from("\"Time\",\"Ground Speed\",\"Yaw Rate\"\n\"s\",\"km/h\",\"deg/s\"\n");
    let n = (total / v / 0.05).round() as usize;
    for j in 0..=n {
        let t = (j as f64 * 0.05).min(total / v);
        let d = v * t;
        let k = if d > l1 && d < l1 + arc {
            1.0 / r_m
        } else {
            0.0
        };
        let _ = writeln!(csv, "{t:.3},{:.3},{:.5}", 3.6 * v, (v * k).to_degrees());
    }
    let p = temp_dir("channel_log_units_row").join("motec.csv");
    std::fs::write(&p, csv).unwrap();
    assert_eq!(sniff_csv(&p).unwrap(), CsvKind::Channels);
    let loaded = read(&p, None);
    let len = loaded.built.track.length_m();
    assert!(
        rel(len, total).abs() < 0.005,
        "length {len} against {total}"
    );
    let turn = turning_rad(&loaded.built.track);
    assert!(
        (turn - std::f64::consts::FRAC_PI_2).abs() < 0.03,
        "turning {turn}"
    );
    let notes = loaded.built.notes.join("\n");
    assert!(
        notes.contains("units from the row under the header"),
        "{notes}"
    );
    assert!(notes.contains("km/h, from its name"), "{notes}");
}

/// A yaw rate and a lateral acceleration beside a speed whose name has no unit: a_y = r v
/// tells its unit (km/h here, on a slow log whose values, under 40, alone would be taken as
/// m/s), and the length is the course's.
#[test]
fn channel_log_speed_unit_from_both_channels() {
    let (r_m, v) = (20.0, 8.0);
    let (l1, arc, l2) = (30.0, std::f64::consts::FRAC_PI_2 * r_m, 30.0);
    let total = l1 + arc + l2;
    let mut csv = String::from("Time,Speed,Yaw Rate [deg/s],Lateral Acc [g]\n");
    let n = (total / v / 0.05).round() as usize;
    for j in 0..=n {
        let t = (j as f64 * 0.05).min(total / v);
        let d = v * t;
        let k = if d > l1 && d < l1 + arc {
            1.0 / r_m
        } else {
            0.0
        };
        let _ = writeln!(
            csv,
            "{t:.3},{:.3},{:.5},{:.5}",
            3.6 * v,
            (v * k).to_degrees(),
            v * v * k / G
        );
    }
    let p = temp_dir("channel_log_both").join("both.csv");
    std::fs::write(&p, csv).unwrap();
    let loaded = read(&p, None);
    let len = loaded.built.track.length_m();
    assert!(
        rel(len, total).abs() < 0.005,
        "length {len} against {total}"
    );
    let notes = loaded.built.notes.join("\n");
    assert!(
        notes.contains("km/h, from the lateral acceleration"),
        "{notes}"
    );
}

/// A stop mid-straight (8 m/s down to rest over 2 s, 3 s standing, back up over 2 s) on
/// a 40 m straight before a 90° left turn of R 20 m and 30 m more: the standstill rows are
/// dropped, and the distance across the stop is kept (the length is the course's).
#[test]
fn channel_log_with_a_stop_keeps_its_distance() {
    let (r_m, v0) = (20.0, 8.0);
    let (l1, arc, l2) = (40.0, std::f64::consts::FRAC_PI_2 * r_m, 30.0);
    let total = l1 + arc + l2;
    // Speed and distance at time t (piecewise linear speed, its distance exact).
    let knots = [(0.0, v0), (2.0, v0), (4.0, 0.0), (7.0, 0.0), (9.0, v0)];
    let state = |t: f64| -> (f64, f64) {
        let mut d = 0.0;
        for w in knots.windows(2) {
            let ((ta, va), (tb, vb)) = (w[0], w[1]);
            if t <= tb {
                let v = va + (vb - va) * (t - ta) / (tb - ta);
                return (d + 0.5 * (va + v) * (t - ta), v);
            }
            d += 0.5 * (va + vb) * (tb - ta);
        }
        let (tl, vl) = knots[knots.len() - 1];
        (d + vl * (t - tl), vl)
    };
    let mut csv = String::from("Time [s],Speed [km/h],Yaw Rate [deg/s]\n");
    let mut t = 0.0;
    let mut standing = 0;
    loop {
        let (d, v) = state(t);
        let d = d.min(total);
        let k = if d > l1 && d < l1 + arc {
            1.0 / r_m
        } else {
            0.0
        };
        let _ = writeln!(csv, "{t:.3},{:.4},{:.5}", 3.6 * v, (v * k).to_degrees());
        standing += usize::from(v < 0.5);
        if d >= total {
            break;
        }
        t += 0.05;
    }
    assert!(standing > 60, "the log stands for 3 s: {standing} rows");
    let p = temp_dir("channel_log_stop").join("stop.csv");
    std::fs::write(&p, csv).unwrap();
    let loaded = read(&p, None);
    let len = loaded.built.track.length_m();
    assert!(
        rel(len, total).abs() < 0.005,
        "length {len} against {total}"
    );
    let turn = turning_rad(&loaded.built.track);
    assert!(
        (turn - std::f64::consts::FRAC_PI_2).abs() < 0.03,
        "turning {turn}"
    );
    let notes = loaded.built.notes.join("\n");
    assert!(notes.contains("standstill row"), "{notes}");
}

/// The oval, one flying lap logged with yaw noise and a 1 deg/s gyro bias: open by default
/// (its heading not closed), a circuit with `--closed` whose heading is closed by
/// spreading the gap as a bias, its length and lap time the exact circuit's.
#[test]
fn channel_log_of_a_circuit_closes_with_closed() {
    let truth = shipped_exact("oval");
    assert!(truth.closed);
    let (true_len, true_lap) = (truth.length_m(), lap_time_s(&truth));
    let log = Log {
        speed_noise_mps: 0.1,
        channel_noise: 0.5,
        yaw_bias_degps: 1.0,
        seed: 3,
        ..Log::clean(Channel::YawDeg)
    };
    let path = write_log(&truth, log, "channel_log_oval");
    let open = read(&path, None);
    assert!(!open.built.track.closed, "open by default");
    let loaded = read(&path, Some(true));
    let t = &loaded.built.track;
    assert!(t.closed);
    let (len_err, lap_err) = errors_against(t, true_len, true_lap, "oval");
    assert!(len_err.abs() < 0.005, "length {len_err:+.4}");
    assert!(lap_err.abs() < 0.01, "lap {lap_err:+.4}");
    // One full turn left; the bias (1 deg/s over the lap) was taken out.
    let turn = turning_rad(t);
    assert!(
        (turn - std::f64::consts::TAU).abs() < 0.02,
        "turning {turn} rad"
    );
    let notes = loaded.built.notes.join("\n");
    assert!(notes.contains("heading closed to 1 turn"), "{notes}");
}

/// A speed without a curvature channel or positions is refused in one line naming what
/// was found and what is needed (exit 2); existing routes are unchanged: with coordinates
/// a log with a yaw rate is a GPS log, with x, y a centre line.
#[test]
fn channel_log_without_a_channel_is_refused_and_routes_are_kept() {
    let dir = temp_dir("channel_log_refused");
    let p = dir.join("speed_only.csv");
    std::fs::write(
        &p,
        "Time,GPS Speed,Throttle\n0,10,50\n0.05,10,50\n0.1,10,50\n",
    )
    .unwrap();
    let message = sniff_csv(&p).unwrap_err().to_string();
    for word in [
        "`GPS Speed`",
        "no positions",
        "Yaw Rate",
        "Lateral Acc",
        "Throttle",
    ] {
        assert!(message.contains(word), "{word} in: {message}");
    }
    let out = lapsim_bin(&["track", "--track", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");

    let p = dir.join("no_time.csv");
    std::fs::write(&p, "GPS Speed,Yaw Rate\n10,0\n10,0\n10,0\n10,0\n").unwrap();
    let e = load(&p, &TrackOptions::default()).unwrap_err().to_string();
    assert!(e.contains("time column"), "{e}");

    let gps = dir.join("gps.csv");
    std::fs::write(
        &gps,
        "Time,GPS Latitude,GPS Longitude,GPS Speed,Yaw Rate\n0,52.0,4.0,10,0\n",
    )
    .unwrap();
    assert_eq!(sniff_csv(&gps).unwrap(), CsvKind::Gps);
    let xy = dir.join("xy.csv");
    std::fs::write(&xy, "x,y,speed,yaw rate\n0,0,1,0\n").unwrap();
    assert_eq!(sniff_csv(&xy).unwrap(), CsvKind::Xy);
}

/// Write a 20 Hz log of `laps` flying laps of the circuit `track` between an out-lap (the
/// last 30 % of a lap) and an in-lap (the first 30 %), with the logger's `Lap` column
/// (the out-lap is lap 1): yaw rate in deg/s with noise and a bias. With `glitch`, two
/// rows in the middle of lap 2 say lap 3 (a column's glitch).
fn write_laps(track: &Track, laps: usize, glitch: bool, dir: &str) -> PathBuf {
    let lap = lapsim::simulate(&my20(), track, &run_options(true)).unwrap();
    let mut times = vec![0.0];
    let mut dists = vec![0.0];
    for e in &lap.elements {
        times.push(e.time_s);
        dists.push(e.distance_m);
    }
    let lap_s = *times.last().unwrap();
    let length_m = track.length_m();
    // Distance and speed at a time into a lap (linear in time within an element).
    let state = |t: f64| -> (f64, f64) {
        let i = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
        let f = (t - times[i - 1]) / (times[i] - times[i - 1]).max(1e-12);
        let d = dists[i - 1] + f * (dists[i] - dists[i - 1]);
        (
            d,
            (dists[i] - dists[i - 1]) / (times[i] - times[i - 1]).max(1e-12),
        )
    };
    let mut rng = Rng::new(11);
    let mut csv = String::from("Time,Lap,GPS Speed [km/h],Yaw Rate [deg/s]\n");
    let (t_from, t_to) = (0.7 * lap_s, (laps as f64 + 1.3) * lap_s);
    let n = ((t_to - t_from) / 0.05).round() as usize;
    for j in 0..=n {
        let t = t_from + j as f64 * 0.05;
        let k = (t / lap_s).floor();
        let (d, v) = state(t - k * lap_s);
        let kappa = curvature_at(track, d.min(length_m));
        let r = (v * kappa).to_degrees() + 0.3 + 0.5 * gauss(&mut rng);
        let in_lap = t - k * lap_s;
        let number = if glitch && k == 1.0 && (in_lap - 0.5 * lap_s).abs() < 0.06 {
            3
        } else {
            k as usize + 1
        };
        let _ = writeln!(
            csv,
            "{:.3},{number},{:.2},{r:.4}",
            t - t_from,
            3.6 * (v + 0.1 * gauss(&mut rng))
        );
    }
    let file = temp_dir(dir).join("laps.csv");
    std::fs::write(&file, csv).unwrap();
    file
}

/// The default import settings with `--lap n`.
fn lap_options(n: usize) -> TrackOptions {
    TrackOptions {
        gps: lapsim::input::tracks::GpsOptions {
            lap: Some(n),
            ..Default::default()
        },
        ..TrackOptions::default()
    }
}

/// A log of several laps without positions, its laps numbered by the logger: the
/// complete laps (between the out- and in-lap) are fitted together as a circuit, without
/// `--closed`; its length and lap time come out as the exact oval's; `--lap N` picks the
/// logger's lap N, and a lap the log does not have, or `--lap` on a log without a lap
/// column, is refused naming what it has.
#[test]
fn channel_log_of_several_laps_is_split_by_its_lap_column() {
    let truth = shipped_exact("oval");
    let (true_len, true_lap) = (truth.length_m(), lap_time_s(&truth));
    let path = write_laps(&truth, 3, false, "channel_log_laps");
    let loaded = read(&path, None);
    let t = &loaded.built.track;
    assert!(t.closed, "a circuit from its laps");
    let notes = loaded.built.notes.join("\n");
    assert!(notes.contains("5 laps numbered by column `Lap`"), "{notes}");
    assert!(notes.contains("1: "), "{notes}");
    assert!(
        notes.contains("(out-lap)") && notes.contains("(in-lap)"),
        "{notes}"
    );
    assert!(
        notes.contains("lap 2 selected, 3 complete laps fitted together"),
        "{notes}"
    );
    let (len_err, lap_err) = errors_against(t, true_len, true_lap, "oval, 3 laps");
    // Each lap's pass runs to the next lap's first sample: its length is the lap's, not
    // one sample interval (about 1 m) short.
    assert!(len_err.abs() < 0.002, "length {len_err:+.4}");
    assert!(lap_err.abs() < 0.005, "lap {lap_err:+.4}");
    let third = load(&path, &lap_options(3)).unwrap();
    assert!(third.built.notes.join("\n").contains("lap 3 selected"));
    let missing = load(&path, &lap_options(9)).unwrap_err().to_string();
    assert!(
        missing.contains("lap 9 was asked for") && missing.contains("laps 1 to 5"),
        "{missing}"
    );
    // The out-lap asked for is an open course (not the circuit driven).
    let out_lap = load(&path, &lap_options(1)).unwrap();
    assert!(!out_lap.built.track.closed);
    assert!(out_lap.built.notes.join("\n").contains("INCOMPLETE"));
    // Two rows of a glitch in the lap column do not split lap 2, nor make a lap 3 of it.
    let glitched = write_laps(&truth, 3, true, "channel_log_laps_glitch");
    for options in [TrackOptions::default(), lap_options(3)] {
        let g = load(&glitched, &options).unwrap();
        let notes = g.built.notes.join("\n");
        assert!(notes.contains("5 laps numbered by column `Lap`"), "{notes}");
        assert!(notes.contains("3 complete laps fitted together"), "{notes}");
        assert!(rel(g.built.track.length_m(), true_len).abs() < 0.002);
    }
    // Without a lap column, --lap has nothing to pick from.
    let one = write_log(&truth, Log::clean(Channel::YawDeg), "channel_log_one_lap");
    let refused = load(&one, &lap_options(2)).unwrap_err().to_string();
    assert!(refused.contains("lap-number column"), "{refused}");
}
