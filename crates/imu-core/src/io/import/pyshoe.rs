//! PyShoe (University of Toronto) Vicon trial CSV: `t_s, acc_*_mps2, gyr_*_radps, vicon_*_m, zv_shoe_opt`.
//!
//! Already SI (s, m/s^2, rad/s, m), so no conversion; the Vicon ground-truth positions and the optimal
//! zero-velocity labels are kept beside the recording. The IMU (MicroStrain 3DM-GX3-25) is mounted with body z
//! pointing down, so at rest acc_z reads about -9.8 m/s^2: the specific force points up, along -z.

use super::{number, vec3, ImportError, Table};
use crate::io::recording::{Recording, Sample};
use nalgebra::Vector3;

const FORMAT: &str = "PyShoe";
const HEADER: [&str; 11] = [
    "t_s",
    "acc_x_mps2",
    "acc_y_mps2",
    "acc_z_mps2",
    "gyr_x_radps",
    "gyr_y_radps",
    "gyr_z_radps",
    "vicon_x_m",
    "vicon_y_m",
    "vicon_z_m",
    "zv_shoe_opt",
];

/// One PyShoe trial.
#[derive(Debug, Clone, PartialEq)]
pub struct PyShoeTrial {
    /// acc m/s^2, gyr rad/s; time as in the file (s).
    pub recording: Recording,
    /// Vicon position of the shoe at each sample, m.
    pub vicon_m: Vec<Vector3<f64>>,
    /// PyShoe's optimal zero-velocity (stance) label at each sample.
    pub zv: Vec<bool>,
}

/// True when a header line is PyShoe's.
pub fn looks_like(first_line: &str) -> bool {
    let l = first_line.to_ascii_lowercase();
    l.starts_with("t_s,acc_x_mps2") || (l.starts_with("t_s,") && l.contains("vicon_x_m"))
}

/// Reads a PyShoe trial CSV.
pub fn read(text: &str) -> Result<PyShoeTrial, ImportError> {
    let mut table = Table::open(FORMAT, text, &HEADER)?;
    let header = table.header.clone();
    let mut recording = Recording::with_columns(true, true, false, false);
    let mut vicon_m = Vec::new();
    let mut zv = Vec::new();
    while let Some((line, row)) = table.next_row(HEADER.len())? {
        let t = number(FORMAT, line, "t_s", &row[0])?;
        let acc = vec3(FORMAT, line, &header, row, 1)?;
        let gyr = vec3(FORMAT, line, &header, row, 4)?;
        let vicon = vec3(FORMAT, line, &header, row, 7)?;
        let label = number(FORMAT, line, "zv_shoe_opt", &row[10])?;
        if !super::time_advances(FORMAT, line, &recording, t)? {
            continue; // a repeated timestamp: keep the first row
        }
        super::push_sample(FORMAT, &mut recording, Sample::inertial(t, acc, gyr))?;
        vicon_m.push(vicon);
        zv.push(label >= 0.5);
    }
    if recording.is_empty() {
        return Err(ImportError::NoSamples { format: FORMAT });
    }
    Ok(PyShoeTrial {
        recording,
        vicon_m,
        zv,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_small_trial() {
        let text = "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps,vicon_x_m,vicon_y_m,vicon_z_m,zv_shoe_opt\n\
                    0.005,-2.79,0.63,-9.39,-0.0037,0.0099,0.0072,0.0047,0.08,0.12,1\n\
                    0.010,-2.69,0.63,-9.38,0.0087,0.0185,-0.0039,0.0048,0.08,0.12,0\n";
        let t = read(text).unwrap();
        assert_eq!(t.recording.len(), 2);
        assert_eq!(t.zv, vec![true, false]);
        assert_eq!(t.recording.acc.as_ref().unwrap()[1].z, -9.38);
        assert_eq!(t.vicon_m[0], Vector3::new(0.0047, 0.08, 0.12));
        let e = read("t_s,acc_x_mps2\n1,2\n").unwrap_err();
        assert!(matches!(e, ImportError::Header { .. }), "{e:?}");
        let short = format!("{}\n0.1,1,2\n", HEADER.join(","));
        assert!(matches!(
            read(&short),
            Err(ImportError::FieldCount {
                line: 2,
                found: 3,
                expected: 11,
                ..
            })
        ));
    }
}
