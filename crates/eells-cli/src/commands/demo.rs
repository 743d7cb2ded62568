//! `eells demo`: the main job on embedded data — Figures 2 and 6 of the paper.
//!
//! Writes `OUT/figure2.png` (one curve on S² through six markers, solved four ways) and
//! `OUT/figure2.json` (per method: misfit, intrinsic Eells energy, spread of equally spaced
//! samples), and prints the table; then `OUT/figure6.png` (hue colourisation of a generated
//! black disc, uniform vs edge metric) with its hue errors; then `OUT/volume.png` (three slices
//! of a direction field in a box, 32³ nodes → S² through 300 scattered directions).

use std::path::Path;

use super::{write_atomically, CliError};
use crate::figure2;
use crate::png_output;
use crate::render::sphere::render_sphere_panels;

/// Write the demo figures into `out`.
pub fn run(out: &Path) -> Result<(), CliError> {
    let out_name = out.display().to_string();
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::new(&out_name, format!("cannot create directory: {e}")))?;
    let fig = figure2::compute()?;
    let png = out.join("figure2.png");
    png_output::write(
        &png,
        &render_sphere_panels(&fig.panels, &figure2::view(), 360, 4),
    )?;
    let json = out.join("figure2.json");
    let text = serde_json::to_string_pretty(&fig.summary).expect("summary serialises");
    write_atomically(&json, (text + "\n").as_bytes())?;
    println!(
        "Figure 2: six markers on S^2, one curve four ways ({} nodes on [0, 1])",
        201
    );
    println!(
        "{:<52} {:>10} {:>14} {:>12} {:>6}",
        "method", "misfit", "Eells energy", "speed ratio", "steps"
    );
    for m in &fig.summary {
        println!(
            "{:<52} {:>10.2e} {:>14.2} {:>12.2} {:>6}",
            m.method, m.misfit, m.eells_energy, m.speed_ratio, m.iterations
        );
    }
    println!("wrote {} and {}", png.display(), json.display());

    let fig6 = crate::figure6::compute()?;
    let png6 = out.join("figure6.png");
    png_output::write(&png6, &crate::figure6::draw(&fig6))?;
    println!("Figure 6: colouring a black disc from 6 hue hints (S^1, Eells energy)");
    println!(
        "{:<10} {:>22} {:>23}",
        "metric", "hue error inside [deg]", "hue error outside [deg]"
    );
    for (name, hue) in [("uniform", &fig6.uniform), ("edges", &fig6.edges)] {
        let (i, o) = crate::figure6::hue_errors(hue);
        println!("{name:<10} {:>22.1} {:>23.1}", 360.0 * i, 360.0 * o);
    }
    println!("wrote {}", png6.display());

    let (n, data) = (32, 300);
    let volume = crate::volume_figure::compute(n, data)?;
    let png_v = out.join("volume.png");
    png_output::write(&png_v, &crate::volume_figure::draw(&volume)?)?;
    println!(
        "Volume: a direction field in [0, 1]^3 on {n}^3 nodes through {data} scattered directions (S^2); \
         mean angle to the field the data came from on the slices: {:.2} deg",
        crate::volume_figure::mean_error_degrees(&volume)?
    );
    println!("wrote {}", png_v.display());
    Ok(())
}
