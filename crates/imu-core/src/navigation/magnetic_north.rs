//! Magnetic north in the track's frame, so that a track can be drawn north-up (issue 19, item 2).
//!
//! The filter's world frame is levelled at the start with zero yaw: its x axis is wherever the board
//! pointed. The calibrated magnetometer's field at the start (`mag_heading::MagReference`, the thesis's
//! 5.1.2 calibration is what makes it a direction) gives magnetic north in that frame: the direction of
//! the field's horizontal component. Turning the track about the vertical by 90 deg minus that
//! direction puts north along +y (x east, y north, z up). Declination is not applied: it is magnetic
//! north, not true north.
//!
//! The start's field may itself be disturbed (a steel desk), and nothing at the start tells. A later
//! stance, a stride or more away, whose field agrees with it in norm and dip and passes the filter's gate
//! (a heading update taken, `MagCounts::taken`) does: a disturbance seldom gives the same field at two
//! places. So north counts as known only when at least one such later stance confirmed it.

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use crate::navigation::mag_heading::MagReference;

/// Magnetic north as the start's field gives it, in the track's world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MagneticNorth {
    /// Direction of magnetic north (the start's horizontal field), rad, counter-clockwise from the
    /// track's x axis.
    pub heading_rad: f64,
    /// |B| at the start, uT.
    pub norm_ut: f64,
    /// Dip of the field below the horizontal at the start, rad.
    pub dip_rad: f64,
    /// Heading updates taken at stances after the start's (each a field that agreed with the start's).
    pub confirmed_by: usize,
}

impl MagneticNorth {
    /// North from the start's reference field and the number of later stances that agreed with it.
    pub fn new(reference: &MagReference, confirmed_by: usize) -> Self {
        MagneticNorth {
            heading_rad: reference.heading_rad,
            norm_ut: reference.norm_ut,
            dip_rad: reference.dip_rad,
            confirmed_by,
        }
    }

    /// Whether a later stance's field agreed with the start's (see the module doc).
    pub fn is_confirmed(&self) -> bool {
        self.confirmed_by > 0
    }

    /// The turn about the vertical that maps the track's frame to x east, y (magnetic) north, z up.
    pub fn north_up(&self) -> Rotation3<f64> {
        Rotation3::from_axis_angle(
            &Vector3::z_axis(),
            std::f64::consts::FRAC_PI_2 - self.heading_rad,
        )
    }

    /// `v` (positions, velocities: any world-frame vectors) turned north-up.
    pub fn rotate(&self, v: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        let r = self.north_up();
        v.iter().map(|p| r * p).collect()
    }

    /// The track's x axis as a compass bearing, deg clockwise from magnetic north in 0..360.
    pub fn x_bearing_deg(&self) -> f64 {
        self.heading_rad.to_degrees().rem_euclid(360.0)
    }

    /// One sentence for the summary: where north is and how far it can be trusted.
    pub fn sentence(&self) -> String {
        let field = format!(
            "the start's field {:.1} uT, dip {:.1} deg",
            self.norm_ut,
            self.dip_rad.to_degrees()
        );
        if self.is_confirmed() {
            format!(
                "magnetic north: the track's x axis points at a bearing of {:.0} deg (clockwise from magnetic north; {field}; {} later stance{} agreed with it; declination not applied)",
                self.x_bearing_deg(),
                self.confirmed_by,
                if self.confirmed_by == 1 { "" } else { "s" }
            )
        } else {
            format!(
                "magnetic north unknown: no later stance's field agreed with the start's ({field}), which may be disturbed; the track cannot be drawn north-up"
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field pointing 30 deg counter-clockwise from the track's x axis: north-up turns that direction
    /// onto +y, and the x axis then lies 30 deg clockwise of north, the compass bearing the summary gives.
    #[test]
    fn north_up_turns_the_field_onto_plus_y() {
        let dip = 60f64.to_radians();
        let h = 30f64.to_radians();
        let world = 50.0 * Vector3::new(dip.cos() * h.cos(), dip.cos() * h.sin(), -dip.sin());
        let reference = MagReference::from_world(&world).unwrap();
        let north = MagneticNorth::new(&reference, 3);
        let turned = north.rotate(&[world, Vector3::x()]);
        assert!(
            turned[0].x.abs() < 1e-9 && turned[0].y > 0.0,
            "{}",
            turned[0]
        );
        // Bearing = atan2(east, north) of the turned x axis.
        let bearing = turned[1].x.atan2(turned[1].y).to_degrees();
        assert!((bearing - 30.0).abs() < 1e-9, "{bearing}");
        assert!((north.x_bearing_deg() - 30.0).abs() < 1e-9);
        let west = MagneticNorth::new(
            &MagReference::from_world(&Vector3::new(0.0, -20.0, -40.0)).unwrap(),
            1,
        );
        assert!(
            (west.x_bearing_deg() - 270.0).abs() < 1e-9,
            "{}",
            west.x_bearing_deg()
        );
        assert!(north.is_confirmed());
        assert!(north.sentence().contains("3 later stances agreed"));
        let unconfirmed = MagneticNorth::new(&reference, 0);
        assert!(!unconfirmed.is_confirmed());
        assert!(unconfirmed.sentence().contains("cannot be drawn north-up"));
    }
}
