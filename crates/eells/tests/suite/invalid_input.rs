//! Every invalid input gets an `Error::Invalid` naming its field; nothing panics.

use eells::error::{DomainPart, Field};
use eells::manifold::{Circle, Euclidean, Sphere, SO3};
use eells::{Error, Grid, Problem};

fn field(e: Error) -> String {
    match e {
        Error::Invalid { field, .. } => field.to_string(),
        other => panic!("expected Error::Invalid, got {other:?}"),
    }
}

fn line() -> Grid {
    Grid::interval(0.0, 1.0, 11).unwrap()
}

#[test]
fn data_errors_name_the_sample() {
    let base = || Problem::new(line(), Sphere::new(2)).sample([0.5], [1.0, 0.0, 0.0]);
    let cases: Vec<(Problem, &str, &str)> = vec![
        (
            base().sample([1.5], [1.0, 0.0, 0.0]),
            "data[1].x",
            "outside the domain",
        ),
        (
            base().sample([f64::NAN], [1.0, 0.0, 0.0]),
            "data[1].x",
            "not a finite",
        ),
        (
            base().sample([0.1, 0.2], [1.0, 0.0, 0.0]),
            "data[1].x",
            "expected 1 coordinate",
        ),
        (
            base().sample([0.1], [1.0, 0.0]),
            "data[1].y",
            "expected 3 numbers",
        ),
        (
            base().sample([0.1], [0.0, 0.0, 0.0]),
            "data[1].y",
            "zero vector",
        ),
        (
            base().sample([0.1], [1.02, 0.0, 0.0]),
            "data[1].y",
            "not a unit vector",
        ),
        (
            base().sample([0.1], [f64::INFINITY, 0.0, 0.0]),
            "data[1].y",
            "not a finite",
        ),
        (base().weight(-1.0), "weight", "positive"),
        (base().weight(f64::NAN), "weight", "positive"),
        (Problem::new(line(), Sphere::new(2)), "data", "at least one"),
    ];
    for (problem, want_field, want_msg) in cases {
        let e = problem.fit().unwrap_err();
        let msg = e.to_string();
        assert_eq!(field(e), want_field, "{msg}");
        assert!(msg.contains(want_msg), "{msg}");
    }
}

#[test]
fn so3_values_must_be_rotations() {
    let reflection = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0];
    let skewed = [1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    for (y, want) in [(reflection, "determinant"), (skewed, "orthonormal")] {
        let e = Problem::new(line(), SO3::new())
            .sample([0.5], y)
            .fit()
            .unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("data[0].y:") && msg.contains(want), "{msg}");
    }
}

#[test]
fn grid_errors_name_the_axis() {
    assert!(Grid::interval(0.0, 1.0, 1)
        .unwrap_err()
        .to_string()
        .starts_with("domain.points:"));
    assert!(Grid::circle(2)
        .unwrap_err()
        .to_string()
        .starts_with("domain.points:"));
    let e = Grid::rectangle([0.0, 0.0], [1.0, -1.0], [3, 3]).unwrap_err();
    assert!(e.to_string().starts_with("domain.hi[1]:"), "{e}");
    let e = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [1 << 20, 1 << 20]).unwrap_err();
    assert!(e.to_string().starts_with("domain.points:"), "{e}");
}

#[test]
fn a_grid_too_large_for_memory_is_refused_before_allocating() {
    // 40k × 40k nodes on S²: the factorisation would need terabytes
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [40_000, 40_000]).unwrap();
    let e = Problem::new(grid, Sphere::new(2))
        .sample([0.5, 0.5], [0.0, 0.0, 1.0])
        .fit()
        .unwrap_err();
    match e {
        Error::TooLarge {
            field,
            needed_mib,
            available_mib,
        } => {
            assert_eq!(field, Field::Domain(DomainPart::Points(None)));
            assert!(needed_mib > available_mib);
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn a_problem_too_large_is_refused_before_any_work() {
    // 12 000² nodes into S¹ (fine grid, coarse ladder and factor ~ 0.6 TB by the estimate):
    // refused by the up-front check, before the coarse grids are solved. No solve starts
    // (no progress is reported), and the refusal takes milliseconds: 1 s is a bound that
    // only a solve (minutes) or an allocation of the grid (gigabytes) could exceed.
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [12_000, 12_000]).unwrap();
    let started = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = started.clone();
    let clock = std::time::Instant::now();
    let e = Problem::new(grid, Circle::new())
        .weight(1e3)
        .sample([0.5, 0.5], [1.0])
        .on_progress(move |_| flag.store(true, std::sync::atomic::Ordering::Relaxed))
        .fit()
        .unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
    assert!(!started.load(std::sync::atomic::Ordering::Relaxed));
    assert!(clock.elapsed().as_secs_f64() < 1.0, "{:?}", clock.elapsed());
}

#[test]
fn data_too_large_to_square_are_refused() {
    let e = Problem::new(line(), Euclidean::new(1))
        .weight(1.0)
        .sample([0.25], [1e308])
        .sample([0.75], [-1.0])
        .fit()
        .unwrap_err();
    assert!(
        e.to_string().starts_with("data[0].y: 1e308 is too large"),
        "{e}"
    );
    // within the limit, but the weighted squares overflow: the objective is checked
    let e = Problem::new(line(), Euclidean::new(1))
        .weight(1e300)
        .sample([0.25], [1e100])
        .sample([0.75], [-1e100])
        .fit()
        .unwrap_err();
    assert!(
        e.to_string().starts_with("data: the objective overflowed"),
        "{e}"
    );
}

/// The multilinear interpolant (what the data term measures) is defined on the domain only;
/// the C² evaluator continues an interval geodesically and wraps a circle
/// (`evaluation.rs` tests that), so only its wrong-length input is an error here.
#[test]
fn multilinear_evaluation_outside_the_domain_is_an_error() {
    let s = Problem::new(line(), Euclidean::new(1))
        .sample([0.5], [1.0])
        .fit()
        .unwrap();
    let e = s.eval_multilinear(&[1.2]).unwrap_err();
    assert!(e.to_string().starts_with("x:"));
    assert!(s.eval_multilinear(&[0.2, 0.3]).is_err());
    assert!(s
        .eval(&[0.2, 0.3])
        .unwrap_err()
        .to_string()
        .starts_with("x:"));
    let c = Problem::new(Grid::circle(16).unwrap(), Circle::new())
        .sample([0.5], [1.0])
        .fit()
        .unwrap();
    assert!(c.eval_multilinear(&[-0.1]).is_err());
    assert!(c.eval_multilinear(&[1.0]).is_ok());
    assert!(c.eval(&[-0.1]).is_ok());
}
