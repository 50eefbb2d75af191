//! Heading from the calibrated magnetometer, one update per stance, taken only where the field is clean.
//! The thesis calibrates the magnetometer (5.1.2) so that the board knows where it points; zero-velocity
//! updates leave heading (yaw) unobservable, so without it a foot-mounted track's heading drifts freely.
//!
//! Indoors the field is disturbed near steel, so each stance's field is judged before it is used:
//! 1. its norm within `norm_tolerance` of the reference's (the field at the start, where the heading is
//!    defined) and its dip within `dip_tolerance_rad`;
//! 2. steady over the stance (the world-frame heading's scatter over the stance at most
//!    `steadiness_rad`: a foot standing still in a clean field sees one heading);
//! 3. its innovation passing a chi-square gate (1 degree of freedom) against the filter's own heading
//!    uncertainty plus the measurement's.
//!
//! The bounds come from a physical argument, not from tuning: a disturbance vector d turns the horizontal
//! field by up to |d| / B_h = |d| / (B cos dip). For that to stay within the measurement's own sigma
//! (5 deg = 0.087 rad) at the dips of the recordings (about 67 deg: London, Toronto), |d| <= 0.087 x 0.39 B,
//! about 3.4 % of B. A d along the field changes the norm by |d|, one across it the dip by |d| / B rad:
//! hence 3 % on the norm and 2 deg (0.035 rad) on the dip. A d across the horizontal field and horizontal
//! changes neither to first order; the steadiness and the gate are there for that one (it moves as the
//! walker passes the steel, and it disagrees with the heading the filter carries).

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// The Earth field as seen at the start: its heading, norm and dip in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagReference {
    /// Heading of the horizontal field component, rad, counter-clockwise from world x.
    pub heading_rad: f64,
    /// |m|, uT.
    pub norm_ut: f64,
    /// Dip: angle of the field below the horizontal, rad.
    pub dip_rad: f64,
}

impl MagReference {
    /// The reference from a body-frame field `mag_ut` seen with attitude `q` (body -> world).
    pub fn from_body(q: &UnitQuaternion<f64>, mag_ut: &Vector3<f64>) -> Option<Self> {
        Self::from_world(&(q * mag_ut))
    }

    /// The reference from a world-frame field `m` (uT).
    pub fn from_world(m: &Vector3<f64>) -> Option<Self> {
        let h = m.x.hypot(m.y);
        if m.norm().is_nan() || m.norm() <= 0.0 || h < 1e-9 {
            return None;
        }
        Some(MagReference {
            heading_rad: m.y.atan2(m.x),
            norm_ut: m.norm(),
            dip_rad: (-m.z).atan2(h),
        })
    }
}

/// The gate's bounds (see the module doc for the argument behind the defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MagGate {
    /// Largest relative difference of the stance's field norm from the reference's.
    pub norm_tolerance: f64,
    /// Largest difference of the stance's dip from the reference's, rad.
    pub dip_tolerance_rad: f64,
    /// Largest scatter (standard deviation) of the world-frame heading over the stance, rad.
    pub steadiness_rad: f64,
    /// Chi-square gate on the normalised innovation y^2 / S (1 degree of freedom; 6.63: 99 %).
    pub chi2_gate: f64,
    /// Fewest samples a stance needs to be judged.
    pub min_samples: usize,
}

impl Default for MagGate {
    fn default() -> Self {
        MagGate {
            norm_tolerance: 0.03,
            dip_tolerance_rad: 2.0_f64.to_radians(),
            steadiness_rad: 5.0_f64.to_radians(),
            chi2_gate: 6.63,
            min_samples: 10,
        }
    }
}

/// How many stances gave a heading update and why the others did not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MagCounts {
    /// Heading updates applied (one per stance).
    pub taken: usize,
    /// Stances refused: field norm off the reference's, dip off, heading unsteady over the stance,
    /// innovation beyond the chi-square gate, too short to judge.
    pub norm_off: usize,
    pub dip_off: usize,
    pub unsteady: usize,
    pub gated: usize,
    pub too_short: usize,
}

impl MagCounts {
    /// Stances refused for any reason.
    pub fn refused(&self) -> usize {
        self.norm_off + self.dip_off + self.unsteady + self.gated + self.too_short
    }
}

impl std::fmt::Display for MagCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} magnetometer heading updates (one per stance), {} stances refused ({} field norm off, {} dip off, {} heading unsteady, {} beyond the chi-square gate, {} too short)",
            self.taken,
            self.refused(),
            self.norm_off,
            self.dip_off,
            self.unsteady,
            self.gated,
            self.too_short
        )
    }
}

/// The verdict on one stance's field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Clean: its mean world-frame heading, rad.
    Clean {
        heading_rad: f64,
    },
    NormOff,
    DipOff,
    Unsteady,
    TooShort,
}

/// The world-frame field over one stance, summed as it comes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StanceField {
    sum: Vector3<f64>,
    sum_norm: f64,
    sum_norm2: f64,
    sum_dir: nalgebra::Vector2<f64>,
    n: usize,
}

impl StanceField {
    /// Adds one sample: the body-frame field `mag_ut` (uT) seen with attitude `q` (body -> world).
    pub fn add(&mut self, q: &UnitQuaternion<f64>, mag_ut: &Vector3<f64>) {
        let m = q * mag_ut;
        if !m.iter().all(|v| v.is_finite()) {
            return;
        }
        let h = m.xy().norm();
        self.sum += m;
        self.sum_norm += m.norm();
        self.sum_norm2 += m.norm_squared();
        if h > 0.0 {
            self.sum_dir += m.xy() / h;
        }
        self.n += 1;
    }

    /// Samples added.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The stance's field judged against `reference` with `gate`'s bounds (all but the chi-square gate,
    /// which needs the filter's uncertainty).
    pub fn judge(&self, reference: &MagReference, gate: &MagGate) -> Verdict {
        if self.n < gate.min_samples.max(2) {
            return Verdict::TooShort;
        }
        let n = self.n as f64;
        let Some(mean) = MagReference::from_world(&(self.sum / n)) else {
            return Verdict::NormOff;
        };
        let norm = self.sum_norm / n;
        if (norm - reference.norm_ut).abs() > gate.norm_tolerance * reference.norm_ut {
            return Verdict::NormOff;
        }
        if (mean.dip_rad - reference.dip_rad).abs() > gate.dip_tolerance_rad {
            return Verdict::DipOff;
        }
        // Circular scatter of the headings: R = |mean unit vector|, sigma = sqrt(-2 ln R).
        let r = (self.sum_dir.norm() / n).clamp(1e-12, 1.0);
        let scatter = (-2.0 * r.ln()).max(0.0).sqrt();
        let norm_sd = (self.sum_norm2 / n - norm * norm).max(0.0).sqrt();
        if scatter > gate.steadiness_rad || norm_sd > gate.norm_tolerance * reference.norm_ut {
            return Verdict::Unsteady;
        }
        Verdict::Clean {
            heading_rad: mean.heading_rad,
        }
    }
}

/// The heading innovation reference - measured, wrapped to [-pi, pi), rad.
pub fn innovation(reference_rad: f64, measured_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (reference_rad - measured_rad + PI).rem_euclid(TAU) - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(heading: f64, dip: f64, norm: f64) -> Vector3<f64> {
        norm * Vector3::new(
            dip.cos() * heading.cos(),
            dip.cos() * heading.sin(),
            -dip.sin(),
        )
    }

    /// A clean stance gives its heading; a field 5 % stronger, one dipping 3 deg more, and one whose
    /// heading swings by 20 deg over the stance are refused, each for its own reason.
    #[test]
    fn judges_a_stance_field() {
        let (dip, norm) = (67f64.to_radians(), 49.0);
        let reference = MagReference::from_world(&field(0.3, dip, norm)).unwrap();
        assert!((reference.dip_rad - dip).abs() < 1e-12 && (reference.norm_ut - norm).abs() < 1e-9);
        let gate = MagGate::default();
        let q = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
        let judge = |f: &dyn Fn(usize) -> Vector3<f64>| {
            let mut s = StanceField::default();
            for k in 0..40 {
                s.add(&q, &(q.inverse() * f(k)));
            }
            s.judge(&reference, &gate)
        };
        match judge(&|_| field(0.5, dip, norm)) {
            Verdict::Clean { heading_rad } => assert!((heading_rad - 0.5).abs() < 1e-9),
            v => panic!("{v:?}"),
        }
        assert_eq!(judge(&|_| field(0.5, dip, 1.05 * norm)), Verdict::NormOff);
        assert_eq!(
            judge(&|_| field(0.5, dip + 3f64.to_radians(), norm)),
            Verdict::DipOff
        );
        assert_eq!(
            judge(&|k| field(0.5 + (k as f64 / 40.0 - 0.5) * 0.7, dip, norm)),
            Verdict::Unsteady
        );
        let mut short = StanceField::default();
        short.add(&q, &field(0.5, dip, norm));
        assert_eq!(short.judge(&reference, &gate), Verdict::TooShort);
        assert!((innovation(3.1, -3.1) - (6.2 - std::f64::consts::TAU)).abs() < 1e-12);
    }
}
