//! How far beyond the end keys to extend an open motion's domain (`Settings::extend`): Newton
//! steps, fits, time and the quality of the extrapolation for extensions e = 0 … 0.25 on a few
//! hundred noisy, recording-like rotation keys (docs/decisions/0021-keyframe-extension.md):
//! `cargo run --release -p eells-apps --example keyframe_extension [KEYS] [SEEDS]`
//! (default 300 keys, 3 seeds).
//!
//! The motions: a smooth tumble (a sum of sinusoids in the rotation vector, 0.1–1.5 Hz, about
//! 1 rad) and a fast spin (3 rad/s about a wobbling axis), sampled at about 30 Hz with ±20 %
//! jitter and 0.5° of noise per key. Extrapolation is scored against the noise-free motion
//! one and three key intervals beyond the last key (where the domain reaches that far), and
//! against holding the last key there (the slerp/SQUAD behaviour).

use std::time::Instant;

use eells_apps::rotations::{
    interpolate_rotations, KeyframePath, Method, Motion, RotationKeys, Settings, Smoothing,
    UnitQuaternion, Vector3, Weighting,
};

/// SplitMix64, uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next().max(1e-300), self.next());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

type Truth = Box<dyn Fn(f64) -> UnitQuaternion<f64>>;

/// The noise-free motion of `kind` for `seed`.
fn motion(kind: &str, rng: &mut Rng) -> Truth {
    let mut terms = Vec::new();
    for _ in 0..4 {
        let axis = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
        let freq = 0.1 + 1.4 * rng.next();
        let amp = 0.2 + 0.4 * rng.next();
        let phase = std::f64::consts::TAU * rng.next();
        terms.push((axis, freq, amp, phase));
    }
    let rv = move |t: f64| {
        terms
            .iter()
            .map(|(a, f, m, p)| a * (m * (std::f64::consts::TAU * f * t + p).sin()))
            .sum::<Vector3<f64>>()
    };
    match kind {
        "tumble" => Box::new(move |t| UnitQuaternion::from_scaled_axis(rv(t))),
        _ => Box::new(move |t| {
            let spin = UnitQuaternion::from_scaled_axis(Vector3::z() * (3.0 * t));
            UnitQuaternion::from_scaled_axis(rv(t) * 0.3) * spin
        }),
    }
}

/// `n` keys of `truth` at about 30 Hz with jitter and 0.5° of noise.
fn keys(truth: &Truth, n: usize, rng: &mut Rng) -> Vec<(f64, UnitQuaternion<f64>)> {
    let dt = 1.0 / 30.0;
    let sigma = 0.5f64.to_radians() / 3f64.sqrt();
    (0..n)
        .map(|k| {
            let t = k as f64 * dt + 0.2 * dt * (rng.next() - 0.5);
            let noise = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sigma;
            (t, truth(t) * UnitQuaternion::from_scaled_axis(noise))
        })
        .collect()
}

/// One row of numbers (averaged over the seeds by the caller).
#[derive(Default, Clone, Copy)]
struct Row {
    seconds: f64,
    newton: f64,
    fits: f64,
    nodes: f64,
    warnings: f64,
    /// Extrapolation error (degrees) one and three key intervals beyond the last key (NaN
    /// where the domain ends before).
    ahead: [f64; 2],
    /// The same errors when the last key is held.
    hold: [f64; 2],
}

impl Row {
    fn mix(&self, r: &Row, k: f64) -> Row {
        let m = |a: f64, b: f64| (a * k + b) / (k + 1.0);
        Row {
            seconds: m(self.seconds, r.seconds),
            newton: m(self.newton, r.newton),
            fits: m(self.fits, r.fits),
            nodes: m(self.nodes, r.nodes),
            warnings: m(self.warnings, r.warnings),
            ahead: [0, 1].map(|i| m(self.ahead[i], r.ahead[i])),
            hold: [0, 1].map(|i| m(self.hold[i], r.hold[i])),
        }
    }
}

fn run(
    data: &[(f64, UnitQuaternion<f64>)],
    truth: &Truth,
    settings: &Settings,
    normalise: bool,
) -> Row {
    let (t0, t1) = (data[0].0, data[data.len() - 1].0);
    let span = t1 - t0;
    // the former behaviour: times rescaled to [0, 1] (a raw weight then means something else)
    let scale = if normalise { 1.0 / span } else { 1.0 };
    let keys =
        RotationKeys::new(data.iter().map(|(t, q)| ((t - t0) * scale, *q))).expect("valid keys");
    let start = Instant::now();
    let path = interpolate_rotations(&keys, Motion::Open, Method::Eells, settings).expect("fits");
    let seconds = start.elapsed().as_secs_f64();
    let spline = path.spline().expect("a spline");
    let dt = span / (data.len() - 1) as f64;
    let last = data[data.len() - 1].1;
    let ahead = [1.0, 3.0].map(|k| {
        let t = t1 + k * dt;
        if k * dt > settings.extend * span * (1.0 + 1e-12) {
            return f64::NAN;
        }
        path.quaternion((t - t0) * scale)
            .expect("a finite time")
            .angle_to(&truth(t))
            .to_degrees()
    });
    let hold = [1.0, 3.0].map(|k| last.angle_to(&truth(t1 + k * dt)).to_degrees());
    Row {
        seconds,
        newton: spline.report().iterations as f64,
        fits: spline.smoothing().fits as f64,
        nodes: spline.grid_report().points[0] as f64,
        warnings: path.warnings().len() as f64,
        ahead,
        hold,
    }
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a number"))
        .collect();
    let n = args.first().copied().unwrap_or(300);
    let seeds = args.get(1).copied().unwrap_or(3) as u64;
    let extensions = [0.0, 0.01, 0.02, 0.05, 0.1, 0.25];
    let variants: [(&str, Weighting); 2] = [
        ("interpolate", Weighting::Smoothing(Smoothing::Interpolate)),
        ("λ = 1e-9", Weighting::Smoothing(Smoothing::Lambda(1e-9))),
    ];
    println!("{n} keys at about 30 Hz, {seeds} seeds; means over the seeds");
    println!(
        "| motion | smoothing | e | seconds | Newton steps | fits | nodes | warnings | error 1 / 3 keys on (°) | holding the last key (°) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for kind in ["tumble", "spin"] {
        let mut rows: Vec<(String, f64, Row)> = Vec::new();
        let mut add = |name: &str, e: f64, r: Row, seed: u64| match rows
            .iter_mut()
            .find(|(a, b, _)| a == name && *b == e)
        {
            Some(row) => row.2 = row.2.mix(&r, seed as f64),
            None => rows.push((name.to_string(), e, r)),
        };
        for seed in 0..seeds {
            let mut rng = Rng(seed + 1);
            let truth = motion(kind, &mut rng);
            let data = keys(&truth, n, &mut rng);
            for (name, weighting) in variants {
                for e in extensions {
                    let s = Settings {
                        weighting,
                        extend: e,
                        ..Settings::default()
                    };
                    add(name, e, run(&data, &truth, &s, false), seed);
                }
            }
            // the former defaults: time rescaled to [0, 1], C = 1e6, 300 nodes
            for e in [0.0, 0.25] {
                let s = Settings {
                    weighting: Weighting::Weight(1e6),
                    nodes: Some(300),
                    extend: e,
                    ..Settings::default()
                };
                add(
                    "former: [0, 1], C = 1e6, 300 nodes",
                    e,
                    run(&data, &truth, &s, true),
                    seed,
                );
            }
        }
        let show = |x: f64| {
            if x.is_nan() {
                "–".to_string()
            } else {
                format!("{x:.2}")
            }
        };
        for (name, e, r) in rows {
            println!(
                "| {kind} | {name} | {e} | {:.3} | {:.1} | {:.1} | {:.0} | {:.1} | {} / {} | {} / {} |",
                r.seconds,
                r.newton,
                r.fits,
                r.nodes,
                r.warnings,
                show(r.ahead[0]),
                show(r.ahead[1]),
                show(r.hold[0]),
                show(r.hold[1])
            );
        }
    }
}
