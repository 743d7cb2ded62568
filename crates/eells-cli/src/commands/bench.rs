//! `eells bench [--quick]`: the performance table of the paper's Sec. 4.5 problems and of the
//! megapixel targets, end to end through the public API.
//!
//! Every case runs in a child process (`eells bench --case NAME`, the same executable), so
//! that its peak memory (VmHWM of /proc/self/status, read by the child after the fits) belongs
//! to that case alone. The child prints one JSON line; the parent prints the table, the growth
//! exponent of time against grid points over the hue series (least squares of log t on log N),
//! and optionally writes all rows as JSON (`--json FILE`, atomically).

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use eells::{Differences, Problem, Smoothing};
use eells_apps::datasets::problems;
use serde::{Deserialize, Serialize};

use super::{write_atomically, CliError};

/// Arguments of `eells bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Small sizes only (under a minute even in a debug build), for CI.
    #[arg(long)]
    pub quick: bool,
    /// Runs per case; the table shows the median (default 5 for cases under a second, else 1;
    /// 1 with --quick).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100))]
    pub runs: Option<u32>,
    /// Only the cases whose name contains this text.
    #[arg(long, value_name = "TEXT")]
    pub only: Option<String>,
    /// Also write the rows as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
    /// Write the first Newton system of every grid level of every case to this directory in
    /// MatrixMarket format (for `scripts/cholmod_compare.py`).
    #[arg(long, value_name = "DIR")]
    pub export_matrix: Option<PathBuf>,
    /// Also solve every exported system with CHOLMOD (scripts/cholmod_compare.py, run by
    /// $EELLS_REFERENCE_PYTHON or python3; scipy's splu without scikit-sparse) and print its
    /// times and the difference of its solution from eells's under each row.
    #[arg(long)]
    pub reference: bool,
    /// Linear solver of the Newton systems: `auto` (the library's choice: multigrid on boxes,
    /// ambient on large 2-D grids into S² and SO(3), else direct), `direct` (sparse Cholesky,
    /// banded on intervals and circles), `multigrid`
    /// (conjugate gradients preconditioned by a multigrid cycle, on every grid that can be
    /// coarsened) or `ambient` (conjugate gradients preconditioned by the scalar free-solution
    /// factor per ambient component, on N of dimension ≥ 2), to compare them on the same cases.
    #[arg(long, value_name = "SOLVER", default_value = "auto", value_parser = ["auto", "direct", "multigrid", "ambient"])]
    pub linear_solver: String,
    /// Multigrid settings (with `--linear-solver multigrid` only): interpolation of the
    /// prolongation, `linear` or `cubic` (default: the library's).
    #[arg(long, value_name = "KIND", value_parser = ["linear", "cubic"])]
    pub multigrid_interpolation: Option<String>,
    /// Multigrid: Gauss–Seidel sweeps before and after each coarse correction.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=10))]
    pub multigrid_sweeps: Option<u32>,
    /// Multigrid: coarsen until at most this many unknowns (solved by Cholesky).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(100..))]
    pub multigrid_coarsest: Option<u64>,
    /// Multigrid: coarse corrections per level (1: V-cycle, 2: W-cycle).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=3))]
    pub multigrid_cycle_index: Option<u32>,
    /// Differences of the energy terms in every case: `embedded` (the paper's) or `log-map`
    /// (default: each case's own, the library's default unless the case names one).
    #[arg(long, value_name = "KIND", value_parser = ["embedded", "log-map"])]
    pub differences: Option<String>,
    /// Run one case in this process and print its JSON row (used by the parent run).
    #[arg(long, value_name = "NAME", hide = true)]
    pub case: Option<String>,
}

/// One benchmark problem.
pub(super) struct Case {
    pub(super) name: &'static str,
    /// In the growth-exponent series.
    pub(super) series: bool,
    pub(super) build: fn() -> Problem,
}

/// A benchmark case outside the growth-exponent series.
fn case(name: &'static str, build: fn() -> Problem) -> Case {
    Case {
        name,
        series: false,
        build,
    }
}

/// A benchmark case in the growth-exponent series.
fn series(name: &'static str, build: fn() -> Problem) -> Case {
    Case {
        name,
        series: true,
        build,
    }
}

fn cases(quick: bool) -> Vec<Case> {
    let mut v = vec![
        case("line_105_S2", || problems::line(105)),
        case("square_118_S2", || problems::square(11)),
        case("square_726_S2", || problems::square(27)),
        case("square_2.7k_S2", || problems::square(52)),
        // the paper's rows use its embedded differences; the library's default on S² is
        // log-map (decision 0034)
        case("line_105_S2_logmap", || {
            problems::line(105).differences(Differences::LogMap)
        }),
        case("square_2.7k_S2_logmap", || {
            problems::square(52).differences(Differences::LogMap)
        }),
        case("hue_14k_S1", || problems::hue(133, 100, 266)),
        // the same with log-map differences (the CLI's choice for hue; quadratic in the lifted
        // angle, energy blocks assembled once per grid)
        case("hue_14k_S1_logmap", || {
            problems::hue(133, 100, 266).differences(Differences::LogMap)
        }),
    ];
    // smoothing: GCV against one fit at a given λ of the same size, interpolation and GCV of
    // 10⁵ and 10⁶ rotation samples
    if !quick {
        v.extend([
            case("line_10k_R1_lambda", || {
                problems::noisy_line(10_000, Smoothing::Lambda(1e-6))
            }),
            case("line_10k_R1_auto", || {
                problems::noisy_line(10_000, Smoothing::Auto)
            }),
            case("square_200x200_R1_lambda", || {
                problems::noisy_square(200, 2000, Smoothing::Lambda(1e-4))
            }),
            case("square_200x200_R1_auto", || {
                problems::noisy_square(200, 2000, Smoothing::Auto)
            }),
            case("imu_10k_SO3_interp", || {
                problems::imu_rotations(10_000, Smoothing::Interpolate)
            }),
            case("imu_10k_SO3_auto", || {
                problems::imu_rotations(10_000, Smoothing::Auto)
            }),
            case("imu_100k_SO3_interp", || {
                problems::imu_rotations(100_000, Smoothing::Interpolate)
            }),
            case("imu_100k_SO3_auto", || {
                problems::imu_rotations(100_000, Smoothing::Auto)
            }),
            case("imu_1M_SO3_interp", || {
                problems::imu_rotations(1_000_000, Smoothing::Interpolate)
            }),
            case("imu_1M_SO3_auto", || {
                problems::imu_rotations(1_000_000, Smoothing::Auto)
            }),
        ]);
    }
    // hue images with 2 % of the pixels as data (1000²: 20 000 data, the target problem)
    if quick {
        v.extend([
            series("hue_50x50_S1", || problems::hue(50, 50, 50)),
            series("hue_100x100_S1", || problems::hue(100, 100, 200)),
            series("hue_150x150_S1", || problems::hue(150, 150, 450)),
        ]);
    } else {
        v.extend([
            series("hue_100x100_S1", || problems::hue(100, 100, 200)),
            series("hue_200x200_S1", || problems::hue(200, 200, 800)),
            series("hue_500x500_S1", || problems::hue(500, 500, 5000)),
            series("hue_1000x1000_S1", || problems::hue(1000, 1000, 20_000)),
            case("hue_1000x1000_S1_logmap", || {
                problems::hue(1000, 1000, 20_000).differences(Differences::LogMap)
            }),
            case("square_300x300_S2", || problems::square(300)),
            case("square_300x300_S2_logmap", || {
                problems::square(300).differences(Differences::LogMap)
            }),
            case("square_1000x1000_S2", || problems::square(1000)),
        ]);
    }
    v.extend(super::bench_volume::cases(quick));
    v
}

/// One row of the table (one case, median over the runs).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Row {
    name: String,
    /// Why the case was not run: the memory estimate's refusal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    refused: Option<String>,
    points: usize,
    unknowns: usize,
    nnz: usize,
    factor_nnz: usize,
    steps: usize,
    coarse_steps: usize,
    converged: bool,
    /// Fits of the smoothing choice (GCV evaluations, interpolation refits, grid checks).
    #[serde(default)]
    fits: usize,
    runs: usize,
    /// Median wall-clock seconds of a whole fit.
    seconds: f64,
    /// CPU seconds (user + system, all threads) of that run: on a machine shared with other
    /// work the wall-clock time overstates the solver's cost, this does not (resolution 10 ms).
    cpu_seconds: f64,
    /// Finest grid only (of the median run): setup, assembly, factorisation, solve, line search.
    setup: f64,
    assembly: f64,
    factorisation: f64,
    solve: f64,
    line_search: f64,
    /// Everything before the finest grid's Newton iteration.
    coarse_seconds: f64,
    factorisations: usize,
    /// `direct`, `multigrid` or `ambient` (finest grid).
    #[serde(default)]
    linear_solver: String,
    /// Conjugate-gradient iterations on the finest grid, all steps.
    #[serde(default)]
    cg_iterations: usize,
    /// Conjugate-gradient iterations of every multigrid-preconditioned system (finest grid).
    #[serde(default)]
    cg_per_step: Vec<usize>,
    /// Coarse levels of the multigrid hierarchy and unknowns of its coarsest level.
    #[serde(default)]
    multigrid_levels: usize,
    #[serde(default)]
    multigrid_coarsest: usize,
    /// Seconds of multigrid setup (Galerkin products, smoother, coarsest factorisation), all
    /// steps; part of `factorisation`.
    #[serde(default)]
    multigrid_setup: f64,
    peak_mib: f64,
    /// The reference solver's results on the exported systems (`--reference`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    reference: Vec<super::bench_reference::ReferenceRow>,
}

/// Run `eells bench`.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    if let Some(name) = &args.case {
        return run_child(args, name);
    }
    let all = cases(args.quick);
    let selected: Vec<&Case> = all
        .iter()
        .filter(|c| {
            args.only
                .as_ref()
                .is_none_or(|s| c.name.contains(s.as_str()))
        })
        .collect();
    if selected.is_empty() {
        return Err(CliError::new("--only", "matches no case"));
    }
    let exe = std::env::current_exe()
        .map_err(|e| CliError::new("bench", format!("cannot find the eells executable: {e}")))?;
    let exports = args
        .reference
        .then(|| super::bench_reference::Exports::new(args.export_matrix.as_deref()))
        .transpose()?;
    let export_dir = exports
        .as_ref()
        .map(|e| e.dir.clone())
        .or_else(|| args.export_matrix.clone());
    let mut rows = Vec::new();
    println!("{}", header());
    for case in selected {
        let mut row = spawn_case(&exe, args, export_dir.as_deref(), case)?;
        println!("{}", format_row(&row));
        if let (Some(e), None) = (&exports, &row.refused) {
            row.reference = super::bench_reference::solve_case(&e.dir.join(case.name))?;
            let per = |seconds: f64, count: usize| seconds / count.max(1) as f64;
            println!(
                "{}",
                super::bench_reference::format_rows(
                    &row.reference,
                    per(row.factorisation, row.factorisations),
                    per(row.solve, row.steps)
                )
            );
        }
        if row.multigrid_levels > 0 {
            println!(
                "  multigrid: {} coarse levels, coarsest {} unknowns, setup {:.3} s, CG iterations per system {:?}",
                row.multigrid_levels, row.multigrid_coarsest, row.multigrid_setup, row.cg_per_step
            );
        }
        rows.push((case.series, row));
    }
    if let Some(e) = exports {
        e.finish();
    }
    let series: Vec<&Row> = rows
        .iter()
        .filter(|(s, r)| *s && r.refused.is_none())
        .map(|(_, r)| r)
        .collect();
    print_growth(&series);
    if let Some(path) = &args.json {
        let rows: Vec<&Row> = rows.iter().map(|(_, r)| r).collect();
        let text = serde_json::to_string_pretty(&rows).expect("rows serialise to JSON");
        write_atomically(path, text.as_bytes())?;
    }
    Ok(())
}

/// The child's part (`--case NAME`): fit the case in this process and print its JSON row.
fn run_child(args: &BenchArgs, name: &str) -> Result<(), CliError> {
    let case = cases(false)
        .into_iter()
        .chain(cases(true))
        .find(|c| c.name == name)
        .ok_or_else(|| CliError::new("--case", format!("no case named {name:?}")))?;
    let runs = args.runs.map(|r| r as usize).or(args.quick.then_some(1));
    let differences = args.differences.as_deref().map(|d| match d {
        "log-map" => Differences::LogMap,
        _ => Differences::Embedded,
    });
    let row = run_case(
        &case,
        runs,
        linear_solver(args),
        differences,
        args.export_matrix.as_deref(),
    )?;
    println!(
        "{}",
        serde_json::to_string(&row).expect("rows serialise to JSON")
    );
    Ok(())
}

/// Run `case` in a child process of `exe` with the parent's settings and read its row.
/// (`export`: the directory of `--export-matrix` or of `--reference`).
fn spawn_case(
    exe: &std::path::Path,
    args: &BenchArgs,
    export: Option<&std::path::Path>,
    case: &Case,
) -> Result<Row, CliError> {
    let mut cmd = Command::new(exe);
    cmd.args(["bench", "--case", case.name]);
    if args.quick {
        cmd.arg("--quick");
    }
    if let Some(r) = args.runs {
        cmd.args(["--runs", &r.to_string()]);
    }
    cmd.args(["--linear-solver", &args.linear_solver]);
    if let Some(d) = &args.differences {
        cmd.args(["--differences", d]);
    }
    if let Some(k) = &args.multigrid_interpolation {
        cmd.args(["--multigrid-interpolation", k]);
    }
    if let Some(n) = args.multigrid_sweeps {
        cmd.args(["--multigrid-sweeps", &n.to_string()]);
    }
    if let Some(n) = args.multigrid_cycle_index {
        cmd.args(["--multigrid-cycle-index", &n.to_string()]);
    }
    if let Some(n) = args.multigrid_coarsest {
        cmd.args(["--multigrid-coarsest", &n.to_string()]);
    }
    if let Some(dir) = export {
        let dir = dir.join(case.name);
        std::fs::create_dir_all(&dir)
            .map_err(|e| CliError::new(dir.display(), format!("cannot create: {e}")))?;
        cmd.arg("--export-matrix").arg(&dir);
    }
    let out = cmd
        .output()
        .map_err(|e| CliError::new(case.name, format!("cannot run the case: {e}")))?;
    if !out.status.success() {
        let msg = String::from_utf8_lossy(&out.stderr);
        return Err(CliError::new(
            case.name,
            msg.trim().trim_start_matches("error: "),
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.trim())
        .map_err(|e| CliError::new(case.name, format!("unreadable result: {e}")))
}

/// The growth exponents of wall time, CPU time and peak memory over the hue `series`.
fn print_growth(series: &[&Row]) {
    if series.len() < 2 {
        return;
    }
    let fit = |f: &dyn Fn(&Row) -> f64| {
        let pts: Vec<(f64, f64)> = series.iter().map(|r| (r.points as f64, f(r))).collect();
        growth_exponent(&pts)
    };
    println!(
        "growth exponent (time ~ points^k, hue series {}..{} points): k = {:.2}",
        series[0].points,
        series[series.len() - 1].points,
        fit(&|r| r.seconds)
    );
    println!(
        "growth exponent of CPU time (CPU s ~ points^k): k = {:.2}",
        fit(&|r| r.cpu_seconds.max(0.01))
    );
    println!(
        "peak memory growth (MiB ~ points^k): k = {:.2}",
        fit(&|r| r.peak_mib)
    );
}

fn header() -> String {
    format!(
        "{:<24} {:>9} {:>9} {:>10} {:>6} {:>4} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9} {:>6} {:>4}",
        "case",
        "points",
        "unknowns",
        "nnz",
        "steps",
        "fits",
        "seconds",
        "cpu",
        "coarse",
        "setup",
        "assembly",
        "factor",
        "solve",
        "search",
        "peak MiB",
        "linear",
        "cg"
    )
}

fn format_row(r: &Row) -> String {
    if let Some(why) = &r.refused {
        return format!("{:<24} refused: {why}", r.name);
    }
    format!(
        "{:<24} {:>9} {:>9} {:>10} {:>6} {:>4} {:>9.4} {:>8.2} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>9.1} {:>6} {:>4}",
        r.name,
        r.points,
        r.unknowns,
        r.nnz,
        format!(
            "{}{}",
            r.steps,
            if r.converged { "" } else { "!" }
        ),
        r.fits,
        r.seconds,
        r.cpu_seconds,
        r.coarse_seconds,
        r.setup,
        r.assembly,
        r.factorisation,
        r.solve,
        r.line_search,
        r.peak_mib,
        match r.linear_solver.as_str() {
            "multigrid" => "mg",
            "ambient" => "ambient",
            _ => "direct",
        },
        r.cg_iterations
    )
}

/// The solver named by `--linear-solver` (validated by clap) with the `--multigrid-*` settings.
fn linear_solver(args: &BenchArgs) -> eells::solver::LinearSolver {
    use eells::solver::{Interpolation, LinearSolver, MultigridOptions};
    let mut o = MultigridOptions::default();
    match args.multigrid_interpolation.as_deref() {
        Some("linear") => o.interpolation = Interpolation::Linear,
        Some(_) => o.interpolation = Interpolation::Cubic,
        None => {}
    }
    if let Some(n) = args.multigrid_sweeps {
        o.sweeps = n as usize;
    }
    if let Some(n) = args.multigrid_coarsest {
        o.coarsest_unknowns = n as usize;
    }
    if let Some(n) = args.multigrid_cycle_index {
        o.cycle_index = n as usize;
    }
    match args.linear_solver.as_str() {
        "direct" => LinearSolver::Direct,
        "multigrid" => LinearSolver::Multigrid(o),
        "ambient" => LinearSolver::Ambient,
        _ => LinearSolver::Auto,
    }
}

/// Least-squares slope of log y against log x.
fn growth_exponent(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|p| p.0).sum::<f64>() / n,
        logs.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Fit the case `runs` times (default: 5 if the first fit took under a second, else 1) and
/// report the median run; `differences` replaces the case's own; with `export`, write the
/// first system of every solver there.
fn run_case(
    case: &Case,
    runs: Option<usize>,
    linear_solver: eells::solver::LinearSolver,
    differences: Option<Differences>,
    export: Option<&std::path::Path>,
) -> Result<Row, CliError> {
    let mut options = eells::SolverOptions::default();
    options.advanced.linear_solver = linear_solver;
    let mut problem = (case.build)().options(options);
    if let Some(d) = differences {
        problem = problem.differences(d);
    }
    if let Err(e @ eells::Error::TooLarge { .. }) = problem.check_memory() {
        return Ok(Row {
            name: case.name.to_string(),
            refused: Some(e.to_string()),
            ..Row::default()
        });
    }
    if let Some(dir) = export {
        let dir = dir.to_path_buf();
        problem = problem.on_linear_system(move |system| {
            if let Err(e) = crate::matrix_market::write_system(&dir, system) {
                eprintln!("warning: {}: cannot write the system: {e}", dir.display());
            }
        });
    }
    let mut fits = Vec::new();
    loop {
        let (start, cpu) = (Instant::now(), cpu_seconds());
        let spline = problem.fit()?;
        let seconds = start.elapsed().as_secs_f64();
        fits.push((
            seconds,
            cpu_seconds() - cpu,
            spline.report().clone(),
            spline.grid().len(),
            spline.smoothing().fits,
        ));
        let wanted = runs.unwrap_or(if fits[0].0 < 1.0 { 5 } else { 1 });
        if fits.len() >= wanted {
            break;
        }
    }
    fits.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (seconds, cpu_seconds, report, points, choice_fits) = fits[fits.len() / 2].clone();
    let t = &report.timings;
    Ok(Row {
        name: case.name.to_string(),
        points,
        fits: choice_fits,
        unknowns: t.unknowns,
        nnz: t.nnz,
        factor_nnz: t.factor_nnz,
        steps: report.iterations,
        coarse_steps: report.coarse_iterations,
        converged: report.converged(),
        runs: fits.len(),
        seconds,
        cpu_seconds,
        setup: t.setup,
        assembly: t.assembly,
        factorisation: t.factorisation,
        solve: t.solve,
        line_search: t.line_search,
        coarse_seconds: t.coarse_seconds,
        factorisations: t.factorisations,
        linear_solver: t.linear_path.as_str().to_string(),
        cg_iterations: t.cg_iterations,
        cg_per_step: t.cg_per_step.clone(),
        multigrid_levels: t.multigrid_levels,
        multigrid_coarsest: t.multigrid_coarsest,
        multigrid_setup: t.multigrid_setup,
        peak_mib: peak_memory_mib(),
        ..Row::default()
    })
}

/// User + system CPU time of this process (all threads) from /proc/self/stat, in seconds
/// (clock ticks of 1/100 s, Linux's USER_HZ); 0 where /proc is not available.
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // fields after the parenthesised command name; utime, stime are fields 14, 15
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
            Some(ticks / 100.0)
        })
        .unwrap_or(0.0)
}

/// VmHWM (peak resident set size) of this process in MiB, 0 where /proc is not available.
fn peak_memory_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growth_exponent_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [1e4, 4e4, 2.5e5, 1e6]
            .iter()
            .map(|&x: &f64| (x, 3e-6 * x.powf(1.1)))
            .collect();
        assert!((growth_exponent(&pts) - 1.1).abs() < 1e-12);
    }
}
