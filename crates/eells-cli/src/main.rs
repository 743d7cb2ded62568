//! `eells`: manifold-valued thin-plate splines from the command line.
//!
//! Every failure prints exactly one line `error: <field path>: <what is wrong>` on stderr and
//! exits with status 2 (also a panic, as a last resort); success exits 0.

use eells_cli::commands;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{Parser, Subcommand};

/// Transparent huge pages for the large arrays of big fits (see the module).
#[global_allocator]
static ALLOCATOR: eells_cli::huge_pages::HugePages = eells_cli::huge_pages::HugePages;

/// Exit status of every error.
const EXIT_ERROR: u8 = 2;

/// Manifold-valued thin-plate splines (Steinke et al. 2008).
#[derive(Debug, Parser)]
#[command(name = "eells", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Fit a spline to the data of PROBLEM.json and write RESULT.json.
    Fit(commands::fit::FitArgs),
    /// Interpolate rotation keyframes (SO(3)) and write the samples as CSV.
    Rotations(commands::keyframes::KeyframeArgs),
    /// Interpolate direction keyframes on the sphere S^2 and write the samples as CSV.
    SphereCurve(commands::keyframes::KeyframeArgs),
    /// Colour a grey image from a few colour hints (hue on S^1 and saturation splines; Fig. 6).
    Colorize(commands::colorize::ColorizeArgs),
    /// The paper's hue experiment (Fig. 7): keep full S and V, a few hues; --report compares.
    ///
    /// Not a competitive codec: the container keeps the full S and V channels (8 bits each, as
    /// one PNG) and the hue of a random fraction of the pixels, and `eells decompress` rebuilds
    /// the other hues with a spline. Full S and V dominate its size: on the seven photos of
    /// docs/colour.md it is 1.5-12x the bytes of a JPEG of the same photo with the same RGB
    /// error (`--report` gives both, as `bytes.container` and `bytes.jpeg_matching`).
    Compress(commands::compress::CompressArgs),
    /// Rebuild an image from `eells compress` output (the hue by a spline).
    Decompress(commands::compress::DecompressArgs),
    /// Write the example figures.
    Demo {
        /// Output directory.
        #[arg(long, default_value = "eells-demo")]
        out: PathBuf,
    },
    /// Learn postures of a planar arm and track a tip path (Sec. 4.2, Fig. 3).
    Ik(commands::ik::IkArgs),
    /// Time the paper's problems and the megapixel grids; print the performance table.
    Bench(commands::bench::BenchArgs),
    /// Map the unit square onto a surface (mesh or sphere) through markers (Sec. 4.3, Figs. 1, 4, 5).
    MapSurface(commands::map_surface::MapSurfaceArgs),
}

fn main() -> ExitCode {
    install_panic_hook();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return command_line_error(&e),
    };
    let result = match &cli.command {
        Command::Fit(args) => commands::fit::run(args),
        Command::Colorize(args) => commands::colorize::run(args),
        Command::Compress(args) => commands::compress::run_compress(args),
        Command::Decompress(args) => commands::compress::run_decompress(args),
        Command::Demo { out } => commands::demo::run(out),
        Command::Rotations(args) => commands::keyframes::run_rotations(args),
        Command::SphereCurve(args) => commands::keyframes::run_sphere(args),
        Command::Ik(args) => commands::ik::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::MapSurface(args) => commands::map_surface::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_ERROR)
        }
    }
}

/// A panic is a bug, but it still ends as one `error:` line and status 2.
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "panic".into());
        let at = info
            .location()
            .map(|l| format!(" (at {}:{})", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("error: internal: {}{at}", commands::one_line(&msg));
        std::process::exit(EXIT_ERROR.into());
    }));
}

/// `--help` and `--version` print as usual; every other command-line problem becomes one
/// `error: <argument>: <message>` line.
fn command_line_error(e: &clap::Error) -> ExitCode {
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    eprintln!("error: {}", clap_message(e));
    ExitCode::from(EXIT_ERROR)
}

fn clap_message(e: &clap::Error) -> String {
    // "--tolerance <T>" → "--tolerance"
    let arg_name = |s: &str| {
        let s = s.split_whitespace().next().unwrap_or(s);
        s.trim_start_matches('<').trim_end_matches('>').to_string()
    };
    let arg = match e.get(ContextKind::InvalidArg) {
        Some(ContextValue::String(s)) => Some(arg_name(s)),
        Some(ContextValue::Strings(v)) => v.first().map(|s| arg_name(s)),
        _ => None,
    };
    let value = match e.get(ContextKind::InvalidValue) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    let source = std::error::Error::source(e).map(|s| s.to_string());
    match (e.kind(), arg) {
        (ErrorKind::MissingRequiredArgument, Some(arg)) => format!("{arg}: missing"),
        (ErrorKind::MissingSubcommand | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand, _) => {
            "command line: missing subcommand (expected one of: fit, rotations, sphere-curve, ik, map-surface, colorize, compress, decompress, demo, bench; see eells --help)"
                .into()
        }
        (ErrorKind::ValueValidation | ErrorKind::InvalidValue, Some(arg)) => {
            let value = value.unwrap_or_default();
            match source {
                Some(why) => format!(
                    "{arg}: invalid value {value:?}: {}",
                    commands::one_line(&why)
                ),
                None => format!("{arg}: invalid value {value:?}"),
            }
        }
        (_, arg) => {
            let rendered = e.render().to_string();
            let first = rendered
                .lines()
                .next()
                .unwrap_or("invalid command line")
                .trim();
            let first = first.strip_prefix("error: ").unwrap_or(first);
            format!("{}: {first}", arg.unwrap_or_else(|| "command line".into()))
        }
    }
}
