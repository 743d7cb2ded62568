//! The figures of `eells ik` (Fig. 3d, e, f/g, h of the paper), drawn with
//! [`crate::render::plot2d`].

use std::f64::consts::PI;
use std::io::Cursor;

use eells_apps::robotics::PostureModel;
use image::Rgb;

use crate::commands::ik::{training_band, Outcome};
use crate::render::plot2d::{
    angle_ticks, colour_bar, colour_map, colours, legend, value_ticks, Axes, Canvas, FrameLabels,
};

/// Render every figure as (file name, PNG bytes).
pub fn render_all(o: &Outcome) -> Result<Vec<(String, Vec<u8>)>, String> {
    let figs = [
        ("fig3d.png", fig3d(o)),
        ("fig3e.png", fig3e(o)),
        ("fig3fg.png", fig3fg(o)),
        ("fig3h.png", fig3h(o)),
    ];
    figs.into_iter()
        .map(|(name, c)| {
            let mut buf = Cursor::new(Vec::new());
            c.img
                .write_to(&mut buf, image::ImageFormat::Png)
                .map_err(|e| format!("{name}: cannot encode PNG: {e}"))?;
            Ok((name.to_string(), buf.into_inner()))
        })
        .collect()
}

/// Ticks for a task-space axis of half-width `h`.
fn task_ticks(h: f64) -> Vec<f64> {
    let step = if h > 1.5 { 1.0 } else { 0.5 };
    let k = (h / step).floor() as i64;
    (-k..=k).map(|i| i as f64 * step).collect()
}

fn task_axes(o: &Outcome, left: f64, top: f64, size: f64) -> Axes {
    let (lo, hi) = o.model.domain();
    Axes {
        left,
        top,
        width: size,
        height: size,
        x: (lo[0], hi[0]),
        y: (lo[1], hi[1]),
    }
}

fn training_crosses(c: &mut Canvas, ax: &Axes, model: &PostureModel, colour: Rgb<u8>) {
    c.set_clip(Some(ax.rect()));
    for e in model.examples() {
        let p = ax.px(e.x[0], e.x[1]);
        c.cross(p, 5.0, 3.5, colours::WHITE);
        c.cross(p, 5.0, 1.8, colour);
    }
    c.set_clip(None);
}

fn reach_circle(c: &mut Canvas, ax: &Axes, o: &Outcome, colour: Rgb<u8>) {
    c.set_clip(Some(ax.rect()));
    let pts: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let a = k as f64 * PI / 180.0;
            ax.px(o.arm.reach() * a.cos(), o.arm.reach() * a.sin())
        })
        .collect();
    c.dashed(&pts, 1.2, colour, 6.0, 4.0);
    c.set_clip(None);
}

fn frame_task(c: &mut Canvas, ax: &Axes, title: &str) {
    let t = task_ticks(ax.x.1);
    ax.frame(
        c,
        &FrameLabels {
            title,
            xlabel: "x",
            ylabel: "y",
            xticks: &t,
            yticks: &value_ticks(&t),
        },
    );
}

/// Fig. 3d: the first (innermost) joint angle of q_pred over task space, Eells spline on the
/// torus next to the thin-plate spline on raw angles, one colour map (−π dark blue, π dark
/// red).
fn fig3d(o: &Outcome) -> Canvas {
    let size = 340.0;
    let mut c = Canvas::new(920, 470);
    c.text_centred(
        440.0,
        8.0,
        "Fig. 3d  innermost joint angle q1 of q_pred(x, y)",
        2,
        colours::BLACK,
    );
    for (k, (m, title)) in [
        (&o.model, "Eells spline into the torus (S^1)^3"),
        (&o.raw, "thin-plate spline on raw angles"),
    ]
    .into_iter()
    .enumerate()
    {
        let ax = task_axes(o, 50.0 + k as f64 * (size + 50.0), 60.0, size);
        colour_map(&mut c, &ax, -PI, PI, |x, y| {
            m.predict([x, y])
                .ok()
                .map(|q| eells_apps::robotics::wrap(q[0]))
        });
        reach_circle(&mut c, &ax, o, colours::WHITE);
        training_crosses(&mut c, &ax, m, colours::BLACK);
        let base = ax.px(0.0, 0.0);
        c.disc(base, 3.5, colours::WHITE, 1.0);
        frame_task(&mut c, &ax, title);
    }
    colour_bar(
        &mut c,
        (50.0 + 2.0 * (size + 50.0), 60.0, 18.0, size),
        -PI,
        PI,
        &angle_ticks(),
        "q1",
    );
    c.text(
        50.0,
        60.0 + size + 38.0,
        "x training postures   dashed: reach   dot: base",
        1,
        colours::BLACK,
    );
    c
}

/// Ticks at round multiples along a time axis [0, last].
fn time_ticks(last: f64) -> Vec<f64> {
    let raw = last / 4.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|&s| s >= raw)
        .unwrap_or(raw);
    (0..)
        .map(|i| i as f64 * step)
        .take_while(|&t| t <= last + 1e-9)
        .collect()
}

fn path_px(ax: &Axes, pts: &[[f64; 2]]) -> Vec<(f64, f64)> {
    pts.iter().map(|p| ax.px(p[0], p[1])).collect()
}

/// Fig. 3e: desired path and the tips of both controllers over the reachable workspace, and
/// the tracking error over time.
fn fig3e(o: &Outcome) -> Canvas {
    let size = 380.0;
    let mut c = Canvas::new(900, 510);
    c.text_centred(
        450.0,
        8.0,
        "Fig. 3e  task-space tracking",
        2,
        colours::BLACK,
    );
    let ax = task_axes(o, 50.0, 60.0, size);
    c.set_clip(Some(ax.rect()));
    let r = o.arm.reach() * ax.scale_x();
    c.disc(ax.px(0.0, 0.0), r, colours::YELLOW, 1.0);
    if o.arm.inner_reach() > 0.0 {
        c.disc(
            ax.px(0.0, 0.0),
            o.arm.inner_reach() * ax.scale_x(),
            colours::WHITE,
            1.0,
        );
    }
    c.polyline(&path_px(&ax, &o.posture.desired), 7.0, colours::RED);
    c.polyline(&path_px(&ax, &o.rmrc.tip), 4.0, colours::BLUE);
    c.polyline(&path_px(&ax, &o.posture.tip), 1.8, colours::GREEN);
    let start = o.posture.desired[0];
    c.disc(ax.px(start[0], start[1]), 5.0, colours::BLACK, 1.0);
    c.c_text_at(&ax, start, "start");
    c.disc(ax.px(0.0, 0.0), 4.0, colours::BLACK, 1.0);
    c.set_clip(None);
    training_crosses(&mut c, &ax, &o.model, colours::BLACK);
    frame_task(&mut c, &ax, "tip paths (yellow: reachable)");
    legend(
        &mut c,
        ax.left + 6.0,
        ax.top + ax.height - 52.0,
        &[
            (colours::RED, "desired x_d(t)"),
            (colours::BLUE, "RMRC"),
            (colours::GREEN, "posture controller (8)"),
        ],
    );

    // tracking error over time, log scale
    let ep = o.posture.tracking_errors();
    let er = o.rmrc.tracking_errors();
    let steps = ep.len() as f64 - 1.0;
    let lg = |v: f64| v.max(1e-7).log10();
    let top = ep
        .iter()
        .chain(&er)
        .map(|&v| lg(v))
        .fold(-7.0, f64::max)
        .ceil()
        .max(-6.0);
    let bottom = top - 5.0;
    let ax2 = Axes {
        left: 560.0,
        top: 60.0,
        width: 310.0,
        height: size,
        x: (0.0, steps),
        y: (bottom, top),
    };
    c.set_clip(Some(ax2.rect()));
    let series = |e: &[f64]| -> Vec<(f64, f64)> {
        e.iter()
            .enumerate()
            .map(|(k, &v)| ax2.px(k as f64, lg(v)))
            .collect()
    };
    c.polyline(&series(&er), 2.0, colours::BLUE);
    c.polyline(&series(&ep), 2.0, colours::GREEN);
    c.set_clip(None);
    let ylabels: Vec<(f64, String)> = (0..=5)
        .map(|i| {
            let e = bottom + i as f64;
            (e, format!("1e{}", e as i64))
        })
        .collect();
    let xt = time_ticks(steps);
    ax2.frame(
        &mut c,
        &FrameLabels {
            title: "tracking error |x - x_d| (log)",
            xlabel: "time step",
            ylabel: "",
            xticks: &xt,
            yticks: &ylabels,
        },
    );
    c.text(
        ax2.left,
        ax2.top + ax2.height + 38.0,
        &format!(
            "RMS: RMRC {:.1e}, posture {:.1e}",
            o.rmrc.rms_tracking_error(),
            o.posture.rms_tracking_error(),
        ),
        1,
        colours::BLACK,
    );
    c
}

trait TextAt {
    fn c_text_at(&mut self, ax: &Axes, p: [f64; 2], s: &str);
}

impl TextAt for Canvas {
    fn c_text_at(&mut self, ax: &Axes, p: [f64; 2], s: &str) {
        let (x, y) = ax.px(p[0], p[1]);
        self.text(x + 8.0, y + 4.0, s, 1, colours::BLACK);
    }
}

/// Whether every joint after the first is inside the training band of its side.
fn natural(o: &Outcome, q: &[f64], x: [f64; 2]) -> bool {
    (1..q.len()).all(|j| {
        training_band(&o.model, x, j)
            .map(|(a, b)| q[j] >= a - 1e-9 && q[j] <= b + 1e-9)
            .unwrap_or(false)
    })
}

/// Colour of postures outside the training bands (the paper's red boxes).
const OUTSIDE: Rgb<u8> = Rgb([150, 40, 170]);

/// Fig. 3f/g: arm postures along the path, RMRC and posture controller; postures whose
/// middle/outer angles leave the training range of their side are drawn in purple.
fn fig3fg(o: &Outcome) -> Canvas {
    let size = 380.0;
    let mut c = Canvas::new(880, 510);
    c.text_centred(
        440.0,
        8.0,
        "Fig. 3f/g  postures along the path",
        2,
        colours::BLACK,
    );
    for (k, (run, title, col)) in [
        (&o.rmrc, "(f) RMRC, null-space pull to rest", colours::BLUE),
        (
            &o.posture,
            "(g) posture controller, eq. (8)",
            colours::GREEN,
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let ax = task_axes(o, 50.0 + k as f64 * (size + 50.0), 60.0, size);
        c.set_clip(Some(ax.rect()));
        c.disc(
            ax.px(0.0, 0.0),
            o.arm.reach() * ax.scale_x(),
            Rgb([253, 248, 215]),
            1.0,
        );
        c.polyline(&path_px(&ax, &run.desired), 2.0, colours::RED);
        let n = run.q.len();
        let every = (n / 16).max(1);
        let mut ks: Vec<usize> = (0..n).step_by(every).collect();
        if ks.last() != Some(&(n - 1)) {
            ks.push(n - 1);
        }
        let mut unnatural = 0;
        for &i in &ks {
            let pts = o.arm.joint_positions(&run.q[i]);
            let ok = natural(o, &run.q[i], run.desired[i]);
            if !ok {
                unnatural += 1;
            }
            let colour = if ok { col } else { OUTSIDE };
            let px: Vec<(f64, f64)> = pts.iter().map(|p| ax.px(p[0], p[1])).collect();
            c.polyline(&px, 2.2, colour);
            for p in &px[1..px.len() - 1] {
                c.disc(*p, 2.6, colours::BLACK, 1.0);
            }
        }
        c.disc(ax.px(0.0, 0.0), 4.5, colours::BLACK, 1.0);
        c.set_clip(None);
        frame_task(&mut c, &ax, title);
        c.text(
            ax.left,
            ax.top + ax.height + 38.0,
            &format!(
                "{}/{} postures outside training bands (purple)",
                unnatural,
                ks.len()
            ),
            1,
            colours::BLACK,
        );
    }
    c
}

/// Split a wrapped-angle series where it jumps through ±π, so no line crosses the plot.
fn angle_segments(ax: &Axes, v: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (k, &a) in v.iter().enumerate() {
        if k > 0 && (a - v[k - 1]).abs() > PI {
            out.push(Vec::new());
        }
        out.last_mut().expect("non-empty").push(ax.px(k as f64, a));
    }
    out
}

/// Fig. 3h: inner, middle and outer joint angle over time for both controllers and q_pred,
/// with the training range of the current side in grey.
fn fig3h(o: &Outcome) -> Canvas {
    let n = o.arm.joints();
    let (w, ph, gap) = (760.0, 150.0, 46.0);
    let height = 70.0 + n as f64 * (ph + gap) + 30.0;
    let mut c = Canvas::new(880, height as u32);
    c.text_centred(
        440.0,
        8.0,
        "Fig. 3h  joint angles over time",
        2,
        colours::BLACK,
    );
    let steps = o.posture.q.len();
    let pred: Vec<Vec<f64>> = o
        .posture
        .desired
        .iter()
        .map(|&x| o.model.predict(x).unwrap_or_else(|_| vec![f64::NAN; n]))
        .collect();
    for j in 0..n {
        let name = match (j, n) {
            (0, _) => "inner angle q1".to_string(),
            (j, n) if j + 1 == n => format!("outer angle q{}", j + 1),
            (j, _) => format!("middle angle q{}", j + 1),
        };
        let ax = Axes {
            left: 70.0,
            top: 70.0 + j as f64 * (ph + gap),
            width: w,
            height: ph,
            x: (0.0, steps as f64 - 1.0),
            y: (-PI, PI),
        };
        c.set_clip(Some(ax.rect()));
        if j > 0 {
            for (k, &x) in o.posture.desired.iter().enumerate() {
                if let Some((a, b)) = training_band(&o.model, x, j) {
                    let (x0, y0) = ax.px(k as f64 - 0.5, b);
                    let (x1, y1) = ax.px(k as f64 + 0.5, a);
                    c.fill_rect(x0, y0, x1, y1 + 1.0, colours::LIGHT, 1.0);
                }
            }
        }
        let zero = [ax.px(0.0, 0.0), ax.px(steps as f64, 0.0)];
        c.line(zero[0], zero[1], 1.0, colours::GREY, 0.6);
        let series = |runq: &[Vec<f64>]| runq.iter().map(|q| q[j]).collect::<Vec<f64>>();
        for seg in angle_segments(&ax, &series(&pred)) {
            c.dashed(&seg, 1.6, colours::ORANGE, 6.0, 4.0);
        }
        for (run, col) in [(&o.rmrc, colours::BLUE), (&o.posture, colours::GREEN)] {
            for seg in angle_segments(&ax, &series(&run.q)) {
                c.polyline(&seg, 2.0, col);
            }
        }
        c.set_clip(None);
        let xt = time_ticks(steps as f64 - 1.0);
        ax.frame(
            &mut c,
            &FrameLabels {
                title: "",
                xlabel: if j + 1 == n { "time step" } else { "" },
                ylabel: &name,
                xticks: &xt,
                yticks: &angle_ticks(),
            },
        );
    }
    // legend in one row
    let y = 40.0;
    let mut x = 70.0;
    c.dashed(
        &[(x, y + 4.0), (x + 24.0, y + 4.0)],
        1.6,
        colours::ORANGE,
        6.0,
        4.0,
    );
    c.text(x + 30.0, y, "q_pred(x_d)", 1, colours::BLACK);
    x += 150.0;
    c.fill_rect(x, y - 2.0, x + 24.0, y + 10.0, colours::LIGHT, 1.0);
    c.text(
        x + 30.0,
        y,
        "training range on the current side",
        1,
        colours::BLACK,
    );
    x += 330.0;
    for (col, s) in [
        (colours::BLUE, "RMRC"),
        (colours::GREEN, "posture controller (8)"),
    ] {
        c.line((x, y + 4.0), (x + 24.0, y + 4.0), 2.5, col, 1.0);
        c.text(x + 30.0, y, s, 1, colours::BLACK);
        x += 80.0;
    }
    c
}
