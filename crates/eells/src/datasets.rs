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
