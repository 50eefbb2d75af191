//! Ground truth a file carries beside its samples (PyShoe's Vicon positions): the data as the importers
//! read it. How a track is scored against it is navigation's (`navigation::ground_truth`), which depends
//! on this, not the other way round.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Whose truth it is, which fixes how a track is scored against it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TruthSource {
    /// PyShoe (Wagstaff et al. 2020) Vicon positions, in PyShoe's reflected frame (`pyshoe_score`).
    PyShoeVicon,
}

impl TruthSource {
    /// The name of the source, for the user.
    pub fn name(self) -> &'static str {
        match self {
            TruthSource::PyShoeVicon => "PyShoe Vicon",
        }
    }

    /// How the headline figure is computed, for the user.
    pub fn metric(self) -> &'static str {
        match self {
            TruthSource::PyShoeVicon => {
                "PyShoe's ARMSE (its one-point alignment 0.8 m from the start, 2-D)"
            }
        }
    }
}

/// Truth positions, one per sample of the recording they came with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    pub source: TruthSource,
    /// Position of the sensor at each sample, in the source's own frame, m.
    pub position_m: Vec<[f64; 3]>,
}

impl GroundTruth {
    /// PyShoe Vicon truth from its positions (PyShoe's frame, m).
    pub fn pyshoe(vicon_m: &[Vector3<f64>]) -> Self {
        GroundTruth {
            source: TruthSource::PyShoeVicon,
            position_m: vicon_m.iter().map(|p| [p.x, p.y, p.z]).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.position_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position_m.is_empty()
    }
}
