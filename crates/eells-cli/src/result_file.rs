//! RESULT.json: evaluated values, the solver's report and optionally the grid values.
//!
//! The document is one JSON object with its keys in a fixed order, one key per line, and
//! one line per evaluated value or grid node, so that it is both easy to parse and to read.

use eells::Spline;

/// Everything written to RESULT.json.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultFile {
    /// The spline at each query point, natural coordinates (empty without query points).
    pub eval: Vec<Vec<f64>>,
    /// Smoothness energy S(Ψ) of the solution.
    pub energy: f64,
    /// Data misfit Σ d²(y_i, Ψ(x_i)).
    pub misfit: f64,
    /// Newton iterations on N.
    pub iterations: usize,
    /// Whether the tolerance was reached.
    pub converged: bool,
    /// Why the iteration stopped: `tolerance`, `max_iterations` or `line_search`.
    pub stop: &'static str,
    /// Iterations of the free (Euclidean) solve.
    pub free_iterations: usize,
    /// Newton iterations on coarser grids (the coarse-to-fine start of large problems).
    pub coarse_iterations: usize,
    /// Norm of the tangent gradient at the end.
    pub gradient_norm: f64,
    /// Wall time of the fit, in seconds.
    pub seconds: f64,
    /// Grid shape and node values, with `--grid`.
    pub grid: Option<GridValues>,
}

/// The grid part of RESULT.json.
#[derive(Debug, Clone, PartialEq)]
pub struct GridValues {
    /// Nodes per axis.
    pub shape: Vec<usize>,
    /// One natural-coordinate value per node, first axis fastest.
    pub values: Vec<Vec<f64>>,
}

impl ResultFile {
    /// Collect the result of a fit. `eval` are the spline's values at the query points.
    pub fn new(spline: &Spline, eval: Vec<Vec<f64>>, seconds: f64, with_grid: bool) -> Self {
        let r = spline.report();
        ResultFile {
            eval,
            energy: r.energy,
            misfit: r.misfit,
            iterations: r.iterations,
            converged: r.converged(),
            stop: r.stop.as_str(),
            free_iterations: r.free_iterations,
            coarse_iterations: r.coarse_iterations,
            gradient_norm: r.gradient_norm,
            seconds,
            grid: with_grid.then(|| GridValues {
                shape: spline.grid().shape(),
                values: spline.grid_values_natural(),
            }),
        }
    }

    /// The JSON text, ending with a newline.
    pub fn to_json(&self) -> String {
        let mut s = String::from("{\n");
        s += &format!("  \"eval\": {},\n", rows(&self.eval, "  "));
        s += &format!("  \"energy\": {},\n", num(self.energy));
        s += &format!("  \"misfit\": {},\n", num(self.misfit));
        s += &format!("  \"iterations\": {},\n", self.iterations);
        s += &format!("  \"converged\": {},\n", self.converged);
        s += &format!("  \"stop\": \"{}\",\n", self.stop);
        s += &format!("  \"free_iterations\": {},\n", self.free_iterations);
        s += &format!("  \"coarse_iterations\": {},\n", self.coarse_iterations);
        s += &format!("  \"gradient_norm\": {},\n", num(self.gradient_norm));
        s += &format!("  \"seconds\": {}", num(self.seconds));
        if let Some(g) = &self.grid {
            let shape: Vec<String> = g.shape.iter().map(|n| n.to_string()).collect();
            s += ",\n  \"grid\": {\n";
            s += &format!("    \"shape\": [{}],\n", shape.join(", "));
            s += &format!("    \"values\": {}\n", rows(&g.values, "    "));
            s += "  }";
        }
        s += "\n}\n";
        s
    }
}

/// A number as JSON (`null` for a non-finite value, which JSON cannot represent).
fn num(x: f64) -> String {
    serde_json::to_string(&x).unwrap_or_else(|_| "null".into())
}

/// A list of lists of numbers, one inner list per line.
fn rows(rows: &[Vec<f64>], indent: &str) -> String {
    if rows.is_empty() {
        return "[]".into();
    }
    let lines: Vec<String> = rows
        .iter()
        .map(|r| {
            let v: Vec<String> = r.iter().map(|&x| num(x)).collect();
            format!("{indent}  [{}]", v.join(", "))
        })
        .collect();
    format!("[\n{}\n{indent}]", lines.join(",\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_parses_and_keeps_key_order() {
        let r = ResultFile {
            eval: vec![vec![1.0, 0.0], vec![0.5, f64::NAN]],
            energy: 1.5,
            misfit: 1e-12,
            iterations: 3,
            converged: true,
            stop: "tolerance",
            free_iterations: 1,
            coarse_iterations: 0,
            gradient_norm: 0.0,
            seconds: 0.25,
            grid: Some(GridValues {
                shape: vec![2],
                values: vec![vec![1.0], vec![2.0]],
            }),
        };
        let text = r.to_json();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["eval"][1][1], serde_json::Value::Null);
        assert_eq!(v["grid"]["shape"][0], 2);
        assert_eq!(v["stop"], "tolerance");
        let keys: Vec<usize> = [
            "\"eval\"",
            "\"energy\"",
            "\"misfit\"",
            "\"seconds\"",
            "\"grid\"",
        ]
        .iter()
        .map(|k| text.find(k).unwrap())
        .collect();
        assert!(keys.windows(2).all(|w| w[0] < w[1]));
        let empty = ResultFile {
            eval: vec![],
            grid: None,
            ..r
        };
        let v: serde_json::Value = serde_json::from_str(&empty.to_json()).unwrap();
        assert_eq!(v["eval"], serde_json::json!([]));
        assert!(v.get("grid").is_none());
    }
}
