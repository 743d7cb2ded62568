//! The suite's random numbers: a SplitMix64 generator (no `rand` dependency, and every run
//! checks the same points), its seeds, and the random rotations and tangent vectors drawn from it.

use super::super::Manifold;
use super::linalg::{add, combine, dot, norm, scale};

pub use crate::rng::Rng;

/// The suite's draws beyond the generator's own.
impl Rng {
    /// `n` independent standard normals.
    pub fn normal_vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.normal()).collect()
    }

    /// Uniformly distributed unit vector in R^n (n ≥ 1).
    pub fn unit_vector(&mut self, n: usize) -> Vec<f64> {
        loop {
            let v = self.normal_vec(n);
            let r = norm(&v);
            if r > 1e-3 {
                return v.iter().map(|a| a / r).collect();
            }
        }
    }
}

/// Seed derived from the manifold's name (FNV-1a), so different manifolds see different
/// points but every run the same ones.
pub(super) fn seed_for(m: &dyn Manifold, salt: u64) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ salt;
    for b in m.name().bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// Random tangent vector at x (basis `b`) of length `len`.
pub(super) fn random_tangent(rng: &mut Rng, b: &[f64], p: usize, n: usize, len: f64) -> Vec<f64> {
    let c = rng.unit_vector(n);
    scale(&combine(b, p, n, &c), len)
}

/// A uniformly distributed random rotation (from a uniform unit quaternion), as nine
/// row-major entries.
pub fn random_rotation(rng: &mut Rng) -> Vec<f64> {
    let q = rng.unit_vector(4);
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    vec![
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

/// A random n × n orthogonal matrix (Gram–Schmidt on a Gaussian matrix), row-major.
pub(super) fn random_orthogonal(rng: &mut Rng, n: usize) -> Vec<f64> {
    let mut cols: Vec<Vec<f64>> = Vec::new();
    while cols.len() < n {
        let mut v = rng.normal_vec(n);
        for c in &cols {
            let d = dot(&v, c);
            v = add(&v, c, -d);
        }
        let r = norm(&v);
        if r > 1e-3 {
            cols.push(scale(&v, 1.0 / r));
        }
    }
    let mut q = vec![0.0; n * n];
    for (c, col) in cols.iter().enumerate() {
        for i in 0..n {
            q[i * n + c] = col[i];
        }
    }
    q
}
