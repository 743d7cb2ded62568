//! Property tests over random problems (proptest): whatever the data, the solver returns
//! finite values on N, reports the energy of what it returns, and terminates.
#![allow(clippy::needless_range_loop)]

use crate::common;

use common::{rotate, rotation};
use eells::manifold::{Circle, Sphere, Torus, SO3};
use eells::{Energy, Grid, Manifold, Problem, SolverOptions};
use nalgebra::Rotation3;
use proptest::prelude::*;

/// The Eells / harmonic energy of grid values, recomputed independently of the library's
/// `Terms`: second differences (or first differences) straight from the grid's definition,
/// projected with P = B Bᵀ from the manifold's tangent basis, trapezoid weights on the
/// boundary layers of the other axes.
fn independent_energy(grid: &Grid, man: &dyn Manifold, energy: Energy, psi: &[f64]) -> f64 {
    let (p, m) = (man.ambient_dim(), man.dim());
    let shape = grid.shape();
    let axes = grid.axes();
    let h: Vec<f64> = axes.iter().map(|a| a.spacing()).collect();
    let vol: f64 = h.iter().product();
    let idx = |i: &[usize]| -> usize {
        if i.len() == 1 {
            i[0]
        } else {
            i[0] + shape[0] * i[1]
        }
    };
    let val = |i: &[usize]| &psi[idx(i) * p..idx(i) * p + p];
    let mut basis = vec![0.0; p * m];
    let proj_sq = |x: &[f64], r: &[f64], basis: &mut [f64]| -> f64 {
        man.tangent_basis(x, basis);
        (0..m)
            .map(|a| (0..p).map(|k| basis[k * m + a] * r[k]).sum::<f64>().powi(2))
            .sum()
    };
    let trap = |i: &[usize], skip: usize| -> f64 {
        (0..i.len())
            .filter(|&b| b != skip && !axes[b].periodic && (i[b] == 0 || i[b] + 1 == shape[b]))
            .fold(1.0, |t, _| t * 0.5)
    };
    let mut total = 0.0;
    let d = shape.len();
    let count: usize = shape.iter().product();
    for k in 0..count {
        let i: Vec<usize> = if d == 1 {
            vec![k]
        } else {
            vec![k % shape[0], k / shape[0]]
        };
        let shift = |a: usize, s: isize| -> Vec<usize> {
            let mut j = i.clone();
            j[a] = (i[a] as isize + s).rem_euclid(shape[a] as isize) as usize;
            j
        };
        let fits = |a: usize| axes[a].periodic || (i[a] >= 1 && i[a] + 1 < shape[a]);
        match energy {
            Energy::Eells => {
                for a in 0..d {
                    if fits(a) {
                        let r: Vec<f64> = (0..p)
                            .map(|c| {
                                (val(&shift(a, -1))[c] - 2.0 * val(&i)[c] + val(&shift(a, 1))[c])
                                    / (h[a] * h[a])
                            })
                            .collect();
                        total += vol * trap(&i, a) * proj_sq(val(&i), &r, &mut basis);
                    }
                }
                if d == 2 && fits(0) && fits(1) {
                    let corner = |s0: isize, s1: isize| {
                        let mut j = shift(0, s0);
                        j[1] = (i[1] as isize + s1) as usize;
                        j
                    };
                    let r: Vec<f64> = (0..p)
                        .map(|c| {
                            (val(&corner(1, 1))[c]
                                - val(&corner(1, -1))[c]
                                - val(&corner(-1, 1))[c]
                                + val(&corner(-1, -1))[c])
                                / (4.0 * h[0] * h[1])
                        })
                        .collect();
                    total += 2.0 * vol * proj_sq(val(&i), &r, &mut basis);
                }
            }
            Energy::Harmonic => {
                for a in 0..d {
                    if axes[a].periodic || i[a] + 1 < shape[a] {
                        let r2: f64 = (0..p)
                            .map(|c| ((val(&shift(a, 1))[c] - val(&i)[c]) / h[a]).powi(2))
                            .sum();
                        total += vol * trap(&i, a) * r2;
                    }
                }
            }
        }
    }
    total
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Sphere,
    So3,
    Torus,
    Circle,
}

fn manifold(kind: Kind) -> Box<dyn Manifold> {
    match kind {
        Kind::Sphere => Box::new(Sphere::new(2)),
        Kind::So3 => Box::new(SO3::new()),
        Kind::Torus => Box::new(Torus::new(2)),
        Kind::Circle => Box::new(Circle::new()),
    }
}

/// A random value of N in natural coordinates from three numbers in [−1, 1].
fn value(kind: Kind, u: [f64; 3]) -> Vec<f64> {
    match kind {
        Kind::Sphere => {
            let v = [u[0] + 1e-3, u[1], u[2]];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            vec![v[0] / n, v[1] / n, v[2] / n]
        }
        Kind::So3 => SO3::from_rotation(&rotation([u[0] + 1e-3, u[1], u[2]], 3.0 * u[0])).to_vec(),
        Kind::Torus => vec![4.0 * u[0], 4.0 * u[1]],
        Kind::Circle => vec![4.0 * u[2]],
    }
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        Just(Kind::Sphere),
        Just(Kind::So3),
        Just(Kind::Torus),
        Just(Kind::Circle)
    ]
}

#[allow(clippy::type_complexity)]
fn problem() -> impl Strategy<
    Value = (
        Kind,
        bool,
        bool,
        usize,
        usize,
        f64,
        Vec<([f64; 2], [f64; 3])>,
    ),
> {
    (
        kind(),
        any::<bool>(),
        any::<bool>(),
        3usize..14,
        3usize..10,
        -1.0f64..6.0,
        prop::collection::vec(
            (
                [0.0f64..1.0, 0.0f64..1.0],
                [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0],
            ),
            1..6,
        ),
    )
}

proptest! {
    // a fixed seed: the same 40 cases on every run (random exploration is the fuzzers' job)
    #![proptest_config(common::fixed_proptest(40))]

    #[test]
    fn solutions_lie_on_n_report_their_energy_and_terminate(
        (kind, two_d, harmonic, nx, ny, log_c, data) in problem()
    ) {
        let grid = if two_d {
            Grid::rectangle([0.0, 0.0], [1.0, 1.0], [nx, ny]).unwrap()
        } else {
            Grid::interval(0.0, 1.0, nx * ny).unwrap()
        };
        let energy = if harmonic { Energy::Harmonic } else { Energy::Eells };
        let man: std::sync::Arc<dyn Manifold> = manifold(kind).into();
        // the embedded stencils, which `independent_energy` recomputes (log-map energies are
        // checked against central differences by the assembly checks and `log_map.rs`)
        let mut p = Problem::with_shared(grid.clone(), man.clone())
            .energy(energy)
            .differences(eells::Differences::Embedded)
            .weight(10f64.powf(log_c));
        for (x, u) in &data {
            let x: Vec<f64> = if two_d { x.to_vec() } else { vec![x[0]] };
            p = p.sample(x, value(kind, *u));
        }
        let spline = p.fit().expect("valid problem");
        let r = spline.report();
        let psi = spline.grid_values();
        prop_assert!(psi.iter().all(|v| v.is_finite()), "non-finite grid values");
        prop_assert!(r.energy.is_finite() && r.misfit.is_finite());
        let off = psi.chunks(man.ambient_dim()).map(|x| man.distance_from(x)).fold(0.0, f64::max);
        prop_assert!(off < 1e-9, "grid value {off} away from N");
        let e = independent_energy(&grid, man.as_ref(), energy, psi);
        prop_assert!((e - r.energy).abs() <= 1e-9 * e.abs().max(1e-6), "energy {} vs recomputed {e}", r.energy);
        // the report is the iteration's: every accepted step lowered the objective (Armijo),
        // the last one is the reported objective, and the reported energy and misfit add up
        let objectives: Vec<f64> = r.history.iter().map(|h| h.objective).collect();
        // (a step whose slope is at round-off may raise the objective by round-off, ~1e-12)
        prop_assert!(
            objectives.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-10) + 1e-300),
            "objective rose: {objectives:?}"
        );
        if let Some(last) = objectives.last() {
            prop_assert!((last - r.objective).abs() <= 1e-9 * r.objective.abs().max(1e-12));
        }
        let weight = 10f64.powf(log_c);
        prop_assert!((r.energy + weight * r.misfit - r.objective).abs() <= 1e-9 * r.objective.abs().max(1e-12));
        // "converged" means at the minimiser the iteration was heading for: iterating on to a
        // thousand times the tolerance lowers the objective by no more than round-off (a change
        // of 1e-10 in the grid values moves a quadratic objective by ~1e-20 relative; a stop
        // taken too early, or a stall called convergence, leaves far more)
        if r.converged() {
            let tight = p
                .clone()
                .options(SolverOptions { tolerance: 1e-13, max_iterations: 300, ..Default::default() })
                .fit()
                .expect("valid problem");
            let gain = r.objective - tight.report().objective;
            prop_assert!(
                gain <= 1e-9 * r.objective.abs() + 1e-15,
                "a converged fit at {} iterates on to {} ({:?})",
                r.objective, tight.report().objective, tight.report().stop
            );
        }
    }

    #[test]
    fn sphere_splines_rotate_with_their_data(
        axis in [-1.0f64..1.0, -1.0f64..1.0, 0.1f64..1.0],
        angle in -3.0f64..3.0,
        data in prop::collection::vec((0.0f64..1.0, [-1.0f64..1.0, -1.0f64..1.0, 0.2f64..1.0]), 2..5),
    ) {
        let grid = Grid::interval(0.0, 1.0, 41).unwrap();
        let q = rotation(axis, angle);
        let fit = |r: &Rotation3<f64>| {
            let mut p = Problem::new(grid.clone(), Sphere::new(2)).weight(100.0);
            for (t, u) in &data {
                p = p.sample([*t], rotate(r, &value(Kind::Sphere, *u)));
            }
            p.fit().unwrap()
        };
        let base = fit(&rotation([1.0, 0.0, 0.0], 0.0));
        let moved = fit(&q);
        prop_assume!(base.report().converged() && moved.report().converged());
        for k in 0..grid.len() {
            let want = rotate(&q, &base.grid_values()[3 * k..3 * k + 3]);
            let got = &moved.grid_values()[3 * k..3 * k + 3];
            for i in 0..3 {
                prop_assert!((want[i] - got[i]).abs() < 1e-7, "node {k}: {want:?} vs {got:?}");
            }
        }
    }
}
