//! How the command line's PROBLEM.json and the Python package name each [`Field`]: the
//! `Display` of a field is its path in a problem file (`domain.points[1]`, `data[3].y`,
//! `manifold.factors[0].dim`), which every edge prints.

use std::fmt;

use super::field;
use crate::error::{DomainPart, Field, ManifoldPart, SamplePart};

/// `[i]` for `Some(i)`, nothing for `None`.
fn index(i: Option<usize>) -> String {
    i.map(|i| format!("[{i}]")).unwrap_or_default()
}

impl fmt::Display for DomainPart {
    /// The part's path below `domain` (empty for the domain as a whole).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DomainPart::Whole => Ok(()),
            DomainPart::Kind => write!(f, ".{}", field::KIND),
            DomainPart::Lo(a) => write!(f, ".{}{}", field::LO, index(*a)),
            DomainPart::Hi(a) => write!(f, ".{}{}", field::HI, index(*a)),
            DomainPart::Points(a) => write!(f, ".{}{}", field::POINTS, index(*a)),
        }
    }
}

impl fmt::Display for ManifoldPart {
    /// The part's path below `manifold` (empty for the manifold as a whole).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ManifoldPart::Whole => Ok(()),
            ManifoldPart::Kind => write!(f, ".{}", field::KIND),
            ManifoldPart::Dim => write!(f, ".{}", field::DIM),
            ManifoldPart::Factors => write!(f, ".{}", field::FACTORS),
            ManifoldPart::Path => write!(f, ".{}", field::PATH),
            ManifoldPart::Factor(i, part) => write!(f, ".{}{part}", field::factor(*i)),
        }
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Field::Domain(part) => write!(f, "{}{part}", field::DOMAIN),
            Field::Manifold(part) => write!(f, "{}{part}", field::MANIFOLD),
            Field::Data => f.write_str("data"),
            Field::Sample { index: i, part } => match part {
                SamplePart::X { axis } => write!(f, "data[{i}].x{}", index(*axis)),
                SamplePart::Y => write!(f, "data[{i}].y"),
                SamplePart::W => write!(f, "data[{i}].w"),
            },
            Field::Point { axis } => write!(f, "x{}", index(*axis)),
            Field::Derivative => f.write_str("nu"),
            Field::Values => f.write_str("values"),
            Field::Weight => f.write_str("weight"),
            Field::Smoothing => f.write_str("smoothing"),
            Field::Differences => f.write_str("differences"),
            Field::Metric(k) => write!(f, "metric{}", index(*k)),
            Field::EdgeGain => f.write_str("edge_gain"),
            Field::EdgeBlur => f.write_str("edge_blur"),
            Field::Image => f.write_str("image"),
            Field::Channel(c) => write!(f, "channels[{c}]"),
            Field::Tolerance => f.write_str("tolerance"),
            Field::Ridge => f.write_str("ridge"),
            Field::HomotopyWeight => f.write_str("init.mu0"),
            Field::Input(name) => f.write_str(name),
        }
    }
}

impl Field {
    /// A manifold part as the part of product factor `i`: `factors[i].dim` for `dim`.
    pub(crate) fn in_factor(self, i: usize) -> Field {
        match self {
            Field::Manifold(part) => Field::Manifold(ManifoldPart::Factor(i, Box::new(part))),
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_named_as_problem_files_name_them() {
        let cases = [
            (Field::Domain(DomainPart::Whole), "domain"),
            (Field::Domain(DomainPart::Lo(None)), "domain.lo"),
            (
                Field::Domain(DomainPart::Points(Some(1))),
                "domain.points[1]",
            ),
            (Field::Manifold(ManifoldPart::Dim), "manifold.dim"),
            (
                Field::Manifold(ManifoldPart::Dim).in_factor(1).in_factor(0),
                "manifold.factors[0].factors[1].dim",
            ),
            (
                Field::Sample {
                    index: 3,
                    part: SamplePart::X { axis: Some(1) },
                },
                "data[3].x[1]",
            ),
            (
                Field::Sample {
                    index: 0,
                    part: SamplePart::Y,
                },
                "data[0].y",
            ),
            (Field::Point { axis: None }, "x"),
            (Field::Metric(Some(7)), "metric[7]"),
            (Field::HomotopyWeight, "init.mu0"),
            (Field::Input("--nodes".into()), "--nodes"),
        ];
        for (field, name) in cases {
            assert_eq!(field.to_string(), name);
        }
    }
}
