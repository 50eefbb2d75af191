//! Why the detected stance onsets differ from PyShoe's labelled ones, trial by trial: each labelled
//! stance (a run of `zv_shoe_opt`) is matched with the detected still runs that overlap it, and the
//! counts say how they differ: split (one labelled stance, several detected runs: how long the moving
//! gaps between them are), missed (no detected run: how low the statistic got in it against gamma),
//! merged (one detected run over several labelled ones) and spurious (a detected run over no label).
//! The labels' own short runs and short gaps (flicker) are counted too.
//!
//! `cargo run --release -p imu-core --example stance_diagnostics [-- TRIAL ...|xio|gap|audit|motion]` (track defaults; `DUMP=dir`
//! also writes `dir/TRIAL.csv`: t_s, the statistic, detected and labelled flags).

#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

use imu_core::navigation::position::TrackOptions;
use imu_core::navigation::stance_detector::{detect_stance_adaptive, still_runs, test_statistic};
use std::ops::Range;

fn overlaps(a: &Range<usize>, b: &Range<usize>) -> bool {
    a.start < b.end && b.start < a.end
}

/// x-io's closed loops (no labels): the still runs with the gaps between them, before and after joining
/// runs closer than `min_gap_s`, and the onset-to-onset period.
fn xio(opts: &imu_core::navigation::stance_detector::StanceOptions) -> Result<(), String> {
    for (name, _) in trials::XIO_LOOPS {
        let rec = trials::xio_walk(name)?;
        let acc = rec.acc().map_err(|e| e.to_string())?;
        let gyr = rec.gyr().map_err(|e| e.to_string())?;
        for gap in [0.0, opts.min_gap_s] {
            let o = imu_core::navigation::stance_detector::StanceOptions {
                min_gap_s: gap,
                ..*opts
            };
            let (still, _) = detect_stance_adaptive(acc, gyr, &rec.t_s, &o);
            let runs = still_runs(&still);
            let ts = &rec.t_s;
            let mut gaps: Vec<f64> = runs
                .windows(2)
                .map(|w| ts[w[1].start] - ts[w[0].end - 1])
                .collect();
            let mut per: Vec<f64> = runs
                .windows(2)
                .map(|w| ts[w[1].start] - ts[w[0].start])
                .collect();
            gaps.sort_by(f64::total_cmp);
            per.sort_by(f64::total_cmp);
            println!(
                "x-io {name}, min gap {gap:.2} s: {} still runs over {:.1} s; median onset-to-onset {:.3} s; shortest gaps {:?}",
                runs.len(),
                ts[ts.len() - 1] - ts[0],
                per.get(per.len() / 2).copied().unwrap_or(f64::NAN),
                gaps.iter().take(12).map(|g| (g * 1e3).round() / 1e3).collect::<Vec<_>>()
            );
        }
    }
    Ok(())
}

/// `gap`: each trial's ratio to PyShoe's best (PyShoe's scoring) with the track defaults but `min_gap_s`
/// 0, 0.1, 0.2 and 0.3 s: what filling the short gaps with zero-velocity updates does to the track.
fn gap_effect() -> Result<(), String> {
    use imu_core::navigation::position::track;
    use imu_core::navigation::pyshoe_score::score;
    let gaps = [0.0, 0.1, 0.2, 0.3];
    println!("| trial | ratio at min gap 0 / 0.1 / 0.2 / 0.3 s | stances |");
    for t in trials::load_all()? {
        let mut ratios = Vec::new();
        let mut stances = Vec::new();
        for g in gaps {
            let o = TrackOptions {
                min_gap_s: g,
                ..TrackOptions::default()
            };
            let tr = track(&t.data.recording, None, &o, &mut imu_core::Silent)
                .map_err(|e| e.to_string())?;
            ratios.push(score(&tr.position_m, &t.data.vicon_m).armse_m / t.info.best_error_m);
            stances.push(tr.summary.stance_periods);
        }
        println!(
            "| {} | {} | {:?} |",
            t.info.trial,
            ratios
                .iter()
                .map(|r| format!("{r:.2}"))
                .collect::<Vec<_>>()
                .join(" / "),
            stances
        );
    }
    Ok(())
}

/// `audit`: on each walk, the footfalls (`stance_detector::footfalls`, track defaults) against PyShoe's
/// labelled stances (runs of `zv_shoe_opt` joined the same way), and for each one the other side lacks,
/// the two independent witnesses: how low the shoe's Vicon speed gets in it (against the median over
/// the footfalls both agree on) and how long after the footfall before it it starts (against the
/// median stride, onset to onset).
fn label_audit(opts: &imu_core::navigation::stance_detector::StanceOptions) -> Result<(), String> {
    use imu_core::navigation::stance_detector::detect_stances;
    for t in trials::load_all()? {
        if t.session == "2018-02-09" {
            continue; // hand-carried, not a walk
        }
        let rec = &t.data.recording;
        let acc = rec.acc().map_err(|e| e.to_string())?;
        let gyr = rec.gyr().map_err(|e| e.to_string())?;
        let feet = detect_stances(acc, gyr, &rec.t_s, opts).stances;
        let a = trials::label_audit(&t.data, &feet);
        println!(
            "{}: {} footfalls, {} labelled stances; median stride {:.3} s; median lowest Vicon speed in the footfalls both have {:.3} m/s",
            t.info.trial, a.footfalls, a.labelled, a.stride_s, a.agreed_speed_mps
        );
        for u in &a.unlabelled {
            println!(
                "  footfall without a label at {:.2} s ({:.3} s long): lowest Vicon speed {:.3} m/s, {}",
                u.t_s,
                u.len_s,
                u.lowest_speed_mps,
                u.after_s
                    .map_or("the first".into(), |s| format!("{s:.3} s after the footfall before"))
            );
        }
        for u in &a.missed {
            println!(
                "  labelled stance without a footfall at {:.2} s ({:.3} s long): lowest Vicon speed {:.3} m/s",
                u.t_s, u.len_s, u.lowest_speed_mps
            );
        }
    }
    Ok(())
}

/// `motion`: how far below the recording's strongest motion (the 99th percentile of the 2 s window
/// peaks of T) the windows peak, in decades: the windows wholly inside a labelled stance (a foot at
/// rest) against the windows of the walk (those with a labelled and an unlabelled sample), which
/// `AdaptiveThresholdOptions::motion_decades` (2) must tell apart.
fn motion_windows(
    opts: &imu_core::navigation::stance_detector::StanceOptions,
) -> Result<(), String> {
    use imu_core::navigation::adaptive_threshold::{running_max, strongest_motion};
    let (mut rest_hi, mut walk_lo) = (f64::NEG_INFINITY, f64::INFINITY);
    for t in trials::load_all()? {
        if t.session == "2018-02-09" {
            continue; // hand-carried: its labels are still nearly throughout
        }
        let rec = &t.data.recording;
        let acc = rec.acc().map_err(|e| e.to_string())?;
        let gyr = rec.gyr().map_err(|e| e.to_string())?;
        let stat = test_statistic(acc, gyr, opts);
        let half = 200; // 2 s at 200 Hz
        let peaks = running_max(&stat, half);
        let labelled: Vec<usize> = {
            let mut c = vec![0usize; t.data.zv.len() + 1];
            for (k, &z) in t.data.zv.iter().enumerate() {
                c[k + 1] = c[k] + usize::from(z);
            }
            c
        };
        let n = stat.len();
        let strongest = strongest_motion(&peaks).ok_or("a statistic with no finite value")?;
        let (mut rest, mut walk) = (Vec::new(), Vec::new());
        for k in (half..n.saturating_sub(half)).step_by(20) {
            let still = labelled[k + half + 1] - labelled[k - half];
            let rel = (peaks[k] / strongest).log10();
            if still == 2 * half + 1 {
                rest.push(rel);
            } else if still > 0 {
                walk.push(rel);
            }
        }
        walk.sort_by(f64::total_cmp);
        let hi = rest.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let lo = walk.get(walk.len() / 20).copied().unwrap_or(f64::NAN);
        rest_hi = rest_hi.max(hi);
        walk_lo = walk_lo.min(lo);
        println!(
            "{}: {} windows at rest peak at most {hi:.2} decades from the strongest motion; the walk's (5th percentile) {lo:.2}",
            t.info.trial,
            rest.len()
        );
    }
    println!("over the walks: at rest at most {rest_hi:.2}, the walk's at least {walk_lo:.2} (5th percentile)");
    Ok(())
}

fn main() -> Result<(), String> {
    let only: Vec<String> = std::env::args().skip(1).collect();
    let opts = TrackOptions::default().stance();
    if only.iter().any(|a| a == "xio") {
        return xio(&opts);
    }
    if only.iter().any(|a| a == "gap") {
        return gap_effect();
    }
    if only.iter().any(|a| a == "audit") {
        return label_audit(&opts);
    }
    if only.iter().any(|a| a == "motion") {
        return motion_windows(&opts);
    }
    for t in trials::load_all()? {
        if !only.is_empty() && !only.contains(&t.info.trial) {
            continue;
        }
        let rec = &t.data.recording;
        let acc = rec.acc().map_err(|e| e.to_string())?;
        let gyr = rec.gyr().map_err(|e| e.to_string())?;
        let stat = test_statistic(acc, gyr, &opts);
        let (still, choice) = detect_stance_adaptive(acc, gyr, &rec.t_s, &opts);
        if let Ok(dir) = std::env::var("DUMP") {
            // t_s, T, detected still, labelled still: for plotting.
            let mut csv = String::from("t_s,stat,still,zv\n");
            for k in 0..stat.len() {
                csv.push_str(&format!(
                    "{},{:.4e},{},{}\n",
                    rec.t_s[k],
                    stat[k],
                    u8::from(still[k]),
                    u8::from(t.data.zv[k])
                ));
            }
            let path = format!("{dir}/{}.csv", t.info.trial);
            std::fs::write(&path, csv).map_err(|e| format!("{path}: {e}"))?;
        }
        let det = still_runs(&still);
        let lab = still_runs(&t.data.zv);
        let ts = &rec.t_s;
        let dur = |r: &Range<usize>| ts[r.end.min(ts.len() - 1)] - ts[r.start];
        let gaps = |runs: &[Range<usize>]| -> Vec<f64> {
            runs.windows(2)
                .map(|w| ts[w[1].start] - ts[w[0].end - 1])
                .collect()
        };
        let (mut split, mut missed, mut merged, mut spurious) = (0, 0, 0, 0);
        let mut split_gaps = Vec::new();
        let mut missed_min = Vec::new();
        for l in &lab {
            let hit: Vec<&Range<usize>> = det.iter().filter(|d| overlaps(d, l)).collect();
            if hit.is_empty() {
                missed += 1;
                let m = stat[l.clone()]
                    .iter()
                    .cloned()
                    .fold(f64::INFINITY, f64::min);
                missed_min.push((ts[l.start], dur(l), m));
            } else if hit.len() > 1 {
                split += hit.len() - 1;
                for w in hit.windows(2) {
                    split_gaps.push(ts[w[1].start] - ts[w[0].end - 1]);
                }
            }
        }
        let mut spurious_at = Vec::new();
        for d in &det {
            let n = lab.iter().filter(|l| overlaps(d, l)).count();
            if n == 0 {
                spurious += 1;
                spurious_at.push((ts[d.start], dur(d)));
            } else if n > 1 {
                merged += n - 1;
            }
        }
        let lg = gaps(&lab);
        let dg = gaps(&det);
        let short = |v: &[f64], s: f64| v.iter().filter(|&&g| g < s).count();
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|g| format!("{g:.3}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        println!(
            "{}: detected {} labelled {} (gamma {:.2e}); split +{split}, spurious +{spurious}, missed -{missed}, merged -{merged}",
            t.info.trial,
            det.len(),
            lab.len(),
            choice.gamma
        );
        println!(
            "  labels: runs < 0.05 s: {}, gaps < 0.2 s: {} (shortest gaps {}); detected gaps < 0.2 s: {} (shortest {})",
            lab.iter().filter(|r| dur(r) < 0.05).count(),
            short(&lg, 0.2),
            fmt(&{
                let mut g = lg.clone();
                g.sort_by(f64::total_cmp);
                g.truncate(5);
                g
            }),
            short(&dg, 0.2),
            fmt(&{
                let mut g = dg.clone();
                g.sort_by(f64::total_cmp);
                g.truncate(8);
                g
            })
        );
        if !split_gaps.is_empty() {
            println!("  split gaps (s): {}", fmt(&split_gaps));
        }
        for (at, d) in &spurious_at {
            println!("  spurious run at {at:.2} s, {d:.3} s long");
        }
        for (at, d, m) in &missed_min {
            println!(
                "  missed label at {at:.2} s, {d:.3} s long: lowest T {m:.2e} ({:.2} decade above gamma)",
                (m / choice.gamma).log10()
            );
        }
        // Label and detected run length and stride (onset-to-onset) medians.
        let med = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        let period = |runs: &[Range<usize>]| {
            med(runs
                .windows(2)
                .map(|w| ts[w[1].start] - ts[w[0].start])
                .collect())
        };
        println!(
            "  median run: labels {:.3} s, detected {:.3} s; median onset-to-onset: labels {:.3} s, detected {:.3} s",
            med(lab.iter().map(dur).collect()),
            med(det.iter().map(dur).collect()),
            period(&lab),
            period(&det)
        );
    }
    Ok(())
}
