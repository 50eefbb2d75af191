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

/// The samples on a ceiling the axis hits again and again (the track's own rule,
/// `GyrCeiling::detect`: per axis and sign, within `band` of that side's extreme where that side has at
/// least `min_runs` such runs), as runs (axis, first, last inclusive).
pub fn ceiling_runs(
    gyr: &[nalgebra::Vector3<f64>],
    band: f64,
    min_runs: usize,
) -> Vec<(usize, usize, usize)> {
    let Some(c) = imu_core::navigation::gyro_saturation::GyrCeiling::detect(gyr, band, min_runs)
    else {
        return Vec::new();
    };
    let mut runs = Vec::new();
    for ax in 0..3 {
        let mut start = None;
        for (k, w) in gyr.iter().enumerate() {
            match (c.saturated(w)[ax], start) {
                (true, None) => start = Some(k),
                (false, Some(i)) => {
                    runs.push((ax, i, k - 1));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(i) = start {
            runs.push((ax, i, gyr.len() - 1));
        }
    }
    runs
}
