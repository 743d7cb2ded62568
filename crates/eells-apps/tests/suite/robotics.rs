//! Sec. 4.2 / Fig. 3: posture splines into the torus and the posture controllers (the
//! routed null-space law, the default, and eq. (8)).
//!
//! The numbers these tests assert were measured with the default setup (planar PA-10,
//! 15 training postures, 41 × 41 grid, C = 1e4, the 400-step default path); each bound
//! leaves a margin above or below the measurement, stated next to it.

use std::sync::OnceLock;

use eells_apps::robotics::control::{self, Controller, PostureGains, PostureLaw, RmrcGains, Run};
use eells_apps::robotics::posture::{self, AngleSpace, PostureModel, PostureOptions};
use eells_apps::robotics::self_motion::SelfMotion;
use eells_apps::robotics::{torus_distance, PlanarChain};

struct Setup {
    arm: PlanarChain,
    model: PostureModel,
    raw: PostureModel,
    path: Vec<[f64; 2]>,
    posture: Run,
    rmrc: Run,
}

fn setup() -> &'static Setup {
    static S: OnceLock<Setup> = OnceLock::new();
    S.get_or_init(|| {
        let arm = PlanarChain::pa10_planar();
        let examples = posture::training_postures(&arm);
        let options = PostureOptions::for_chain(&arm);
        let model = PostureModel::fit(&arm, &examples, &options).unwrap();
        let raw = PostureModel::fit_in(&arm, &examples, &options, AngleSpace::Raw).unwrap();
        let path = control::default_path(&arm, 400);
        let q0 = control::reach(&arm, &model.predict(path[0]).unwrap(), path[0]).unwrap();
        let posture = control::simulate(
            &arm,
            &Controller::Posture {
                model: &model,
                gains: PostureGains::default(),
            },
            &path,
            &q0,
        )
        .unwrap();
        let rmrc = control::simulate(
            &arm,
            &Controller::Rmrc(RmrcGains::with_rest(q0.clone())),
            &path,
            &q0,
        )
        .unwrap();
        Setup {
            arm,
            model,
            raw,
            path,
            posture,
            rmrc,
        }
    })
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn training_postures_reach_their_positions_and_bend_by_side() {
    let s = setup();
    let ex = s.model.examples();
    assert_eq!(ex.len(), 15);
    for e in ex {
        let tip = s.arm.forward(&e.q);
        assert!((tip[0] - e.x[0]).hypot(tip[1] - e.x[1]) < 1e-9, "{e:?}");
        let sign = if e.x[0] > 0.0 { 1.0 } else { -1.0 };
        assert!(e.q[1] * sign > 0.0 && e.q[2] * sign > 0.0, "{e:?}");
    }
    // the data really cross ±π: some first-joint angles close to π and some close to −π
    assert!(ex.iter().any(|e| e.q[0] > 2.5) && ex.iter().any(|e| e.q[0] < -2.5));
}

#[test]
fn spline_reproduces_training_postures() {
    let s = setup();
    let worst = s
        .model
        .examples()
        .iter()
        .map(|e| torus_distance(&s.model.predict(e.x).unwrap(), &e.q))
        .fold(0.0, f64::max);
    println!("worst training-posture error of the Eells spline: {worst:.4} rad");
    assert!(
        worst < 0.05,
        "tolerance of C = 1e4 is 0.05 rad, got {worst}"
    );
    assert!(s.model.spline().report().converged());
    // log-map differences make the torus energy quadratic in the lifted angles: measured 4
    // Newton steps (the embedded stencil took 58)
    let steps = s.model.spline().report().iterations;
    assert!(steps <= 10, "{steps} Newton steps");
}

/// Mean over the path of the distance from q_pred(x_d) to the nearest posture that reaches
/// x_d: no controller that tracks exactly can be closer to q_pred on average.
fn floor(s: &Setup) -> f64 {
    let d: Vec<f64> = s
        .path
        .iter()
        .map(|&x| {
            SelfMotion::sample(&s.arm, x)
                .unwrap()
                .distance(&s.model.predict(x).unwrap())
        })
        .collect();
    mean(&d)
}

#[test]
fn the_default_law_tracks_like_rmrc_and_follows_q_pred() {
    let s = setup();
    assert_eq!(PostureGains::default().law, PostureLaw::NullSpace);
    let (p, r) = (s.posture.rms_tracking_error(), s.rmrc.rms_tracking_error());
    // Sec. 4.2's claim as issue 22 states it: RMS at most 1.5 × RMRC's. Measured 3.9e-7
    // against 2.7e-4 (the Gauss–Newton corrections remove the step's second-order drift).
    assert!(p <= 1.5 * r, "posture {p:.2e}, RMRC {r:.2e}");
    let near = |run: &Run| mean(&run.distances_to_prediction(&s.model).unwrap());
    let (dp, dr, lower) = (near(&s.posture), near(&s.rmrc), floor(s));
    println!("mean distance to q_pred: posture {dp:.4}, RMRC {dr:.4}, floor {lower:.4}");
    // The floor (measured 0.103 rad: q_pred's own tip misses x_d, most near the top where
    // q_pred straightens between the two bends) bounds every exactly tracking controller; the
    // routed pull stays within 0.006 of it on average (measured 0.109; the excess is the
    // change of bend at the top). Bounds: 0.02 above the floor, 0.12 absolute, and a tenth of
    // RMRC's 1.56.
    assert!(dp < lower + 0.02 && dp < 0.12, "{dp} vs floor {lower}");
    assert!(dp < 0.1 * dr, "{dp} vs RMRC {dr}");
    // the floor sits where the sampled bound says (0.103, sampling error < 0.01)
    assert!((0.09..0.11).contains(&lower), "floor {lower}");
}

#[test]
fn eq8_stays_available_and_trades_tracking_for_posture() {
    let s = setup();
    let gains = PostureGains {
        law: PostureLaw::Eq8,
        ..PostureGains::default()
    };
    let run = control::simulate(
        &s.arm,
        &Controller::Posture {
            model: &s.model,
            gains,
        },
        &s.path,
        &s.rmrc.q[0],
    )
    .unwrap();
    // measured RMS 9.1e-3, mean distance to q_pred 0.064 rad: the pull drags the tip after
    // q_pred's own tip, so eq. (8) is closer to q_pred than the floor of exact tracking
    let d = mean(&run.distances_to_prediction(&s.model).unwrap());
    let rms = run.rms_tracking_error();
    assert!(rms > 5e-3 && rms < 0.015, "eq8 RMS {rms}");
    assert!(d < floor(s), "eq8 distance {d} vs floor {}", floor(s));
    let last = run.q.last().unwrap();
    assert!(last[1] < 0.0 && last[2] < 0.0, "eq8 ends at {last:?}");
}

#[test]
fn raw_angle_spline_fails_the_pi_transition() {
    let s = setup();
    // along the path: how far apart the two models' first joint gets
    let gap = s
        .path
        .iter()
        .map(|&x| {
            let (a, b) = (s.model.predict(x).unwrap(), s.raw.predict(x).unwrap());
            torus_distance(&a[..1], &b[..1])
        })
        .fold(0.0, f64::max);
    // tip error of the predicted postures themselves along the path
    let tip_err = |m: &PostureModel| {
        s.path
            .iter()
            .map(|&x| {
                let t = s.arm.forward(&m.predict(x).unwrap());
                (t[0] - x[0]).hypot(t[1] - x[1])
            })
            .fold(0.0, f64::max)
    };
    let (e_eells, e_raw) = (tip_err(&s.model), tip_err(&s.raw));
    println!(
        "first-joint gap {gap:.3} rad; max tip error of q_pred: eells {e_eells:.3}, raw {e_raw:.3}"
    );
    // measured: gap 3.1 rad (the raw spline points the first link the opposite way where the
    // data pass through ±π), tip errors 0.09 (Eells) and 1.76 (raw) for reach 1
    assert!(gap > 2.5, "raw spline too close to the Eells spline: {gap}");
    assert!(e_raw > 2.0 * e_eells, "raw {e_raw} vs eells {e_eells}");
}

#[test]
fn both_controllers_track_the_path() {
    let s = setup();
    let (p, r) = (s.posture.rms_tracking_error(), s.rmrc.rms_tracking_error());
    println!("RMS tracking error: posture {p:.2e}, RMRC {r:.2e}");
    // documented bound: 1.5 % of the reach (1). Measured: posture 3.9e-7, RMRC 2.7e-4.
    assert!(p < 0.015 && r < 0.015, "posture {p}, RMRC {r}");
}

#[test]
fn posture_controller_stays_closer_to_training_postures() {
    let s = setup();
    let dp = s.posture.distances_to_examples(&s.model);
    let dr = s.rmrc.distances_to_examples(&s.model);
    let pp = s.posture.distances_to_prediction(&s.model).unwrap();
    let pr = s.rmrc.distances_to_prediction(&s.model).unwrap();
    println!(
        "nearest training posture: posture {:.3}, RMRC {:.3}; q_pred: posture mean {:.3} max {:.3}, RMRC mean {:.3} max {:.3}",
        mean(&dp),
        mean(&dr),
        mean(&pp),
        pp.iter().cloned().fold(0.0, f64::max),
        mean(&pr),
        pr.iter().cloned().fold(0.0, f64::max)
    );
    println!(
        "limits: posture {:?} RMRC {:?}",
        s.posture.limit_violations(&s.arm),
        s.rmrc.limit_violations(&s.arm)
    );
    // The paper's claim (Fig. 3h). Measured means: nearest training posture 0.38 vs 0.88 rad,
    // q_pred 0.11 vs 1.56 rad. Asserted margins: at most 60 % and 20 % of RMRC's.
    assert!(
        mean(&dp) < 0.6 * mean(&dr),
        "{} vs {}",
        mean(&dp),
        mean(&dr)
    );
    assert!(
        mean(&pp) < 0.2 * mean(&pr),
        "{} vs {}",
        mean(&pp),
        mean(&pr)
    );
    // and on the left the posture controller bends left, as the training postures do
    let last = s.posture.q.last().unwrap();
    let last_rmrc = s.rmrc.q.last().unwrap();
    assert!(
        last[1] < 0.0 && last[2] < 0.0,
        "posture controller ends at {last:?}"
    );
    assert!(last_rmrc[1] > 0.0, "RMRC ends at {last_rmrc:?}");
}
