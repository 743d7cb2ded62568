//! Evaluation at given times (`RotationPath::at`, `SpherePath::at`): the angular velocity and
//! acceleration against finite differences of the rotations themselves, exact baseline rates,
//! no clamping outside the domain, and independence from the other times asked for.

use eells_apps::rotations::{
    interpolate_rotations, interpolate_sphere, Frame, KeyframePath, Method, Motion, RotationKeys,
    RotationPath, Settings, SphereKeys,
};
use nalgebra::{UnitQuaternion, Vector3};

fn rot(x: f64, y: f64, z: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(Vector3::new(x, y, z))
}

fn keys() -> RotationKeys {
    RotationKeys::new([
        (0.0, rot(0.0, 0.0, 0.0)),
        (0.2, rot(0.0, 0.0, 1.2)),
        (0.45, rot(1.0, 0.5, 1.0)),
        (0.7, rot(-0.3, 1.6, 0.2)),
        (1.0, rot(0.0, 2.5, 0.0)),
    ])
    .unwrap()
}

fn path(motion: Motion, method: Method) -> RotationPath {
    let keys = if motion == Motion::Closed {
        RotationKeys::new([
            (0.0, rot(0.0, 0.0, 0.0)),
            (0.2, rot(0.3, 0.2, 1.3)),
            (0.45, rot(0.0, 0.9, 2.6)),
            (0.6, rot(-0.8, 0.4, -2.2)),
            (0.8, rot(-0.2, -0.4, -1.1)),
        ])
        .unwrap()
    } else {
        keys()
    };
    interpolate_rotations(&keys, motion, method, &Settings::default()).unwrap()
}

/// World-frame ω and ω̇ from the rotations alone: with u(s) = log(R(t+s) R(t)ᵀ) (the world
/// rotation vector), ω = (u(h) − u(−h))/2h and ω̇ = d/dt of ω, by central differences of ω at
/// ±h. Step h = 1e-4: the truncation error is O(h²|ω⃛|) ≈ 1e-8·(10³ rad/t³ on these keys),
/// round-off ≈ 1e-16/h for ω and 1e-16/h² for ω̇.
fn fd_world(p: &RotationPath, t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let h = 1e-4;
    let q = |t: f64| p.quaternion(t).unwrap();
    let w = |t: f64| {
        let up = (q(t + h) * q(t).inverse()).scaled_axis();
        let um = (q(t - h) * q(t).inverse()).scaled_axis();
        (up - um) / (2.0 * h)
    };
    (w(t), (w(t + h) - w(t - h)) / (2.0 * h))
}

#[test]
fn spline_rates_agree_with_finite_differences_of_the_rotations() {
    for (motion, method) in [
        (Motion::Open, Method::Eells),
        (Motion::Open, Method::Embed),
        (Motion::Closed, Method::Eells),
        (Motion::Open, Method::Squad),
    ] {
        let p = path(motion, method);
        // inside segments (the baselines are smooth only there) and, for the splines, beyond
        // the last key inside the extension
        for t in [0.1, 0.33, 0.58, 0.9, 1.01] {
            if method == Method::Squad && t > 1.0 {
                continue;
            }
            let s = p.at(t, Frame::World).unwrap();
            let (w, a) = fd_world(&p, t);
            // differences of O(1e-8) truncation on ω, ~1e-6 on ω̇ (see fd_world), against
            // |ω| ~ 5 and |ω̇| ~ 50: relative 1e-6 and 1e-4
            let ew = (s.angular_velocity - w).norm();
            let ea = (s.angular_acceleration - a).norm();
            assert!(ew < 1e-6 * (1.0 + w.norm()), "{method:?} {t}: ω {ew}");
            assert!(
                ea < 1e-4 * (1.0 + a.norm()),
                "{method:?} {t}: ω̇ {ea} of {}",
                a.norm()
            );
            // the body frame is the world frame rotated back
            let b = p.at(t, Frame::Body).unwrap();
            let r = s.rotation;
            assert!((r * b.angular_velocity - s.angular_velocity).norm() < 1e-12);
            assert!((r * b.angular_acceleration - s.angular_acceleration).norm() < 1e-10);
        }
    }
}

#[test]
fn slerp_has_constant_rates_on_each_segment_and_holds_the_end_keys() {
    let p = path(Motion::Open, Method::Slerp);
    let k = keys();
    let q = k.quaternions();
    for i in 0..4 {
        let (t0, t1) = (k.times()[i], k.times()[i + 1]);
        let xi = (q[i].inverse() * q[i + 1]).scaled_axis() / (t1 - t0);
        // at the key itself: the segment that starts there
        for t in [t0, t0 + 0.3 * (t1 - t0), t1 - 1e-9] {
            let s = p.at(t, Frame::Body).unwrap();
            assert!((s.angular_velocity - xi).norm() < 1e-9, "{i} {t}");
            assert_eq!(s.angular_acceleration, Vector3::zeros());
        }
    }
    // the last key belongs to the last segment; beyond the keys the end key is held
    let last = p.at(1.0, Frame::Body).unwrap();
    assert!(last.angular_velocity.norm() > 1.0);
    for t in [-5.0, -0.01, 1.01, 7.0] {
        let s = p.at(t, Frame::World).unwrap();
        let key = if t < 0.0 { q[0] } else { q[4] };
        assert!(s.rotation.angle_to(&key) < 1e-12, "{t}");
        assert_eq!(s.angular_velocity, Vector3::zeros());
    }
}

#[test]
fn beyond_the_domain_the_spline_continues_geodesically_and_nothing_is_clamped() {
    let p = path(Motion::Open, Method::Eells);
    let (_, hi) = p.domain();
    let end = p.at(hi, Frame::Body).unwrap();
    for dt in [0.05, 0.5, 3.0] {
        let s = p.at(hi + dt, Frame::Body).unwrap();
        // R(hi + dt) = R(hi) exp(dt ω_body), with ω_body constant and ω̇ = 0
        let want = end.rotation * UnitQuaternion::from_scaled_axis(end.angular_velocity * dt);
        assert!(s.rotation.angle_to(&want) < 1e-9, "{dt}");
        // the library's geodesic jet has zero acceleration up to round-off
        assert!((s.angular_velocity - end.angular_velocity).norm() < 1e-9);
        assert!(s.angular_acceleration.norm() < 1e-12);
    }
    // not clamped: far beyond the end the rotation keeps moving
    let a = p.quaternion(hi + 0.1).unwrap();
    let b = p.quaternion(hi + 0.2).unwrap();
    assert!(a.angle_to(&b) > 0.01);
    // a non-finite time is an error naming `t`
    let e = p.at(f64::NAN, Frame::World).unwrap_err();
    assert!(e.to_string().contains('t'), "{e}");
}

#[test]
fn a_value_does_not_depend_on_the_other_times() {
    let p = path(Motion::Open, Method::Eells);
    let s = p.sample(0.0, 1.0, 11, Frame::World).unwrap();
    let fine = p.sample(0.0, 1.0, 101, Frame::World).unwrap();
    for (k, a) in s.iter().enumerate() {
        let b = &fine[10 * k];
        let alone = p.at(a.t, Frame::World).unwrap();
        assert!((a.t - b.t).abs() < 1e-15);
        for other in [b, &alone] {
            assert!(a.rotation.angle_to(&other.rotation) < 1e-12);
            assert!((a.angular_velocity - other.angular_velocity).norm() < 1e-9);
            assert!((a.angular_acceleration - other.angular_acceleration).norm() < 1e-9);
        }
    }
}

#[test]
fn sphere_rates_agree_with_finite_differences() {
    let pts = [
        (0.0, Vector3::new(1.0, 0.0, 0.0)),
        (0.3, Vector3::new(0.0, 1.0, 0.0)),
        (0.5, Vector3::new(0.0, 0.6, 0.8)),
        (1.0, Vector3::new(-0.6, 0.0, 0.8)),
    ];
    let keys = SphereKeys::new(pts).unwrap();
    for method in [Method::Eells, Method::Embed, Method::Slerp] {
        let p = interpolate_sphere(&keys, Motion::Open, method, &Settings::default()).unwrap();
        let x = |t: f64| p.point(t).unwrap();
        let h = 1e-4;
        for t in [0.1, 0.4, 0.77] {
            let s = p.at(t).unwrap();
            let v = (x(t + h) - x(t - h)) / (2.0 * h);
            let acc = (x(t + h) - x(t) * 2.0 + x(t - h)) / (h * h);
            let acc = acc - s.point * s.point.dot(&acc);
            // O(h²) truncation (≈ 1e-8 × third derivatives ~ 1e2) and 1e-16/h² round-off
            assert!(
                (s.velocity - v).norm() < 1e-6 * (1.0 + v.norm()),
                "{method:?} {t}"
            );
            assert!(
                (s.acceleration - acc).norm() < 1e-4 * (1.0 + acc.norm()),
                "{method:?} {t}: {} vs {}",
                s.acceleration,
                acc
            );
            assert!((s.angular_velocity - s.point.cross(&s.velocity)).norm() < 1e-15);
            assert!(s.velocity.dot(&s.point).abs() < 1e-12);
        }
    }
}
