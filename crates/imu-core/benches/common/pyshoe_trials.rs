//! The 16 PyShoe Vicon trials of `tests/fixtures/pyshoe-vicon` (gzip-compressed CSV) and PyShoe's per-trial
//! optimised results (`trials.json`), for the cross-validation bench and the tests; and x-io's two closed
//! NGIMU loops (`tests/fixtures/xio-gait`), which the same bench and examples check beside them.

use imu_core::io::import::pyshoe::{self, PyShoeTrial};
use std::io::Read;

/// PyShoe's per-trial optimised result (`trials.json`, other fields not needed here): thresholds tuned on
/// that trial's own ground truth.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct TrialInfo {
    pub trial: String,
    /// PyShoe's lowest ARMSE over its detectors and thresholds, m.
    pub best_error_m: f64,
}

/// One trial with its PyShoe result; `session` is the date prefix (yyyy-mm-dd).
pub struct Trial {
    pub info: TrialInfo,
    pub session: String,
    pub data: PyShoeTrial,
}

pub fn fixture_dir() -> String {
    format!(
        "{}/../../tests/fixtures/pyshoe-vicon",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Reads one gzip-compressed trial.
pub fn read_trial(name: &str) -> Result<PyShoeTrial, String> {
    let path = format!("{}/{name}.csv.gz", fixture_dir());
    let file = std::fs::File::open(&path).map_err(|e| format!("{path}: {e}"))?;
    let mut text = String::new();
    flate2::read::GzDecoder::new(file)
        .read_to_string(&mut text)
        .map_err(|e| format!("{path}: not a readable gzip CSV: {e}"))?;
    pyshoe::read(&text).map_err(|e| format!("{path}: {e}"))
}

/// Every trial listed in `trials.json`, in its order.
pub fn load_all() -> Result<Vec<Trial>, String> {
    let path = format!("{}/trials.json", fixture_dir());
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    let infos: Vec<TrialInfo> = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    infos
        .into_iter()
        .map(|info| {
            let data = read_trial(&info.trial)?;
            let session = info.trial.get(..10).unwrap_or(&info.trial).to_string();
            Ok(Trial {
                info,
                session,
                data,
            })
        })
        .collect()
}

/// Still flags from the Vicon track itself (an independent count of the stances, not PyShoe's SHOE
/// labels): the shoe's speed over +-20 ms (central difference of `vicon_m`, m, at `t_s`, s) below
/// `max_speed_mps` (0.2 m/s: a swinging foot moves at 1-5 m/s). Vicon dropouts only add moving samples.
pub fn vicon_still(
    t_s: &[f64],
    vicon_m: &[nalgebra::Vector3<f64>],
    max_speed_mps: f64,
) -> Vec<bool> {
    vicon_speed(t_s, vicon_m)
        .into_iter()
        .map(|v| v < max_speed_mps)
        .collect()
}

/// The shoe's Vicon speed at each sample, m/s: central difference of `vicon_m` over +-4 samples
/// (+-20 ms); infinite where the times do not increase.
pub fn vicon_speed(t_s: &[f64], vicon_m: &[nalgebra::Vector3<f64>]) -> Vec<f64> {
    let n = t_s.len().min(vicon_m.len());
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(4), (k + 4).min(n - 1));
            let dt = t_s[b] - t_s[a];
            if dt > 0.0 {
                (vicon_m[b] - vicon_m[a]).norm() / dt
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// x-io's closed-loop walk `name` (`short_walk.csv` or `long_walk.csv`), with x-io's published end-to-start
/// distance for it, m.
pub const XIO_LOOPS: [(&str, f64); 2] = [("short_walk.csv", 0.082), ("long_walk.csv", 0.421)];

/// Reads x-io's NGIMU walk `name` from `tests/fixtures/xio-gait`.
pub fn xio_walk(name: &str) -> Result<imu_core::Recording, String> {
    let path = format!(
        "{}/../../tests/fixtures/xio-gait/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    Ok(imu_core::io::import::xio::read_ngimu(&text)
        .map_err(|e| format!("{path}: {e}"))?
        .recording)
}

/// Reads x-io's CalInertialAndMag walk `name` from `tests/fixtures/xio-gait` (x-io's own calibration
/// applied, magnetometer included).
pub fn xio_cal_walk(name: &str) -> Result<imu_core::Recording, String> {
    let path = format!(
        "{}/../../tests/fixtures/xio-gait/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    Ok(imu_core::io::import::xio::read_cal_inertial_and_mag(&text)
        .map_err(|e| format!("{path}: {e}"))?
        .recording)
}

/// One stance that one side has and the other lacks (`label_audit`).
pub struct Unmatched {
    /// Start, s of `t_s`, and length, s (printed by `examples/stance_diagnostics`, not the bench).
    #[allow(dead_code)]
    pub t_s: f64,
    #[allow(dead_code)]
    pub len_s: f64,
    /// The lowest Vicon speed of the shoe in it, m/s.
    pub lowest_speed_mps: f64,
    /// From the start of the footfall before to its start, s (`None` for the first).
    pub after_s: Option<f64>,
}

/// The footfalls of a trial against PyShoe's labelled stances (runs of `zv_shoe_opt` joined across
/// `MIN_SWING_S`), with the two witnesses the labels do not shape: the shoe's Vicon speed and the stride.
pub struct LabelAudit {
    pub footfalls: usize,
    pub labelled: usize,
    /// Median onset-to-onset time of the footfalls, s.
    pub stride_s: f64,
    /// Median lowest Vicon speed in the footfalls that overlap a labelled stance, m/s.
    pub agreed_speed_mps: f64,
    /// Footfalls over no labelled stance.
    pub unlabelled: Vec<Unmatched>,
    /// Labelled stances over no footfall.
    pub missed: Vec<Unmatched>,
}

fn overlaps(a: &std::ops::Range<usize>, b: &std::ops::Range<usize>) -> bool {
    a.start < b.end && b.start < a.end
}

fn median_of(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

pub fn label_audit(trial: &PyShoeTrial, feet: &[std::ops::Range<usize>]) -> LabelAudit {
    use imu_core::navigation::stance_detector::{stance_periods, MIN_SWING_S};
    let ts = &trial.recording.t_s;
    let labels = stance_periods(&trial.zv, ts, MIN_SWING_S);
    let speed = vicon_speed(ts, &trial.vicon_m);
    let lowest = |r: &std::ops::Range<usize>| {
        speed[r.start.min(speed.len())..r.end.min(speed.len())]
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    };
    let unmatched = |r: &std::ops::Range<usize>, after_s: Option<f64>| Unmatched {
        t_s: ts[r.start],
        len_s: ts[r.end - 1] - ts[r.start],
        lowest_speed_mps: lowest(r),
        after_s,
    };
    LabelAudit {
        footfalls: feet.len(),
        labelled: labels.len(),
        stride_s: median_of(
            feet.windows(2)
                .map(|w| ts[w[1].start] - ts[w[0].start])
                .collect(),
        ),
        agreed_speed_mps: median_of(
            feet.iter()
                .filter(|f| labels.iter().any(|l| overlaps(f, l)))
                .map(lowest)
                .collect(),
        ),
        unlabelled: feet
            .iter()
            .enumerate()
            .filter(|(_, f)| !labels.iter().any(|l| overlaps(f, l)))
            .map(|(i, f)| unmatched(f, i.checked_sub(1).map(|p| ts[f.start] - ts[feet[p].start])))
            .collect(),
        missed: labels
            .iter()
            .filter(|l| !feet.iter().any(|f| overlaps(f, l)))
            .map(|l| unmatched(l, None))
            .collect(),
    }
}

/// The trial with a wait of `wait_s` before and after the walk: the samples of its first labelled still
/// run before, of its last after (less 50 ms at each end, so the foot stands as it does where the walk
/// starts and ends), played back and forth, at the trial's median sample interval. A labelled stance is
/// not quite still (its mean rate is 0.03-3.6 deg/s on these trials, the foot settling), and played for
/// 20 s that would be a turn the accelerometer never sees: the rate played is the run's own minus its
/// mean, plus the mean rate of the trial's quietest second (the gyro bias as well as it can be had).
/// Returns the recording and the range of the walk's own samples in it (the Vicon track is that
/// range's; score the track's samples there).
pub fn with_wait(
    trial: &PyShoeTrial,
    wait_s: f64,
) -> (imu_core::Recording, std::ops::Range<usize>) {
    let r = &trial.recording;
    let n = r.len();
    let (acc, gyr) = (r.acc().expect("acc"), r.gyr().expect("gyr"));
    let dt = r.median_dt_s().expect("a trial of two samples or more");
    let runs = imu_core::navigation::stance_detector::still_runs(&trial.zv);
    let played = |r: std::ops::Range<usize>| {
        let trim = ((0.05 / dt) as usize).min(r.len() / 4);
        let (s0, len) = (r.start + trim, (r.len() - 2 * trim).max(1));
        move |k: usize| {
            let p = k % (2 * len);
            s0 + if p < len { p } else { 2 * len - 1 - p }
        }
    };
    let before = played(runs.first().cloned().unwrap_or(0..1));
    let after = played(runs.last().cloned().unwrap_or(n - 1..n));
    let mean = |r: std::ops::Range<usize>| {
        let len = r.len().max(1) as f64;
        r.map(|k| gyr[k]).sum::<nalgebra::Vector3<f64>>() / len
    };
    let second = ((1.0 / dt).round() as usize).clamp(1, n);
    let quietest = (0..=n - second)
        .step_by((second / 4).max(1))
        .min_by(|&a, &b| {
            let rms = |s: usize| (s..s + second).map(|k| gyr[k].norm_squared()).sum::<f64>();
            rms(a).total_cmp(&rms(b))
        })
        .unwrap_or(0);
    let bias = mean(quietest..quietest + second);
    let offset = |r: Option<&std::ops::Range<usize>>| {
        r.map_or(nalgebra::Vector3::zeros(), |r| bias - mean(r.clone()))
    };
    let (off_before, off_after) = (offset(runs.first()), offset(runs.last()));
    let m = (wait_s / dt).round() as usize;
    let mut out = imu_core::Recording::with_columns(true, true, false, false);
    let (mut a, mut g) = (Vec::new(), Vec::new());
    let zero = nalgebra::Vector3::zeros();
    let src = (0..m)
        .map(|k| (before(k), off_before))
        .chain((0..n).map(|k| (k, zero)))
        .chain((0..m).map(|k| (after(k), off_after)));
    for (i, (k, off)) in src.enumerate() {
        out.t_s.push(i as f64 * dt);
        a.push(acc[k]);
        g.push(gyr[k] + off);
    }
    out.acc = Some(a);
    out.gyr = Some(g);
    (out, m..m + n)
}
