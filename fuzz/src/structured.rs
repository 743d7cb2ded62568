//! Structure-aware inputs: `arbitrary`-derived descriptions turned into problem JSON, `.eells`
//! containers and RESULT.json contents, mostly valid so that the fuzzer spends its time past
//! the first syntax check — with a few knobs that break one thing at a time.

use arbitrary::{Arbitrary, Result, Unstructured};
use eells::{GridReport, InputReport, InputTolerance, Smoothing, SmoothingReport};
use eells_cli::container::Compressed;
use eells_cli::result_file::{GridValues, ResultFile};
use serde_json::{json, Value};

/// A number that is usually ordinary and sometimes extreme.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl<'a> Arbitrary<'a> for Num {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        Ok(Num(match u.int_in_range(0u8..=9)? {
            0 => f64::arbitrary(u)?,
            1 => [0.0, -0.0, 1e-300, 1e300, 1e12, 1e-12, f64::MIN_POSITIVE][u.choose_index(7)?],
            2 => (i16::arbitrary(u)? as f64) * 1e3,
            _ => (i16::arbitrary(u)? as f64) / 4096.0,
        }))
    }
}

/// A point of the domain given as fractions of each axis (0 ↦ lo, 65535 ↦ hi), or raw.
#[derive(Debug, Clone, Arbitrary)]
pub enum PointSpec {
    Inside(Vec<u16>),
    Raw(Vec<Num>),
    Scalar(Num),
}

/// A value: made valid for the manifold from a few numbers, or raw.
#[derive(Debug, Clone, Arbitrary)]
pub enum ValueSpec {
    Valid(Vec<Num>),
    Raw(Vec<Num>),
}

#[derive(Debug, Clone, Arbitrary)]
pub enum DomainSpec {
    Interval { lo: Num, len: Num, points: u8 },
    Rectangle { lo: [Num; 2], len: [Num; 2], points: [u8; 2] },
    Circle { points: u8 },
    Raw(RawJson),
}

#[derive(Debug, Clone, Arbitrary)]
pub enum ManifoldSpec {
    Euclidean(u8),
    Sphere(u8),
    Circle,
    Torus(u8),
    So3,
    Raw(RawJson),
}

/// A small arbitrary JSON value, to put where a well-formed one is expected.
#[derive(Debug, Clone, Arbitrary)]
pub enum RawJson {
    Null,
    Bool(bool),
    Number(Num),
    Count(u64),
    String(String),
    Array(Vec<Num>),
    Object(Vec<(String, Num)>),
}

impl RawJson {
    fn to_json(&self) -> Value {
        match self {
            RawJson::Null => Value::Null,
            RawJson::Bool(b) => json!(b),
            RawJson::Number(n) => json!(n.0),
            RawJson::Count(n) => json!(n),
            RawJson::String(s) => json!(s),
            RawJson::Array(v) => json!(v.iter().map(|n| n.0).collect::<Vec<_>>()),
            RawJson::Object(v) => Value::Object(
                v.iter()
                    .map(|(k, n)| (k.clone(), json!(n.0)))
                    .collect(),
            ),
        }
    }
}

#[derive(Debug, Clone, Arbitrary)]
pub struct SolverSpec {
    pub max_iterations: Option<u8>,
    pub tolerance: Option<Num>,
    pub init: Option<u8>,
}

/// A whole problem file.
#[derive(Debug, Clone, Arbitrary)]
pub struct ProblemSpec {
    pub domain: DomainSpec,
    pub manifold: ManifoldSpec,
    pub energy: Option<bool>,
    pub weight: Option<Num>,
    pub data: Vec<(PointSpec, ValueSpec)>,
    pub eval: Option<Vec<PointSpec>>,
    pub solver: Option<SolverSpec>,
    /// An extra top-level field (rejected as unknown unless it is one of the known ones).
    pub extra: Option<(String, RawJson)>,
}

impl ProblemSpec {
    /// The JSON document.
    pub fn to_json(&self) -> Value {
        let (domain, axes): (Value, Vec<(f64, f64)>) = match &self.domain {
            DomainSpec::Interval { lo, len, points } => (
                json!({"kind": "interval", "lo": lo.0, "hi": lo.0 + len.0, "points": points}),
                vec![(lo.0, lo.0 + len.0)],
            ),
            DomainSpec::Rectangle { lo, len, points } => {
                let hi = [lo[0].0 + len[0].0, lo[1].0 + len[1].0];
                (
                    json!({"kind": "rectangle", "lo": [lo[0].0, lo[1].0], "hi": hi, "points": points}),
                    vec![(lo[0].0, hi[0]), (lo[1].0, hi[1])],
                )
            }
            DomainSpec::Circle { points } => {
                (json!({"kind": "circle", "points": points}), vec![(0.0, 1.0)])
            }
            DomainSpec::Raw(r) => (r.to_json(), vec![(0.0, 1.0)]),
        };
        let (manifold, kind, dim): (Value, &str, usize) = match &self.manifold {
            ManifoldSpec::Euclidean(d) => {
                (json!({"kind": "euclidean", "dim": d % 8}), "euclidean", (d % 8) as usize)
            }
            ManifoldSpec::Sphere(d) => {
                (json!({"kind": "sphere", "dim": d % 6}), "sphere", (d % 6) as usize)
            }
            ManifoldSpec::Circle => (json!({"kind": "circle"}), "circle", 1),
            ManifoldSpec::Torus(d) => {
                (json!({"kind": "torus", "dim": d % 5}), "torus", (d % 5) as usize)
            }
            ManifoldSpec::So3 => (json!({"kind": "so3"}), "so3", 3),
            ManifoldSpec::Raw(r) => (r.to_json(), "raw", 1),
        };
        let point = |p: &PointSpec| -> Value {
            match p {
                PointSpec::Inside(f) => json!(axes
                    .iter()
                    .enumerate()
                    .map(|(i, &(lo, hi))| {
                        let t = f.get(i).copied().unwrap_or(0) as f64 / 65535.0;
                        lo + t * (hi - lo)
                    })
                    .collect::<Vec<_>>()),
                PointSpec::Raw(v) => json!(v.iter().map(|n| n.0).collect::<Vec<_>>()),
                PointSpec::Scalar(n) => json!(n.0),
            }
        };
        let value = |v: &ValueSpec| -> Value {
            match v {
                ValueSpec::Raw(v) => json!(v.iter().map(|n| n.0).collect::<Vec<_>>()),
                ValueSpec::Valid(v) => json!(valid_value(kind, dim, v)),
            }
        };
        let mut doc = json!({
            "domain": domain,
            "manifold": manifold,
            "data": self.data.iter().map(|(x, y)| json!({"x": point(x), "y": value(y)})).collect::<Vec<_>>(),
        });
        if let Some(e) = self.energy {
            doc["energy"] = json!(if e { "eells" } else { "harmonic" });
        }
        if let Some(w) = self.weight {
            doc["weight"] = json!(w.0);
        }
        if let Some(e) = &self.eval {
            doc["eval"] = json!(e.iter().map(point).collect::<Vec<_>>());
        }
        if let Some(s) = &self.solver {
            let mut o = serde_json::Map::new();
            if let Some(n) = s.max_iterations {
                o.insert("max_iterations".into(), json!(n));
            }
            if let Some(t) = s.tolerance {
                o.insert("tolerance".into(), json!(t.0));
            }
            if let Some(i) = s.init {
                let names = ["auto", "free", "homotopy", "gradual"];
                o.insert("init".into(), json!(names[i as usize % names.len()]));
            }
            doc["solver"] = Value::Object(o);
        }
        if let Some((k, v)) = &self.extra {
            doc[k.as_str()] = v.to_json();
        }
        doc
    }
}

/// A value on the manifold built from the numbers `v` (cycled as needed).
fn valid_value(kind: &str, dim: usize, v: &[Num]) -> Vec<f64> {
    let at = |i: usize| {
        if v.is_empty() {
            0.5
        } else {
            let x = v[i % v.len()].0;
            if x.is_finite() {
                x
            } else {
                0.0
            }
        }
    };
    match kind {
        "euclidean" | "torus" => (0..dim).map(at).collect(),
        "circle" => vec![at(0)],
        "sphere" => {
            let mut y: Vec<f64> = (0..=dim).map(|i| at(i).clamp(-1e6, 1e6)).collect();
            let n = y.iter().map(|a| a * a).sum::<f64>().sqrt();
            if n > 1e-6 {
                y.iter_mut().for_each(|a| *a /= n);
            } else {
                y.iter_mut().for_each(|a| *a = 0.0);
                y[0] = 1.0;
            }
            y
        }
        "so3" => {
            // exp of a rotation vector (Rodrigues), row-major
            let w = [at(0), at(1), at(2)].map(|a| a.clamp(-10.0, 10.0));
            let th = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let (a, b) = if th < 1e-8 {
                (1.0, 0.5)
            } else {
                (th.sin() / th, (1.0 - th.cos()) / (th * th))
            };
            let k = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
            let mut r = [0.0; 9];
            for i in 0..3 {
                for j in 0..3 {
                    let k2: f64 = (0..3).map(|l| k[i][l] * k[l][j]).sum();
                    r[3 * i + j] = if i == j { 1.0 } else { 0.0 } + a * k[i][j] + b * k2;
                }
            }
            r.to_vec()
        }
        _ => (0..3).map(at).collect(),
    }
}

/// A container's content: small images, samples strictly ascending by construction.
#[derive(Debug, Clone)]
pub struct ContainerSpec(pub Compressed);

impl<'a> Arbitrary<'a> for ContainerSpec {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        let width = u.int_in_range(1usize..=48)?;
        let height = u.int_in_range(1usize..=48)?;
        let n = width * height;
        let mut v = vec![0u8; n];
        let mut s = vec![0u8; n];
        // a constant part (compresses well) and a random part
        let fill = u8::arbitrary(u)?;
        for k in 0..n {
            v[k] = if u.ratio(1u8, 2u8)? { fill } else { u8::arbitrary(u)? };
            s[k] = u8::arbitrary(u).unwrap_or(0);
        }
        let mut index = Vec::new();
        let mut k = u.int_in_range(0usize..=n - 1)?;
        loop {
            index.push(k as u32);
            let step = if u.ratio(1u8, 3u8)? {
                1
            } else {
                u.int_in_range(1usize..=300)?
            };
            k += step;
            if k >= n || u.is_empty() {
                break;
            }
        }
        let hue = index
            .iter()
            .map(|_| u16::arbitrary(u).unwrap_or(0))
            .collect();
        Ok(ContainerSpec(Compressed {
            width,
            height,
            seed: u64::arbitrary(u)?,
            v,
            s,
            index,
            hue,
        }))
    }
}

/// RESULT.json contents with arbitrary numbers (NaN and ±∞ included).
#[derive(Debug, Clone)]
pub struct ResultSpec(pub ResultFile);

impl<'a> Arbitrary<'a> for ResultSpec {
    fn arbitrary(u: &mut Unstructured<'a>) -> Result<Self> {
        let row = |u: &mut Unstructured<'a>, p: usize| -> Result<Vec<f64>> {
            (0..p).map(|_| Ok(Num::arbitrary(u)?.0)).collect()
        };
        let p = u.int_in_range(1usize..=9)?;
        let eval = (0..u.int_in_range(0usize..=6)?)
            .map(|_| row(u, p))
            .collect::<Result<Vec<_>>>()?;
        let grid = if bool::arbitrary(u)? {
            let shape: Vec<usize> = (0..u.int_in_range(1usize..=2)?)
                .map(|_| u.int_in_range(1usize..=4))
                .collect::<Result<_>>()?;
            let values = (0..shape.iter().product::<usize>())
                .map(|_| row(u, p))
                .collect::<Result<Vec<_>>>()?;
            Some(GridValues { shape, values })
        } else {
            None
        };
        let requested = [None, Some(Smoothing::Auto), Some(Smoothing::Interpolate)];
        Ok(ResultSpec(ResultFile {
            eval,
            energy: Num::arbitrary(u)?.0,
            misfit: Num::arbitrary(u)?.0,
            iterations: usize::arbitrary(u)?,
            converged: bool::arbitrary(u)?,
            stop: ["tolerance", "max_iterations", "line_search"][u.choose_index(3)?],
            free_iterations: usize::arbitrary(u)?,
            coarse_iterations: usize::arbitrary(u)?,
            gradient_norm: Num::arbitrary(u)?.0,
            seconds: Num::arbitrary(u)?.0,
            smoothing: SmoothingReport {
                requested: requested[u.choose_index(3)?],
                lambda: Num::arbitrary(u)?.0,
                weight: Num::arbitrary(u)?.0,
                edf: Num::arbitrary(u)?.0,
                gcv: Option::<Num>::arbitrary(u)?.map(|n| n.0),
                fits: usize::arbitrary(u)?,
                max_residual: Num::arbitrary(u)?.0,
                trace_estimated: bool::arbitrary(u)?,
                at_search_limit: bool::arbitrary(u)?,
            },
            grid_report: GridReport {
                points: vec![u.int_in_range(2usize..=9)?],
                from_data: bool::arbitrary(u)?,
                discretisation_error: Option::<Num>::arbitrary(u)?.map(|n| n.0),
                target: Option::<Num>::arbitrary(u)?.map(|n| n.0),
                crowded_cells: usize::arbitrary(u)?,
                capped_by_memory: bool::arbitrary(u)?,
            },
            input: InputReport {
                tolerance: InputTolerance::strict(bool::arbitrary(u)?),
                values: usize::arbitrary(u)?,
                normalised: usize::arbitrary(u)?,
                largest_deviation: Num::arbitrary(u)?.0,
            },
            grid,
            warnings: Vec::<String>::arbitrary(u)?,
        }))
    }
}
