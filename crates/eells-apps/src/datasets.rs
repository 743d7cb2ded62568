//! Small embedded data sets used by the demo, the examples and the benchmarks, so that every
//! one of them runs on the same numbers without files.

/// Six directions on S² at times in [0, 1], in the spirit of the paper's Figure 2: a curve
/// that winds around the z axis, crossing the azimuth seam ±π between t = 0.4 and 0.55.
pub const FIGURE2_MARKERS: [(f64, [f64; 3]); 6] = [
    (0.1, [0.0, 0.8, 0.6]),
    (0.25, [-0.6, 0.8, 0.0]),
    (0.4, [-0.8, 0.0, 0.6]),
    (0.55, [-0.36, -0.48, 0.8]),
    (0.7, [0.6, -0.8, 0.0]),
    (0.9, [0.8, 0.0, -0.6]),
];

/// Four markers on [0, 1]² with targets on S² (the setting of the paper's Figure 4, the
/// square mapped onto the sphere): a patch spanning 90° of longitude and 45° of latitude.
pub fn square_markers() -> [([f64; 2], [f64; 3]); 4] {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    [
        ([0.25, 0.25], [s, -s, 0.0]),
        ([0.75, 0.25], [s, s, 0.0]),
        ([0.25, 0.75], [s, -0.5, 0.5]),
        ([0.75, 0.75], [s, 0.5, 0.5]),
    ]
}

/// The benchmark problems of the paper's Sec. 4.5 table and of the performance targets, built
/// through the public API so that `eells bench` and `cargo bench` time exactly the same fits.
pub mod problems {
    use eells::manifold::Sphere;
    use eells::{Differences, Grid, Problem};

    /// [0, 1] → S², `nodes` nodes, the six markers of [`super::FIGURE2_MARKERS`], C = 1e4
    /// (the paper's 105-point line), with the paper's embedded differences (the library's
    /// default on S² is log-map: `.differences(Differences::LogMap)` for that row).
    pub fn line(nodes: usize) -> Problem {
        let mut p = Problem::new(
            Grid::interval(0.0, 1.0, nodes).expect("at least 2 nodes"),
            Sphere::new(2),
        )
        .differences(Differences::Embedded)
        .weight(1e4);
        for (t, y) in super::FIGURE2_MARKERS {
            p = p.sample([t], y);
        }
        p
    }

    /// [0, 1]² → S² on an n × n grid with the four markers of [`super::square_markers`],
    /// C = 1e4 (the paper's "Lena" squares: n = 11, 27, 52 for 118, 726, 2.7k points), with
    /// the paper's embedded differences like [`line()`].
    pub fn square(n: usize) -> Problem {
        let mut p = Problem::new(
            Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).expect("at least 2 nodes per axis"),
            Sphere::new(2),
        )
        .differences(Differences::Embedded)
        .weight(1e4);
        for (x, y) in super::square_markers() {
            p = p.sample(x, y);
        }
        p
    }

    /// A hue image → S¹: a w × h grid on [0, 1] × [0, h/w] with `data` samples at
    /// pseudo-random positions (fixed seed) of a smooth hue field that wraps through red
    /// several times, hue = 6x + 2 sin(3y) radians, C = 1e3. The paper's "flower 14k" is
    /// w = 133, h = 100 with 2 % of the pixels (266) as data.
    pub fn hue(w: usize, h: usize, data: usize) -> Problem {
        let aspect = h as f64 / w as f64;
        let p = Problem::new(
            Grid::rectangle([0.0, 0.0], [1.0, aspect], [w, h]).expect("at least 2 nodes per axis"),
            Sphere::new(1),
        )
        .weight(1e3);
        let mut state = 12345u64;
        let mut next = || uniform(&mut state);
        let samples: Vec<eells::Sample> = (0..data)
            .map(|_| {
                let (x, y) = (next(), aspect * next());
                let angle = 6.0 * x + 2.0 * (3.0 * y).sin();
                eells::Sample {
                    x: vec![x, y],
                    y: vec![angle.cos(), angle.sin()],
                    w: 1.0,
                }
            })
            .collect();
        p.samples(samples)
    }

    /// A pseudo-random number in [0, 1) from `state` (the LCG of [`hue`]).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `n` noisy samples of a smooth curve on [0, 1] → R¹ (noise 0.1 on an amplitude 1,
    /// irregular times), smoothed as `smoothing` says, on a grid chosen from the data: the
    /// 1-D rows of the smoothing benchmarks.
    pub fn noisy_line(n: usize, smoothing: eells::Smoothing) -> Problem {
        let mut state = 7u64;
        let samples: Vec<eells::Sample> = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.8 * uniform(&mut state)) / n as f64;
                let y =
                    (6.0 * t).sin() + 0.3 * (17.0 * t).cos() + 0.1 * (uniform(&mut state) - 0.5);
                eells::Sample::new([t], [y])
            })
            .collect();
        Problem::new(
            Grid::interval(0.0, 1.0, 2).expect("2 nodes"),
            eells::manifold::Euclidean::new(1),
        )
        .grid_from_data()
        .smoothing(smoothing)
        .samples(samples)
    }

    /// `data` noisy scattered samples of a smooth surface on an n × n grid of [0, 1]² → R¹:
    /// the 2-D rows of the smoothing benchmarks.
    pub fn noisy_square(n: usize, data: usize, smoothing: eells::Smoothing) -> Problem {
        let mut state = 11u64;
        let samples: Vec<eells::Sample> = (0..data)
            .map(|_| {
                let (x, y) = (uniform(&mut state), uniform(&mut state));
                let z = (3.0 * x).sin() * (2.0 * y).cos() + 0.1 * (uniform(&mut state) - 0.5);
                eells::Sample::new([x, y], [z])
            })
            .collect();
        Problem::new(
            Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).expect("at least 2 nodes per axis"),
            eells::manifold::Euclidean::new(1),
        )
        .smoothing(smoothing)
        .samples(samples)
    }

    /// The smooth rotation field of the volume benchmarks on [0, 1]³: the rotation by the
    /// vector ω(x) = (1.2 x₀ − 0.4, 0.9 sin(2 x₁) + 0.3 x₂, 1.1 x₂ + 0.5 sin(3 x₀)), which turns
    /// by up to about 100° across the box.
    pub fn volume_rotation(x: [f64; 3]) -> [f64; 9] {
        eells::manifold::SO3::from_scaled_axis([
            1.2 * x[0] - 0.4,
            0.9 * (2.0 * x[1]).sin() + 0.3 * x[2],
            1.1 * x[2] + 0.5 * (3.0 * x[0]).sin(),
        ])
    }

    /// The direction field of the volume benchmarks: [`volume_rotation`] applied to e₂ (the
    /// third column of the rotation matrix, row-major).
    pub fn volume_direction(x: [f64; 3]) -> [f64; 3] {
        let r = volume_rotation(x);
        [r[2], r[5], r[8]]
    }

    /// `data` positions in [0, 1]³ at pseudo-random places (fixed seed).
    fn volume_positions(data: usize) -> Vec<[f64; 3]> {
        let mut state = 2026u64;
        (0..data)
            .map(|_| std::array::from_fn(|_| uniform(&mut state)))
            .collect()
    }

    /// A direction field in a box: [0, 1]³ on an n × n × n grid → S², through `data`
    /// scattered directions of [`volume_direction`], C = 1e3 (the volume rows: 300 data on
    /// 32³, 64³ and 128³ nodes).
    pub fn volume_directions(n: usize, data: usize) -> Problem {
        Problem::new(
            Grid::cuboid([0.0; 3], [1.0; 3], [n; 3]).expect("at least 2 nodes per axis"),
            Sphere::new(2),
        )
        .weight(1e3)
        .samples(volume_direction_samples(data))
    }

    /// The data of [`volume_directions`]: `data` directions of [`volume_direction`] at
    /// pseudo-random places in [0, 1]³ (fixed seed).
    pub fn volume_direction_samples(data: usize) -> Vec<eells::Sample> {
        volume_positions(data)
            .into_iter()
            .map(|x| eells::Sample::new(x, volume_direction(x)))
            .collect()
    }

    /// A rotation field in a box: [0, 1]³ on an n × n × n grid → SO(3), through `data`
    /// scattered rotations of [`volume_rotation`], C = 1e3.
    pub fn volume_rotations(n: usize, data: usize) -> Problem {
        let samples = volume_positions(data)
            .into_iter()
            .map(|x| eells::Sample::new(x, volume_rotation(x)));
        Problem::new(
            Grid::cuboid([0.0; 3], [1.0; 3], [n; 3]).expect("at least 2 nodes per axis"),
            eells::manifold::SO3::new(),
        )
        .weight(1e3)
        .samples(samples)
    }

    /// `n` orientation samples at 100 Hz with ±30 % timing jitter (seconds) of a smooth
    /// rotation with 0.6° noise per axis, on SO(3), on a grid chosen from the data: the rows
    /// of the 1-D scale benchmarks (10⁵ and 10⁶ samples).
    pub fn imu_rotations(n: usize, smoothing: eells::Smoothing) -> Problem {
        let mut state = 3u64;
        let dt = 0.01;
        let noise = 0.6f64.to_radians();
        let samples: Vec<eells::Sample> = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.6 * (uniform(&mut state) - 0.5)) * dt;
                let mut w = [
                    1.4 * (0.3 * t).sin(),
                    0.8 * (0.5 * t).cos(),
                    0.4 * (0.11 * t).sin(),
                ];
                for v in &mut w {
                    *v += noise * (uniform(&mut state) - 0.5) * 12f64.sqrt();
                }
                eells::Sample::new([t], eells::manifold::SO3::from_scaled_axis(w))
            })
            .collect();
        let end = n as f64 * dt;
        Problem::new(
            Grid::interval(-dt, end, 2).expect("2 nodes"),
            eells::manifold::SO3::new(),
        )
        .grid_from_data()
        .smoothing(smoothing)
        .samples(samples)
    }
}
