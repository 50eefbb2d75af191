//! Which gyro error model explains the heading drift on the 16 PyShoe Vicon trials (issue 19)? The heading
//! a stride gains against Vicon is regressed on what each error model would add to the world-vertical
//! rate over that stride, with the filter's own attitude R(t) (forward only, zero-velocity updates leaving
//! yaw and the vertical gyro bias alone, so that yaw follows the gyro alone):
//! - a constant gyro bias b (body, rad/s): d(yaw) = sum_i (sum_t R_zi dt) b_i (3 columns);
//! - scale and misalignment E (body, w_m = (I + E) w): sum_ij (sum_t R_zi w_j dt) E_ij (9 columns);
//! - g-sensitivity G (rad/s per m/s^2, w_m = w + G f): sum_ij (sum_t R_zi f_j dt) G_ij (9 columns).
//!
//! Per stride: the heading error e of the stride (mid-stance to mid-stance, our track against Vicon's
//! un-reflected track, rad); its change from one stride to the next against the features summed from the
//! first stride's mid-swing to the next one's (and, cumulative, every stride against the trial's first).
//! Printed: R^2 in sample, leave-one-session-out (fitted on the other sessions, scored on the held-out
//! one) and leave-one-trial-out within its session (sessions with enough strides) per model, and the
//! fitted parameters on all trials. R^2 is about zero (no model), so a negative figure predicts worse
//! than none.
//!
//! `cargo run --release -p imu-core --example heading_cause`

#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

use imu_core::navigation::position::{track, TrackOptions};
use imu_core::navigation::zupt_eskf;
use imu_core::Silent;
use nalgebra::{DMatrix, DVector, Vector3};

/// One stride-to-stride row: the session, the heading gained against truth (rad) and the 21 features.
struct Row {
    session: String,
    trial: String,
    de_rad: f64,
    f: [f64; 21],
}

/// The rows of one trial: stride-to-stride increments, or (`cumulative`) every stride's heading error
/// against its first usable stride's with the features summed from that stride's mid-swing.
fn rows_of(t: &trials::Trial, o: &TrackOptions, cumulative: bool) -> Result<Vec<Row>, String> {
    let rec = &t.data.recording;
    let tr = track(rec, None, o, &mut Silent).map_err(|e| e.to_string())?;
    let (acc, gyr) = (
        rec.acc().map_err(|e| e.to_string())?,
        rec.gyr().map_err(|e| e.to_string())?,
    );
    let e = zupt_eskf::run(&rec.t_s, acc, gyr, None, &tr.stance, &o.eskf(), &mut |_| {
        true
    })
    .ok_or("cancelled")?;
    // Vicon in our right-handed frame (PyShoe's is reflected: y -> -y).
    let truth: Vec<Vector3<f64>> = t
        .data
        .vicon_m
        .iter()
        .map(|p| Vector3::new(p.x, -p.y, p.z))
        .collect();
    let feet = &tr.footfalls;
    let n = rec.len().min(truth.len());
    // Per stride (footfall a to footfall b): its heading error and the mid-swing sample.
    let mut strides: Vec<(f64, usize)> = Vec::new();
    for w in feet.windows(2) {
        let (a, b) = ((w[0].start + w[0].end) / 2, (w[1].start + w[1].end) / 2);
        if b >= n {
            break;
        }
        let dv = (truth[b] - truth[a]).xy();
        let de = (e.position_m[b] - e.position_m[a]).xy();
        let swing = (w[0].end + w[1].start) / 2;
        if dv.norm() < 0.3 || de.norm() < 0.3 {
            strides.push((f64::NAN, swing));
            continue;
        }
        strides.push(((dv.x * de.y - dv.y * de.x).atan2(dv.dot(&de)), swing));
    }
    let mut rows = Vec::new();
    let first = strides.iter().copied().find(|s| s.0.is_finite());
    for w in strides.windows(2) {
        let ((mut e0, mut k0), (e1, k1)) = (w[0], w[1]);
        if cumulative {
            let Some(f0) = first else { break };
            (e0, k0) = f0;
            if k1 <= k0 {
                continue;
            }
        }
        if !(e0.is_finite() && e1.is_finite()) {
            continue;
        }
        let mut f = [0.0; 21];
        for k in (k0 + 1)..=k1.min(n - 1) {
            let dt = rec.t_s[k] - rec.t_s[k - 1];
            let r = e.orientation[k].to_rotation_matrix();
            let rz = r.matrix().row(2);
            for i in 0..3 {
                f[i] += rz[i] * dt;
                for j in 0..3 {
                    f[3 + 3 * i + j] += rz[i] * gyr[k][j] * dt;
                    f[12 + 3 * i + j] += rz[i] * acc[k][j] * dt;
                }
            }
        }
        let de = (e1 - e0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        rows.push(Row {
            session: t.session.clone(),
            trial: t.info.trial.clone(),
            de_rad: de,
            f,
        });
    }
    Ok(rows)
}

/// Least squares on the chosen feature columns of the kept rows; `None` if singular.
fn fit(rows: &[&Row], cols: &[usize]) -> Option<DVector<f64>> {
    let a = DMatrix::from_fn(rows.len(), cols.len(), |r, c| rows[r].f[cols[c]]);
    let y = DVector::from_fn(rows.len(), |r, _| rows[r].de_rad);
    a.svd(true, true).solve(&y, 1e-12).ok()
}

/// 1 - residual / total sum of squares of the heading gains (about zero: no model at all).
fn r2(rows: &[&Row], cols: &[usize], x: &DVector<f64>) -> f64 {
    let (mut res, mut tot) = (0.0, 0.0);
    for r in rows {
        let p: f64 = cols.iter().zip(x.iter()).map(|(c, v)| r.f[*c] * v).sum();
        res += (r.de_rad - p).powi(2);
        tot += r.de_rad.powi(2);
    }
    1.0 - res / tot
}

fn main() -> Result<(), String> {
    let all = trials::load_all()?;
    let o = TrackOptions {
        smooth: false,
        zupt_leaves_yaw: true,
        zupt_leaves_yaw_bias: true,
        ..TrackOptions::default()
    };
    for cumulative in [false, true] {
        let mut rows = Vec::new();
        for t in &all {
            rows.extend(rows_of(t, &o, cumulative)?);
        }
        println!(
            "\n{}",
            if cumulative {
                "Cumulative: each stride's heading error against the trial's first stride's"
            } else {
                "Increments: stride to stride"
            }
        );
        report(&all, &rows)?;
    }
    Ok(())
}

fn report(all: &[trials::Trial], rows: &[Row]) -> Result<(), String> {
    let mut sessions: Vec<String> = all.iter().map(|t| t.session.clone()).collect();
    sessions.dedup();
    let models: [(&str, Vec<usize>); 5] = [
        ("gyro bias (3)", (0..3).collect()),
        ("scale + misalignment (9)", (3..12).collect()),
        ("g-sensitivity (9)", (12..21).collect()),
        ("bias + scale/misalignment (12)", (0..12).collect()),
        ("all three (21)", (0..21).collect()),
    ];
    println!(
        "{} heading gains on {} trials, RMS {:.3} deg",
        rows.len(),
        all.len(),
        (rows.iter().map(|r| r.de_rad.powi(2)).sum::<f64>() / rows.len() as f64)
            .sqrt()
            .to_degrees()
    );
    println!("| model | R^2 in sample | R^2 leave-one-session-out | R^2 leave-one-trial-out within its session |\n|---|---:|---:|---:|");
    for (name, cols) in &models {
        let every: Vec<&Row> = rows.iter().collect();
        let x = fit(&every, cols).ok_or("singular")?;
        let (mut res, mut tot) = (0.0, 0.0);
        for s in &sessions {
            let train: Vec<&Row> = rows.iter().filter(|r| &r.session != s).collect();
            let test: Vec<&Row> = rows.iter().filter(|r| &r.session == s).collect();
            let Some(xs) = fit(&train, cols) else {
                continue;
            };
            for r in test {
                let p: f64 = cols.iter().zip(xs.iter()).map(|(c, v)| r.f[*c] * v).sum();
                res += (r.de_rad - p).powi(2);
                tot += r.de_rad.powi(2);
            }
        }
        // Leave one trial out within its own session (a model that changes from session to session,
        // e.g. with the mounting, but holds within one).
        let (mut res_t, mut tot_t) = (0.0, 0.0);
        let mut trials_seen: Vec<&str> = rows.iter().map(|r| r.trial.as_str()).collect();
        trials_seen.dedup();
        for tname in trials_seen {
            let Some(sess) = rows.iter().find(|r| r.trial == tname).map(|r| &r.session) else {
                continue;
            };
            let train: Vec<&Row> = rows
                .iter()
                .filter(|r| &r.session == sess && r.trial != tname)
                .collect();
            if train.len() < 3 * cols.len() {
                continue;
            }
            let Some(xs) = fit(&train, cols) else {
                continue;
            };
            for r in rows.iter().filter(|r| r.trial == tname) {
                let p: f64 = cols.iter().zip(xs.iter()).map(|(c, v)| r.f[*c] * v).sum();
                res_t += (r.de_rad - p).powi(2);
                tot_t += r.de_rad.powi(2);
            }
        }
        println!(
            "| {name} | {:.3} | {:.3} | {:.3} |",
            r2(&every, cols, &x),
            1.0 - res / tot,
            1.0 - res_t / tot_t
        );
        if cols.len() <= 12 {
            let v: Vec<String> = x.iter().map(|v| format!("{v:+.4}")).collect();
            println!("  fitted on all: [{}]", v.join(", "));
        }
    }
    // Per session, the bias-only fit (deg/s about each body axis).
    for s in &sessions {
        let sel: Vec<&Row> = rows.iter().filter(|r| &r.session == s).collect();
        if let Some(x) = fit(&sel, &[0, 1, 2]) {
            println!(
                "  {s}: {} strides, bias fit ({:+.3}, {:+.3}, {:+.3}) deg/s, R^2 {:.3}",
                sel.len(),
                x[0].to_degrees(),
                x[1].to_degrees(),
                x[2].to_degrees(),
                r2(&sel, &[0, 1, 2], &x)
            );
        }
    }
    Ok(())
}
