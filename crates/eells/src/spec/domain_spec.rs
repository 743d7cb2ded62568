//! [`DomainSpec`]: an interval, rectangle, circle or cuboid by its ends and node counts.

use super::{field, unknown_kind};
use crate::error::{DomainPart, Error, Field, Result};
use crate::Grid;

/// The kinds of domain, by the names problems use for them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DomainKind {
    /// `"interval"`: [lo, hi].
    Interval,
    /// `"rectangle"`: [lo₀, hi₀] × [lo₁, hi₁].
    Rectangle,
    /// `"circle"`: a periodic parameter in [0, 1).
    Circle,
    /// `"cuboid"`: [lo₀, hi₀] × [lo₁, hi₁] × [lo₂, hi₂].
    Cuboid,
}

impl DomainKind {
    /// Every kind, in the order messages list them.
    pub const ALL: [DomainKind; 4] = [
        DomainKind::Interval,
        DomainKind::Rectangle,
        DomainKind::Circle,
        DomainKind::Cuboid,
    ];

    /// The kind's name (`"interval"`).
    pub fn name(self) -> &'static str {
        match self {
            DomainKind::Interval => "interval",
            DomainKind::Rectangle => "rectangle",
            DomainKind::Circle => "circle",
            DomainKind::Cuboid => "cuboid",
        }
    }

    /// The kind called `name` (exact spelling); an error about the domain's kind listing the
    /// kinds otherwise.
    pub fn parse(name: &str) -> Result<Self> {
        let kind = Field::Domain(DomainPart::Kind);
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| unknown_kind(kind, name, &Self::ALL.map(Self::name)))
    }

    /// The fields a spec of this kind has, [`field::KIND`] included (a circle has no ends).
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            DomainKind::Circle => &[field::KIND, field::POINTS],
            _ => &[field::KIND, field::LO, field::HI, field::POINTS],
        }
    }

    /// Number of axes.
    pub fn axes(self) -> usize {
        match self {
            DomainKind::Interval | DomainKind::Circle => 1,
            DomainKind::Rectangle => 2,
            DomainKind::Cuboid => 3,
        }
    }
}

/// A grid domain M by kind, ends and node counts per axis; [`DomainSpec::build`] checks it.
#[derive(Debug, Clone, PartialEq)]
pub enum DomainSpec {
    /// [lo, hi] with `points` nodes, both ends included.
    Interval {
        /// Left end.
        lo: f64,
        /// Right end.
        hi: f64,
        /// Number of nodes.
        points: usize,
    },
    /// [lo₀, hi₀] × [lo₁, hi₁] with `points[a]` nodes on axis a.
    Rectangle {
        /// Lower ends.
        lo: [f64; 2],
        /// Upper ends.
        hi: [f64; 2],
        /// Nodes per axis.
        points: [usize; 2],
    },
    /// The circle: a periodic parameter t ∈ [0, 1) at t_k = k / points.
    Circle {
        /// Number of nodes.
        points: usize,
    },
    /// [lo₀, hi₀] × [lo₁, hi₁] × [lo₂, hi₂] with `points[a]` nodes on axis a.
    Cuboid {
        /// Lower ends.
        lo: [f64; 3],
        /// Upper ends.
        hi: [f64; 3],
        /// Nodes per axis.
        points: [usize; 3],
    },
}

impl DomainSpec {
    /// The kind of this spec.
    pub fn kind(&self) -> DomainKind {
        match self {
            DomainSpec::Interval { .. } => DomainKind::Interval,
            DomainSpec::Rectangle { .. } => DomainKind::Rectangle,
            DomainSpec::Circle { .. } => DomainKind::Circle,
            DomainSpec::Cuboid { .. } => DomainKind::Cuboid,
        }
    }

    /// A spec of `kind` from per-axis lists, each of [`DomainKind::axes`] entries (else an
    /// error about `lo`, `hi` or `points` as a whole); a circle ignores `lo` and `hi`, its
    /// parameter always runs over [0, 1). For callers that hold every domain the same way, as
    /// the Python package does.
    pub fn from_axes(kind: DomainKind, lo: &[f64], hi: &[f64], points: &[usize]) -> Result<Self> {
        const LO: DomainPart = DomainPart::Lo(None);
        const HI: DomainPart = DomainPart::Hi(None);
        const POINTS: DomainPart = DomainPart::Points(None);
        Ok(match kind {
            DomainKind::Interval => {
                let ([lo], [hi]) = (named(lo, LO)?, named(hi, HI)?);
                let [points] = named(points, POINTS)?;
                DomainSpec::Interval { lo, hi, points }
            }
            DomainKind::Rectangle => DomainSpec::Rectangle {
                lo: named(lo, LO)?,
                hi: named(hi, HI)?,
                points: named(points, POINTS)?,
            },
            DomainKind::Circle => {
                let [points] = named(points, POINTS)?;
                DomainSpec::Circle { points }
            }
            DomainKind::Cuboid => DomainSpec::Cuboid {
                lo: named(lo, LO)?,
                hi: named(hi, HI)?,
                points: named(points, POINTS)?,
            },
        })
    }

    /// The grid, checked: finite ends with hi > lo on every axis, at least
    /// [`MIN_INTERVAL_POINTS`](super::MIN_INTERVAL_POINTS) nodes per axis
    /// ([`MIN_PERIODIC_POINTS`](super::MIN_PERIODIC_POINTS) on the circle), at most
    /// [`MAX_NODES`](super::MAX_NODES) in all. Errors are about the domain's parts
    /// (`domain.lo`, `domain.hi[1]`, `domain.points[2]`, `domain.points` for too many nodes).
    pub fn build(&self) -> Result<Grid> {
        match *self {
            DomainSpec::Interval { lo, hi, points } => Grid::interval(lo, hi, points),
            DomainSpec::Rectangle { lo, hi, points } => Grid::rectangle(lo, hi, points),
            DomainSpec::Circle { points } => Grid::circle(points),
            DomainSpec::Cuboid { lo, hi, points } => Grid::cuboid(lo, hi, points),
        }
    }
}

/// Exactly `N` values, one per axis; otherwise the message about the list as a whole:
/// `expected 2 numbers, got 3`.
pub fn per_axis<const N: usize, T: Copy>(values: &[T]) -> std::result::Result<[T; N], String> {
    <[T; N]>::try_from(values).map_err(|_| {
        let noun = if N == 1 { "number" } else { "numbers" };
        format!("expected {N} {noun}, got {}", values.len())
    })
}

/// [`per_axis`] for the domain's `part`.
fn named<const N: usize, T: Copy>(values: &[T], part: DomainPart) -> Result<[T; N]> {
    per_axis(values).map_err(|message| Error::invalid(Field::Domain(part), message))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The message of a spec's error as a problem reports it (`domain.…: …`).
    fn err(spec: DomainSpec) -> String {
        spec.build().unwrap_err().to_string()
    }

    fn interval(lo: f64, hi: f64, points: usize) -> DomainSpec {
        DomainSpec::Interval { lo, hi, points }
    }

    fn rectangle(points: [usize; 2]) -> DomainSpec {
        DomainSpec::Rectangle {
            lo: [0.0, 0.0],
            hi: [1.0, 1.0],
            points,
        }
    }

    #[test]
    fn every_kind_builds() {
        assert_eq!(interval(0.0, 1.0, 11).build().unwrap().shape(), [11]);
        assert_eq!(rectangle([4, 5]).build().unwrap().shape(), [4, 5]);
        let circle = DomainSpec::Circle { points: 8 }.build().unwrap();
        assert_eq!(circle.shape(), [8]);
        assert!(circle.axes()[0].periodic);
        let cuboid = DomainSpec::Cuboid {
            lo: [0.0; 3],
            hi: [1.0, 2.0, 3.0],
            points: [3, 4, 5],
        };
        let grid = cuboid.build().unwrap();
        assert_eq!(grid.shape(), [3, 4, 5]);
        assert_eq!(grid.axes()[2].hi, 3.0);
        for spec in [interval(0.0, 1.0, 2), rectangle([2, 2]), cuboid] {
            assert_eq!(spec.kind().axes(), spec.build().unwrap().dim());
        }
    }

    #[test]
    fn kinds_by_name() {
        for kind in DomainKind::ALL {
            assert_eq!(DomainKind::parse(kind.name()), Ok(kind));
        }
        let e = DomainKind::parse("box").unwrap_err();
        assert_eq!(
            e.to_string(),
            "domain.kind: unknown kind \"box\" (expected one of: interval, rectangle, circle, cuboid)"
        );
        assert!(DomainKind::parse("Interval").is_err());
        assert_eq!(DomainKind::Circle.fields(), ["kind", "points"]);
    }

    #[test]
    fn bad_values_give_the_command_lines_messages() {
        assert_eq!(
            err(interval(1.0, 0.0, 11)),
            "domain.hi: must be greater than lo (0 <= 1)"
        );
        assert_eq!(
            err(interval(0.0, 1.0, 1)),
            "domain.points: needs at least 2 points per axis, got 1"
        );
        assert_eq!(
            err(interval(f64::NAN, 1.0, 11)),
            "domain.lo: is not a finite number"
        );
        assert_eq!(
            err(rectangle([4, 1])),
            "domain.points[1]: needs at least 2 points per axis, got 1"
        );
        assert_eq!(
            err(DomainSpec::Circle { points: 2 }),
            "domain.points: needs at least 3 points per axis, got 2"
        );
        let cuboid = DomainSpec::Cuboid {
            lo: [0.0; 3],
            hi: [1.0, 1.0, -1.0],
            points: [4; 3],
        };
        assert_eq!(
            err(cuboid),
            "domain.hi[2]: must be greater than lo (-1 <= 0)"
        );
    }

    #[test]
    fn limits() {
        assert_eq!(
            err(interval(0.0, 1.0, super::super::MAX_NODES + 1)),
            "domain.points: too many grid points"
        );
        assert!(interval(0.0, 1.0, super::super::MIN_INTERVAL_POINTS)
            .build()
            .is_ok());
        let fewest = super::super::MIN_PERIODIC_POINTS;
        assert!(DomainSpec::Circle { points: fewest }.build().is_ok());
        assert!(DomainSpec::Circle { points: fewest - 1 }.build().is_err());
        assert_eq!(
            err(rectangle([1 << 16, 1 << 16])),
            "domain.points: too many grid points"
        );
    }

    #[test]
    fn per_axis_lists() {
        let spec = DomainSpec::from_axes(DomainKind::Rectangle, &[0.0, 0.0], &[1.0, 1.0], &[4, 5]);
        assert_eq!(spec, Ok(rectangle([4, 5])));
        let e = DomainSpec::from_axes(DomainKind::Rectangle, &[0.0; 3], &[1.0; 2], &[4, 4]);
        assert_eq!(
            e.unwrap_err().to_string(),
            "domain.lo: expected 2 numbers, got 3"
        );
        let e = DomainSpec::from_axes(DomainKind::Cuboid, &[0.0; 3], &[1.0; 3], &[4, 4]);
        assert_eq!(
            e.unwrap_err().to_string(),
            "domain.points: expected 3 numbers, got 2"
        );
        let e = DomainSpec::from_axes(DomainKind::Interval, &[0.0], &[1.0], &[]);
        assert_eq!(
            e.unwrap_err().to_string(),
            "domain.points: expected 1 number, got 0"
        );
        // the circle's parameter runs over [0, 1) whatever the ends say
        let spec = DomainSpec::from_axes(DomainKind::Circle, &[], &[], &[6]);
        assert_eq!(spec, Ok(DomainSpec::Circle { points: 6 }));
    }
}
