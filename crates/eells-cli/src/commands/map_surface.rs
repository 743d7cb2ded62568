//! `eells map-surface --mesh MESH --markers MARKERS.csv --out DIR`: map the unit square onto
//! a surface N ⊂ R³ through a few markers (Sec. 4.3 of the paper, Figs. 1, 4, 5).
//!
//! Ψ: [0, 1]² → N is one of
//! * `eells` — the manifold-valued thin-plate spline, S_Eells + C Σ d²(yᵢ, Ψ(xᵢ)) (eqs. 1, 3);
//! * `harmonic` — the same with the harmonic energy ∫ |dΨ|² (eq. 9);
//! * `project` — the thin-plate spline in R³ (eq. 3 with N = R³), projected onto N pointwise
//!   (the paper's Fig. 4b).
//!
//! Between grid nodes the map is π(bilinear interpolant of the node values), π the closest
//! point projection onto N. `--mesh sphere` is the analytic unit sphere. The marker targets
//! are snapped to N (closest point) and the snap distances reported; targets further off than
//! [`Target::silent_snap`] are counted in a `warning:` line and the report's `input`, or
//! refused under `--strict`. `--smoothing` (default
//! `interpolate`: through every marker) or a raw `--weight C` decide how closely the map
//! follows the markers; a `w` column in the markers file weighs them. Every line of the fits'
//! warnings is printed as `warning: …` on stderr.
//!
//! Output (written into a temporary directory renamed to DIR at the end, so a failure leaves
//! no partial output): `map.obj` + `map.mtl` + `texture.png` (the mapped grid as a triangle
//! mesh with (u, v) texture coordinates), `render.png` (the textured map over the grey
//! surface), `report.json` (energies, marker errors, distortion — see
//! [`crate::surface_report`]) and, with `--compare`, `compare.png` (project | harmonic |
//! Eells side by side, the paper's Fig. 4 b–d) with all three methods in the report.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use eells::manifold::{Euclidean, Manifold};
use eells::{
    Differences, Energy, Grid, GridReport, InputReport, InputTolerance, Problem, Sample, Smoothing,
    SmoothingReport, SolveReport, SolverOptions,
};
use eells_apps::Weighting;
use image::{Rgb, RgbImage};
use nalgebra::{distance, Point3, Vector3};
use serde_json::{json, Value};

use super::differences_arg::DifferencesArg;
use super::markers_csv::{read_markers, Marker};
use super::smoothing_args::{self, grid_json, input_json, print_warnings, smoothing_json};
use super::{read_image, CliError};
use crate::output_dir::OutputDir;
use crate::png_output;
use crate::progress::Spinner;
use crate::render::coverage::Mask;
use crate::render::raster::{Camera, Paint, Raster, Vertex};
use crate::render::text;
use crate::surface_report::{convex_hull, polygon_area, target_hull_area, Cells};
use crate::surface_target::{normalize_or, Target};

/// Written into every report; an existing DIR whose report.json contains it is replaced.
const REPORT_TAG: &str = "\"command\": \"eells map-surface\"";
/// Mapped-grid subdivision for drawing: about this many sub-cells per side.
const DRAW_CELLS: usize = 160;

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MapMethod {
    /// Manifold-valued thin-plate spline (Eells energy, eq. 1).
    Eells,
    /// Harmonic energy (eq. 9): piecewise geodesic, contracts.
    Harmonic,
    /// Thin-plate spline in R^3, then projected onto the surface (Fig. 4b).
    Project,
}

impl MapMethod {
    fn name(self) -> &'static str {
        match self {
            MapMethod::Eells => "eells",
            MapMethod::Harmonic => "harmonic",
            MapMethod::Project => "project",
        }
    }
    /// "(b) name" etc.: the panel letter of Fig. 4, a space, then the name.
    fn title(self) -> &'static str {
        match self {
            MapMethod::Eells => "(d) Eells",
            MapMethod::Harmonic => "(c) harmonic",
            MapMethod::Project => "(b) R³ spline, projected",
        }
    }
}

/// `--surface-model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SurfaceModel {
    /// The smooth surface through the vertex tangent planes (`SmoothMeshSurface`).
    Smooth,
    /// The flat triangles with interpolated normals (`MeshSurface`).
    Flat,
}

/// Arguments of `eells map-surface`.
#[derive(Debug, Clone, clap::Args)]
pub struct MapSurfaceArgs {
    /// Target surface: an OBJ or PLY triangle mesh, or `sphere` for the analytic unit sphere
    /// (a file named "sphere" is `./sphere`).
    #[arg(long, value_name = "MESH")]
    pub mesh: PathBuf,
    /// Surface model of a mesh: `smooth` (default: the C⁴ surface through the vertex tangent
    /// planes, on which Newton converges) or `flat` (the triangles with interpolated normals,
    /// the paper's setting; its objective is only piecewise smooth).
    #[arg(long, value_enum, default_value = "smooth")]
    pub surface_model: SurfaceModel,
    /// Markers: CSV lines u,v,x,y,z with an optional name ((u, v) in [0, 1]^2, target in R^3; header optional).
    #[arg(long, value_name = "MARKERS.csv")]
    pub markers: PathBuf,
    /// Grid nodes per side of the unit square (3 to 1001).
    #[arg(long, value_name = "N", default_value_t = 41)]
    pub grid: usize,
    /// Texture image (PNG or JPEG), v upwards; default: a coloured checkerboard.
    #[arg(long, value_name = "IMG.png")]
    pub texture: Option<PathBuf>,
    /// The map.
    #[arg(long, value_enum, default_value = "eells")]
    pub method: MapMethod,
    /// Stencils of the eells and harmonic maps onto the sphere: `log-map` (default there) or
    /// `embedded` (the paper's); meshes have the embedded ones only.
    #[arg(long, value_enum)]
    pub differences: Option<DifferencesArg>,
    /// How closely the map follows the markers: `interpolate` (default: through every
    /// marker), `auto` (λ by generalised cross-validation) or a scale-free λ > 0.
    #[arg(long, value_name = "interpolate|auto|λ", allow_negative_numbers = true)]
    pub smoothing: Option<String>,
    /// Raw data weight C of eq. (3) (positive), instead of --smoothing.
    #[arg(long, value_name = "C", value_parser = parse_positive, allow_negative_numbers = true)]
    pub weight: Option<f64>,
    /// View direction towards the viewer, `auto` (mean normal at the markers) or DX,DY,DZ.
    #[arg(long, value_name = "auto|DX,DY,DZ", default_value = "auto")]
    pub view: String,
    /// Screen "up" direction UX,UY,UZ (default +z for the sphere, +y for meshes).
    #[arg(long, value_name = "UX,UY,UZ")]
    pub up: Option<String>,
    /// Picture size in pixels (64 to 4096; compare.png is three of these side by side).
    #[arg(long, value_name = "PX", default_value_t = 800)]
    pub size: u32,
    /// Also fit the other two methods: compare.png and a "comparison" in the report.
    #[arg(long)]
    pub compare: bool,
    /// Refuse a marker target farther from the surface than this fraction of the surface's
    /// bounding-box diagonal (a target is snapped to its closest point; one far off is
    /// usually given in other units or for another mesh).
    #[arg(long, value_name = "FRACTION", default_value_t = DEFAULT_MAX_SNAP,
          value_parser = parse_positive, allow_negative_numbers = true)]
    pub max_snap: f64,
    /// Maximum Newton iterations.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub max_iterations: usize,
    /// Convergence tolerance: largest change of a grid value in one step, relative to
    /// max(1, largest |coordinate| of the targets) (default 1e-10 on the sphere and the smooth
    /// surface model; with `--surface-model flat`, 1e-5 of the bounding-box diagonal, as that
    /// objective is only piecewise smooth).
    #[arg(long, value_name = "T", value_parser = parse_positive, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Refuse marker targets off the surface (further than 1e-6 from the unit sphere, 1e-4
    /// of the bounding-box diagonal from a mesh) instead of snapping them with a warning.
    #[arg(long)]
    pub strict: bool,
    /// No progress spinner.
    #[arg(long, short)]
    pub quiet: bool,
    /// Output directory (must not exist, be empty, or hold an earlier map-surface output).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Default of `--max-snap`: 5 % of the bounding-box diagonal, far more than a marker placed
/// on a rendering of the surface or read off a scan is off (10⁻³ or less), far less than a
/// marker in the wrong units or of another model.
pub const DEFAULT_MAX_SNAP: f64 = 0.05;

fn parse_positive(s: &str) -> Result<f64, String> {
    let c: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if c.is_finite() && c > 0.0 {
        Ok(c)
    } else {
        Err("must be a positive finite number".into())
    }
}

fn parse_vector(s: &str, flag: &str) -> Result<[f64; 3], CliError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || CliError::new(flag, format!("expected three numbers DX,DY,DZ, got {s:?}"));
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut v = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p.parse::<f64>().map_err(|_| bad())?;
        if !v[k].is_finite() {
            return Err(bad());
        }
    }
    if Vector3::from(v).norm() < 1e-12 {
        return Err(CliError::new(flag, "must not be the zero vector"));
    }
    Ok(v)
}

/// A snapped marker.
struct Snap {
    marker: Marker,
    target: [f64; 3],
    distance: f64,
}

/// One fitted map: node values z_k ∈ R³ (on N except for `project`, where they are the
/// R³ spline's values) and their projections onto N.
struct Fitted {
    method: MapMethod,
    z: Vec<f64>,
    nodes: Vec<[f64; 3]>,
    solver: Option<SolveReport>,
    free_solver: Option<SolveReport>,
    smoothing: SmoothingReport,
    grid: GridReport,
    warnings: Vec<String>,
    seconds: f64,
}

impl Fitted {
    /// Ψ(u, v) = π(bilinear interpolant of z).
    fn eval(&self, grid: &Grid, target: &Target, uv: [f64; 2]) -> [f64; 3] {
        let st = grid.locate(&uv).expect("(u, v) inside the unit square");
        let mut z = [0.0; 3];
        for (&j, &w) in st.nodes.iter().zip(&st.weights) {
            for (za, ya) in z.iter_mut().zip(&self.z[3 * j..3 * j + 3]) {
                *za += w * ya;
            }
        }
        target.project(z)
    }
}

/// Run `eells map-surface`.
pub fn run(args: &MapSurfaceArgs) -> Result<(), CliError> {
    let weighting = smoothing_args::weighting(
        args.weight,
        args.smoothing.as_deref(),
        Weighting::Smoothing(Smoothing::Interpolate),
    )?;
    let input = read_inputs(args)?;
    let fits = fit_methods(args, &input, weighting)?;
    let files = outputs(args, &input, &fits)?;
    if let Some(line) = input.snapped.summary("markers snapped onto the surface") {
        eprintln!("warning: {line}");
    }
    if let Target::Smooth(m, _) = &input.target {
        let failed = m.projection_failures();
        if failed > 0 {
            eprintln!(
                "warning: {failed} closest-point projections onto the smooth surface stopped \
                 short of Newton's tolerance (their last iterates were used)"
            );
        }
    }
    for (i, f) in fits.maps.iter().enumerate() {
        let prefix = if i == 0 {
            String::new()
        } else {
            format!("{} (comparison): ", f.method.name())
        };
        print_warnings(&prefix, &f.warnings);
    }
    input.out.write(&files)
}

/// What `run` checks and reads before fitting.
struct Inputs {
    /// `--view` (None: `auto`) and `--up`.
    view: Option<[f64; 3]>,
    up: Option<[f64; 3]>,
    target: Target,
    /// The markers, snapped onto the target.
    snaps: Vec<Snap>,
    /// How far they were snapped (deviations relative to [`Target::size`]).
    snapped: InputReport,
    texture: RgbImage,
    /// How the report names the texture and the markers file.
    texture_name: String,
    markers_name: String,
    out: OutputDir,
}

/// Check the arguments and read every input, in the order their errors are reported.
fn read_inputs(args: &MapSurfaceArgs) -> Result<Inputs, CliError> {
    if !(3..=1001).contains(&args.grid) {
        return Err(CliError::new(
            "--grid",
            format!("must be between 3 and 1001, got {}", args.grid),
        ));
    }
    if !(64..=4096).contains(&args.size) {
        return Err(CliError::new(
            "--size",
            format!("must be between 64 and 4096, got {}", args.size),
        ));
    }
    let view = match args.view.trim() {
        "auto" => None,
        s => Some(parse_vector(s, "--view")?),
    };
    let up = args
        .up
        .as_deref()
        .map(|s| parse_vector(s, "--up"))
        .transpose()?;
    let markers = read_markers(&args.markers)?;
    let target = read_target(&args.mesh, args.surface_model)?;
    let (texture, texture_name) = match &args.texture {
        Some(p) => (read_image(p)?.to_rgb8(), p.display().to_string()),
        None => (checkerboard(512), "checkerboard (built in)".to_string()),
    };
    let out = OutputDir::check(&args.out, "--out", REPORT_TAG)?;
    let markers_name = args.markers.display().to_string();
    let (snaps, snapped) = snap_markers(markers, &target, &markers_name, args.strict)?;
    check_snap_distances(&snaps, &target, args.max_snap, &markers_name)?;
    Ok(Inputs {
        view,
        up,
        target,
        snaps,
        snapped,
        texture,
        texture_name,
        markers_name,
        out,
    })
}

/// Snap each marker's target onto the surface, and report how far: a marker further than
/// [`Target::silent_snap`] of the surface's size counts as normalised (warned about), or is
/// refused under `--strict`; errors name the line of the markers file.
fn snap_markers(
    markers: Vec<Marker>,
    target: &Target,
    name: &str,
    strict: bool,
) -> Result<(Vec<Snap>, InputReport), CliError> {
    let silent = target.silent_snap();
    let mut report = InputReport::new(InputTolerance::strict(strict));
    let snaps = markers
        .into_iter()
        .map(|m| {
            let at = format!("{name}:{}", m.line);
            let s = target.snap(m.target).ok_or_else(|| {
                CliError::new(
                    &at,
                    "the target is the centre of the sphere, which has no closest point on it",
                )
            })?;
            let deviation = s.distance / target.size();
            if deviation > silent {
                if strict {
                    return Err(CliError::new(
                        &at,
                        format!(
                            "the target is {deviation:.3e} off the surface (relative to its \
                             size), allowed {silent:e} with --strict"
                        ),
                    ));
                }
                report.normalised += 1;
            }
            report.values += 1;
            report.largest_deviation = report.largest_deviation.max(deviation);
            Ok(Snap {
                target: s.position,
                distance: s.distance,
                marker: m,
            })
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    Ok((snaps, report))
}

/// Refuse the first marker whose target is farther from the surface than `fraction` of its
/// bounding-box diagonal, naming its line.
fn check_snap_distances(
    snaps: &[Snap],
    target: &Target,
    fraction: f64,
    name: &str,
) -> Result<(), CliError> {
    let (lo, hi) = target.bounding_box();
    let diagonal = distance(&Point3::from(lo), &Point3::from(hi));
    // NaN or infinite distances (overflowing targets) are refused too
    match snaps
        .iter()
        .find(|s| !s.distance.is_finite() || s.distance > fraction * diagonal)
    {
        Some(s) => Err(CliError::new(
            format!("{name}:{}", s.marker.line),
            format!(
                "the target is {:.3e} from the surface, {:.1} % of its bounding-box diagonal \
                 {diagonal:.3e}, more than --max-snap {fraction} allows (other units or \
                 another model?)",
                s.distance,
                100.0 * s.distance / diagonal
            ),
        )),
        None => Ok(()),
    }
}

/// The problem every method shares, and the fitted maps.
struct Fits {
    grid: Grid,
    samples: Vec<Sample>,
    options: SolverOptions,
    manifold: Arc<dyn Manifold>,
    /// The `--method` map first, then (with `--compare`) the other two.
    maps: Vec<Fitted>,
}

/// Fit `--method`, and with `--compare` the other two methods, behind one spinner.
fn fit_methods(
    args: &MapSurfaceArgs,
    input: &Inputs,
    weighting: Weighting,
) -> Result<Fits, CliError> {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [args.grid, args.grid])?;
    let samples: Vec<Sample> = input
        .snaps
        .iter()
        .map(|s| Sample {
            x: s.marker.uv.to_vec(),
            y: s.target.to_vec(),
            w: s.marker.weight,
        })
        .collect();
    let options = SolverOptions {
        max_iterations: args.max_iterations,
        tolerance: args
            .tolerance
            .unwrap_or_else(|| default_tolerance(&input.target, &input.snaps)),
        ..SolverOptions::default()
    };
    let manifold = input.target.manifold();
    let spinner = Spinner::new(args.quiet);
    let methods: Vec<MapMethod> = if args.compare {
        let mut m = vec![args.method];
        m.extend(
            [MapMethod::Project, MapMethod::Harmonic, MapMethod::Eells]
                .into_iter()
                .filter(|&x| x != args.method),
        );
        m
    } else {
        vec![args.method]
    };
    let mut maps = Vec::new();
    for &method in &methods {
        let fit = fit(
            method,
            &grid,
            &input.target,
            &manifold,
            &samples,
            weighting,
            options,
            args.differences.map(DifferencesArg::library),
            &spinner,
        )?;
        maps.push(fit);
    }
    spinner.finish();
    Ok(Fits {
        grid,
        samples,
        options,
        manifold,
        maps,
    })
}

/// Every output file, rendered and serialised in memory (nothing is written yet).
fn outputs(
    args: &MapSurfaceArgs,
    input: &Inputs,
    fits: &Fits,
) -> Result<Vec<(String, Vec<u8>)>, CliError> {
    let target = &input.target;
    let (centre, radius) = scene_sphere(target);
    let toward = match input.view {
        Some(v) => v,
        None => auto_view(target, &input.snaps, centre),
    };
    let up = input.up.unwrap_or_else(|| target.default_up());
    let camera = Camera::looking_at(centre, radius, toward, up, args.size);
    let draw = target.draw_mesh();
    let picture = |f: &Fitted, title: &str| {
        render_map(
            target,
            &draw,
            &fits.grid,
            f,
            &input.snaps,
            &input.texture,
            &camera,
            radius,
            args.size,
            title,
        )
    };
    let main = &fits.maps[0];
    let render_png = picture(main, &main.method.title()[4..]);

    let summaries: Vec<Value> = fits
        .maps
        .iter()
        .map(|f| {
            summary(
                f,
                &fits.grid,
                target,
                &fits.manifold,
                &fits.samples,
                &input.snaps,
            )
        })
        .collect::<Result<_, CliError>>()?;
    let mut report = report_json(args, input, fits, (toward, up), &summaries[0]);
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    if args.compare {
        let obj = report.as_object_mut().expect("object");
        obj.insert("comparison".into(), Value::Array(summaries.clone()));
        let order = [MapMethod::Project, MapMethod::Harmonic, MapMethod::Eells];
        let panels: Vec<RgbImage> = order
            .iter()
            .map(|m| {
                let f = fits
                    .maps
                    .iter()
                    .find(|f| f.method == *m)
                    .expect("all three fitted");
                picture(f, m.title())
            })
            .collect();
        files.push((
            "compare.png".into(),
            png_output::encode(&side_by_side(&panels)),
        ));
    }
    let report_text = serde_json::to_string_pretty(&report).expect("serialises") + "\n";
    debug_assert!(report_text.contains(REPORT_TAG));
    files.push((
        "map.obj".into(),
        map_obj(&fits.grid, main, target).into_bytes(),
    ));
    files.push(("map.mtl".into(), MAP_MTL.as_bytes().to_vec()));
    files.push(("texture.png".into(), png_output::encode(&input.texture)));
    files.push(("render.png".into(), png_output::encode(&render_png)));
    files.push(("report.json".into(), report_text.into_bytes()));
    Ok(files)
}

/// report.json up to the comparison: the settings, the main map's `summary` and its markers.
fn report_json(
    args: &MapSurfaceArgs,
    input: &Inputs,
    fits: &Fits,
    (toward, up): ([f64; 3], [f64; 3]),
    summary: &Value,
) -> Value {
    let mut report = json!({
        "command": "eells map-surface",
        "surface": input.target.describe(),
        "mesh": args.mesh.display().to_string(),
        "surface_model": input.target.model(),
        // closest-point projections onto the smooth surface that missed Newton's tolerance
        // (also a warning line)
        "projection_failures": match &input.target {
            Target::Smooth(m, _) => m.projection_failures(),
            _ => 0,
        },
        "markers_file": input.markers_name,
        "input": input_json(&input.snapped),
        "texture": input.texture_name,
        "tolerance": fits.options.tolerance,
        "max_iterations": fits.options.max_iterations,
        "view": { "toward_viewer": toward, "up": up },
        "units": "lengths in the surface's units; areas per unit (u, v) area; distortion dimensionless",
    });
    let obj = report.as_object_mut().expect("object");
    for (k, v) in summary.as_object().expect("object") {
        obj.insert(k.clone(), v.clone());
    }
    obj.insert(
        "markers".into(),
        markers_json(&fits.maps[0], &fits.grid, &input.target, &input.snaps),
    );
    report
}

/// Each marker: where it is given, snapped and mapped to by `f`, and the errors.
fn markers_json(f: &Fitted, grid: &Grid, target: &Target, snaps: &[Snap]) -> Value {
    Value::Array(
        snaps
            .iter()
            .map(|s| {
                let psi = f.eval(grid, target, s.marker.uv);
                json!({
                    "line": s.marker.line,
                    "name": s.marker.name,
                    "uv": s.marker.uv,
                    "given": s.marker.target,
                    "snapped": s.target,
                    "snap_distance": s.distance,
                    "mapped": psi,
                    "geodesic_error": target.geodesic_distance(s.target, psi),
                    "euclidean_error": distance(&Point3::from(psi), &Point3::from(s.target)),
                })
            })
            .collect(),
    )
}

/// Default `--tolerance`: 1e-10 on the sphere and the smooth surface (smooth objectives,
/// quadratic convergence); on flat triangles 1e-5 of the mesh's bounding-box diagonal
/// (docs/mesh.md: near the minimiser nodes oscillate across edges by up to ~1e-6 of the
/// mesh's size, so a smaller tolerance only runs into the iteration cap), expressed relative
/// to the solver's scale max(1, largest |target coordinate|).
fn default_tolerance(target: &Target, snaps: &[Snap]) -> f64 {
    match target {
        Target::Sphere | Target::Smooth(..) => 1e-10,
        Target::Mesh(..) => {
            let (lo, hi) = target.bounding_box();
            let scale = snaps
                .iter()
                .flat_map(|s| s.target)
                .fold(1.0f64, |a, v| a.max(v.abs()));
            1e-5 * distance(&Point3::from(lo), &Point3::from(hi)) / scale
        }
    }
}

/// The target surface named by `--mesh`, as `--surface-model` models a mesh.
fn read_target(path: &Path, model: SurfaceModel) -> Result<Target, CliError> {
    if path.as_os_str() == "sphere" {
        return Ok(Target::Sphere);
    }
    let field = |e: eells::Error| e.map_field(|_| eells::error::Field::Input("--mesh".into()));
    let name = path.display().to_string();
    Ok(match model {
        SurfaceModel::Flat => Target::Mesh(
            Arc::new(eells::spec::read_mesh_surface(path).map_err(field)?),
            name,
        ),
        SurfaceModel::Smooth => Target::Smooth(
            Arc::new(eells::spec::read_smooth_mesh_surface(path).map_err(field)?),
            name,
        ),
    })
}

#[allow(clippy::too_many_arguments)]
fn fit(
    method: MapMethod,
    grid: &Grid,
    target: &Target,
    manifold: &Arc<dyn Manifold>,
    samples: &[Sample],
    weighting: Weighting,
    options: SolverOptions,
    differences: Option<Differences>,
    spinner: &Spinner,
) -> Result<Fitted, CliError> {
    let start = Instant::now();
    let on_n = |energy| {
        let p = Problem::with_shared(grid.clone(), manifold.clone()).energy(energy);
        match differences {
            Some(d) => p.differences(d),
            None => p,
        }
    };
    let problem = match method {
        MapMethod::Project => Problem::new(grid.clone(), Euclidean::new(3)),
        MapMethod::Eells => on_n(Energy::Eells),
        MapMethod::Harmonic => on_n(Energy::Harmonic),
    };
    let mut problem = weighting
        .apply(problem)
        .samples(samples.iter().cloned())
        .options(options);
    if let Some(cb) = spinner.callback() {
        problem = problem.on_progress(cb);
    }
    let spline = problem.fit()?;
    let z = spline.grid_values().to_vec();
    let nodes = z
        .chunks(3)
        .map(|c| target.project([c[0], c[1], c[2]]))
        .collect();
    let report = spline.report().clone();
    let (solver, free_solver) = match method {
        MapMethod::Project => (None, Some(report)),
        _ => (Some(report), None),
    };
    Ok(Fitted {
        method,
        z,
        nodes,
        solver,
        free_solver,
        smoothing: spline.smoothing(),
        grid: spline.grid_report().clone(),
        warnings: spline.warnings(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The numbers of one method: energies, marker errors, distortion, hull, solver.
fn summary(
    f: &Fitted,
    grid: &Grid,
    target: &Target,
    manifold: &Arc<dyn Manifold>,
    samples: &[Sample],
    snaps: &[Snap],
) -> Result<Value, CliError> {
    let flat: Vec<f64> = f.nodes.iter().flatten().copied().collect();
    // the parts of the objective do not depend on C; the fit's own C is given for its value
    let energy = |e: Energy| -> Result<eells::Objective, CliError> {
        Ok(Problem::with_shared(grid.clone(), manifold.clone())
            .energy(e)
            .weight(f.smoothing.weight)
            .samples(samples.iter().cloned())
            .objective(&flat)?)
    };
    let eells::Objective {
        energy: eells,
        misfit,
        ..
    } = energy(Energy::Eells)?;
    let harmonic = energy(Energy::Harmonic)?.energy;
    let (mut geo, mut euc) = (Vec::new(), Vec::new());
    for s in snaps {
        let psi = f.eval(grid, target, s.marker.uv);
        geo.push(target.geodesic_distance(s.target, psi));
        euc.push(distance(&Point3::from(psi), &Point3::from(s.target)));
    }
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let n = grid.shape()[0];
    let cells = Cells::new(n, &f.nodes);
    let uvs: Vec<[f64; 2]> = snaps.iter().map(|s| s.marker.uv).collect();
    let hull_idx = convex_hull(&uvs);
    let hull: Vec<[f64; 2]> = hull_idx.iter().map(|&i| uvs[i]).collect();
    let hull_json = if hull.len() >= 3 {
        let mapped = cells.mapped_hull_area(&hull);
        let targets: Vec<[f64; 3]> = hull_idx.iter().map(|&i| snaps[i].target).collect();
        let mean = hull
            .iter()
            .fold([0.0, 0.0], |m, p| [m[0] + p[0], m[1] + p[1]]);
        let mean = [mean[0] / hull.len() as f64, mean[1] / hull.len() as f64];
        let d2 = |p: [f64; 2]| (p[0] - mean[0]).powi(2) + (p[1] - mean[1]).powi(2);
        let apex = (0..snaps.len())
            .filter(|i| !hull_idx.contains(i))
            .min_by(|&a, &b| d2(uvs[a]).total_cmp(&d2(uvs[b])))
            .map(|i| snaps[i].target);
        let target_area = target_hull_area(target, &targets, apex);
        json!({
            "marker_lines": hull_idx.iter().map(|&i| snaps[i].marker.line).collect::<Vec<_>>(),
            "domain_area": polygon_area(&hull),
            "mapped_area": mapped,
            "target_area": target_area,
            "hull_area_ratio": target_area.map(|t| mapped / t),
        })
    } else {
        Value::Null
    };
    let solver = |r: &SolveReport| {
        json!({
            "iterations": r.iterations,
            "free_iterations": r.free_iterations,
            "coarse_iterations": r.coarse_iterations,
            "converged": r.converged(),
            "stop": r.stop.as_str(),
            "gradient_norm": r.gradient_norm,
            "objective": r.objective,
            // the finest grid's Newton iterations: tangent gradient (max-norm) at the start of
            // the step, objective after it, the line search's step length, the largest change
            // of a node, whether the exact Newton model was used
            "history": r.history.iter().map(|h| json!({
                "gradient_norm": h.gradient_norm,
                "objective": h.objective,
                "step_length": h.step_length,
                "max_change": h.max_change,
                "newton": h.newton,
            })).collect::<Vec<_>>(),
        })
    };
    Ok(json!({
        "method": f.method.name(),
        "energies": { "eells": eells, "harmonic": harmonic, "misfit": misfit },
        "marker_errors": {
            "max_geodesic": max(&geo), "rms_geodesic": rms(&geo),
            "max_euclidean": max(&euc), "rms_euclidean": rms(&euc),
            "max_snap_distance": snaps.iter().map(|s| s.distance).fold(0.0, f64::max),
        },
        "distortion": cells.report(&hull),
        "hull": hull_json,
        "solver": f.solver.as_ref().map(solver),
        "r3_solver": f.free_solver.as_ref().map(solver),
        "smoothing": smoothing_json(&f.smoothing),
        "grid": grid_json(&f.grid),
        "warnings": f.warnings,
        "seconds": f.seconds,
    }))
}

/// Centre and radius of a sphere around the surface.
fn scene_sphere(target: &Target) -> ([f64; 3], f64) {
    let (lo, hi) = target.bounding_box();
    let centre = nalgebra::center(&Point3::from(lo), &Point3::from(hi));
    let radius = target
        .draw_mesh()
        .vertices
        .iter()
        .map(|v| distance(&centre, &Point3::from(*v)))
        .fold(0.0, f64::max);
    (centre.into(), radius)
}

/// Default view: from the side of the mean surface normal at the markers (for the sphere,
/// the mean marker direction), or along +z if that mean vanishes.
fn auto_view(target: &Target, snaps: &[Snap], _centre: [f64; 3]) -> [f64; 3] {
    let mut n = Vector3::zeros();
    for s in snaps {
        n += Vector3::from(target.project_with_normal(s.target).1);
    }
    normalize_or(n, Vector3::z()).into()
}

const MAP_MTL: &str =
    "# eells map-surface\nnewmtl map\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd texture.png\n";

/// The mapped grid as an OBJ mesh: one vertex, texture coordinate (u, v) and normal per grid
/// node, two triangles per cell.
fn map_obj(grid: &Grid, f: &Fitted, target: &Target) -> String {
    use std::fmt::Write;
    let n = grid.shape()[0];
    let mut s = String::from(
        "# eells map-surface: the unit square mapped onto the surface\nmtllib map.mtl\n",
    );
    let _ = writeln!(s, "# method {}, {n} x {n} grid nodes", f.method.name());
    for p in &f.nodes {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    for k in 0..n * n {
        let x = grid.node(k);
        let _ = writeln!(s, "vt {} {}", x[0], x[1]);
    }
    for p in &f.nodes {
        let nrm = target.project_with_normal(*p).1;
        let _ = writeln!(s, "vn {} {} {}", nrm[0], nrm[1], nrm[2]);
    }
    s += "usemtl map\n";
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = i + n * j + 1;
            let (b, c, d) = (a + 1, a + n, a + n + 1);
            let _ = writeln!(s, "f {a}/{a}/{a} {b}/{b}/{b} {d}/{d}/{d}");
            let _ = writeln!(s, "f {a}/{a}/{a} {d}/{d}/{d} {c}/{c}/{c}");
        }
    }
    s
}

/// A 512-pixel checkerboard of 8 × 8 squares tinted by (u, v): red grows to the right, green
/// upwards, so that orientation and distortion are both visible.
pub fn checkerboard(size: u32) -> RgbImage {
    RgbImage::from_fn(size, size, |x, y| {
        let u = (f64::from(x) + 0.5) / f64::from(size);
        let v = 1.0 - (f64::from(y) + 0.5) / f64::from(size);
        let dark = ((u * 8.0) as u32 + (v * 8.0) as u32) % 2 == 1;
        let k = if dark { 0.55 } else { 1.0 };
        let c = [0.25 + 0.75 * u, 0.25 + 0.75 * v, 0.55];
        Rgb(c.map(|c| (c * k * 255.0).round() as u8))
    })
}

#[allow(clippy::too_many_arguments)]
fn render_map(
    target: &Target,
    draw: &crate::surface_target::DrawMesh,
    grid: &Grid,
    f: &Fitted,
    snaps: &[Snap],
    texture: &RgbImage,
    camera: &Camera,
    radius: f64,
    size: u32,
    title: &str,
) -> RgbImage {
    let mut r = Raster::new(size, [1.0, 1.0, 1.0]);
    let grey = Paint::Flat([0.72, 0.72, 0.72]);
    for t in &draw.triangles {
        let v = t.map(|i| Vertex {
            position: draw.vertices[i as usize],
            normal: draw.normals[i as usize],
            uv: [0.0, 0.0],
        });
        r.triangle(camera, &v, grey, 0.0);
    }
    // the map, subdivided so that its chords stay close to the surface
    let n = grid.shape()[0];
    let k = DRAW_CELLS.div_ceil(n - 1).max(1);
    let m = (n - 1) * k + 1;
    let mut verts = Vec::with_capacity(m * m);
    for j in 0..m {
        for i in 0..m {
            let uv = [i as f64 / (m - 1) as f64, j as f64 / (m - 1) as f64];
            let p = f.eval(grid, target, uv);
            let (_, nrm) = target.project_with_normal(p);
            verts.push(Vertex {
                position: p,
                normal: nrm,
                uv,
            });
        }
    }
    let bias = 4e-3 * radius;
    for j in 0..m - 1 {
        for i in 0..m - 1 {
            let a = i + m * j;
            let (b, c, d) = (a + 1, a + m, a + m + 1);
            r.triangle(
                camera,
                &[verts[a], verts[b], verts[d]],
                Paint::Texture(texture),
                bias,
            );
            r.triangle(
                camera,
                &[verts[a], verts[d], verts[c]],
                Paint::Texture(texture),
                bias,
            );
        }
    }
    let tol = 2e-2 * radius;
    let dots: Vec<[Option<Pixel>; 2]> = snaps
        .iter()
        .map(|s| {
            let psi = f.eval(grid, target, s.marker.uv);
            [
                r.visible(camera, s.target, tol),
                r.visible(camera, psi, tol),
            ]
        })
        .collect();
    let mut img = r.into_image();
    let px = f64::from(size) / 800.0;
    let disc = |img: &mut RgbImage, c: Pixel, radius: f64, colour: Rgb<u8>| {
        let m = radius.ceil() as i64 + 2;
        let side = (2 * m + 1) as u32;
        let mut mask = Mask::window(c.0 as i64 - m, c.1 as i64 - m, side, side);
        mask.disc(c, radius);
        mask.composite(img, colour, 1.0);
    };
    for [given, mapped] in dots {
        if let Some(c) = given {
            disc(&mut img, c, 6.5 * px, Rgb([20, 20, 20]));
            disc(&mut img, c, 5.0 * px, Rgb([40, 200, 40]));
        }
        if let Some(c) = mapped {
            disc(&mut img, c, 2.8 * px, Rgb([230, 30, 30]));
        }
    }
    let title_px = (0.028 * size as f32).max(13.0);
    let (ink, halo) = (Rgb([0, 0, 0]), Rgb([255, 255, 255]));
    text::draw_with_halo(&mut img, (8.0, 8.0), title, title_px, ink, halo);
    img
}

/// A point in picture coordinates.
type Pixel = (f64, f64);

/// Pictures of equal height side by side.
fn side_by_side(panels: &[RgbImage]) -> RgbImage {
    let w: u32 = panels.iter().map(|p| p.width()).sum();
    let h = panels.iter().map(|p| p.height()).max().unwrap_or(1);
    let mut out = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    let mut x0 = 0;
    for p in panels {
        image::imageops::replace(&mut out, p, i64::from(x0), 0);
        x0 += p.width();
    }
    out
}
