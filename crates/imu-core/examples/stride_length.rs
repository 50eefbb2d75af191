//! Why the tracks are short footfall to footfall (issue 19): per PyShoe Vicon trial, our filter's stride path
//! (the horizontal path between stance midpoints) over Vicon's, with three sets of stance labels: the track's
//! own detector, PyShoe's truth-tuned SHOE labels (`zv_shoe_opt`) and Vicon's own still samples (foot speed
//! below 0.2 m/s, `trials::vicon_still`), and where in the swing the shortfall builds up (the stride's
//! along-track deficit, % of the stride, at tenths of the swing from the last stance sample to the next
//! first). A shortfall that stays with Vicon's labels is not the detector's. Then each swing integrated
//! freely from the filter's attitude and biases at the stance's end (no update inside it): its displacement
//! over Vicon's and the velocity it leaves at the next footfall; and the accelerometer's norm at rest (g
//! when its scale is right). Found (issue 19): the tracks are short with PyShoe's labels as with ours
//! (0.972 / 0.973), shorter with Vicon's (0.899: a rolling foot is not still); each swing integrated
//! freely is 0.967 of Vicon's and leaves -0.014 m/s at the footfall, so the shortfall is in the data's own
//! integral, not in the updates, the smoother or the detector; the accelerometer reads 9.796-9.808 m/s^2 at
//! rest in four mountings (Toronto's g 9.805), which rules out a scale error of more than about 0.2 %.
//! The gyro clips (its y axis flat at about -9.1 rad/s, `clipped`) in 36 of the 240 swings: those integrate
//! to 0.957 of Vicon's, the other 204 to 0.9715, so clipping adds to the shortfall where it happens but
//! is not its cause.
//!
//! Trimming the stances (`TRIM=a,b`: a samples off each stance's start, b off its end, scored as PyShoe
//! scores) lengthens the strides little and costs score: 0,8 gives 0.978 and median 1.10 (1.07 untrimmed),
//! 4,0 0.975 and 1.09, 2,2 0.977 and 1.14.
//!
//! `cargo run --release -p imu-core --example stride_length` (`PHASE=1` prints the per-trial profiles).

#[allow(dead_code)] // ceiling_runs serves heading_drift only
#[path = "../benches/common/gyro_clipping.rs"]
mod gyro_clipping;
#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

use imu_core::navigation::position::{track, TrackOptions};
use imu_core::navigation::stance_detector::{stance_periods, still_runs, MIN_SWING_S};
use imu_core::navigation::strapdown::{self, NavState};
use imu_core::navigation::zupt_eskf;
use imu_core::Silent;
use nalgebra::Vector3;

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    0.5 * (v[(n - 1) / 2] + v[n / 2])
}

/// Our stride path over Vicon's between the midpoints of `periods`, and the along-track deficit profile.
fn stride_figures(
    est: &[Vector3<f64>],
    vicon: &[Vector3<f64>],
    periods: &[std::ops::Range<usize>],
) -> (f64, [f64; 11]) {
    let mids: Vec<usize> = periods.iter().map(|r| (r.start + r.end) / 2).collect();
    let path = |p: &[Vector3<f64>]| {
        mids.windows(2)
            .map(|w| (p[w[1]] - p[w[0]]).xy().norm())
            .sum::<f64>()
    };
    let ratio = path(est) / path(vicon);
    let mut profiles: Vec<[f64; 11]> = Vec::new();
    for w in periods.windows(2) {
        let (i, j) = (w[0].end - 1, w[1].start);
        if !(40..400).contains(&(j - i)) {
            continue;
        }
        let td = (vicon[j] - vicon[i]).xy();
        let l = td.norm();
        if l < 0.4 {
            continue;
        }
        let ed = (est[j] - est[i]).xy();
        let turn = td.y.atan2(td.x) - ed.y.atan2(ed.x);
        let (c, s) = (turn.cos(), turn.sin());
        let u = td / l;
        let mut prof = [0.0; 11];
        for (q, p) in prof.iter_mut().enumerate() {
            let k = i + ((j - i) as f64 * q as f64 / 10.0).round() as usize;
            let t = (vicon[k] - vicon[i]).xy().dot(&u);
            let e = (est[k] - est[i]).xy();
            let e = nalgebra::Vector2::new(c * e.x - s * e.y, s * e.x + c * e.y).dot(&u);
            *p = (t - e) / l * 100.0;
        }
        profiles.push(prof);
    }
    let mut med = [f64::NAN; 11];
    for (q, m) in med.iter_mut().enumerate() {
        *m = median(profiles.iter().map(|p| p[q]).collect());
    }
    (ratio, med)
}

/// Samples where one gyro axis sits on a clipped plateau (`gyro_clipping::clipped_runs`).
fn clipped(gyr: &[Vector3<f64>]) -> Vec<bool> {
    let mut out = vec![false; gyr.len()];
    for (_, i, j) in gyro_clipping::clipped_runs(gyr) {
        out[i..=j].iter_mut().for_each(|c| *c = true);
    }
    out
}

/// Each swing integrated freely (no update inside it) from the filter's state at the stance's last sample
/// (its attitude and biases; velocity zero): the swing's displacement over Vicon's and the velocity left at
/// the next stance's first sample along the stride, m/s (what the zero-velocity update there removes).
fn free_swings(
    rec: &imu_core::Recording,
    eskf: &zupt_eskf::EskfTrack,
    vicon: &[Vector3<f64>],
    periods: &[std::ops::Range<usize>],
    g: f64,
) -> (Vec<f64>, Vec<f64>, Vec<bool>) {
    let (acc, gyr) = (rec.acc().unwrap(), rec.gyr().unwrap());
    let clip = clipped(gyr);
    let (mut ratios, mut residuals, mut clips) = (Vec::new(), Vec::new(), Vec::new());
    for w in periods.windows(2) {
        let (i, j) = (w[0].end - 1, w[1].start);
        if !(40..400).contains(&(j - i)) {
            continue;
        }
        let td = (vicon[j] - vicon[i]).xy();
        if td.norm() < 0.4 {
            continue;
        }
        let mut s = NavState::at_rest(eskf.orientation[i]);
        for k in i + 1..=j {
            let dt = rec.t_s[k] - rec.t_s[k - 1];
            strapdown::propagate(
                &mut s,
                &(acc[k] - eskf.bias_a),
                &(gyr[k] - eskf.bias_g),
                dt,
                g,
            );
        }
        let ed = s.p_m.xy();
        ratios.push(ed.norm() / td.norm());
        residuals.push(s.v_mps.xy().dot(&(ed / ed.norm())));
        clips.push(clip[i..=j].iter().any(|&c| c));
    }
    (ratios, residuals, clips)
}

fn main() -> Result<(), String> {
    let all = trials::load_all()?;
    let o = TrackOptions::default();
    let phase = std::env::var("PHASE").is_ok();
    println!("| trial | ours (own labels) | with PyShoe's labels | with Vicon's still samples | each swing free, ours / Vicon's | velocity left at the footfall, m/s | accelerometer at rest, m/s^2 | gyro samples clipped |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    let (mut free_clipped, mut free_clean) = (Vec::new(), Vec::new());
    let (mut free, mut resid) = (Vec::new(), Vec::new());
    let trim: Option<(usize, usize)> = std::env::var("TRIM").ok().and_then(|s| {
        let (a, b) = s.split_once(',')?;
        Some((a.parse().ok()?, b.parse().ok()?))
    });
    let (mut trimmed, mut trimmed_len, mut own) = (Vec::new(), Vec::new(), Vec::new());
    let mut cols: [Vec<f64>; 3] = Default::default();
    let mut profs: [Vec<[f64; 11]>; 3] = Default::default();
    for t in &all {
        let rec = &t.data.recording;
        let vicon = &t.data.vicon_m;
        let tr = track(rec, None, &o, &mut Silent).map_err(|e| e.to_string())?;
        let (acc, gyr) = (
            rec.acc().map_err(|e| e.to_string())?,
            rec.gyr().map_err(|e| e.to_string())?,
        );
        let vstill = trials::vicon_still(&rec.t_s, vicon, 0.2);
        let mut row = Vec::new();
        // TRIM=a,b: our stances with a samples off their start and b off their end (third column).
        if let Some((a, b)) = trim {
            let mut lab = tr.stance.clone();
            for r in still_runs(&tr.stance) {
                let (s0, e0) = (r.start + a, r.end.saturating_sub(b));
                for (k, l) in lab.iter_mut().enumerate().take(r.end).skip(r.start) {
                    *l = k >= s0 && k < e0;
                }
            }
            let e = zupt_eskf::run(&rec.t_s, acc, gyr, None, &lab, &o.eskf(), &mut |_| true)
                .ok_or("the filter failed")?;
            let sc = imu_core::navigation::pyshoe_score::score(&e.position_m, vicon);
            trimmed.push(sc.armse_m / t.info.best_error_m);
            let (r, _) = stride_figures(&e.position_m, vicon, &tr.footfalls);
            trimmed_len.push(r);
            own.push(
                imu_core::navigation::pyshoe_score::score(&tr.position_m, vicon).armse_m
                    / t.info.best_error_m,
            );
        }
        for (c, labels) in [tr.stance.clone(), t.data.zv.clone(), vstill]
            .into_iter()
            .enumerate()
        {
            let est = if c == 0 {
                tr.position_m.clone()
            } else {
                zupt_eskf::run(&rec.t_s, acc, gyr, None, &labels, &o.eskf(), &mut |_| true)
                    .ok_or("the filter failed")?
                    .position_m
            };
            let periods: Vec<_> = if c == 0 {
                tr.footfalls.clone()
            } else {
                let p = stance_periods(&labels, &rec.t_s, MIN_SWING_S);
                if p.is_empty() {
                    still_runs(&labels)
                } else {
                    p
                }
            };
            let (r, prof) = stride_figures(&est, vicon, &periods);
            if r.is_finite() && r > 0.0 && periods.len() > 4 {
                cols[c].push(r);
                profs[c].push(prof);
            }
            row.push(format!("{r:.4}"));
            if phase {
                eprintln!(
                    "{} labels {c}: {}",
                    t.info.trial,
                    prof.iter()
                        .map(|x| format!("{x:5.2}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                );
            }
        }
        let eskf = zupt_eskf::run(&rec.t_s, acc, gyr, None, &tr.stance, &o.eskf(), &mut |_| {
            true
        })
        .ok_or("the filter failed")?;
        let (fr, res, cl) = free_swings(rec, &eskf, vicon, &tr.footfalls, o.eskf().g_mps2);
        for (r, c) in fr.iter().zip(&cl) {
            if *c {
                free_clipped.push(*r);
            } else {
                free_clean.push(*r);
            }
        }
        if !fr.is_empty() {
            free.push(median(fr.clone()));
            resid.push(median(res.clone()));
        }
        row.push(format!("{:.4}", median(fr)));
        row.push(format!("{:+.3}", median(res)));
        // The accelerometer's reading at rest (stance samples turning under 0.05 rad/s): g if its scale
        // is right.
        let rest: Vec<f64> = (0..acc.len().min(tr.stance.len()))
            .filter(|&k| tr.stance[k] && gyr[k].norm() < 0.05)
            .map(|k| acc[k].norm())
            .collect();
        row.push(format!("{:.4}", median(rest)));
        row.push(clipped(gyr).iter().filter(|&&c| c).count().to_string());
        println!("| {} | {} |", t.info.trial, row.join(" | "));
    }
    let m: Vec<String> = cols
        .iter()
        .map(|c| format!("{:.4}", median(c.clone())))
        .collect();
    println!(
        "| median | {} | {:.4} | {:+.3} | | |",
        m.join(" | "),
        median(free),
        median(resid)
    );
    println!(
        "each swing free, ours / Vicon's: {:.4} over {} swings with a clipped gyro sample, {:.4} over {} without",
        median(free_clipped.clone()),
        free_clipped.len(),
        median(free_clean.clone()),
        free_clean.len()
    );
    if let Some((a, b)) = trim {
        let worst = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
        println!(
            "stances trimmed by {a} / {b} samples: stride path {:.4}, PyShoe-aligned ratio median {:.3} worst {:.2} (untrimmed {:.3} / {:.2})",
            median(trimmed_len.clone()),
            median(trimmed.clone()),
            worst(&trimmed),
            median(own.clone()),
            worst(&own)
        );
    }
    for (c, name) in ["own", "PyShoe's", "Vicon's"].iter().enumerate() {
        let p: Vec<String> = (0..11)
            .map(|q| format!("{:5.2}", median(profs[c].iter().map(|p| p[q]).collect())))
            .collect();
        println!(
            "deficit through the swing, % of the stride, {name} labels: {}",
            p.join(" ")
        );
    }
    Ok(())
}
