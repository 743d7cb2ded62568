//! `eells fit PROBLEM.json`: fit a spline and write RESULT.json.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use eells::error::Field;
use eells::Smoothing;

use super::{one_line, write_atomically, CliError};
use crate::problem_file;
use crate::progress::Spinner;
use crate::result_file::{Derivatives, ResultFile};

/// Arguments of `eells fit`.
#[derive(Debug, Clone, clap::Args)]
pub struct FitArgs {
    /// The problem (JSON; `-` reads standard input).
    #[arg(value_name = "PROBLEM.json")]
    pub problem: PathBuf,
    /// Write the result here instead of to standard output (atomically: the file appears only
    /// when everything succeeded).
    #[arg(long, value_name = "RESULT.json")]
    pub out: Option<PathBuf>,
    /// Also write the values at every grid node.
    #[arg(long)]
    pub grid: bool,
    /// Maximum number of Newton iterations (overrides `solver.max_iterations`).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub max_iterations: Option<usize>,
    /// How closely to follow the data: `interpolate`, `auto` (GCV) or a positive number λ
    /// (overrides `smoothing`; not together with a `weight` in the problem).
    #[arg(long, value_name = "VALUE", allow_negative_numbers = true)]
    pub smoothing: Option<String>,
    /// Convergence tolerance, a positive number (overrides `solver.tolerance`).
    #[arg(long, value_name = "T", value_parser = parse_tolerance, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Also write the partial derivatives of order 1 (or 1 and 2) at the `eval` points, per
    /// domain axis, in natural coordinates (overrides `derivatives`; 0: none).
    #[arg(long, value_name = "0|1|2", value_parser = clap::value_parser!(u8).range(0..=2))]
    pub derivatives: Option<u8>,
    /// Refuse data values further than 1e-6 off the manifold (as `"strict": true` in the
    /// problem; by default values within 1e-2 are normalised, with a warning).
    #[arg(long)]
    pub strict: bool,
    /// No progress bar (it is shown on a terminal for solves longer than a second).
    #[arg(long, short)]
    pub quiet: bool,
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    let t: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    problem_file::check_tolerance(t, "--tolerance")
        .map(|()| t)
        .map_err(|_| "must be a positive finite number".to_string())
}

/// `--smoothing`, read by the library's parser; its errors name the flag.
fn smoothing_flag(args: &FitArgs) -> Result<Option<Smoothing>, CliError> {
    let Some(text) = &args.smoothing else {
        return Ok(None);
    };
    problem_file::parse_smoothing(text)
        .map(Some)
        .map_err(|e| CliError::from(as_flag(e)))
}

/// An error about the smoothing, as one about `--smoothing`.
fn as_flag(e: eells::Error) -> eells::Error {
    e.map_field(|f| match f {
        Field::Smoothing => Field::Input("--smoothing".into()),
        other => other,
    })
}

/// Run `eells fit`: fit, write RESULT.json, then print the fit's warnings as `warning:` lines
/// on stderr (they do not change the exit status).
pub fn run(args: &FitArgs) -> Result<(), CliError> {
    let smoothing = smoothing_flag(args)?;
    let stdin = args.problem.as_os_str() == "-";
    let root = if stdin {
        "<stdin>".to_string()
    } else {
        args.problem.display().to_string()
    };
    let text = read_input(&args.problem, stdin)
        .map_err(|e| CliError::new(&root, format!("cannot read: {e}")))?;
    // the files a problem names are relative to its directory (stdin: the working directory)
    let dir = match args.problem.parent() {
        Some(dir) if !stdin => dir,
        _ => Path::new(""),
    };
    let file = problem_file::parse_str_in(&text, &root, dir)?;

    let mut options = file.options;
    if let Some(n) = args.max_iterations {
        options.max_iterations = n;
    }
    if let Some(t) = args.tolerance {
        options.tolerance = t;
    }
    let mut problem = file.problem.options(options);
    if args.strict {
        problem = problem.input_tolerance(eells::InputTolerance::Strict);
    }
    if let Some(s) = smoothing {
        problem = problem.smoothing(s);
    }
    let spinner = Spinner::new(args.quiet);
    if let Some(callback) = spinner.callback() {
        problem = problem.on_progress(callback);
    }

    let start = Instant::now();
    let fitted = problem.fit();
    spinner.finish();
    // with the flag given, an error about the smoothing (the file's weight C against it) is
    // about the flag
    let spline = fitted.map_err(|e| if smoothing.is_some() { as_flag(e) } else { e })?;
    let seconds = start.elapsed().as_secs_f64();

    let eval = file
        .eval
        .iter()
        .enumerate()
        .map(|(i, x)| {
            spline
                .eval(x)
                .map_err(|e| crate::problem_file::at_point(e, &format!("eval[{i}]")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let order = args.derivatives.map_or(file.derivatives, usize::from);
    let mut result = ResultFile::new(&spline, eval, seconds, args.grid);
    // the eval points come from the C² evaluator, which on rectangles and boxes may miss
    // interpolated data by more than the tolerance: say so when it is used
    if !file.eval.is_empty() {
        result.warnings.extend(spline.evaluator_warning());
    }
    if order > 0 {
        result.derivatives = Some(Derivatives::at(&spline, &file.eval, order)?);
    }
    let json = result.to_json();

    match &args.out {
        Some(path) => write_atomically(path, json.as_bytes())?,
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(json.as_bytes())
                .and_then(|()| out.flush())
                .map_err(|e| CliError::new("stdout", format!("cannot write: {e}")))?;
        }
    }
    for w in &result.warnings {
        eprintln!("warning: {}", one_line(w));
    }
    Ok(())
}

fn read_input(path: &Path, stdin: bool) -> std::io::Result<Vec<u8>> {
    if stdin {
        let mut buf = Vec::new();
        std::io::stdin().lock().read_to_end(&mut buf)?;
        Ok(buf)
    } else {
        std::fs::read(path)
    }
}
