//! Leave-one-session-out cross-validation of every tuned stance/track parameter over the 16 PyShoe Vicon
//! trials of `tests/fixtures/pyshoe-vicon` (sessions = date prefixes), scored as PyShoe scores
//! (`navigation::pyshoe_score`: one-point alignment at 0.8 m, 2-D ARMSE), against PyShoe's per-trial
//! optimised best (`trials.json`, thresholds tuned on each trial's own truth: an upper anchor).
//!
//! `cargo bench -p imu-core --bench position_cv` (release; `CV_DUMP=file.tsv` also writes every candidate's
//! figures on every trial). Every trial is run twice: as recorded, and with a 20 s wait before and
//! after (`trials::with_wait`, scored on the walk's own samples). For each held-out session the
//! parameters are chosen on the other four sessions (lowest mean log ratio to PyShoe's best over both
//! runs, plus mean |log| of the detector's still runs over PyShoe's label runs on the training walks),
//! then the held-out trials are scored with them: those out-of-sample figures are the headline. The defaults in the code must be the
//! choice on all 16 (the table says whether they are). Stances are counted as `TrackSummary::stance_periods`
//! (still runs joined across moving gaps under `MIN_SWING_S`), the labels' and the Vicon foot speed's the
//! same way; the raw runs are shown beside. Also: x-io's closed loops with the code defaults.

#[path = "common/heading.rs"]
#[allow(dead_code)]
mod heading;
#[path = "common/pyshoe_trials.rs"]
mod trials;

use imu_core::io::gyro_stamp::GyroStamp;
use imu_core::io::import::Format;
use imu_core::navigation::adaptive_threshold::AdaptiveThresholdOptions;
use imu_core::navigation::position::{track, GyrSaturationOptions, TrackOptions};
use imu_core::navigation::pyshoe_score::{score, PyShoeScore, ALIGN_DIST_M, FALLBACK_INDEX};
use imu_core::navigation::stance_detector::{
    detect_stance_adaptive, drop_short_runs, stance_onsets, stance_periods, StanceOptions,
    MIN_SWING_S,
};
use imu_core::Silent;

/// One candidate setting of the tuned parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    quantile: f64,
    margin_decades: f64,
    window_s: f64,
    /// Windows counted for the floor: peak within this many decades of the strongest motion; 0: all.
    motion_decades: f64,
    min_still_s: f64,
    /// Still runs closer than this are one stance, s (`StanceOptions::min_gap_s`).
    min_gap_s: f64,
    /// Filter: zero-velocity pseudo-measurement sigma, m/s; accelerometer noise density, m/s^2/sqrt(Hz).
    zero_velocity_mps: f64,
    acc_noise: f64,
    /// Filter start: alignment samples (0: the whole first still run), initial gyro bias from the start.
    align_samples: usize,
    gyro_bias_from_rest: bool,
    /// Heading hold in stance (`TrackOptions::yaw_rate_hold_rad_s`), rad/s; `None`: off.
    yaw_rate_hold_rad_s: Option<f64>,
    /// Zero-velocity updates leave heading alone (`TrackOptions::zupt_leaves_yaw`), and the vertical gyro
    /// bias too (`zupt_leaves_yaw_bias`).
    zupt_leaves_yaw: bool,
    zupt_leaves_yaw_bias: bool,
    /// Two-sample coning term of the attitude step (`TrackOptions::coning`).
    coning: bool,
    /// A saturated gyro's treatment (`TrackOptions::gyr_saturation`); `None`: off.
    gyr_saturation: Option<GyrSaturationOptions>,
    /// Lever from a rolling foot's pivot to the IMU (`EskfNoise::pivot_lever_m`), m; 0: off.
    pivot_lever_m: f64,
}

impl Candidate {
    fn options(&self) -> TrackOptions {
        let d = TrackOptions::default();
        TrackOptions {
            adaptive: AdaptiveThresholdOptions {
                quantile: self.quantile,
                margin_decades: self.margin_decades,
                window_s: self.window_s,
                motion_decades: self.motion_decades,
                ..d.adaptive
            },
            min_still_s: self.min_still_s,
            min_gap_s: self.min_gap_s,
            align_samples: self.align_samples,
            gyro_bias_from_rest: self.gyro_bias_from_rest,
            yaw_rate_hold_rad_s: self.yaw_rate_hold_rad_s,
            zupt_leaves_yaw: self.zupt_leaves_yaw,
            zupt_leaves_yaw_bias: self.zupt_leaves_yaw_bias,
            coning: self.coning,
            gyr_saturation: self.gyr_saturation,
            noise: imu_core::navigation::zupt_eskf::EskfNoise {
                zero_velocity_mps: self.zero_velocity_mps,
                acc_mps2_per_sqrt_hz: self.acc_noise,
                pivot_lever_m: self.pivot_lever_m,
                ..d.noise
            },
            ..d
        }
    }
    fn label(&self) -> String {
        format!(
            "q {:.2}, margin {:.2}, window {:.1} s, motion {:.1}, min still {:.2} s, min gap {:.2} s, zv {:.3} m/s, acc {:.3}, align {}, bias_g0 {}, yaw hold {}, ZUPT yaw {}, coning {}, saturation {}, pivot {:.2} m",
            self.quantile,
            self.margin_decades,
            self.window_s,
            self.motion_decades,
            self.min_still_s,
            self.min_gap_s,
            self.zero_velocity_mps,
            self.acc_noise,
            self.align_samples,
            if self.gyro_bias_from_rest { "rest" } else { "0" },
            self.yaw_rate_hold_rad_s
                .map_or("off".to_string(), |s| format!("{s:.2} rad/s")),
            match (self.zupt_leaves_yaw, self.zupt_leaves_yaw_bias) {
                (false, false) => "corrected",
                (true, false) => "left",
                (_, true) => "left with its bias",
            },
            if self.coning { "on" } else { "off" },
            self.gyr_saturation.map_or("off".to_string(), |g| format!(
                "{:.2} rad/s ({} runs within {:.0} %)",
                g.sigma_rad_s,
                g.min_runs,
                g.band * 100.0
            )),
            self.pivot_lever_m
        )
    }
}

struct Result1 {
    score: PyShoeScore,
    /// The same trial with a wait of `WAIT_S` before and after (`trials::with_wait`), scored on the
    /// walk's own samples, and its footfalls.
    waited: PyShoeScore,
    waited_onsets: usize,
    /// Stances (still runs joined across a swing's `MIN_SWING_S`: `TrackSummary::stance_periods`).
    onsets: usize,
    /// The same as index ranges (`Track::footfalls`).
    footfalls: Vec<std::ops::Range<usize>>,
    /// The detector's still runs before any gap is filled (`min_gap_s` 0).
    raw_runs: usize,
    gamma: f64,
    /// Heading error at PyShoe's alignment point against least squares, deg; stride heading drift,
    /// deg/min and deg/100 m (`common/heading.rs`).
    heading_at_align_deg: f64,
    drift_deg_per_min: f64,
    drift_deg_per_100m: f64,
    /// Horizontal distance of ours and of Vicon's from their starts at PyShoe's alignment sample, m.
    align_disp_m: (f64, f64),
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Zero-velocity updates that leave heading alone (`zupt_leaves_yaw`, with or without the vertical gyro
/// bias) in the grid: `CV_ZUPT_YAW=1` adds them (three times the candidates); by default only the optimal
/// update. Measured (144 candidates, issue 19): out of sample median 1.07, worst 2.13, least squares
/// 0.0274 m, |drift| 6.5 deg/min (all as without), after the wait worst 2.90 (without: 2.60); only the
/// held-out 2018-02-22 chose "left" (1.53 there), the choice on all 16 is the optimal update.
/// `CV_CONING=1` adds the two-sample coning term (`coning`; twice the candidates). Measured (96
/// candidates, issue 19): every held-out session and all 16 choose it (the table then says DIFFERENT), but
/// out of sample it scores as without (median 1.07, worst 2.13, least squares 0.0274 m; |drift| 6.6
/// against 6.5 deg/min, the wait's worst 2.61 against 2.60) and x-io's loops end 49 / 143 mm (48 / 136):
/// no win, loops worse, so it stays off and out of the default grid.
/// A saturated gyro (`gyro_saturation`): off, or the attitude's uncertainty widened on the ceiling by
/// 0.5, 1 or 3 rad/s (a ceiling hit by 8 runs within 3 % of the extreme), or by 1 rad/s where 4 runs
/// within 5 % suffice. Measured (240 candidates, issue 19): every held-out session chooses it on; out of
/// sample median 1.06, worst 2.13 (off: 1.07 / 2.13), least squares 0.0274 m (the same), |drift| 5.4
/// deg/min (6.5), after the wait 1.11 / 2.31 (1.18 / 2.60); 2017-11-27-11-13-10 1.30 -> 0.72,
/// 2017-12-15-17-59-19 1.04 -> 0.86, 2017-11-27-11-12-18 1.24 -> 1.05; 2017-11-22-11-28-39 1.71 -> 1.82
/// (its fold's zero-velocity sigma changed; no ceiling there). The choice on all 16, the default: 1 rad/s,
/// 4 runs within 5 %.
fn saturation_grid() -> Vec<Option<GyrSaturationOptions>> {
    let s = |band, min_runs, sigma_rad_s| {
        Some(GyrSaturationOptions {
            band,
            min_runs,
            sigma_rad_s,
        })
    };
    vec![
        None,
        s(0.03, 8, 0.5),
        s(0.03, 8, 1.0),
        s(0.03, 8, 3.0),
        s(0.05, 4, 1.0),
    ]
}

fn heading_grid() -> Vec<(bool, bool, bool, Option<GyrSaturationOptions>)> {
    let on = |name: &str| std::env::var(name).is_ok_and(|v| v == "1");
    let yaw = if on("CV_ZUPT_YAW") {
        vec![(false, false), (true, false), (true, true)]
    } else {
        vec![(false, false)]
    };
    let coning = if on("CV_CONING") {
        vec![false, true]
    } else {
        vec![false]
    };
    let sat = saturation_grid();
    yaw.iter()
        .flat_map(|&(a, b)| coning.iter().map(move |&c| (a, b, c)))
        .flat_map(|(a, b, c)| sat.iter().map(move |&g| (a, b, c, g)))
        .collect()
}

/// A rolling foot's pivot-to-IMU lever (`EskfNoise::pivot_lever_m`), m: off, or up to a foot's reach
/// from its heel or ball to an instep-mounted IMU (about 0.1 m; a foot is about 0.26 m long). Measured
/// (720 candidates, issue 19): out of sample median 1.03, worst 2.12 (without: 1.06 / 2.13), least squares
/// 0.0261 m (0.0274), |drift| 5.4 deg/min (the same), after the wait 1.11 / 2.42 (1.11 / 2.31); every fold
/// chose 5 cm but the held-out 2017-12-15 (off); the choice on all 16, the default: 5 cm. x-io's loops
/// then end 21 / 86 mm (29 / 50).
const PIVOT_LEVERS_M: [f64; 3] = [0.0, 0.05, 0.1];

/// The wait before and after each walk in its second run, s: long enough that the still windows
/// outnumber the walk's (the trials are 19-77 s long).
const WAIT_S: f64 = 20.0;

fn main() {
    let all = trials::load_all().expect("the PyShoe fixtures");
    let waited: Vec<(imu_core::Recording, std::ops::Range<usize>)> = all
        .iter()
        .map(|t| trials::with_wait(&t.data, WAIT_S))
        .collect();
    let mut grid = Vec::new();
    // Fixed, not searched: the quantile 0.9 was chosen by no held-out session of the 640-candidate grids
    // (always 0.75), thinned to keep the run short now that every track runs twice; `motion_decades` is
    // set from the measured separation of rest and walk windows (`examples/stance_diagnostics -- motion`).
    let (quantile, motion_decades) = (0.75, 2.0);
    // Thinned to make room for the heading hold: the margins 0.25 / 1.25, the 3 s window and the
    // accelerometer noise 0.01 were chosen by no held-out session of the 320-candidate grid (07037f0).
    let acc_noise = 0.035;
    let window_s = 2.0;
    for &margin_decades in &[0.5, 0.75, 1.0] {
        for &min_still_s in &[0.02, 0.04] {
            // Off, or through gaps shorter than a swing (0.1 and 0.2 s were never chosen
            // either: a 1280-candidate run, thinned to keep the run short).
            for &min_gap_s in &[0.0, MIN_SWING_S] {
                for &zero_velocity_mps in &[0.01, 0.003] {
                    // A start-of-recording gyro bias (`gyro_bias_from_rest`) lost on every
                    // held-out session of the 640-candidate grid; thinned to keep the run short.
                    for (align_samples, gyro_bias_from_rest) in [(20, false), (0, false)] {
                        // Heading hold in stance (a planted foot's world-vertical rate zero within
                        // 0.5 / 0.2 / 0.1 rad/s per sample) was in the grid (192 candidates): out of
                        // sample median 1.06, worst 2.06 (without: 1.07 / 2.13), but least squares
                        // 0.0281 m (without: 0.0275), after the wait worst 2.73 (2.60), and the
                        // choice on all 16 (0.5 rad/s) takes x-io's loops to 51 / 167 mm (48 / 136):
                        // not kept, off.
                        let yaw_rate_hold_rad_s = None;
                        for (
                            (zupt_leaves_yaw, zupt_leaves_yaw_bias, coning, gyr_saturation),
                            pivot_lever_m,
                        ) in heading_grid()
                            .into_iter()
                            .flat_map(|h| PIVOT_LEVERS_M.map(|r| (h, r)))
                        {
                            grid.push(Candidate {
                                quantile,
                                margin_decades,
                                window_s,
                                motion_decades,
                                min_still_s,
                                min_gap_s,
                                zero_velocity_mps,
                                acc_noise,
                                align_samples,
                                gyro_bias_from_rest,
                                yaw_rate_hold_rad_s,
                                zupt_leaves_yaw,
                                zupt_leaves_yaw_bias,
                                coning,
                                gyr_saturation,
                                pivot_lever_m,
                            });
                        }
                    }
                }
            }
        }
    }
    // The labelled stances: PyShoe's zv label runs, joined across moving gaps shorter than a swing
    // (`MIN_SWING_S`, 0.3 s): the raw runs count every flicker of the labels within a stance (2018-02-22:
    // 42 runs for about 20 stances). Beside them, the raw runs and the Vicon foot-speed stances.
    let stances_of = |flags: &[bool], t_s: &[f64]| stance_periods(flags, t_s, MIN_SWING_S).len();
    let labelled: Vec<usize> = all
        .iter()
        .map(|t| stances_of(&t.data.zv, &t.data.recording.t_s))
        .collect();
    let labelled_raw: Vec<usize> = all.iter().map(|t| stance_onsets(&t.data.zv)).collect();
    let vicon: Vec<usize> = all
        .iter()
        .map(|t| {
            let t_s = &t.data.recording.t_s;
            let mut f = trials::vicon_still(t_s, &t.data.vicon_m, 0.2);
            drop_short_runs(&mut f, 4);
            stances_of(&f, t_s)
        })
        .collect();
    let t0 = std::time::Instant::now();
    // results[c][t], the candidates split over the machine's cores.
    let run = |c: &Candidate| -> Vec<Result1> {
        let o = c.options();
        let raw_opts = StanceOptions {
            min_gap_s: 0.0,
            ..o.stance()
        };
        all.iter()
            .enumerate()
            .map(|(ti, t)| {
                let rec = &t.data.recording;
                let tr = track(rec, None, &o, &mut Silent).expect("a track");
                let (acc, gyr) = (rec.acc().expect("acc"), rec.gyr().expect("gyr"));
                let (raw, _) = detect_stance_adaptive(acc, gyr, &rec.t_s, &raw_opts);
                let (wrec, walk) = &waited[ti];
                let w = track(wrec, None, &o, &mut Silent).expect("a track");
                let h = heading::heading_report(
                    &rec.t_s,
                    &tr.position_m,
                    &t.data.vicon_m,
                    &tr.footfalls,
                );
                let sc = score(&tr.position_m, &t.data.vicon_m);
                let from_start = |p: &[nalgebra::Vector3<f64>]| {
                    p.get(sc.align_index)
                        .map_or(f64::NAN, |q| (q - p[0]).xy().norm())
                };
                Result1 {
                    align_disp_m: (from_start(&tr.position_m), from_start(&t.data.vicon_m)),
                    heading_at_align_deg: h.at_align_deg,
                    drift_deg_per_min: h.drift_deg_per_min,
                    drift_deg_per_100m: h.drift_deg_per_100m,
                    score: sc,
                    waited: score(&w.position_m[walk.clone()], &t.data.vicon_m),
                    waited_onsets: w.summary.stance_periods,
                    onsets: tr.summary.stance_periods,
                    footfalls: tr.footfalls,
                    raw_runs: stance_onsets(&raw),
                    gamma: tr.summary.threshold.as_ref().map_or(f64::NAN, |c| c.gamma),
                }
            })
            .collect()
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = grid.len().div_ceil(cores).max(1);
    let results: Vec<Vec<Result1>> = std::thread::scope(|s| {
        let handles: Vec<_> = grid
            .chunks(chunk)
            .map(|cs| s.spawn(move || cs.iter().map(run).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a candidate's tracks"))
            .collect()
    });
    let elapsed = t0.elapsed().as_secs_f64();
    if let Ok(path) = std::env::var("CV_DUMP") {
        // Every candidate's figures on every trial, tab-separated, to study the choice offline.
        let mut out = String::from(
            "candidate\ttrial\tarmse_m\tbest_m\tstances\tlabelled\traw_runs\tlabel_runs\tgamma\twaited_armse_m\twaited_stances\n",
        );
        for (c, rs) in results.iter().enumerate() {
            for (t, r) in rs.iter().enumerate() {
                out.push_str(&format!(
                    "{}\t{}\t{:.6}\t{}\t{}\t{}\t{}\t{}\t{:.4e}\t{:.6}\t{}\n",
                    grid[c].label(),
                    all[t].info.trial,
                    r.score.armse_m,
                    all[t].info.best_error_m,
                    r.onsets,
                    labelled[t],
                    r.raw_runs,
                    labelled_raw[t],
                    r.gamma,
                    r.waited.armse_m,
                    r.waited_onsets
                ));
            }
        }
        std::fs::write(&path, out).expect("CV_DUMP: a writable path");
    }
    let ratio = |c: usize, t: usize| results[c][t].score.armse_m / all[t].info.best_error_m;
    let waited_ratio = |c: usize, t: usize| results[c][t].waited.armse_m / all[t].info.best_error_m;
    // Both goals of the issue count: the mean log ratio to PyShoe's best, plus the mean |log| of the
    // detector's still runs over PyShoe's label runs on the training walks (the detector must find the
    // stances, not only score well where a wrong count happens to help: without it the choice left out
    // of the hand-carried session counted 63 onsets for 2 and scored 5.6x). Raw runs on both sides, not
    // the joined stances: the labels are SHOE at PyShoe's tuned threshold, and how it splits stances
    // tells that threshold; the joined counts agree for nearly every threshold (with them in the cost
    // the choice left out of 2018-02-09 moved to one scoring 5.6x there: measured, 1280-candidate grid).
    let onset_off = |c: usize, t: usize| {
        let l = labelled_raw[t].max(1) as f64;
        (results[c][t].raw_runs.max(1) as f64 / l).ln().abs()
    };
    // Each trial counts twice in the ratio term, as recorded and with a wait before and after (a user
    // stands still before walking off and after stopping; the still windows then outnumber the walk's).
    let cost = |c: usize, keep: &dyn Fn(usize) -> bool| {
        let v: Vec<f64> = (0..all.len())
            .filter(|&t| keep(t))
            .flat_map(|t| [ratio(c, t).ln(), waited_ratio(c, t).ln()])
            .collect();
        let w: Vec<f64> = (0..all.len())
            .filter(|&t| keep(t) && all[t].session != "2018-02-09")
            .map(|t| onset_off(c, t))
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
            + w.iter().sum::<f64>() / w.len().max(1) as f64
    };
    let best_on = |keep: &dyn Fn(usize) -> bool| {
        (0..grid.len())
            .min_by(|&a, &b| cost(a, keep).total_cmp(&cost(b, keep)))
            .expect("a grid")
    };
    let mut sessions: Vec<String> = all.iter().map(|t| t.session.clone()).collect();
    sessions.dedup();
    println!(
        "PyShoe Vicon trials: leave-one-session-out cross-validation over {} candidate settings ({} tracks in {elapsed:.1} s)",
        grid.len(),
        2 * grid.len() * all.len()
    );
    println!("| trial | held-out choice | ours PyShoe-aligned m | ours least-squares m | PyShoe best m | ratio | heading at 0.8 m deg | drift deg/min | drift deg/100 m | stances / labelled | still runs / label runs | Vicon stances | gamma | after a {WAIT_S:.0} s wait: ratio, stances |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut out_ratios = Vec::new();
    let mut out_waited = Vec::new();
    // Out of sample: least-squares ARMSE and its ratio, |stride heading drift| (deg/min).
    let (mut out_ls, mut out_ls_ratio, mut out_drift) = (Vec::new(), Vec::new(), Vec::new());
    // The walks whose footfalls are off the labels, with what the labels do not shape (`label_audit`).
    let mut audits = Vec::new();
    // The trials where PyShoe's alignment falls back to its sample 300 (ours never 0.8 m out).
    let mut fallbacks = Vec::new();
    // Stance onsets within 10 % of the labels, on the walks (2018-02-09 is hand-carried, not a walk).
    let (mut walks, mut onsets_ok, mut raw_ok, mut vicon_ok) = (0, 0, 0, 0);
    let within = |a: usize, b: usize| (a as f64 - b as f64).abs() <= 0.1 * b.max(1) as f64;
    for s in &sessions {
        let c = best_on(&|t| &all[t].session != s);
        for (t, tr) in all.iter().enumerate().filter(|(_, t)| &t.session == s) {
            let r = &results[c][t];
            let rt = ratio(c, t);
            out_ratios.push(rt);
            out_ls.push(r.score.armse_least_squares_m);
            out_ls_ratio.push(r.score.armse_least_squares_m / tr.info.best_error_m);
            if r.drift_deg_per_min.is_finite() {
                out_drift.push(r.drift_deg_per_min.abs());
            }
            out_waited.push(waited_ratio(c, t));
            if r.score.fell_back {
                fallbacks.push(format!(
                    "  {}: ours is never {ALIGN_DIST_M} m from its start, so PyShoe's alignment falls back to its \
                     sample {FALLBACK_INDEX}; by then ours had moved {:.1e} m and Vicon's {:.1e} m, so the turn it \
                     applies ({:+.0} deg) is the direction of noise (least squares: ratio {:.2}; \
                     `examples/heading_drift` gives the range over every turn)",
                    tr.info.trial,
                    r.align_disp_m.0,
                    r.align_disp_m.1,
                    r.score.yaw_rad.to_degrees(),
                    r.score.armse_least_squares_m / tr.info.best_error_m
                ));
            }
            if tr.session != "2018-02-09" {
                walks += 1;
                onsets_ok += usize::from(within(r.onsets, labelled[t]));
                raw_ok += usize::from(within(r.onsets, labelled_raw[t]));
                vicon_ok += usize::from(within(r.onsets, vicon[t]));
                if !within(r.onsets, labelled[t]) {
                    audits.push((t, trials::label_audit(&tr.data, &r.footfalls)));
                }
            }
            println!(
                "| {} | {} | {:.4} | {:.4} | {:.3} | {:.2} | {:+.2} | {:+.1} | {:+.1} | {} / {} | {} / {} | {} | {:.2e} | {:.2}, {} |",
                tr.info.trial,
                grid[c].label(),
                r.score.armse_m,
                r.score.armse_least_squares_m,
                tr.info.best_error_m,
                rt,
                r.heading_at_align_deg,
                r.drift_deg_per_min,
                r.drift_deg_per_100m,
                r.onsets,
                labelled[t],
                r.raw_runs,
                labelled_raw[t],
                vicon[t],
                r.gamma,
                waited_ratio(c, t),
                r.waited_onsets
            );
        }
    }
    let worst = out_ratios.iter().cloned().fold(0.0, f64::max);
    let med = median(&mut out_ratios.clone());
    println!(
        "out of sample: median ratio {med:.2}, worst {worst:.2} (goal: median <= 0.95, worst <= 2.0); \
         least squares: median {:.4} m, median ratio {:.2}; median |heading drift| {:.1} deg/min; \
         after a {WAIT_S:.0} s wait before and after: median {:.2}, worst {:.2}; \
         stance onsets within 10 % of the labelled stances on {onsets_ok} of {walks} walking trials \
         (of the raw label runs: {raw_ok}; of the Vicon stances: {vicon_ok})",
        median(&mut out_ls),
        median(&mut out_ls_ratio),
        median(&mut out_drift),
        median(&mut out_waited.clone()),
        out_waited.iter().cloned().fold(0.0, f64::max)
    );
    for f in &fallbacks {
        println!("{f}");
    }
    for (t, a) in &audits {
        let span = |v: &mut dyn Iterator<Item = f64>| {
            let v: Vec<f64> = v.collect();
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            if v.is_empty() {
                "-".to_string()
            } else {
                format!("{lo:.3}-{hi:.3}")
            }
        };
        println!(
            "  {}: {} footfalls for {} labelled stances; the {} footfalls without a label start {} s after the one before \
             (median stride {:.3} s), the shoe's Vicon speed in them down to {} m/s ({:.3} m/s in the footfalls both have){}",
            all[*t].info.trial,
            a.footfalls,
            a.labelled,
            a.unlabelled.len(),
            span(&mut a.unlabelled.iter().filter_map(|u| u.after_s)),
            a.stride_s,
            span(&mut a.unlabelled.iter().map(|u| u.lowest_speed_mps)),
            a.agreed_speed_mps,
            if a.missed.is_empty() {
                String::new()
            } else {
                format!(
                    "; {} labelled stances without a footfall (Vicon speed down to {} m/s)",
                    a.missed.len(),
                    span(&mut a.missed.iter().map(|u| u.lowest_speed_mps))
                )
            },
        );
    }
    let all_c = best_on(&|_| true);
    let d = TrackOptions::default();
    let code = Candidate {
        quantile: d.adaptive.quantile,
        margin_decades: d.adaptive.margin_decades,
        window_s: d.adaptive.window_s,
        motion_decades: d.adaptive.motion_decades,
        min_still_s: d.min_still_s,
        min_gap_s: d.min_gap_s,
        zero_velocity_mps: d.noise.zero_velocity_mps,
        acc_noise: d.noise.acc_mps2_per_sqrt_hz,
        align_samples: d.align_samples,
        gyro_bias_from_rest: d.gyro_bias_from_rest,
        yaw_rate_hold_rad_s: d.yaw_rate_hold_rad_s,
        zupt_leaves_yaw: d.zupt_leaves_yaw,
        zupt_leaves_yaw_bias: d.zupt_leaves_yaw_bias,
        coning: d.coning,
        gyr_saturation: d.gyr_saturation,
        pivot_lever_m: d.noise.pivot_lever_m,
    };
    println!(
        "choice on all 16: {}; the code's defaults: {} ({})",
        grid[all_c].label(),
        code.label(),
        if grid[all_c] == code {
            "the same"
        } else {
            "DIFFERENT: update the defaults"
        }
    );
    if let Some(ci) = grid.iter().position(|c| *c == code) {
        let mut r: Vec<f64> = (0..all.len()).map(|t| ratio(ci, t)).collect();
        let w = r.iter().cloned().fold(0.0, f64::max);
        let ls: Vec<f64> = (0..all.len())
            .map(|t| results[ci][t].score.armse_least_squares_m)
            .collect();
        let py: Vec<f64> = (0..all.len())
            .map(|t| results[ci][t].score.armse_m)
            .collect();
        let walks_ok = (0..all.len())
            .filter(|&t| all[t].session != "2018-02-09")
            .filter(|&t| within(results[ci][t].onsets, labelled[t]))
            .count();
        let wr: Vec<f64> = (0..all.len()).map(|t| waited_ratio(ci, t)).collect();
        println!(
            "code defaults in sample: median ratio {:.2}, worst {w:.2}; after a {WAIT_S:.0} s wait median {:.2}, worst {:.2}; \
             median ARMSE {:.4} m PyShoe-aligned, {:.4} m least squares; \
             stance onsets within 10 % of the labelled stances on {walks_ok} of {walks} walking trials",
            median(&mut r),
            median(&mut wr.clone()),
            wr.iter().cloned().fold(0.0, f64::max),
            median(&mut py.clone()),
            median(&mut ls.clone())
        );
    }
    // x-io's closed loops with the code defaults, the gyro read as x-io's formats declare (point samples,
    // as `imu-lab track` and the page read them), and with heuristic drift elimination added.
    let xio_defaults = TrackOptions::default()
        .declared_by(Some(GyroStamp::Instant))
        .with_full_scale(Format::XioNgimu.gyro_full_scale_rad_s());
    for (name, xio_m) in trials::XIO_LOOPS {
        let rec = trials::xio_walk(name).expect("x-io fixture");
        let t = track(&rec, None, &xio_defaults, &mut Silent).expect("a track");
        let hde = TrackOptions {
            drift_elimination: Some(Default::default()),
            ..xio_defaults
        };
        let th = track(&rec, None, &hde, &mut Silent).expect("a track");
        let end = t.position_m.last().expect("samples") - t.position_m[0];
        println!(
            "x-io {name}: end point {:.3} m from the start (x-io {xio_m} m; {:.3} m with drift elimination), {} stances, {}",
            end.norm(),
            th.summary.end_to_start_m,
            t.summary.stance_periods,
            t.summary
                .threshold
                .as_ref()
                .map_or(String::new(), |c| c.reason.clone())
        );
    }
    // x-io's CalInertialAndMag walks (calibrated magnetometer): the straight line's lateral deviation
    // from its best straight line, the climbs, with the magnetometer off (the default) and on, and with
    // heuristic drift elimination (off by default).
    println!("| x-io walk | magnetometer / drift elimination | end point m | climb m | lateral RMS m | lateral max m | heading updates |");
    println!("|---|---|---:|---:|---:|---:|---|");
    for name in [
        "straightLine_CalInertialAndMag.csv",
        "stairsAndCorridor_CalInertialAndMag.csv",
        "spiralStairs_CalInertialAndMag.csv",
    ] {
        let rec = trials::xio_cal_walk(name).expect("x-io fixture");
        for (mag, hde) in [(false, false), (true, false), (false, true)] {
            let o = TrackOptions {
                magnetometer: Some(mag),
                drift_elimination: hde.then(Default::default),
                ..xio_defaults
            };
            let t = track(&rec, None, &o, &mut Silent).expect("a track");
            let (rms, max) = heading::lateral_deviation(&t.position_m);
            println!(
                "| {name} | {} | {:.3} | {:.3} | {rms:.3} | {max:.3} | {} |",
                match (mag, hde) {
                    (true, _) => "magnetometer on",
                    (_, true) => "drift elimination on",
                    _ => "off",
                },
                t.summary.end_to_start_m,
                t.summary.climb_m,
                match (mag, t.summary.drift_elimination) {
                    (true, _) => t.summary.heading.to_string(),
                    (_, Some(c)) => c.to_string(),
                    _ => "-".to_string(),
                }
            );
        }
    }
}
