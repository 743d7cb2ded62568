//! RESULT.json: evaluated values, the solver's report, the smoothing and grid reports, the
//! fit's warnings and optionally the grid values.
//!
//! The document is one JSON object with its keys in a fixed order, one key per line, and
//! one line per evaluated value, grid node or warning, so that it is both easy to parse and
//! to read.

use eells::{GridReport, InputReport, InputTolerance, Smoothing, SmoothingReport, Spline};

/// Everything written to RESULT.json.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultFile {
    /// The spline at each query point, natural coordinates (empty without query points).
    pub eval: Vec<Vec<f64>>,
    /// Its partial derivatives there, when asked for (`"derivatives"`, `--derivatives`).
    pub derivatives: Option<Derivatives>,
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
    /// What the fit chose for the smoothing ([`Spline::smoothing`]).
    pub smoothing: SmoothingReport,
    /// How the grid was chosen and how well it resolves the data ([`Spline::grid_report`]).
    pub grid_report: GridReport,
    /// What converting the data's values onto N did ([`Spline::input_report`]).
    pub input: InputReport,
    /// Grid shape and node values, with `--grid` (written inside the `grid` block).
    pub grid: Option<GridValues>,
    /// [`Spline::warnings`], one line each.
    pub warnings: Vec<String>,
}

/// The `derivatives` block: partial derivatives of the C² evaluator ([`Spline::derivative`])
/// at each query point, in natural coordinates, one list per domain axis (first) or per pair
/// of axes α ≤ β in the order of `pairs` (second).
#[derive(Debug, Clone, PartialEq)]
pub struct Derivatives {
    /// 1 or 2.
    pub order: usize,
    /// (α, β), α ≤ β: (0, 0), (0, 1), …, (0, d − 1), (1, 1), …
    pub pairs: Vec<[usize; 2]>,
    /// Per point, per axis α: ∂Ψ/∂x^α.
    pub first: Vec<Vec<Vec<f64>>>,
    /// Per point, per pair: ∂²Ψ/∂x^α∂x^β (empty for order 1).
    pub second: Vec<Vec<Vec<f64>>>,
}

impl Derivatives {
    /// The derivatives of `spline` of order `order` (1 or 2) at the points `eval`; an error
    /// names the point (`eval[3]`).
    pub fn at(spline: &Spline, eval: &[Vec<f64>], order: usize) -> eells::Result<Self> {
        let d = spline.grid().axes().len();
        let pairs: Vec<[usize; 2]> = (0..d).flat_map(|a| (a..d).map(move |b| [a, b])).collect();
        let (mut first, mut second) = (Vec::new(), Vec::new());
        for (i, x) in eval.iter().enumerate() {
            let at = |nu: Vec<usize>| {
                spline
                    .derivative(x, &nu)
                    .map_err(|e| crate::problem_file::at_point(e, &format!("eval[{i}]")))
            };
            let unit = |a: usize| (0..d).map(|k| usize::from(k == a)).collect::<Vec<_>>();
            first.push(
                (0..d)
                    .map(|a| at(unit(a)))
                    .collect::<eells::Result<Vec<_>>>()?,
            );
            if order >= 2 {
                let row = pairs.iter().map(|&[a, b]| {
                    let mut nu = unit(a);
                    nu[b] += 1;
                    at(nu)
                });
                second.push(row.collect::<eells::Result<Vec<_>>>()?);
            }
        }
        Ok(Derivatives {
            order,
            pairs,
            first,
            second,
        })
    }

    /// The block (with its trailing comma and newline).
    fn json(&self) -> String {
        let nested = |per_point: &[Vec<Vec<f64>>]| -> Vec<String> {
            per_point
                .iter()
                .map(|lists| {
                    let v: Vec<String> = lists
                        .iter()
                        .map(|r| {
                            format!(
                                "[{}]",
                                r.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
                            )
                        })
                        .collect();
                    format!("[{}]", v.join(", "))
                })
                .collect()
        };
        let pairs: Vec<String> = self
            .pairs
            .iter()
            .map(|[a, b]| format!("[{a}, {b}]"))
            .collect();
        let fields = [
            format!("\"order\": {}", self.order),
            format!("\"pairs\": [{}]", pairs.join(", ")),
            format!("\"first\": {}", lines(&nested(&self.first), "    ")),
            format!("\"second\": {}", lines(&nested(&self.second), "    ")),
        ];
        format!("  \"derivatives\": {},\n", block(&fields))
    }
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
            derivatives: None,
            energy: r.energy,
            misfit: r.misfit,
            iterations: r.iterations,
            converged: r.converged(),
            stop: r.stop.as_str(),
            free_iterations: r.free_iterations,
            coarse_iterations: r.coarse_iterations,
            gradient_norm: r.gradient_norm,
            seconds,
            smoothing: spline.smoothing(),
            grid_report: spline.grid_report().clone(),
            input: spline.input_report(),
            grid: with_grid.then(|| GridValues {
                shape: spline.grid().shape(),
                values: spline.grid_values_natural(),
            }),
            warnings: spline.warnings(),
        }
    }

    /// The JSON text, ending with a newline.
    pub fn to_json(&self) -> String {
        let mut s = String::from("{\n");
        s += &format!("  \"eval\": {},\n", rows(&self.eval, "  "));
        if let Some(d) = &self.derivatives {
            s += &d.json();
        }
        s += &format!("  \"energy\": {},\n", num(self.energy));
        s += &format!("  \"misfit\": {},\n", num(self.misfit));
        s += &format!("  \"iterations\": {},\n", self.iterations);
        s += &format!("  \"converged\": {},\n", self.converged);
        s += &format!("  \"stop\": \"{}\",\n", self.stop);
        s += &format!("  \"free_iterations\": {},\n", self.free_iterations);
        s += &format!("  \"coarse_iterations\": {},\n", self.coarse_iterations);
        s += &format!("  \"gradient_norm\": {},\n", num(self.gradient_norm));
        s += &format!("  \"seconds\": {},\n", num(self.seconds));
        s += &self.smoothing_json();
        s += &self.grid_json();
        let i = &self.input;
        let fields = [
            format!("\"strict\": {}", i.tolerance == InputTolerance::Strict),
            format!("\"values\": {}", i.values),
            format!("\"normalised\": {}", i.normalised),
            format!("\"largest_deviation\": {}", num(i.largest_deviation)),
        ];
        s += &format!("  \"input\": {},\n", block(&fields));
        let warnings: Vec<String> = self.warnings.iter().map(|w| string(w)).collect();
        s += &format!("  \"warnings\": {}\n", lines(&warnings, "  "));
        s += "}\n";
        s
    }

    /// The `smoothing` block (with its trailing comma and newline).
    fn smoothing_json(&self) -> String {
        let r = &self.smoothing;
        let requested = match r.requested {
            None => "null".to_string(),
            Some(Smoothing::Lambda(l)) => num(l),
            Some(s) => string(&s.to_string()),
        };
        let fields = [
            format!("\"lambda\": {}", num(r.lambda)),
            format!("\"weight\": {}", num(r.weight)),
            format!("\"edf\": {}", num(r.edf)),
            format!("\"gcv\": {}", optional(r.gcv)),
            format!("\"fits\": {}", r.fits),
            format!("\"max_residual\": {}", num(r.max_residual)),
            format!("\"requested\": {requested}"),
        ];
        format!("  \"smoothing\": {},\n", block(&fields))
    }

    /// The `grid` block, with the node values under `--grid` (trailing comma and newline).
    fn grid_json(&self) -> String {
        let g = &self.grid_report;
        let mut fields = vec![
            format!("\"points\": {}", counts(&g.points)),
            format!("\"from_data\": {}", g.from_data),
            format!(
                "\"discretisation_error\": {}",
                optional(g.discretisation_error)
            ),
            format!("\"target\": {}", optional(g.target)),
            format!("\"crowded_cells\": {}", g.crowded_cells),
            format!("\"capped_by_memory\": {}", g.capped_by_memory),
        ];
        if let Some(v) = &self.grid {
            fields.push(format!("\"shape\": {}", counts(&v.shape)));
            fields.push(format!("\"values\": {}", rows(&v.values, "    ")));
        }
        format!("  \"grid\": {},\n", block(&fields))
    }
}

/// An object of `fields` (`"key": value` each), one per line, nested one level.
fn block(fields: &[String]) -> String {
    format!("{{\n    {}\n  }}", fields.join(",\n    "))
}

/// A list of counts on one line.
fn counts(n: &[usize]) -> String {
    let v: Vec<String> = n.iter().map(|n| n.to_string()).collect();
    format!("[{}]", v.join(", "))
}

/// A string as JSON.
fn string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "null".into())
}

/// An optional number as JSON (`null` when absent).
fn optional(x: Option<f64>) -> String {
    x.map_or_else(|| "null".into(), num)
}

/// A number as JSON (`null` for a non-finite value, which JSON cannot represent).
fn num(x: f64) -> String {
    serde_json::to_string(&x).unwrap_or_else(|_| "null".into())
}

/// A list of lists of numbers, one inner list per line.
fn rows(rows: &[Vec<f64>], indent: &str) -> String {
    let items: Vec<String> = rows
        .iter()
        .map(|r| {
            let v: Vec<String> = r.iter().map(|&x| num(x)).collect();
            format!("[{}]", v.join(", "))
        })
        .collect();
    lines(&items, indent)
}

/// A list of JSON values, one per line (`[]` when empty).
fn lines(items: &[String], indent: &str) -> String {
    if items.is_empty() {
        return "[]".into();
    }
    let lines: Vec<String> = items.iter().map(|x| format!("{indent}  {x}")).collect();
    format!("[\n{}\n{indent}]", lines.join(",\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> ResultFile {
        ResultFile {
            eval: vec![vec![1.0, 0.0], vec![0.5, f64::NAN]],
            derivatives: None,
            energy: 1.5,
            misfit: 1e-12,
            iterations: 3,
            converged: true,
            stop: "tolerance",
            free_iterations: 1,
            coarse_iterations: 0,
            gradient_norm: 0.0,
            seconds: 0.25,
            smoothing: SmoothingReport {
                requested: Some(Smoothing::Auto),
                lambda: 1e-4,
                weight: 2.5e3,
                edf: 4.5,
                gcv: Some(0.125),
                fits: 17,
                max_residual: 0.01,
                trace_estimated: false,
                at_search_limit: false,
            },
            grid_report: GridReport {
                points: vec![2],
                from_data: true,
                discretisation_error: Some(1e-6),
                target: None,
                crowded_cells: 0,
                capped_by_memory: false,
            },
            input: InputReport {
                tolerance: InputTolerance::Forgiving,
                values: 4,
                normalised: 3,
                largest_deviation: 1.7e-3,
            },
            grid: Some(GridValues {
                shape: vec![2],
                values: vec![vec![1.0], vec![2.0]],
            }),
            warnings: vec!["a \"quoted\" line".into()],
        }
    }

    #[test]
    fn json_parses_and_keeps_key_order() {
        let r = example();
        let text = r.to_json();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["eval"][1][1], serde_json::Value::Null);
        assert_eq!(v["grid"]["shape"][0], 2);
        assert_eq!(v["grid"]["values"][1][0], 2.0);
        assert_eq!(v["stop"], "tolerance");
        assert_eq!(v["smoothing"]["requested"], "auto");
        assert_eq!(v["smoothing"]["gcv"], 0.125);
        assert_eq!(v["smoothing"]["fits"], 17);
        assert_eq!(v["grid"]["from_data"], true);
        assert_eq!(v["grid"]["target"], serde_json::Value::Null);
        assert_eq!(v["warnings"][0], "a \"quoted\" line");
        assert_eq!(v["input"]["normalised"], 3);
        assert_eq!(v["input"]["largest_deviation"], 1.7e-3);
        assert_eq!(v["input"]["strict"], false);
        let keys: Vec<usize> = [
            "\"eval\"",
            "\"energy\"",
            "\"misfit\"",
            "\"seconds\"",
            "\"smoothing\"",
            "\"grid\"",
            "\"input\"",
            "\"warnings\"",
        ]
        .iter()
        .map(|k| text.find(k).unwrap())
        .collect();
        assert!(keys.windows(2).all(|w| w[0] < w[1]));
        let mut empty = ResultFile {
            eval: vec![],
            derivatives: None,
            grid: None,
            warnings: vec![],
            ..r
        };
        empty.smoothing.requested = Some(Smoothing::Lambda(0.5));
        let v: serde_json::Value = serde_json::from_str(&empty.to_json()).unwrap();
        assert_eq!(v["eval"], serde_json::json!([]));
        assert_eq!(v["warnings"], serde_json::json!([]));
        assert_eq!(v["smoothing"]["requested"], 0.5);
        assert!(v["grid"].get("values").is_none());
        assert_eq!(v["grid"]["points"], serde_json::json!([2]));
        empty.smoothing.requested = None;
        let v: serde_json::Value = serde_json::from_str(&empty.to_json()).unwrap();
        assert_eq!(v["smoothing"]["requested"], serde_json::Value::Null);
    }
}
