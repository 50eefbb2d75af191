//! Ground truth a file carries beside its samples (PyShoe's Vicon positions), and a track compared with it
//! the way that truth's source scores its own tracks. Not in the thesis, which had no tracking system to
//! compare with (its 6.6 judges position by eye).
//!
//! The headline is the source's own figure (for PyShoe: `pyshoe_score`, one-point alignment at 0.8 m,
//! 2-D ARMSE); least squares over every sample is given beside it, labelled, because it is kinder.

pub use crate::io::truth::{GroundTruth, TruthSource};
use crate::navigation::pyshoe_score::{self, PyShoeScore};
use nalgebra::Vector3;
use thiserror::Error;

/// Why a track cannot be compared with the truth.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TruthError {
    #[error("the track has {track} positions but the file's ground truth has {truth}: track the whole imported file again (a trimmed or appended recording no longer matches its truth)")]
    Length { track: usize, truth: usize },
    #[error("the track is empty: compute it first")]
    Empty,
}

/// A track scored against ground truth, with both drawn in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthComparison {
    pub source: TruthSource,
    /// The source's own score (the headline), m.
    pub armse_m: f64,
    /// The same, rounded as the source prints it, m.
    pub armse_rounded_m: f64,
    /// ARMSE after the least-squares alignment (rotation about z and translation), m: kinder, beside.
    pub armse_least_squares_m: f64,
    /// The sample the source's alignment used.
    pub align_index: usize,
    /// The track after the source's alignment, right-handed, z up, m.
    pub track_m: Vec<Vector3<f64>>,
    /// The truth in the same right-handed frame, m.
    pub truth_m: Vec<Vector3<f64>>,
}

impl TruthComparison {
    /// One line for the user: the headline and, labelled, the kinder figure.
    pub fn sentence(&self) -> String {
        format!(
            "against the file's {} truth: {} {:.3} m; least-squares alignment (kinder, every sample) {:.3} m",
            self.source.name(),
            self.source.metric(),
            self.armse_m,
            self.armse_least_squares_m
        )
    }
}

/// Scoring lives here, beside the scores it uses; the type itself is the importers' (`io::truth`).
impl GroundTruth {
    /// Scores `track_m` (right-handed, z up, one position per sample of the recording) as the source
    /// scores, and returns both in one right-handed frame for plotting.
    pub fn compare(&self, track_m: &[Vector3<f64>]) -> Result<TruthComparison, TruthError> {
        if track_m.is_empty() {
            return Err(TruthError::Empty);
        }
        if track_m.len() != self.position_m.len() {
            return Err(TruthError::Length {
                track: track_m.len(),
                truth: self.position_m.len(),
            });
        }
        let truth: Vec<Vector3<f64>> = self.position_m.iter().map(|&p| p.into()).collect();
        match self.source {
            TruthSource::PyShoeVicon => {
                // The estimate as PyShoe aligns it (in its reflected frame), then both reflected back
                // (y -> -y is its own inverse) so that the plot is right-handed.
                let (s, aligned): (PyShoeScore, _) = pyshoe_score::score_and_align(track_m, &truth);
                Ok(TruthComparison {
                    source: self.source,
                    armse_m: s.armse_m,
                    armse_rounded_m: s.armse_rounded_m,
                    armse_least_squares_m: s.armse_least_squares_m,
                    align_index: s.align_index,
                    track_m: pyshoe_score::to_pyshoe_frame(&aligned),
                    truth_m: pyshoe_score::to_pyshoe_frame(&truth),
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// A walk of truth in PyShoe's frame; the track is the truth reflected into a right-handed frame,
    /// turned by 1.2 rad and shifted, plus a 0.05 m offset in x after 1000 samples.
    fn walk() -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let truth: Vec<Vector3<f64>> = (0..2000)
            .map(|k| {
                let t = k as f64 * 0.005;
                Vector3::new(1.5 * t, (0.7 * t).sin(), 0.0)
            })
            .collect();
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.2);
        let track = truth
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let q = Vector3::new(p.x, -p.y, p.z);
                let err = if k >= 1000 { 0.05 } else { 0.0 };
                rot * (q + Vector3::new(err, 0.0, 0.0)) + Vector3::new(2.0, 3.0, 0.0)
            })
            .collect();
        (truth, track)
    }

    #[test]
    fn scores_as_pyshoe_and_draws_both_in_one_frame() {
        let (truth, track) = walk();
        let gt = GroundTruth::pyshoe(&truth);
        let c = gt.compare(&track).unwrap();
        // Half the samples are off by 0.05 m in one horizontal axis: PyShoe's per-sample error is
        // sqrt(dx^2 / 2), so the ARMSE is 0.5 * 0.05 / sqrt(2) once aligned on a sample before the offset.
        let expected = 0.5 * 0.05 / 2f64.sqrt();
        assert!(c.align_index < 1000, "{}", c.align_index);
        assert!((c.armse_m - expected).abs() < 1e-9, "{}", c.armse_m);
        assert!(c.armse_least_squares_m <= c.armse_m + 1e-12);
        // In the plot frame the aligned track lies on the reflected truth where there is no error.
        for k in [0, 500, 999] {
            assert!((c.track_m[k] - c.truth_m[k]).norm() < 1e-9, "{k}");
            assert!((c.truth_m[k].y + truth[k].y).abs() < 1e-12);
        }
        assert!(c.sentence().contains("PyShoe's ARMSE"), "{}", c.sentence());
        assert!(c.sentence().contains("least-squares"), "{}", c.sentence());
    }

    #[test]
    fn a_track_of_another_length_is_refused_with_a_sentence() {
        let (truth, track) = walk();
        let gt = GroundTruth::pyshoe(&truth);
        let e = gt.compare(&track[..1500]).unwrap_err();
        assert_eq!(
            e,
            TruthError::Length {
                track: 1500,
                truth: 2000
            }
        );
        assert!(e
            .to_string()
            .contains("track the whole imported file again"));
        assert_eq!(gt.compare(&[]).unwrap_err(), TruthError::Empty);
    }
}
