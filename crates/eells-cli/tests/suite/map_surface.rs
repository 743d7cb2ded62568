//! `eells map-surface`: end-to-end runs on small grids (files, counts, report bounds, the
//! Fig. 4 effects as numbers) and one test per class of bad input (exit status 2, one
//! `error:` line naming the culprit, no output directory).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn eells(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eells"))
        .arg("map-surface")
        .args(args)
        .output()
        .unwrap()
}

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
        .to_str()
        .unwrap()
        .to_string()
}

/// The four markers of Fig. 4 (examples/data/sphere_markers.csv).
fn sphere_markers() -> String {
    repo("examples/data/sphere_markers.csv")
}

/// Run, expect success and at most `warning:` lines on stderr; returns those lines.
fn run_ok(args: &[&str]) -> Vec<String> {
    let out = eells(args);
    assert!(out.status.success(), "{out:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.lines().all(|l| l.starts_with("warning: ")), "{err}");
    err.lines().map(String::from).collect()
}

fn report(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

fn num(v: &Value, path: &str) -> f64 {
    let mut x = v;
    for k in path.split('.') {
        x = &x[k];
    }
    x.as_f64().unwrap_or_else(|| panic!("{path}: {x:?}"))
}

/// Run the four-marker sphere problem with all three methods on a 12 × 12 grid.
fn sphere_comparison(dir: &Path, weight: &str) -> (Value, PathBuf) {
    let out = dir.join("out");
    run_ok(&[
        "--mesh",
        "sphere",
        "--markers",
        &sphere_markers(),
        "--grid",
        "12",
        "--weight",
        weight,
        "--compare",
        "--size",
        "96",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    (report(&out), out)
}

fn method<'a>(r: &'a Value, name: &str) -> &'a Value {
    r["comparison"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["method"] == name)
        .unwrap_or_else(|| panic!("no {name} in the comparison"))
}

#[test]
fn sphere_run_writes_a_complete_textured_mesh_and_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let (r, out) = sphere_comparison(dir.path(), "1e6");
    // 12 × 12 nodes: 144 vertices, texture coordinates and normals, 2 · 11² triangles
    let obj = std::fs::read_to_string(out.join("map.obj")).unwrap();
    let count = |p: &str| obj.lines().filter(|l| l.starts_with(p)).count();
    assert_eq!(
        (count("v "), count("vt "), count("vn "), count("f ")),
        (144, 144, 144, 242)
    );
    assert!(obj.contains("mtllib map.mtl\n") && obj.contains("usemtl map\n"));
    // every vertex lies on the unit sphere, every vt in the unit square, indices in range
    for l in obj.lines() {
        let f: Vec<&str> = l.split_whitespace().collect();
        match f[0] {
            "v" => {
                let p: Vec<f64> = f[1..].iter().map(|x| x.parse().unwrap()).collect();
                let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                assert!((r - 1.0).abs() < 1e-12, "{l}");
            }
            "vt" => {
                let t: Vec<f64> = f[1..].iter().map(|x| x.parse().unwrap()).collect();
                assert!(t.iter().all(|x| (0.0..=1.0).contains(x)), "{l}");
            }
            "f" => {
                for c in &f[1..] {
                    let i: usize = c.split('/').next().unwrap().parse().unwrap();
                    assert!((1..=144).contains(&i), "{l}");
                }
            }
            _ => {}
        }
    }
    let mtl = std::fs::read_to_string(out.join("map.mtl")).unwrap();
    assert!(mtl.contains("newmtl map") && mtl.contains("map_Kd texture.png"));
    let tex = image::open(out.join("texture.png")).unwrap();
    assert_eq!((tex.width(), tex.height()), (512, 512));
    let render = image::open(out.join("render.png")).unwrap().to_rgb8();
    assert_eq!((render.width(), render.height()), (96, 96));
    // the default view looks at the sphere from the markers' mean direction, inside the
    // mapped patch: the centre shows the (coloured) checkerboard, not the grey sphere (r = g =
    // b), and the corners the white background
    let c = render.get_pixel(48, 48).0;
    assert!(c[0] != c[1] || c[1] != c[2], "centre pixel {c:?} is grey");
    assert_eq!(render.get_pixel(0, 95).0, [255, 255, 255]);
    let grey = render.get_pixel(48, 90).0;
    assert!(
        grey[0] == grey[1] && grey[1] == grey[2] && grey[0] < 250,
        "{grey:?}"
    );
    let compare = image::open(out.join("compare.png")).unwrap();
    assert_eq!((compare.width(), compare.height()), (3 * 96, 96));

    // the report: the chosen method (eells) at the top level, every method in the comparison
    assert_eq!(r["method"], "eells");
    assert_eq!(r["markers"].as_array().unwrap().len(), 4);
    assert!(r["solver"]["converged"].as_bool().unwrap());
    // targets are unit vectors already: snapped by nothing
    assert!(num(&r, "marker_errors.max_snap_distance") < 1e-15);
    // C = 1e6: the markers are interpolated; the misfit scales like 1/C (1e-3 at C = 1e4,
    // 1e-5 at 1e6 measured), so 1e-4 is 10× above what we see and 10× below C = 1e4
    for m in ["eells", "harmonic", "project"] {
        let e = num(method(&r, m), "marker_errors.max_geodesic");
        assert!(e < 1e-4, "{m}: marker error {e}");
    }
    // each energy is lowest for the map that minimises it (the same data term, C = 1e6)
    let energy = |m: &str, e: &str| num(method(&r, m), &format!("energies.{e}"));
    assert!(energy("eells", "eells") < energy("project", "eells"));
    assert!(energy("eells", "eells") < energy("harmonic", "eells"));
    assert!(energy("harmonic", "harmonic") < energy("eells", "harmonic"));
    assert!(energy("harmonic", "harmonic") < energy("project", "harmonic"));
}

#[test]
fn fig4_fish_eye_of_the_projection_and_contraction_of_the_harmonic_map() {
    let dir = tempfile::tempdir().unwrap();
    let (r, _) = sphere_comparison(dir.path(), "1e4");
    let (eells, harmonic, project) = (
        method(&r, "eells"),
        method(&r, "harmonic"),
        method(&r, "project"),
    );
    let spread = |m: &Value| num(m, "distortion.all_cells.area_ratio.spread_q95_q05");
    let area = |m: &Value| num(m, "distortion.all_cells.mapped_area");
    let hull = |m: &Value| num(m, "hull.hull_area_ratio");
    // Fish-eye: the projected plane's cells vary in area by q95/q5 = 7.3 (measured, 12 × 12;
    // 8.0 at 16 × 16), Eells' by 2.1 — the data's own stretch (a 90° × 45° patch); require 2.5×.
    assert!(
        spread(project) > 2.5 * spread(eells),
        "{} vs {}",
        spread(project),
        spread(eells)
    );
    // Contraction: the harmonic image of the square has about a quarter of Eells' area
    // (0.65 vs 2.43 measured; it shrinks further under refinement), require below half …
    assert!(
        area(harmonic) < 0.5 * area(eells),
        "{} vs {}",
        area(harmonic),
        area(eells)
    );
    // … and it fills only part of the markers' hull (0.59 measured), Eells most of it
    // (0.88); the projection of the plane through four coplanar markers is exactly the
    // spherical hull, so its ratio is 1 up to the grid's bilinear error (0.980 at 12 × 12,
    // 0.990 at 16 × 16, 0.997 at 21 × 21 measured) — an independent check of the hull area.
    assert!(hull(harmonic) < 0.7, "{}", hull(harmonic));
    assert!(hull(eells) > 0.8, "{}", hull(eells));
    assert!((hull(project) - 1.0).abs() < 0.03, "{}", hull(project));
}

#[test]
fn an_earlier_output_is_replaced_and_a_foreign_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let args = |out: &Path| {
        vec![
            "--mesh".to_string(),
            "sphere".into(),
            "--markers".into(),
            sphere_markers(),
            "--grid".into(),
            "6".into(),
            "--size".into(),
            "64".into(),
            "--out".into(),
            out.to_str().unwrap().into(),
        ]
    };
    let a = args(&out);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    run_ok(&a);
    std::fs::write(out.join("stale.txt"), "x").unwrap();
    run_ok(&a);
    assert!(
        !out.join("stale.txt").exists(),
        "the old output was not replaced"
    );
    assert!(out.join("report.json").exists());
    // no temporary directories left behind
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["out".to_string()]);

    let foreign = dir.path().join("mine");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "keep me").unwrap();
    let b = args(&foreign);
    let b: Vec<&str> = b.iter().map(String::as_str).collect();
    let o = eells(&b);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1);
    assert!(
        err.contains("--out") && err.contains("not an earlier output"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(foreign.join("notes.txt")).unwrap(),
        "keep me"
    );
}

/// Run with `markers` (CSV text, or None for the Fig. 4 file) and `extra` arguments; expect
/// failure. Returns the one stderr line with the temporary directory replaced by `TMP`.
fn fails(markers: Option<&str>, extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("markers.csv");
    let markers_path = match markers {
        Some(text) => {
            std::fs::write(&path, text).unwrap();
            path.to_str().unwrap().to_string()
        }
        None => sphere_markers(),
    };
    let out = dir.path().join("out");
    let mut args = vec!["--markers", &markers_path, "--size", "64"];
    if !extra.contains(&"--grid") {
        args.extend(["--grid", "6"]);
    }
    if !extra.contains(&"--mesh") {
        args.extend(["--mesh", "sphere"]);
    }
    args.extend(extra);
    let o_str = out.to_str().unwrap().to_string();
    args.extend(["--out", &o_str]);
    let o = eells(&args);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(o.stdout.is_empty(), "{o:?}");
    assert!(!out.exists(), "the output directory was created");
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err:?}");
    // no temporary directory left behind either
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().starts_with(".eells"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    err.trim_end()
        .replace(dir.path().to_str().unwrap(), "TMP")
        .to_string()
}

#[test]
fn missing_files_are_named() {
    let e = fails(None, &["--texture", "/nonexistent/t.png"]);
    assert!(
        e.starts_with("error: /nonexistent/t.png: cannot read:"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none.csv");
    let o = eells(&[
        "--mesh",
        "sphere",
        "--markers",
        missing.to_str().unwrap(),
        "--out",
        dir.path().join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(
        err.starts_with(&format!("error: {}: cannot read:", missing.display())),
        "{err}"
    );
    assert!(!dir.path().join("out").exists());
}

#[test]
fn bad_marker_lines_are_named_with_file_and_line() {
    assert_eq!(
        fails(Some("u,v,x,y,z\n0.2,0.2,1,0,0\n0.5,0.5,0,1\n"), &[]),
        "error: TMP/markers.csv:3: expected 5 values u,v,x,y,z (and optionally a name), got 4"
    );
    assert_eq!(
        fails(Some("0.2,0.2,1,0,0\n0.5,abc,0,1,0\n"), &[]),
        "error: TMP/markers.csv:2: v: not a number: \"abc\""
    );
    assert_eq!(
        fails(Some("u,v,x,y,z\n0.2,0.2,1,0,0\n# c\n-0.1,0.5,0,1,0\n"), &[]),
        "error: TMP/markers.csv:4: u = -0.1 is outside [0, 1]"
    );
    assert_eq!(
        fails(Some("0.2,0.2,1,0,0\n0.5,1.5,0,1,0\n"), &[]),
        "error: TMP/markers.csv:2: v = 1.5 is outside [0, 1]"
    );
    assert_eq!(
        fails(Some("0.2,0.2,1,0,0\n0.5,0.5,0,NaN,0\n"), &[]),
        "error: TMP/markers.csv:2: y: not a finite number: NaN"
    );
    assert_eq!(
        fails(Some("0.2,0.2,1,0,0\n0.5,0.5,0,0,0\n"), &[]),
        "error: TMP/markers.csv:2: the target is the centre of the sphere, which has no closest point on it"
    );
    // sphere diagonal 2√3 = 3.464: 5 % is 0.173; a target at radius 1.5 is 0.5 off (14.4 %)
    assert_eq!(
        fails(Some("0.2,0.2,1,0,0\n0.5,0.5,0,1.5,0\n"), &[]),
        "error: TMP/markers.csv:2: the target is 5.000e-1 from the surface, 14.4 % of its \
         bounding-box diagonal 3.464e0, more than --max-snap 0.05 allows (other units or \
         another model?)"
    );
    // an overflowing target is refused the same way, not collapsed onto one point
    assert!(fails(Some("0.2,0.2,1,0,0\n0.5,0.5,1e308,0,0\n"), &[])
        .starts_with("error: TMP/markers.csv:2: the target is inf from the surface"));
    assert_eq!(
        fails(
            Some("0.2,0.2,1,0,0\n0.5,0.5,0,1.5,0\n"),
            &["--max-snap", "0"]
        ),
        "error: --max-snap: invalid value \"0\": must be a positive finite number"
    );
    // a larger allowance takes the marker (snapped, as before)
    let dir = tempfile::tempdir().unwrap();
    let markers = dir.path().join("m.csv");
    std::fs::write(&markers, "0.2,0.2,1,0,0\n0.5,0.5,0,1.5,0\n0.8,0.8,0,0,1\n").unwrap();
    let out = dir.path().join("out");
    let o = eells(&[
        "--markers",
        markers.to_str().unwrap(),
        "--mesh",
        "sphere",
        "--grid",
        "6",
        "--size",
        "64",
        "--max-snap",
        "0.2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    assert_eq!(
        fails(Some("# nothing\n"), &[]),
        "error: TMP/markers.csv: no markers (expected lines u,v,x,y,z)"
    );
}

#[test]
fn an_unreadable_texture_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let tex = dir.path().join("t.png");
    std::fs::write(&tex, b"this is not a png").unwrap();
    let e = fails(None, &["--texture", tex.to_str().unwrap()]);
    assert!(
        e.starts_with(&format!("error: {}: not a readable image", tex.display())),
        "{e}"
    );
}

#[test]
fn bad_flags_are_named() {
    assert_eq!(
        fails(None, &["--grid", "2"]),
        "error: --grid: must be between 3 and 1001, got 2"
    );
    assert_eq!(
        fails(None, &["--view", "1,0"]),
        "error: --view: expected three numbers DX,DY,DZ, got \"1,0\""
    );
    assert_eq!(
        fails(None, &["--weight", "-1"]),
        "error: --weight: invalid value \"-1\": must be a positive finite number"
    );
    assert_eq!(
        fails(None, &["--weight", "1e4", "--smoothing", "interpolate"]),
        "error: smoothing: give either a weight C or a smoothing, not both"
    );
    assert_eq!(
        fails(None, &["--smoothing", "-3"]),
        "error: smoothing: λ must be a positive finite number, got -3"
    );
    assert_eq!(
        fails(None, &["--smoothing", "smooth"]),
        "error: smoothing: must be \"interpolate\", \"auto\" or a positive number λ, got \"smooth\""
    );
}

#[test]
fn by_default_the_map_passes_through_the_markers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let base = [
        "--mesh",
        "sphere",
        "--markers",
        &sphere_markers(),
        "--grid",
        "12",
    ];
    let warnings = run_ok(&[&base[..], &["--size", "64", "--quiet", "--out", o]].concat());
    assert!(warnings.is_empty(), "{warnings:?}");
    let r = report(&out);
    assert_eq!(r["smoothing"]["requested"], "interpolate");
    assert!(num(&r, "smoothing.max_residual") < 1e-8);
    assert!(
        num(&r, "marker_errors.max_geodesic") < 1e-8,
        "{}",
        r["marker_errors"]
    );
    assert_eq!(r["warnings"], serde_json::json!([]));
    assert_eq!(r["grid"]["points"], serde_json::json!([12, 12]));
    // a smoothing λ follows the markers less closely
    run_ok(
        &[
            &base[..],
            &["--smoothing", "1e-2", "--size", "64", "--quiet", "--out", o],
        ]
        .concat(),
    );
    let r = report(&out);
    assert_eq!(r["smoothing"]["requested"], 1e-2);
    assert!(num(&r, "marker_errors.max_geodesic") > 1e-4);
}

#[test]
fn marker_weights_are_sample_weights() {
    let dir = tempfile::tempdir().unwrap();
    let fig4 = std::fs::read_to_string(sphere_markers()).unwrap();
    let rows: Vec<&str> = fig4
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter(|l| l.as_bytes()[0].is_ascii_digit())
        .collect();
    let weighted = |extra: &str| -> String {
        let mut t = String::from("u,v,x,y,z,w\n");
        for r in &rows {
            t += &format!("{},1\n", r.trim());
        }
        t + extra
    };
    let run = |name: &str, text: String| {
        let m = dir.path().join(format!("{name}.csv"));
        std::fs::write(&m, text).unwrap();
        let out = dir.path().join(name);
        run_ok(&[
            "--mesh",
            "sphere",
            "--markers",
            m.to_str().unwrap(),
            "--grid",
            "12",
            "--size",
            "64",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        obj_vertices(&out.join("map.obj"))
    };
    // a marker of weight 0 is no marker
    let plain = run("plain", weighted(""));
    let ignored = run("ignored", weighted("0.5,0.5,0,0,-1,0\n"));
    let diff = plain
        .iter()
        .zip(&ignored)
        .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
        .fold(0.0, f64::max);
    assert!(diff < 1e-9, "{diff}");
    assert_eq!(
        fails(Some(&weighted("0.5,0.5,0,0,-1,-1\n")), &[]),
        format!(
            "error: TMP/markers.csv:{}: w: a weight must be a finite number ≥ 0, got -1",
            rows.len() + 2
        )
    );
}

/// A 9 × 9-vertex triangulated square [-2, 2]² in the plane z = 0, as OBJ text.
fn plane_obj() -> String {
    let mut s = String::new();
    for j in 0..9 {
        for i in 0..9 {
            s += &format!("v {} {} 0\n", -2.0 + 0.5 * i as f64, -2.0 + 0.5 * j as f64);
        }
    }
    for j in 0..8 {
        for i in 0..8 {
            let a = 1 + i + 9 * j;
            s += &format!(
                "f {} {} {}\nf {} {} {}\n",
                a,
                a + 1,
                a + 10,
                a,
                a + 10,
                a + 9
            );
        }
    }
    s
}

fn obj_vertices(path: &Path) -> Vec<[f64; 3]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("v "))
        .map(|l| {
            let v: Vec<f64> = l[2..]
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

#[test]
fn on_a_plane_mesh_the_eells_map_is_the_thin_plate_spline() {
    // In a plane the Eells energy is the thin-plate energy and the projection is the identity
    // on the plane, so `eells` (Newton on the mesh manifold: closest points, tangent planes and
    // geodesics of the mesh) and `project` (the linear R³ spline) must agree — an independent
    // check of the mesh path end to end.
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("plane.obj");
    std::fs::write(&mesh, plane_obj()).unwrap();
    let markers = dir.path().join("m.csv");
    // the last target lies 0.2 above the plane: snapped to (0.05, 0, 0)
    std::fs::write(
        &markers,
        "0.2,0.2,-0.3,-0.3,0\n0.8,0.2,0.3,-0.3,0\n0.2,0.8,-0.3,0.3,0\n0.8,0.8,0.3,0.35,0\n0.5,0.5,0.05,0,0.2\n",
    )
    .unwrap();
    let run = |method: &str| {
        let out = dir.path().join(method);
        run_ok(&[
            "--mesh",
            mesh.to_str().unwrap(),
            "--markers",
            markers.to_str().unwrap(),
            "--grid",
            "9",
            "--method",
            method,
            // the quadratic problem of eq. (3) with the raw weight (an interpolation on the
            // mesh stops at the precision of its closest points)
            "--weight",
            "1e4",
            "--size",
            "64",
            "--out",
            out.to_str().unwrap(),
        ]);
        out
    };
    let (a, b) = (run("eells"), run("project"));
    let (va, vb) = (
        obj_vertices(&a.join("map.obj")),
        obj_vertices(&b.join("map.obj")),
    );
    assert_eq!(va.len(), 81);
    let diff = va
        .iter()
        .zip(&vb)
        .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
        .fold(0.0, f64::max);
    // both solve the same quadratic problem, Newton to a relative step of 1e-10
    assert!(diff < 1e-7, "eells and project differ by {diff}");
    assert!(va.iter().all(|p| p[2].abs() < 1e-12));
    let r = report(&a);
    assert!(r["solver"]["converged"].as_bool().unwrap());
    assert!((num(&r, "marker_errors.max_snap_distance") - 0.2).abs() < 1e-12);
    let snapped = &r["markers"][4]["snapped"];
    assert!((snapped[0].as_f64().unwrap() - 0.05).abs() < 1e-12 && snapped[2] == 0.0);
    // the plane is flat: the target hull is the flat polygon, its image nearly fills it
    let ratio = num(&r, "hull.hull_area_ratio");
    assert!((ratio - 1.0).abs() < 0.05, "{ratio}");
}

#[test]
fn a_broken_mesh_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("broken.obj");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap();
    let e = fails(None, &["--mesh", mesh.to_str().unwrap()]);
    assert!(
        e.starts_with(&format!("error: --mesh: {}: ", mesh.display()))
            && e.contains("out of range"),
        "{e}"
    );
    let e = fails(None, &["--mesh", "/nonexistent/m.obj"]);
    assert!(e.starts_with("error: --mesh: /nonexistent/m.obj: "), "{e}");
    let e = fails(None, &["--mesh", "surface.stl"]);
    assert!(e.contains("unknown mesh format"), "{e}");
}

#[test]
fn on_the_bunny_each_method_minimises_its_own_energy() {
    // Fig. 1's markers on the real 10 000-triangle bunny, a coarse 11 × 11 grid
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_ok(&[
        "--mesh",
        &repo("examples/data/bunny_5k.obj"),
        "--markers",
        &repo("examples/data/bunny_markers.csv"),
        "--grid",
        "11",
        "--weight",
        "1e4",
        "--compare",
        "--size",
        "64",
        "--out",
        out.to_str().unwrap(),
    ]);
    let r = report(&out);
    let obj = std::fs::read_to_string(out.join("map.obj")).unwrap();
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), 200);
    let energy = |m: &str, e: &str| num(method(&r, m), &format!("energies.{e}"));
    assert!(energy("eells", "eells") < energy("project", "eells"));
    assert!(energy("eells", "eells") < energy("harmonic", "eells"));
    assert!(energy("harmonic", "harmonic") < energy("eells", "harmonic"));
    // the bunny is 0.16 m long; at C = 1e4 the markers are met to 0.1 mm (measured 9e-5 m
    // on 21 × 21); 1 mm leaves room for the coarse grid
    for m in ["eells", "harmonic", "project"] {
        let e = num(method(&r, m), "marker_errors.max_geodesic");
        assert!(e < 1e-3, "{m}: {e}");
    }
    // the marker targets were picked among the mesh's vertices, which the smooth surface
    // passes within O(r²κ) (measured 3.1e-4 m, 1.2e-3 of the 0.25 m diagonal)
    assert!(num(&r, "marker_errors.max_snap_distance") < 1e-3);
    assert_eq!(r["surface_model"], "smooth");
    // contraction of the harmonic map (0.31 vs 0.92 on 21 × 21)
    assert!(num(method(&r, "harmonic"), "hull.hull_area_ratio") < 0.6);
    assert!(num(method(&r, "eells"), "hull.hull_area_ratio") > 0.8);
}

#[test]
fn on_the_bunny_the_smooth_surface_model_converges_to_a_small_gradient() {
    // Fig. 1's command at 21 × 21 (the README's grid): with the smooth surface model Newton
    // reaches the tolerance with a gradient of 2.5e-13 (the flat model stalls after 50 steps
    // with 6.8e-2 left, decision 0029); 1e-8 separates the two by orders of magnitude.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run_ok(&[
        "--mesh",
        &repo("examples/data/bunny_5k.obj"),
        "--markers",
        &repo("examples/data/bunny_markers.csv"),
        "--grid",
        "21",
        "--weight",
        "1e4",
        "--size",
        "64",
        "--out",
        out.to_str().unwrap(),
    ]);
    let r = report(&out);
    assert_eq!(r["solver"]["converged"], true, "{}", r["solver"]);
    assert_eq!(r["solver"]["stop"], "tolerance");
    let g = num(&r, "solver.gradient_norm");
    assert!(g < 1e-8, "gradient {g}");
    assert_eq!(r["projection_failures"], 0);
    // superlinear convergence: somewhere two successive steps each cut the gradient by more
    // than 100× (measured 0.15 → 3.0e-3 → 1.9e-5 → 1.3e-9 → 2.5e-13; a linearly converging
    // or stalling iteration does not)
    let g: Vec<f64> = r["solver"]["history"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["gradient_norm"].as_f64().unwrap())
        .collect();
    assert!(
        g.windows(3)
            .any(|w| w[1] < 1e-2 * w[0] && w[2] < 1e-2 * w[1]),
        "{g:?}"
    );
}
