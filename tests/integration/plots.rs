//! Plots decode, have their size, and show what they should (not blank).

use crate::common::{lapsim, my20, shipped, temp_dir};
use lapsim::output::plot::{self, SIZE_PX};
use lapsim::RunOptions;

/// A plot decoded: the plots' height, and their width or (a map fitted to its track)
/// between the height and it.
fn decode(png: &[u8]) -> image::RgbImage {
    let img = image::load_from_memory_with_format(png, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    let (w, h) = img.dimensions();
    assert!(
        h == SIZE_PX.1 && (SIZE_PX.1..=SIZE_PX.0).contains(&w),
        "{w} × {h}"
    );
    img
}

fn count(img: &image::RgbImage, pred: impl Fn([u8; 3]) -> bool) -> usize {
    img.pixels().filter(|p| pred(p.0)).count()
}

#[test]
fn every_plot_of_the_autocross_decodes_and_shows_its_content() {
    let track = shipped("autocross");
    let lap = lapsim::simulate(&my20(), &track, &RunOptions::default()).unwrap();
    let plots = plot::all(
        &lap,
        &track,
        "MY20 on autocross",
        &plot::lap_timing(&lap),
        None,
    )
    .unwrap();
    let names: Vec<_> = plots.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names,
        [
            "velocity_distance.png",
            "velocity_time.png",
            "velocity_element.png",
            "track_speed.png",
            "segments.png"
        ]
    );
    for (name, png) in &plots {
        let img = decode(png);
        if name.starts_with("velocity") {
            assert_eq!(img.dimensions(), SIZE_PX, "{name}");
        }
        let dark = count(&img, |[r, g, b]| r < 90 && g < 90 && b < 90);
        assert!(
            dark > 2000,
            "{name}: axes and text drawn ({dark} dark pixels)"
        );
        if name.starts_with("velocity") {
            // The speed line's blue.
            let line = count(&img, |[r, g, b]| {
                r < 70 && (70..120).contains(&g) && b > 150
            });
            assert!(line > 3000, "{name}: speed line has {line} pixels");
            let apex = count(&img, |[r, g, b]| r > 180 && g < 60 && b < 60);
            assert!(apex > 500, "{name}: apex markers have {apex} pixels");
        }
    }
    let speed_map = decode(&plots[3].1);
    let red = count(&speed_map, |[r, g, b]| r > 200 && g < 110 && b < 60);
    let green = count(&speed_map, |[r, g, b]| g > 170 && r < 110 && b < 60);
    assert!(
        red > 200 && green > 200,
        "speed map: {red} red-ish and {green} green-ish pixels"
    );
    let segments = decode(&plots[4].1);
    let palette = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
    ];
    for c in palette {
        assert!(
            count(&segments, |p| p == c) > 100,
            "segment colour {c:?} drawn"
        );
    }
    // The autocross is about as tall as wide: its maps are narrower than the velocity
    // plots, not a third empty.
    for map in [&speed_map, &segments] {
        assert!(map.width() < SIZE_PX.0 * 9 / 10, "{} px wide", map.width());
    }
}

#[test]
fn the_track_map_has_one_scale_for_both_axes() {
    // The oval spans 90 m (x from -15 to 75) by 30 m: three times as wide as tall.
    let track = shipped("oval");
    let lap = lapsim::simulate(&my20(), &track, &RunOptions::default()).unwrap();
    let img = decode(&plot::segments_png(&lap, &track, "oval").unwrap());
    let coloured: Vec<(u32, u32)> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| {
            [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40]].contains(&p.0)
        })
        .map(|(x, y, _)| (x, y))
        .collect();
    let (x0, x1) = coloured
        .iter()
        .fold((u32::MAX, 0), |(a, b), &(x, _)| (a.min(x), b.max(x)));
    let (y0, y1) = coloured
        .iter()
        .fold((u32::MAX, 0), |(a, b), &(_, y)| (a.min(y), b.max(y)));
    // Track line width (6 px) adds to both extents.
    let ratio = (x1 - x0 - 6) as f64 / (y1 - y0 - 6) as f64;
    assert!((ratio - 90.0 / 30.0).abs() < 0.1, "aspect {ratio}");
}

#[test]
fn run_writes_the_plots_unless_told_not_to() {
    let out = temp_dir("plots_cli");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/slalom.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in [
        "velocity_distance.png",
        "velocity_time.png",
        "velocity_element.png",
        "track_speed.png",
        "segments.png",
    ] {
        decode(&std::fs::read(out.join(name)).unwrap());
    }
    let bare = temp_dir("plots_cli_none");
    let o = lapsim(&[
        "run",
        "--no-plots",
        "--track",
        "tracks/slalom.toml",
        "--out",
        bare.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let mut names: Vec<_> = std::fs::read_dir(&bare)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["manifest.json", "summary.json", "velocity.csv"]);
}

#[test]
fn an_output_folder_that_cannot_be_written_is_refused_without_leftovers() {
    let dir = temp_dir("plots_unwritable");
    let blocker = dir.join("out");
    std::fs::write(&blocker, "a file where the folder should be").unwrap();
    let o = lapsim(&["run", "--out", blocker.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("is not a folder") && err.contains("out"),
        "{err}"
    );
    assert!(o.stdout.is_empty());
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(left.len(), 1, "nothing but the blocking file");
}

#[test]
fn a_logged_speed_is_overlaid_on_the_velocity_plots() {
    let dir = temp_dir("plots_log");
    let log = dir.join("log.csv");
    let mut text = String::from("distance_m,speed_kph\n");
    for i in 0..=160 {
        text.push_str(&format!(
            "{},{}\n",
            i as f64 * 0.5,
            40.0 + 10.0 * (i as f64 / 9.0).sin()
        ));
    }
    std::fs::write(&log, text).unwrap();
    let out = dir.join("out");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/u_turn.toml",
        "--log",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let orange = |name: &str| {
        let img = decode(&std::fs::read(out.join(name)).unwrap());
        count(&img, |[r, g, b]| {
            r > 220 && (120..160).contains(&g) && b < 30
        })
    };
    for name in [
        "velocity_distance.png",
        "velocity_time.png",
        "velocity_element.png",
    ] {
        assert!(
            orange(name) > 1000,
            "{name}: logged line drawn ({} px)",
            orange(name)
        );
    }
    let bare = dir.join("bare");
    let o = lapsim(&[
        "run",
        "--track",
        "tracks/u_turn.toml",
        "--out",
        bare.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let img = decode(&std::fs::read(bare.join("velocity_distance.png")).unwrap());
    assert_eq!(
        count(&img, |[r, g, b]| r > 220
            && (120..160).contains(&g)
            && b < 30),
        0
    );
}

#[test]
fn a_log_without_the_columns_or_going_backwards_is_refused() {
    let dir = temp_dir("plots_bad_log");
    for (name, text, needle) in [
        (
            "nospeed.csv",
            "distance_m,rpm\n0,1\n1,2\n",
            "no speed column",
        ),
        (
            "back.csv",
            "distance_m,speed_mps\n0,1\n5,2\n3,2\n",
            "line 4",
        ),
        (
            "short.csv",
            "distance_m,speed_mps\n0,1\n",
            "fewer than two rows",
        ),
    ] {
        let log = dir.join(name);
        std::fs::write(&log, text).unwrap();
        let o = lapsim(&[
            "run",
            "--log",
            log.to_str().unwrap(),
            "--out",
            dir.join("o").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
        assert!(!dir.join("o").exists(), "{name}: no output written");
    }
}

#[test]
fn the_finish_label_of_a_straight_is_not_cut_at_the_image_edge() {
    // The straight's finish is at the right edge of its map: its label goes on its left.
    let track = shipped("acceleration");
    assert!(!track.closed);
    let lap = lapsim::simulate(&my20(), &track, &RunOptions::default()).unwrap();
    let timing = plot::lap_timing(&lap);
    for (name, png) in [
        (
            "segments",
            plot::segments_png(&lap, &track, "straight").unwrap(),
        ),
        (
            "track_speed",
            plot::track_speed_png(&lap, &track, "straight", &timing).unwrap(),
        ),
    ] {
        let img = decode(&png);
        let (w, h) = img.dimensions();
        // Nothing dark (text) in the last 40 px of the map (the 24 px margin and the plot's
        // edge; the speed map's ends at its colour bar) beside the track: the finish mark
        // is 65 px in from the edge and its label went on from it to the right.
        let right = if name == "segments" { w } else { w - 160 };
        let dark = (right - 40..right)
            .flat_map(|x| (h / 3..2 * h / 3).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 90))
            .count();
        assert_eq!(
            dark, 0,
            "{name}: dark pixels at the right edge beside the finish"
        );
    }
}
