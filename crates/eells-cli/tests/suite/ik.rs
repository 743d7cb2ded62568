//! `eells ik`: invalid CSV input ends in one row-naming `error:` line, exit status 2 and no
//! output; a valid run writes the report and the four figures.

use std::process::{Command, Output};

fn ik(dir: &std::path::Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eells"))
        .arg("ik")
        .arg("--out")
        .arg(dir.join("out"))
        .args(extra)
        .output()
        .unwrap()
}

/// Write `csv` as traj.csv, run `eells ik --trajectory`, expect failure; the stderr line.
fn fails(csv: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("traj.csv");
    std::fs::write(&path, csv).unwrap();
    let out = ik(dir.path(), &["--trajectory", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(out.stdout.is_empty(), "partial stdout: {out:?}");
    assert!(
        !dir.path().join("out").exists(),
        "output directory was created"
    );
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err:?}");
    err.trim_end()
        .replace(path.to_str().unwrap(), "traj.csv")
        .to_string()
}

#[test]
fn bad_trajectory_rows_are_named() {
    assert_eq!(
        fails("x,y\n0.5,0.2\n0.4,abc\n"),
        "error: traj.csv: row 3: column y: \"abc\" is not a finite number"
    );
    assert_eq!(
        fails("0.5,0.2\n# comment\n0.4\n"),
        "error: traj.csv: row 3: expected 2 columns (x, y), got 1"
    );
    assert_eq!(
        fails("x,y\n0.5,0.2\n0.4,0.3\n0.9,0.9\n"),
        "error: traj.csv: row 4: (0.9, 0.9) is out of reach (distance 1.2728 from the base, reach 1)"
    );
    assert_eq!(
        fails("x,y\n0.5,0.2\n5,0\n"),
        "error: traj.csv: row 3: (5, 0) is outside the task-space rectangle [-1.1, 1.1] x [-1.1, 1.1]"
    );
    assert_eq!(
        fails("x,y\n0.5,inf\n0.1,0.2\n"),
        "error: traj.csv: row 2: column y: \"inf\" is not a finite number"
    );
    assert_eq!(
        fails("x,y\n0.5,0.2\n"),
        "error: traj.csv: needs at least two rows (x, y)"
    );
    assert_eq!(fails("x,y\n\n"), "error: traj.csv: no data rows");
}

#[test]
fn missing_files_and_bad_links_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = ik(dir.path(), &["--trajectory", "/nonexistent/t.csv"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with("error: /nonexistent/t.csv: cannot read:"),
        "{err}"
    );
    let out = ik(dir.path(), &["--links", "0.5,-1"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8(out.stderr).unwrap(),
        "error: --links[1]: must be a positive finite length, got -1\n"
    );
    let out = ik(dir.path(), &["--links", "1,0.05"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8(out.stderr).unwrap(),
        "error: --links: only 0 of the 15 default training postures exist for this arm; give --postures\n"
    );
    let p = dir.path().join("p.csv");
    std::fs::write(&p, "x,y,q1,q2,q3\n0.5,0.2,1,2\n").unwrap();
    let out = ik(dir.path(), &["--postures", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.ends_with(": row 2: expected 5 columns (x, y, q1, q2, q3), got 4\n"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists());
}

#[test]
fn smoothing_and_weight_flags() {
    let dir = tempfile::tempdir().unwrap();
    let out = ik(dir.path(), &["--weight", "1e4", "--smoothing", "1e-3"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8(out.stderr).unwrap(),
        "error: smoothing: give either a weight C or a smoothing, not both\n"
    );
    let out = ik(dir.path(), &["--smoothing", "nan"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8(out.stderr).unwrap(),
        "error: smoothing: λ must be a positive finite number, got NaN\n"
    );
    assert!(!dir.path().join("out").exists());
    // the default: the raw weight 1e4/R² of the paper's arm (R = 1), reported with the fit
    let out = ik(dir.path(), &[]);
    assert!(out.status.success(), "{out:?}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/report.json")).unwrap())
            .unwrap();
    let model = &report["posture_model"];
    assert_eq!(model["smoothing"]["weight"], 1e4, "{model}");
    assert_eq!(model["smoothing"]["requested"], serde_json::Value::Null);
    assert!(model["warnings"].is_array());
    assert!(
        report["raw_angle_spline"]["smoothing"]["lambda"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}

/// The default law (null-space, routed) and `--law eq8` on the default path, and the
/// warnings for flags or arms the null-space law does not use. The bounds are issue 22's
/// targets; see docs/decisions/0031 for the measurements quoted.
#[test]
fn the_default_law_and_eq8() {
    let dir = tempfile::tempdir().unwrap();
    let read = || -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/report.json")).unwrap())
            .unwrap()
    };
    let out = ik(dir.path(), &["--lambda2", "0.02"]);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        String::from_utf8(out.stderr).unwrap(),
        "warning: --lambda1 and --lambda2 have no effect with --law null-space\n"
    );
    let r = read();
    let (p, rmrc) = (&r["controllers"]["posture"], &r["controllers"]["rmrc"]);
    assert_eq!(p["settings"]["law"], "null-space");
    assert_eq!(p["settings"]["pull"], "routed along the self-motion");
    assert_eq!(p["settings"]["lambda2"], serde_json::Value::Null);
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    // measured RMS 3.9e-7 against RMRC's 2.7e-4; the target is 1.5 × RMRC's
    assert!(f(&p["rms_tracking_error"]) <= 1.5 * f(&rmrc["rms_tracking_error"]));
    // measured mean distance 0.109 against the floor 0.103 and RMRC's 1.56
    let (d, floor) = (
        f(&p["distance_to_q_pred"]["mean"]),
        f(&r["path"]["distance_floor_rad"]["mean"]),
    );
    assert!(d < floor + 0.02 && d < 0.1 * f(&rmrc["distance_to_q_pred"]["mean"]));
    assert!(r["posture_model"]["solver_iterations"].as_u64().unwrap() <= 10);

    let out = ik(dir.path(), &["--law", "eq8", "--lambda2", "0.02"]);
    assert!(out.status.success() && out.stderr.is_empty(), "{out:?}");
    let p = &read()["controllers"]["posture"];
    assert_eq!(p["settings"]["law"], "eq8");
    assert_eq!(p["settings"]["lambda2"], 0.02);

    // a four-joint arm: no routing, said on stderr and in the report (2-step path, quick)
    let t = dir.path().join("t.csv");
    std::fs::write(&t, "0.5,0.2\n0.45,0.25\n").unwrap();
    let arm = [
        "--links",
        "0.3,0.3,0.2,0.2",
        "--trajectory",
        t.to_str().unwrap(),
    ];
    let out = ik(dir.path(), &arm);
    assert!(out.status.success(), "{out:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with("warning: --law null-space routes along the self-motion only for 3-joint arms; this 4-joint arm"),
        "{err}"
    );
    let r = read();
    assert_eq!(r["path"]["distance_floor_rad"], serde_json::Value::Null);
    assert!(r["controllers"]["posture"]["settings"]["pull"]
        .as_str()
        .unwrap()
        .starts_with("descent"));
}
