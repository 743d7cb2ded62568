//! Failure reporting: every check panics with the manifold, the check and the numbers.

use super::super::Manifold;
use super::linalg::max_diff;

/// Panic unless `err ≤ tol`, naming the manifold, the check and the numbers.
#[track_caller]
pub(super) fn expect(
    m: &dyn Manifold,
    check: &str,
    err: f64,
    tol: f64,
    context: impl FnOnce() -> String,
) {
    if err.is_nan() || err > tol {
        panic!(
            "{}: {check}: error {err:.3e} exceeds tolerance {tol:.1e}\n{}",
            m.name(),
            context()
        );
    }
}

/// Compare two arrays entrywise: max |got − want| ≤ tol.
#[track_caller]
pub(super) fn expect_close(
    m: &dyn Manifold,
    check: &str,
    got: &[f64],
    want: &[f64],
    tol: f64,
    context: impl FnOnce() -> String,
) {
    let err = max_diff(got, want);
    expect(m, check, err, tol, || {
        format!("{}\n  got  = {got:?}\n  want = {want:?}", context())
    });
}
