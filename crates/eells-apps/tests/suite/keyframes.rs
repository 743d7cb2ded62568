//! Keyframe interpolation on SO(3) and S² (`eells_apps::rotations`): every method on a geodesic,
//! smoothness at keys, sign and multiplication invariance, closed motions across t = 0.

use eells_apps::rotations::{
    interpolate_rotations, interpolate_sphere, Frame, KeyframePath, Method, Motion, RotationKeys,
    RotationPath, Settings, Smoothing, SphereKeys, Weighting,
};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

fn rot(x: f64, y: f64, z: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(Vector3::new(x, y, z))
}

/// An unevenly timed, non-geodesic open motion.
fn open_keys() -> Vec<(f64, UnitQuaternion<f64>)> {
    vec![
        (0.0, rot(0.0, 0.0, 0.0)),
        (0.2, rot(0.0, 0.0, 1.2)),
        (0.45, rot(1.0, 0.5, 1.0)),
        (0.7, rot(-0.3, 1.6, 0.2)),
        (1.0, rot(0.0, 2.5, 0.0)),
    ]
}

/// A closed motion (a tumbling spin), keys in [0, 1).
fn closed_keys() -> Vec<(f64, UnitQuaternion<f64>)> {
    vec![
        (0.0, rot(0.0, 0.0, 0.0)),
        (0.2, rot(0.3, 0.2, 1.3)),
        (0.45, rot(0.0, 0.9, 2.6)),
        (0.6, rot(-0.8, 0.4, -2.2)),
        (0.8, rot(-0.2, -0.4, -1.1)),
    ]
}

fn fit(keys: &[(f64, UnitQuaternion<f64>)], motion: Motion, method: Method) -> RotationPath {
    let keys = RotationKeys::new(keys.iter().copied()).unwrap();
    interpolate_rotations(&keys, motion, method, &Settings::default()).unwrap()
}

fn angle(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    a.angle_to(b)
}

#[test]
fn keys_on_one_geodesic_give_that_geodesic_for_every_method() {
    let r0 = rot(0.3, -0.2, 0.5);
    let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
    let speed = 2.0; // rad per unit t
    let at = |t: f64| r0 * UnitQuaternion::from_scaled_axis(axis * speed * t);
    let times = [0.0, 0.15, 0.5, 0.6, 1.0]; // unevenly spaced
    let keys: Vec<_> = times.iter().map(|&t| (t, at(t))).collect();
    for motion_keys in [keys] {
        for method in Method::ALL {
            let path = fit(&motion_keys, Motion::Open, method);
            let mut worst_off: f64 = 0.0;
            for k in 0..=100 {
                let t = k as f64 / 100.0;
                // the curve stays on the geodesic: r0⁻¹ R(t) rotates about `axis`
                let rel = r0.inverse() * path.quaternion(t).unwrap();
                let w = rel.scaled_axis();
                worst_off = worst_off.max((w - axis * axis.dot(&w)).norm());
            }
            assert!(
                worst_off < 1e-6,
                "{method:?} leaves the geodesic by {worst_off}"
            );
            let m = path.metrics();
            assert!(m.max_key_error_deg < 0.05, "{method:?}: {m:?}");
            if method == Method::Eells || method == Method::Slerp {
                // … with the geodesic's constant speed
                for k in 0..=20 {
                    let t = k as f64 / 20.0;
                    let e = angle(&path.quaternion(t).unwrap(), &at(t)).to_degrees();
                    assert!(e < 0.05, "{method:?} at t = {t}: {e}°");
                }
                assert!(m.max_velocity_jump < 1e-3 * speed, "{method:?}: {m:?}");
            }
        }
        // Eells extrapolates the geodesic beyond the keys (over a domain extended by a
        // quarter of the keys' span); slerp holds the end key
        let keys = RotationKeys::new(motion_keys.iter().copied()).unwrap();
        let wide = Settings {
            extend: 0.25,
            ..Settings::default()
        };
        let eells = interpolate_rotations(&keys, Motion::Open, Method::Eells, &wide).unwrap();
        assert_eq!(eells.domain(), (-0.25, 1.25));
        let e = angle(&eells.quaternion(1.2).unwrap(), &at(1.2)).to_degrees();
        assert!(e < 0.1, "Eells at t = 1.2 is {e}° off the geodesic");
        let slerp = fit(&motion_keys, Motion::Open, Method::Slerp);
        assert!(slerp.metrics().extrapolation.unwrap().speed_ratio < 1e-9);
    }
}

#[test]
fn sphere_keys_on_a_great_circle_give_that_great_circle() {
    let at = |t: f64| {
        Vector3::new(
            (2.0 * t).cos(),
            (2.0 * t).sin() * 0.6,
            (2.0 * t).sin() * 0.8,
        )
    };
    let keys = SphereKeys::new([0.0, 0.3, 0.4, 0.9].map(|t| (t, at(t)))).unwrap();
    let normal = Vector3::new(0.0, -0.8, 0.6);
    for method in [Method::Eells, Method::Slerp, Method::Embed] {
        let path = interpolate_sphere(&keys, Motion::Open, method, &Settings::default()).unwrap();
        for k in 0..=90 {
            let off = path.point(k as f64 / 100.0).unwrap().dot(&normal).abs();
            assert!(off < 1e-9, "{method:?}: {off}");
        }
        assert!(path.metrics().max_key_error_deg < 0.05, "{method:?}");
    }
    assert!(interpolate_sphere(&keys, Motion::Open, Method::Squad, &Settings::default()).is_err());
}

#[test]
fn eells_velocity_is_continuous_at_keys_where_slerp_jumps() {
    for (keys, motion) in [(open_keys(), Motion::Open), (closed_keys(), Motion::Closed)] {
        let eells = fit(&keys, motion, Method::Eells).metrics();
        let slerp = fit(&keys, motion, Method::Slerp).metrics();
        let squad = fit(&keys, motion, Method::Squad).metrics();
        let threshold = 0.05 * eells.mean_speed;
        assert!(
            eells.max_velocity_jump < threshold,
            "{motion:?} Eells {eells:?}"
        );
        assert!(
            slerp.max_velocity_jump > 10.0 * threshold,
            "{motion:?} slerp {slerp:?}"
        );
        // unevenly spaced keys: SQUAD is only C⁰ too
        assert!(
            squad.max_velocity_jump > threshold,
            "{motion:?} squad {squad:?}"
        );
        // Eells is also C² at the keys and has the smallest acceleration integral
        assert!(
            eells.max_acceleration_jump < 0.05 * eells.mean_speed.powi(2),
            "{eells:?}"
        );
        for other in [slerp, squad] {
            assert!(eells.integral_squared_acceleration < other.integral_squared_acceleration);
        }
    }
}

#[test]
fn sphere_eells_is_smooth_where_slerp_is_not() {
    let pts = [
        (0.1, Vector3::new(0.0, 0.8, 0.6)),
        (0.25, Vector3::new(-0.6, 0.8, 0.0)),
        (0.4, Vector3::new(-0.8, 0.0, 0.6)),
        (0.55, Vector3::new(-0.36, -0.48, 0.8)),
        (0.7, Vector3::new(0.6, -0.8, 0.0)),
        (0.9, Vector3::new(0.8, 0.0, -0.6)),
    ];
    let keys = SphereKeys::new(pts).unwrap();
    let m = |method| {
        interpolate_sphere(&keys, Motion::Open, method, &Settings::default())
            .unwrap()
            .metrics()
    };
    let (e, s) = (m(Method::Eells), m(Method::Slerp));
    assert!(e.max_velocity_jump < 0.05 * e.mean_speed, "{e:?}");
    assert!(s.max_velocity_jump > 0.5 * s.mean_speed, "{s:?}");
    let x = e.extrapolation.unwrap();
    assert!(x.deviation_deg < 0.5 && x.speed_ratio > 0.95, "{x:?}");
}

#[test]
fn q_and_minus_q_give_identical_results() {
    let keys = open_keys();
    let flipped: Vec<_> = keys
        .iter()
        .enumerate()
        .map(|(i, (t, q))| {
            let q = if i % 2 == 0 {
                UnitQuaternion::new_unchecked(-q.into_inner())
            } else {
                *q
            };
            (*t, q)
        })
        .collect();
    for method in Method::ALL {
        let a = fit(&keys, Motion::Open, method)
            .sample(0.0, 1.0, 50, Frame::World)
            .unwrap();
        let b = fit(&flipped, Motion::Open, method)
            .sample(0.0, 1.0, 50, Frame::World)
            .unwrap();
        assert_eq!(a, b, "{method:?}");
    }
}

#[test]
fn left_and_right_multiplication_commute_with_interpolation() {
    let l = rot(0.4, -1.1, 0.7);
    let r = rot(-0.9, 0.2, 1.5);
    for (keys, motion) in [(open_keys(), Motion::Open), (closed_keys(), Motion::Closed)] {
        let moved: Vec<_> = keys.iter().map(|(t, q)| (*t, l * q * r)).collect();
        for method in Method::ALL {
            let a = fit(&keys, motion, method);
            let b = fit(&moved, motion, method);
            for k in 0..40 {
                let t = k as f64 / 40.0;
                let e = angle(
                    &(l * a.quaternion(t).unwrap() * r),
                    &b.quaternion(t).unwrap(),
                );
                assert!(e < 1e-5, "{motion:?} {method:?} at {t}: {e} rad");
            }
        }
    }
}

#[test]
fn closed_motions_are_c2_across_t_0() {
    // one key at t = 0 and one whose motion crosses the seam between keys
    for keys in [
        closed_keys(),
        closed_keys()
            .into_iter()
            .map(|(t, q)| ((t + 0.1) % 1.0, q))
            .collect::<Vec<_>>(),
    ] {
        let mut keys = keys;
        keys.sort_by(|a, b| a.0.total_cmp(&b.0));
        let path = fit(&keys, Motion::Closed, Method::Eells);
        let n = 400;
        // samples on a window across the seam, expressed in the body frame
        let s = path.sample(0.0, 1.0, n, Frame::World).unwrap();
        let acc = |k: usize| s[k % n].angular_acceleration.norm();
        let vel = |k: usize| s[k % n].angular_velocity;
        // first and second differences across the seam (k = n−1 → 0) against the interior
        let dv = |k: usize| (vel(k + 1) - vel(k)).norm();
        let da = |k: usize| (acc(k + 1) - acc(k)).abs();
        let interior_v = (1..n - 2).map(dv).fold(0.0, f64::max);
        let interior_a = (1..n - 2).map(da).fold(0.0, f64::max);
        assert!(
            dv(n - 1) <= 1.1 * interior_v,
            "{} vs {interior_v}",
            dv(n - 1)
        );
        assert!(
            da(n - 1) <= 1.1 * interior_a + 1e-9,
            "{} vs {interior_a}",
            da(n - 1)
        );
        // periodic: t and t + 1 are the same
        assert!(
            angle(
                &path.quaternion(0.3).unwrap(),
                &path.quaternion(1.3).unwrap()
            ) < 1e-12
        );
        // and the one-sided limits at t = 0 agree
        let m = path.metrics();
        assert!(
            m.max_acceleration_jump < 0.05 * m.mean_speed.powi(2),
            "{m:?}"
        );
    }
}

#[test]
fn keys_are_validated() {
    let q = rot(0.1, 0.2, 0.3);
    assert!(RotationKeys::new([(0.0, q)]).is_err());
    let e = RotationKeys::new([(0.0, q), (0.5, q), (0.4, q)]).unwrap_err();
    assert!(e.to_string().starts_with("keys[2].t"), "{e}");
    let e = RotationKeys::new([(0.0, q), (0.5, q), (0.5, rot(1.0, 0.0, 0.0))]).unwrap_err();
    assert!(e.to_string().contains("repeats"), "{e}");
    // same time, same rotation (even as −q): one key
    let minus = UnitQuaternion::new_unchecked(-q.into_inner());
    assert_eq!(
        RotationKeys::new([(0.0, q), (0.5, q), (0.5, minus)])
            .unwrap()
            .len(),
        2
    );
    let nan = UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    assert!(RotationKeys::new([(0.0, q), (0.5, nan)]).is_err());
    let keys = RotationKeys::new([(0.0, q), (1.0, q)]).unwrap();
    let e = interpolate_rotations(&keys, Motion::Closed, Method::Eells, &Settings::default())
        .unwrap_err();
    assert!(e.to_string().starts_with("keys[1].t"), "{e}");
}

#[test]
fn the_curve_passes_through_the_keys_on_their_own_time_axis() {
    // times in seconds and in milliseconds: the same curve at corresponding times
    let keys = open_keys();
    let ms: Vec<_> = keys.iter().map(|(t, q)| (1000.0 * t, *q)).collect();
    for smoothing in [Smoothing::Interpolate, Smoothing::Lambda(1e-4)] {
        let s = Settings {
            weighting: Weighting::Smoothing(smoothing),
            ..Settings::default()
        };
        let a = interpolate_rotations(
            &RotationKeys::new(keys.iter().copied()).unwrap(),
            Motion::Open,
            Method::Eells,
            &s,
        )
        .unwrap();
        let b = interpolate_rotations(
            &RotationKeys::new(ms.clone()).unwrap(),
            Motion::Open,
            Method::Eells,
            &s,
        )
        .unwrap();
        assert_eq!(b.domain(), (-20.0, 1020.0));
        for k in 0..=104 {
            let t = -0.02 + k as f64 / 100.0;
            let e = angle(
                &a.quaternion(t).unwrap(),
                &b.quaternion(1000.0 * t).unwrap(),
            );
            assert!(e < 1e-6, "{smoothing:?} at {t}: {e} rad");
        }
        if smoothing == Smoothing::Interpolate {
            for (t, q) in &keys {
                let e = angle(&a.quaternion(*t).unwrap(), q);
                assert!(e < 1e-8, "key at {t}: {e} rad");
            }
            assert!(a.warnings().is_empty(), "{:?}", a.warnings());
        }
    }
}

#[test]
fn weights_are_sample_weights_and_zero_ignores_a_key() {
    let keys = open_keys();
    let odd = rot(2.0, -1.0, 0.5);
    let with = |w: f64| {
        let mut k: Vec<_> = keys.iter().map(|(t, q)| (*t, *q, 1.0)).collect();
        k.insert(3, (0.6, odd, w));
        RotationKeys::weighted(k).unwrap()
    };
    let plain = fit(&keys, Motion::Open, Method::Eells);
    let ignored = interpolate_rotations(
        &with(0.0),
        Motion::Open,
        Method::Eells,
        &Settings::default(),
    )
    .unwrap();
    for k in 0..=20 {
        let t = k as f64 / 20.0;
        assert!(
            angle(
                &plain.quaternion(t).unwrap(),
                &ignored.quaternion(t).unwrap()
            ) < 1e-6,
            "{t}"
        );
    }
    // a key of weight 0 is not a key the metrics measure
    assert!(ignored.metrics().max_key_error_deg < 1e-6);
    let e = RotationKeys::weighted([(0.0, odd, 1.0), (1.0, odd, -1.0)]).unwrap_err();
    assert!(e.to_string().starts_with("keys[1].w: "), "{e}");
    // a key given twice counts twice
    let twice =
        RotationKeys::weighted([(0.0, odd, 1.0), (0.0, odd, 2.0), (1.0, odd, 1.0)]).unwrap();
    assert_eq!(twice.weights(), [3.0, 1.0]);
}

#[test]
fn settings_are_checked() {
    let keys = RotationKeys::new(open_keys()).unwrap();
    let bad = |s: Settings| {
        interpolate_rotations(&keys, Motion::Open, Method::Eells, &s)
            .unwrap_err()
            .to_string()
    };
    let nodes = bad(Settings {
        nodes: Some(2),
        ..Settings::default()
    });
    assert_eq!(nodes, "settings.nodes: must be at least 3, got 2");
    let extend = bad(Settings {
        extend: -0.1,
        ..Settings::default()
    });
    assert!(extend.starts_with("settings.extend: "), "{extend}");
    let both = bad(Settings {
        weighting: Weighting::Weight(0.0),
        ..Settings::default()
    });
    assert!(both.starts_with("weight: "), "{both}");
}
