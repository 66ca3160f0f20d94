//! `lapsim check`: lap-time regression for CI.

use crate::common::{lapsim, repo, temp_dir};

#[test]
fn the_shipped_regression_cases_hold() {
    let o = lapsim(&["check", "examples/regression.toml"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("10 cases, 10 hold, 0 do not"), "{out}");
}

fn case(name: &str, track: &str, expected: Option<f64>) -> String {
    let car = repo("cars/my20.toml");
    let track = repo(&format!("tracks/{track}.toml"));
    let expected = expected.map_or(String::new(), |t| format!("lap_time_s = {t}\n"));
    format!(
        "[[case]]\nname = \"{name}\"\ncar = \"{}\"\ntrack = \"{}\"\n{expected}tolerance_pct = 0.1\n\n",
        car.display(),
        track.display()
    )
}

#[test]
fn a_moved_lap_time_fails_reports_junit_and_update_fixes_it() {
    let dir = temp_dir("check_moved");
    let file = dir.join("cases.toml");
    let junit = dir.join("report.xml");
    let text =
        case("acceleration", "acceleration", Some(3.758)) + &case("skidpad", "skidpad", Some(9.0));
    std::fs::write(&file, &text).unwrap();
    let o = lapsim(&[
        "check",
        file.to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(
        out.contains("MOVED") && out.contains("1 hold, 1 do not"),
        "{out}"
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("tests=\"2\" failures=\"1\" errors=\"0\"") && xml.contains("<failure"),
        "{xml}"
    );

    let o = lapsim(&["check", file.to_str().unwrap(), "--update"]);
    assert_eq!(o.status.code(), Some(0));
    // The update writes what the lap now takes, as a plain run computes it.
    let updated = std::fs::read_to_string(&file).unwrap();
    let skidpad = lapsim::simulate(
        &crate::common::my20(),
        &crate::common::shipped("skidpad"),
        &Default::default(),
    )
    .unwrap()
    .summary
    .lap_time_s;
    assert!(
        updated.contains(&format!("lap_time_s = {skidpad:.6}")),
        "{skidpad} in {updated}"
    );
    let o = lapsim(&["check", file.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn a_case_that_cannot_run_is_an_error_with_exit_code_2() {
    let dir = temp_dir("check_error");
    let file = dir.join("cases.toml");
    let text = case("fine", "u_turn", Some(8.068))
        + &case("broken", "u_turn", Some(1.0)).replace("my20.toml", "nope.toml");
    std::fs::write(&file, text).unwrap();
    let o = lapsim(&["check", file.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains("error: ") && out.contains("nope.toml"),
        "{out}"
    );
    // A file with an unknown key is refused like any other input.
    std::fs::write(&file, "[[case]]\nname = \"x\"\nlap_time = 3.0\n").unwrap();
    let o = lapsim(&["check", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown field `lap_time`"));
}

#[test]
fn update_refuses_a_layout_it_cannot_follow_and_changes_nothing() {
    let dir = temp_dir("check_inline");
    let file = dir.join("cases.toml");
    let car = repo("cars/my20.toml");
    let track = repo("tracks/u_turn.toml");
    let inline = format!(
        "case = [{{ name = \"u\", car = \"{}\", track = \"{}\", lap_time_s = 1.0, tolerance_pct = 0.1 }}]\n",
        car.display(),
        track.display()
    );
    std::fs::write(&file, &inline).unwrap();
    let o = lapsim(&["check", file.to_str().unwrap(), "--update"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot update in place"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), inline);
    // A header with spaces inside the brackets is still a case header.
    let spaced = case("u", "u_turn", Some(1.0)).replace("[[case]]", "[[ case ]]");
    std::fs::write(&file, &spaced).unwrap();
    let o = lapsim(&["check", file.to_str().unwrap(), "--update"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        lapsim(&["check", file.to_str().unwrap()]).status.code(),
        Some(0)
    );
}

#[test]
fn case_options_are_checked_like_flags() {
    let dir = temp_dir("check_options");
    let file = dir.join("cases.toml");
    let text = case("u", "u_turn", Some(8.0))
        .replace("tolerance_pct", "element_length_m = -1.0\ntolerance_pct");
    std::fs::write(&file, text).unwrap();
    let o = lapsim(&["check", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("case[1].element_length_m") && err.contains("line 6"),
        "{err}"
    );
}
