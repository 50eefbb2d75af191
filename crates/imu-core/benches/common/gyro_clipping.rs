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
