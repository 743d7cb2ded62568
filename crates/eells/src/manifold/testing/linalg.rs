//! Small dense helpers on row-major slices, so the suite needs no linear-algebra dependency.

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(super) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

pub(super) fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

pub(super) fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch in a comparison");
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

pub(super) fn add(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + t * y).collect()
}

pub(super) fn scale(a: &[f64], t: f64) -> Vec<f64> {
    a.iter().map(|x| t * x).collect()
}

pub(super) fn column(basis: &[f64], p: usize, n: usize, a: usize) -> Vec<f64> {
    (0..p).map(|i| basis[i * n + a]).collect()
}

/// B c for a p × n basis.
pub(super) fn combine(basis: &[f64], p: usize, n: usize, c: &[f64]) -> Vec<f64> {
    (0..p)
        .map(|i| (0..n).map(|a| basis[i * n + a] * c[a]).sum())
        .collect()
}

/// Bᵀ v.
pub(super) fn coords(basis: &[f64], p: usize, n: usize, v: &[f64]) -> Vec<f64> {
    (0..n)
        .map(|a| (0..p).map(|i| basis[i * n + a] * v[i]).sum())
        .collect()
}

pub(super) fn mat_vec(a: &[f64], p: usize, v: &[f64]) -> Vec<f64> {
    (0..p).map(|i| dot(&a[i * p..(i + 1) * p], v)).collect()
}

pub(super) fn mat_mul(a: &[f64], b: &[f64], p: usize) -> Vec<f64> {
    let mut out = vec![0.0; p * p];
    for i in 0..p {
        for k in 0..p {
            let aik = a[i * p + k];
            for j in 0..p {
                out[i * p + j] += aik * b[k * p + j];
            }
        }
    }
    out
}

pub(super) fn transpose(a: &[f64], p: usize) -> Vec<f64> {
    let mut out = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..p {
            out[j * p + i] = a[i * p + j];
        }
    }
    out
}
