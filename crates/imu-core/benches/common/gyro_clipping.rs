//! Where a gyro clips, for the examples that look into PyShoe's short strides (`stride_length`,
//! `heading_drift`).

/// Where the trials' gyro clips (its 3DM-GX3's y axis flattens at about -9.1 rad/s in the fast walks): runs
/// of four or more samples on one axis above 7.5 rad/s, each within 0.06 rad/s of the next. Each run is
/// (axis, first, last), `last` the run's last sample whose successor is also on the plateau.
pub fn clipped_runs(gyr: &[nalgebra::Vector3<f64>]) -> Vec<(usize, usize, usize)> {
    let mut runs = Vec::new();
    for ax in 0..3 {
        let flat = |k: usize| gyr[k][ax].abs() > 7.5 && (gyr[k + 1][ax] - gyr[k][ax]).abs() < 0.06;
        let mut i = 0;
        while i + 1 < gyr.len() {
            if !flat(i) {
                i += 1;
                continue;
            }
            let mut j = i;
            while j + 1 < gyr.len() && flat(j) {
                j += 1;
            }
            if j - i + 1 >= 4 {
                runs.push((ax, i, j));
            }
            i = j + 1;
        }
    }
    runs
}

/// A ceiling an axis hits again and again: per axis and sign, the samples within `band` (a fraction) of
/// that side's extreme over the recording, as runs (axis, first, last inclusive), kept only where that side
/// has at least `min_runs` of them (a saturated sensor piles stride after stride at one level; a genuine
/// peak is reached once).
pub fn ceiling_runs(
    gyr: &[nalgebra::Vector3<f64>],
    band: f64,
    min_runs: usize,
) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    for ax in 0..3 {
        for sign in [1.0, -1.0] {
            let m = gyr.iter().map(|w| sign * w[ax]).fold(f64::MIN, f64::max);
            if m <= 0.0 {
                continue;
            }
            let on = |k: usize| sign * gyr[k][ax] >= m * (1.0 - band);
            let mut runs = Vec::new();
            let mut i = 0;
            while i < gyr.len() {
                if !on(i) {
                    i += 1;
                    continue;
                }
                let mut j = i;
                while j + 1 < gyr.len() && on(j + 1) {
                    j += 1;
                }
                runs.push((ax, i, j));
                i = j + 1;
            }
            if runs.len() >= min_runs {
                out.extend(runs);
            }
        }
    }
    out
}
