//! Zero-velocity-aided inertial navigation: a 15-state error-state Kalman filter, as in OpenShoe
//! (Nilsson et al. 2012) and PyShoe (Wagstaff et al. 2020), the correction algorithm the thesis's ch. 7
//! asks for.
//!
//! Nominal state: attitude q (body -> world), velocity v (m/s), position p (m), accelerometer bias b_a
//! (m/s^2), gyrometer bias b_g (rad/s), propagated by `strapdown::propagate`. Error state (15):
//! dx = [dp (m), dv (m/s), dtheta (rad, world frame: q_true = Exp(dtheta) q), db_a (m/s^2), db_g (rad/s)].
//! Its covariance P is propagated with the linearised dynamics (Phi = I + F dt) and corrected by
//! pseudo-measurements while the stance detector says "still":
//! - zero velocity: 0 = v + n_v;
//! - zero angular rate: w_m = b_g + n_w (observes the gyro bias);
//! - heading from the calibrated magnetometer where the field is clean (norm and dip close to their values
//!   at the start). Without it heading (yaw) and the vertical gyro bias are unobservable: zero-velocity
//!   updates only bound velocity, tilt and the horizontal gyro-bias components, so yaw drifts freely.
//!
//! The generic `ekf.rs` (5.3.3) works on dense dynamic matrices; this filter is fixed-size and exploits
//! the sparsity of Phi and H (unit rows), so it runs well over 1000 times faster than real time.

pub use crate::io::gyro_stamp::GyroStamp;
use crate::navigation::drift_elimination::{straighten, DriftElimination, HdeVerdict};
pub use crate::navigation::drift_elimination::{HdeCounts, HdeOptions};
pub use crate::navigation::error_state::Cov15;
use crate::navigation::error_state::{
    phi_left_rows, rows, transpose15, HRow, History, StepRecord, UpdateRecord, BA, BG, M3, MAX_M,
    P, TH, V,
};
use crate::navigation::gyro_saturation::GyrSaturation;
use crate::navigation::level_floor::{LevelFloor, LevelFloorOptions};
pub use crate::navigation::mag_heading::MagReference;
use crate::navigation::mag_heading::{self, MagCounts, MagGate, StanceField, Verdict};
use crate::navigation::rts_smoother;
use crate::navigation::strapdown::{self, NavState};
use nalgebra::{SVector, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Noise figures of the filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EskfNoise {
    /// Accelerometer white noise density (velocity random walk), m/s^2/sqrt(Hz).
    pub acc_mps2_per_sqrt_hz: f64,
    /// Gyrometer white noise density (angle random walk), rad/s/sqrt(Hz).
    pub gyr_rad_s_per_sqrt_hz: f64,
    /// Accelerometer bias random walk, m/s^3/sqrt(Hz).
    pub acc_bias_walk: f64,
    /// Gyrometer bias random walk, rad/s^2/sqrt(Hz).
    pub gyr_bias_walk: f64,
    /// Standard deviation of the zero-velocity pseudo-measurement, m/s.
    pub zero_velocity_mps: f64,
    /// Standard deviation of the zero-angular-rate pseudo-measurement, rad/s.
    pub zero_rate_rad_s: f64,
    /// Lever from the foot's pivot to the IMU, m (one standard deviation per axis; 0: off). A foot in
    /// stance still rolls (heel to flat, flat to toe) about a contact point the IMU is not on, so while it
    /// turns at w the IMU moves at up to |w| r: the zero-velocity update's variance grows by (|w| r)^2 per
    /// axis (`ZuptEskf::update_still`). Not in the thesis or PyShoe (both hold the foot at exactly zero).
    #[serde(default)]
    pub pivot_lever_m: f64,
    /// Standard deviation of a magnetometer heading measurement, rad.
    pub heading_rad: f64,
}

impl Default for EskfNoise {
    /// Defaults tuned on the fixtures; the process noise is loose like PyShoe's (0.5 m/s^2 and 0.5 deg/s per
    /// sample at 200 Hz, i.e. 0.035 m/s^2/sqrt(Hz) and 6e-4 rad/s/sqrt(Hz)) to absorb vibration and
    /// model errors of a foot-mounted IMU, not the sensor's datasheet noise.
    fn default() -> Self {
        EskfNoise {
            acc_mps2_per_sqrt_hz: 0.01,
            gyr_rad_s_per_sqrt_hz: 6.2e-4,
            acc_bias_walk: 1e-4,
            gyr_bias_walk: 1e-5,
            zero_velocity_mps: 0.01,
            zero_rate_rad_s: 0.2,
            pivot_lever_m: 0.0,
            heading_rad: 5.0_f64.to_radians(),
        }
    }
}

/// Filter settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EskfOptions {
    pub noise: EskfNoise,
    /// g, gravity magnitude, m/s^2.
    pub g_mps2: f64,
    /// Apply the zero-angular-rate pseudo-measurement while still.
    pub zero_rate: bool,
    /// Take g as the norm of the mean specific force over the initial still period (absorbs the
    /// accelerometer's scale error along the vertical, which otherwise adds height on every step).
    pub g_from_rest: bool,
    /// Initial standard deviations: attitude (rad), accelerometer bias (m/s^2), gyro bias (rad/s).
    /// (The gyro-bias figure is a floor: `run` raises it to the uncertainty of the initial estimate.)
    pub init_attitude_rad: f64,
    pub init_acc_bias_mps2: f64,
    pub init_gyr_bias_rad_s: f64,
    /// When a stance's magnetometer field is clean enough for a heading update (`mag_heading`).
    #[serde(default)]
    pub mag_gate: MagGate,
    /// Heading hold in stance: the world-frame vertical rate of a planted foot is zero (it rolls and
    /// pitches about horizontal axes, it does not yaw), a pseudo-measurement 0 = [R (w_m - b_g)]_z + n
    /// with this standard deviation, rad/s; it observes the vertical gyro bias, which zero-velocity
    /// updates alone leave free (the heading drift). `None`: off.
    #[serde(default)]
    pub yaw_rate_hold_rad_s: Option<f64>,
    /// Level-floor height constraint at stances (`level_floor.rs`); `None`: off.
    #[serde(default)]
    pub level_floor: Option<LevelFloorOptions>,
    /// Rauch-Tung-Striebel forward-backward smoothing of position and velocity (`rts_smoother.rs`), for
    /// offline tracks; false: forward filter only (as a live track must be).
    #[serde(default)]
    pub smooth: bool,
    /// Initial alignment over at most this many samples of the first still run (PyShoe: 20); 0: the
    /// whole first still run (a longer average levels better when the start really is still).
    #[serde(default)]
    pub align_samples: usize,
    /// Start the gyro bias at the mean rate over the first still run (false: at zero, as PyShoe). With
    /// PyShoe's own labels it cost up to 9x PyShoe's error on its trials (a foot's "still" start rocks,
    /// and that rate is then integrated as a false bias, a heading drift, for the whole walk).
    #[serde(default)]
    pub gyro_bias_from_rest: bool,
    /// Zero-velocity updates leave heading alone: the yaw row of their gain is zeroed (the Joseph form of
    /// that suboptimal gain keeps P consistent: it differs from the optimal update only in P's yaw-yaw
    /// entry, which is not reduced). A stance's velocity error then corrects velocity, tilt and the
    /// biases but never yaw through the yaw-velocity cross-covariance the swing's horizontal acceleration
    /// builds ([f]x dtheta, Eq. of `error_state::phi_vec`): a foot that is not quite still, an
    /// accelerometer error or a lever arm would otherwise turn the track a little at every step.
    /// False: the optimal update (as OpenShoe and PyShoe).
    #[serde(default)]
    pub zupt_leaves_yaw: bool,
    /// Zero-velocity updates leave the gyro bias of the body axis closest to world vertical alone too
    /// (with `zupt_leaves_yaw` the velocity residual that yaw no longer takes would otherwise go to that
    /// bias, which then turns the heading over the next swing).
    #[serde(default)]
    pub zupt_leaves_yaw_bias: bool,
    /// Two-sample coning correction of the attitude step (Savage 1998, for a rate linear over two steps):
    /// phi = w_k dt + (w_{k-1} dt x w_k dt) / 12, each sample taken as its interval's mean rate (as the
    /// filter's end-sample step does). False: phi = w_k dt. Measured on the PyShoe trials (issue 19):
    /// median heading drift 6.77 against 6.88 deg/min, in-sample median ratio 1.08 against 1.07, x-io
    /// loops 49 / 143 mm against 48 / 136: a foot's coning is no cause of its heading drift. (Reading x-io's
    /// gyro as point samples instead, `gyro_stamp`, their loops end 29 / 50 mm; PyShoe's median with its gyro
    /// so read 1.16: each source declares its own.) In the cross-validation (`benches/position_cv.rs`, `CV_CONING=1`)
    /// every fold picks it by a hair but out of sample it scores as without (1.07 / 2.13): off.
    #[serde(default)]
    pub coning: bool,
    /// What a gyro sample stands for, and so the rate of the attitude step over (t_k-1, t_k]:
    /// `IntervalMean` (the sample is the mean rate over the interval ending at t_k, Eq. 6.1's simulation):
    /// w_k; `Instant` (the rate at t_k, a point sample): the mean of the rate's linear interpolant over the
    /// interval, (w_k-1 + w_k) / 2 (trapezoid). The recording's source declares it
    /// (`io::import::Format::gyro_stamp`, `simulation::Scenario::gyro_stamp`); `TrackOptions::gyro_stamp`.
    #[serde(default = "interval_mean")]
    pub gyro_stamp: GyroStamp,
    /// Heuristic drift elimination (`drift_elimination.rs`, Borenstein 2009): straight strides near a
    /// building axis pull heading onto it. `None`: off (the default: wrong where a walk is not along
    /// dominant directions).
    #[serde(default)]
    pub drift_elimination: Option<HdeOptions>,
    /// Saturated gyro samples (`gyro_saturation`): extra attitude uncertainty about each saturated axis.
    /// `None`: off.
    #[serde(default)]
    pub gyr_saturation: Option<GyrSaturation>,
}

fn interval_mean() -> GyroStamp {
    GyroStamp::IntervalMean
}

impl Default for EskfOptions {
    fn default() -> Self {
        EskfOptions {
            noise: EskfNoise::default(),
            g_mps2: strapdown::G_MPS2,
            zero_rate: false,
            g_from_rest: true,
            init_attitude_rad: 0.5_f64.to_radians(),
            init_acc_bias_mps2: 0.02,
            init_gyr_bias_rad_s: 0.05_f64.to_radians(),
            mag_gate: MagGate::default(),
            yaw_rate_hold_rad_s: None,
            level_floor: None,
            smooth: false,
            align_samples: 0,
            gyro_bias_from_rest: false,
            zupt_leaves_yaw: false,
            zupt_leaves_yaw_bias: false,
            coning: false,
            gyro_stamp: GyroStamp::IntervalMean,
            drift_elimination: None,
            gyr_saturation: None,
        }
    }
}

/// The error-state filter.
#[derive(Debug, Clone, PartialEq)]
pub struct ZuptEskf {
    pub nav: NavState,
    /// b_a, m/s^2.
    pub bias_a: Vector3<f64>,
    /// b_g, rad/s.
    pub bias_g: Vector3<f64>,
    /// Error-state covariance P.
    pub p: Cov15,
    pub opts: EskfOptions,
    /// Magnetic reference, when a magnetometer is used for heading.
    pub mag_ref: Option<MagReference>,
    /// Last world-frame specific force, m/s^2 (for the linearisation).
    f_world: Vector3<f64>,
    /// The last prediction's linearisation (for the smoother): body -> world rotation before the step,
    /// [f_world]x and the step, s.
    pub(crate) last_r: M3,
    pub(crate) last_fs: M3,
    pub(crate) last_dt: f64,
    /// When recording for the smoother: the updates applied since the last prediction.
    pub(crate) record: Option<Vec<UpdateRecord>>,
    /// The last update's correction of the heading (world-frame dtheta_z), rad.
    last_yaw_rad: f64,
    /// The previous step's bias-corrected rate, rad/s (for `coning`).
    prev_w: Option<Vector3<f64>>,
    /// The previous gyro sample as measured, rad/s (for `GyroStamp::Instant`).
    prev_gyr: Option<Vector3<f64>>,
}

/// Columns of `m` in place: m <- Phi m.
#[cfg(test)]
fn phi_left(m: &mut Cov15, r: &nalgebra::Matrix3<f64>, f_skew: &nalgebra::Matrix3<f64>, dt: f64) {
    phi_left_rows(m, &rows(r), &rows(f_skew), dt);
}

/// P <- Phi P Phi^T + Q dt for one prediction step (symmetric result).
pub(crate) fn propagate_cov(p: &mut Cov15, r: &M3, fs: &M3, dt: f64, noise: &EskfNoise) {
    phi_left_rows(p, r, fs, dt);
    transpose15(p.as_mut_slice());
    phi_left_rows(p, r, fs, dt);
    let q = [
        (V, noise.acc_mps2_per_sqrt_hz),
        (TH, noise.gyr_rad_s_per_sqrt_hz),
        (BA, noise.acc_bias_walk),
        (BG, noise.gyr_bias_walk),
    ];
    for (at, s) in q {
        for i in 0..3 {
            p[(at + i, at + i)] += s * s * dt;
        }
    }
}

/// Inverse of a small symmetric positive matrix by Gauss-Jordan with partial pivoting; `None` if singular.
fn invert<const M: usize>(mut a: [[f64; M]; M]) -> Option<[[f64; M]; M]> {
    let mut inv = [[0.0; M]; M];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..M {
        let piv = (c..M).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))?;
        if a[piv][c].is_nan() || a[piv][c].abs() <= 1e-300 {
            return None;
        }
        a.swap(c, piv);
        inv.swap(c, piv);
        let d = 1.0 / a[c][c];
        for j in 0..M {
            a[c][j] *= d;
            inv[c][j] *= d;
        }
        for r in 0..M {
            if r != c {
                let f = a[r][c];
                if f != 0.0 {
                    for j in 0..M {
                        a[r][j] -= f * a[c][j];
                        inv[r][j] -= f * inv[c][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

fn skew(v: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl ZuptEskf {
    /// A filter at rest at the origin with attitude `q0` and initial gyro bias `bias_g0` (rad/s).
    pub fn new(q0: UnitQuaternion<f64>, bias_g0: Vector3<f64>, opts: EskfOptions) -> Self {
        let mut p = Cov15::zeros();
        let set = |p: &mut Cov15, at: usize, s: f64| {
            for i in 0..3 {
                p[(at + i, at + i)] = s * s;
            }
        };
        set(&mut p, P, 1e-5);
        set(&mut p, V, 1e-5);
        set(&mut p, TH, opts.init_attitude_rad);
        set(&mut p, BA, opts.init_acc_bias_mps2);
        set(&mut p, BG, opts.init_gyr_bias_rad_s);
        // Heading is a free choice at the start: no uncertainty about our own definition of it.
        p[(TH + 2, TH + 2)] = 1e-12;
        ZuptEskf {
            nav: NavState::at_rest(q0),
            bias_a: Vector3::zeros(),
            bias_g: bias_g0,
            p,
            opts,
            mag_ref: None,
            f_world: Vector3::new(0.0, 0.0, opts.g_mps2),
            last_r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            last_fs: [[0.0; 3]; 3],
            last_dt: 0.0,
            record: None,
            last_yaw_rad: 0.0,
            prev_w: None,
            prev_gyr: None,
        }
    }

    /// Tells the filter the gyro sample at the start (t_0): with `GyroStamp::Instant` the first step's rate
    /// is then the trapezoid between it and the next sample.
    pub fn start_gyro(&mut self, gyr_rad_s: &Vector3<f64>) {
        self.prev_gyr = Some(*gyr_rad_s);
    }

    /// Prediction over `dt_s` with the raw (calibrated) specific force and rate.
    pub fn predict(&mut self, acc_mps2: &Vector3<f64>, gyr_rad_s: &Vector3<f64>, dt_s: f64) {
        let f = acc_mps2 - self.bias_a;
        let mut w = match (self.opts.gyro_stamp, self.prev_gyr) {
            (GyroStamp::Instant, Some(g0)) => (g0 + gyr_rad_s) * 0.5 - self.bias_g,
            _ => gyr_rad_s - self.bias_g,
        };
        self.prev_gyr = Some(*gyr_rad_s);
        if self.opts.coning {
            let now = w;
            if let Some(w0) = self.prev_w {
                w = now + w0.cross(&now) * (dt_s / 12.0);
            }
            self.prev_w = Some(now);
        }
        let r = *self.nav.q.to_rotation_matrix().matrix();
        self.f_world = strapdown::propagate(&mut self.nav, &f, &w, dt_s, self.opts.g_mps2);
        let fs = skew(&self.f_world);
        self.last_r = rows(&r);
        self.last_fs = rows(&fs);
        self.last_dt = dt_s;
        // P <- Phi P Phi^T + Q dt, with Phi P Phi^T = (Phi (Phi P)^T)^T, symmetric.
        let noise = self.opts.noise;
        propagate_cov(&mut self.p, &self.last_r, &self.last_fs, dt_s, &noise);
        if let Some(sat) = self.opts.gyr_saturation {
            // The rotation a saturated axis did not read, R e_ax (sigma dt), in the world-frame attitude
            // error: a rank-one addition to P's attitude block per saturated axis.
            for (ax, on) in sat.ceiling.saturated(gyr_rad_s).into_iter().enumerate() {
                if on {
                    let u = r.column(ax) * (sat.sigma_rad_s * dt_s);
                    for i in 0..3 {
                        for j in 0..3 {
                            self.p[(TH + i, TH + j)] += u[i] * u[j];
                        }
                    }
                }
            }
        }
    }

    /// Kalman update for a measurement with sparse rows `h` of H: innovation y = H dx + n,
    /// n ~ N(0, diag(var)). Returns false (and changes nothing) when the innovation covariance cannot be
    /// inverted.
    fn update_rows<const M: usize>(
        &mut self,
        h: [HRow; M],
        y: SVector<f64, M>,
        var: SVector<f64, M>,
    ) -> bool {
        self.update_rows_frozen(h, y, var, 0)
    }

    /// `update_rows` with the gain's rows in the bit mask `frozen` zeroed (those states are not corrected),
    /// P by the Joseph form of that gain: (I - K'H) P (I - K'H)^T + K' R K'^T equals the optimal P - K H P
    /// everywhere but between two frozen states, which keep their covariance (K' S = P H^T on every other
    /// row).
    fn update_rows_frozen<const M: usize>(
        &mut self,
        h: [HRow; M],
        y: SVector<f64, M>,
        var: SVector<f64, M>,
        frozen: u16,
    ) -> bool {
        let is_frozen = |i: usize| frozen >> i & 1 == 1;
        let p = self.p.as_mut_slice();
        // P H^T (P symmetric: column i of P is its row i); S = H P H^T + R.
        let mut pht = [[0.0; M]; 15];
        for (i, row) in pht.iter_mut().enumerate() {
            let col = &p[i * 15..i * 15 + 15];
            for (a, ha) in h.iter().enumerate() {
                row[a] = ha.dot(col);
            }
        }
        let mut s = [[0.0; M]; M];
        for (b, hb) in h.iter().enumerate() {
            for a in 0..M {
                let mut v = 0.0;
                for j in 0..hb.n.min(hb.idx.len()) {
                    v += hb.coef[j] * pht[hb.idx[j]][a];
                }
                s[b][a] = v;
            }
            s[b][b] += var[b];
        }
        let Some(s_inv) = invert(s) else {
            return false;
        };
        let mut k = [[0.0; M]; 15];
        let mut dx = SVector::<f64, 15>::zeros();
        for i in 0..15 {
            if is_frozen(i) {
                continue;
            }
            for a in 0..M {
                let mut v = 0.0;
                for b in 0..M {
                    v += pht[i][b] * s_inv[b][a];
                }
                k[i][a] = v;
                dx[i] += v * y[a];
            }
        }
        // P <- P - K H P = P - K (P H^T)^T, symmetric.
        for j in 0..15 {
            for i in j..15 {
                if is_frozen(i) && is_frozen(j) {
                    continue;
                }
                // With a frozen row i the Joseph form's (i, j) entry is P - K_j . (P H^T)_i.
                let (ki, pj) = if is_frozen(i) { (j, i) } else { (i, j) };
                let mut v = 0.0;
                for a in 0..M {
                    v += k[ki][a] * pht[pj][a];
                }
                let new = 0.5 * ((p[j * 15 + i] - v) + (p[i * 15 + j] - v));
                p[j * 15 + i] = new;
                p[i * 15 + j] = new;
            }
        }
        if let Some(rec) = self.record.as_mut() {
            let mut u = UpdateRecord {
                h: [HRow::unit(0); MAX_M],
                m: M.min(MAX_M),
                k: [[0.0; MAX_M]; 15],
                s_inv_y: [0.0; MAX_M],
            };
            for a in 0..u.m {
                u.h[a] = h[a];
                u.s_inv_y[a] = (0..M).map(|b| s_inv[a][b] * y[b]).sum();
                for (uk, kk) in u.k.iter_mut().zip(&k) {
                    uk[a] = kk[a];
                }
            }
            rec.push(u);
        }
        self.inject(&dx);
        self.last_yaw_rad = dx[TH + 2];
        true
    }

    /// `update_rows` for rows that each select one state (`idx`).
    fn update_selected<const M: usize>(
        &mut self,
        idx: [usize; M],
        y: SVector<f64, M>,
        var: SVector<f64, M>,
    ) -> bool {
        self.update_rows(idx.map(HRow::unit), y, var)
    }

    /// Adds the estimated error to the nominal state (the error is then reset to zero).
    fn inject(&mut self, dx: &SVector<f64, 15>) {
        let v3 = |at: usize| Vector3::new(dx[at], dx[at + 1], dx[at + 2]);
        self.nav.p_m += v3(P);
        self.nav.v_mps += v3(V);
        self.nav.q = UnitQuaternion::from_scaled_axis(v3(TH)) * self.nav.q;
        self.bias_a += v3(BA);
        self.bias_g += v3(BG);
    }

    /// Zero-velocity update (and zero angular rate when enabled, with the measured rate `gyr_rad_s`).
    pub fn update_still(&mut self, gyr_rad_s: &Vector3<f64>) -> bool {
        let n = self.opts.noise;
        // A rolling foot moves the IMU at w x r: isotropic, as neither the pivot nor (at the stance's
        // edges, where it matters) the rate's axis is steady; w x r's own covariance, zero along w, cost
        // x-io's long loop 0.19-0.38 m against 0.05 m (issue 19).
        let w = gyr_rad_s - self.bias_g;
        let rolling = w.norm() * n.pivot_lever_m;
        let vv = n.zero_velocity_mps * n.zero_velocity_mps + rolling * rolling;
        let v = self.nav.v_mps;
        let mut frozen = if self.opts.zupt_leaves_yaw {
            1u16 << (TH + 2)
        } else {
            0
        };
        if self.opts.zupt_leaves_yaw_bias {
            // The gyro-bias axis closest to world vertical: its bias turns the heading.
            let r = self.nav.q.to_rotation_matrix();
            let up = r.matrix().row(2);
            let axis = (0..3)
                .max_by(|&a, &b| up[a].abs().total_cmp(&up[b].abs()))
                .unwrap_or(2);
            frozen |= 1u16 << (BG + axis);
        }
        if self.opts.zero_rate {
            let rr = n.zero_rate_rad_s * n.zero_rate_rad_s;
            self.update_rows_frozen(
                [V, V + 1, V + 2, BG, BG + 1, BG + 2].map(HRow::unit),
                SVector::<f64, 6>::from_column_slice(&[-v.x, -v.y, -v.z, w.x, w.y, w.z]),
                SVector::<f64, 6>::from_column_slice(&[vv, vv, vv, rr, rr, rr]),
                frozen,
            )
        } else {
            self.update_rows_frozen(
                [V, V + 1, V + 2].map(HRow::unit),
                SVector::<f64, 3>::new(-v.x, -v.y, -v.z),
                SVector::<f64, 3>::new(vv, vv, vv),
                frozen,
            )
        }
    }

    /// Heading hold in stance (`EskfOptions::yaw_rate_hold_rad_s`): the world-frame vertical rate
    /// [R (w_m - b_g)]_z is zero, H = -R_z. (the third row of R over the gyro-bias states). Returns
    /// whether it was applied.
    pub fn update_yaw_rate(&mut self, gyr_rad_s: &Vector3<f64>) -> bool {
        let Some(sigma) = self.opts.yaw_rate_hold_rad_s else {
            return false;
        };
        let r = self.nav.q.to_rotation_matrix();
        let rz = r.matrix().row(2).transpose();
        let wz = rz.dot(&(gyr_rad_s - self.bias_g));
        self.update_rows(
            [HRow::three([BG, BG + 1, BG + 2], [-rz.x, -rz.y, -rz.z])],
            SVector::<f64, 1>::new(-wz),
            SVector::<f64, 1>::new(sigma * sigma),
        )
    }

    /// Height reset (level floor): z is set to `z_m` (m) without touching the other states, and its
    /// uncertainty to `sigma_m` (m) with no correlation to them. Not a Kalman update on purpose: the false
    /// height comes from model errors the filter cannot see, and a coupled update pushed them into tilt
    /// and accelerometer bias, which cost up to 0.5 m of horizontal error on the x-io walks.
    pub fn reset_height(&mut self, z_m: f64, sigma_m: f64) {
        // Not recorded for the smoother: the reset redefines the height, it is no measurement.
        self.nav.p_m.z = z_m;
        for i in 0..15 {
            self.p[(P + 2, i)] = 0.0;
            self.p[(i, P + 2)] = 0.0;
        }
        self.p[(P + 2, P + 2)] = sigma_m * sigma_m;
    }

    /// Heading update from one stance's clean field (`mag_heading`): its mean world-frame heading
    /// `measured_rad` against the reference's, H selecting the heading error (a turn dtheta_z about world z
    /// turns the world-frame field by dtheta_z). Refused (false, nothing changed) when the normalised
    /// innovation y^2 / S exceeds `mag_gate.chi2_gate`, or without a reference.
    pub fn update_heading(&mut self, measured_rad: f64) -> bool {
        let Some(r) = self.mag_ref else {
            return false;
        };
        let var = self.opts.noise.heading_rad.powi(2);
        self.update_heading_against(
            r.heading_rad,
            measured_rad,
            var,
            self.opts.mag_gate.chi2_gate,
        )
    }

    /// A heading update: `measured_rad` (a world-frame heading computed with the filter's attitude or
    /// track) should read `reference_rad`; variance `var` (rad^2); refused (false) when y^2 / S exceeds
    /// `chi2_gate`. The magnetometer's and the building axes' (`drift_elimination`) updates.
    pub fn update_heading_against(
        &mut self,
        reference_rad: f64,
        measured_rad: f64,
        var: f64,
        chi2_gate: f64,
    ) -> bool {
        let y = mag_heading::innovation(reference_rad, measured_rad);
        let s = self.p[(TH + 2, TH + 2)] + var;
        if !y.is_finite() || y * y > chi2_gate * s {
            return false;
        }
        self.update_selected(
            [TH + 2],
            SVector::<f64, 1>::new(y),
            SVector::<f64, 1>::new(var),
        )
    }

    /// Standard deviation of the heading error, rad.
    pub fn heading_sigma_rad(&self) -> f64 {
        self.p[(TH + 2, TH + 2)].max(0.0).sqrt()
    }
}

/// What the filter produced at every sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EskfTrack {
    /// m, world frame (z up), starting at the origin.
    pub position_m: Vec<Vector3<f64>>,
    /// m/s.
    pub velocity_mps: Vec<Vector3<f64>>,
    /// Body -> world.
    pub orientation: Vec<UnitQuaternion<f64>>,
    /// Final accelerometer bias estimate, m/s^2.
    pub bias_a: Vector3<f64>,
    /// Final gyro bias estimate, rad/s.
    pub bias_g: Vector3<f64>,
    /// Magnetometer heading updates applied (one per clean stance) and the stances refused, by reason.
    pub heading: MagCounts,
    /// The start's field (what the heading updates hold to), when a magnetometer was given.
    pub mag_ref: Option<MagReference>,
    /// Heading updates taken at stances after the one the start's field was read in: each a field that
    /// agreed with the start's elsewhere (`magnetic_north`).
    pub heading_confirmations: usize,
    /// Number of level-floor height updates applied (one per still sample once its floor is known).
    pub height_updates: usize,
    /// Final 1-sigma position uncertainty (root of the trace of the position block), m.
    pub position_sigma_m: f64,
    /// Whether position and velocity are RTS-smoothed (forward-backward) or the forward filter's alone.
    pub smoothed: bool,
    /// Sum of the heading (world-frame yaw) corrections the zero-velocity updates applied, rad (0 with
    /// `zupt_leaves_yaw`): how far the stances alone turned the forward track.
    pub zupt_yaw_rad: f64,
    /// Heuristic drift elimination's strides (all zero when off).
    pub drift_elimination: HdeCounts,
}

/// Runs the filter over a whole recording. `stance[k]` says sample k is still. The initial attitude is
/// levelled from the mean specific force over the first still run (or the first 20 samples), capped at
/// `align_samples`; the initial gyro bias is the mean rate over the first still run when
/// `gyro_bias_from_rest`, else zero.
/// `mag_ut`, when given, is used for heading where clean.
/// `report(k)` is called every 4096 samples with the sample index; returning false stops the run
/// (`None` is then returned).
pub fn run(
    t_s: &[f64],
    acc_mps2: &[Vector3<f64>],
    gyr_rad_s: &[Vector3<f64>],
    mag_ut: Option<&[Vector3<f64>]>,
    stance: &[bool],
    opts: &EskfOptions,
    report: &mut dyn FnMut(usize) -> bool,
) -> Option<EskfTrack> {
    let n = t_s.len().min(acc_mps2.len()).min(gyr_rad_s.len());
    if n == 0 {
        return Some(EskfTrack::default());
    }
    let still_run = initial_window(stance, n);
    let mut init = still_run.clone();
    if opts.align_samples > 0 {
        init.end = init.end.min(init.start + opts.align_samples);
    }
    let len = init.len() as f64;
    let mean_a = acc_mps2[init.clone()].iter().sum::<Vector3<f64>>() / len;
    let still_at_start = stance.first().copied().unwrap_or(false);
    let q0 = strapdown::initial_attitude(&mean_a, 0.0);
    let mut opts = *opts;
    if opts.g_from_rest && still_at_start && mean_a.norm() > 0.5 * opts.g_mps2 {
        opts.g_mps2 = mean_a.norm();
    }
    let mut f = ZuptEskf::new(q0, Vector3::zeros(), opts);
    f.start_gyro(&gyr_rad_s[0]);
    if still_at_start && opts.gyro_bias_from_rest && still_run.len() > 1 {
        // The initial gyro bias is the mean rate over the whole first still run: its uncertainty is the
        // rate's scatter over sqrt(N), tripled because a "still" foot or hand is not perfectly still,
        // and never below the configured floor (bias instability).
        let m = still_run.len() as f64;
        let mean_g = gyr_rad_s[still_run.clone()].iter().sum::<Vector3<f64>>() / m;
        let var = gyr_rad_s[still_run.clone()]
            .iter()
            .map(|w| (w - mean_g).component_mul(&(w - mean_g)))
            .sum::<Vector3<f64>>()
            / (m - 1.0);
        f.bias_g = mean_g;
        for i in 0..3 {
            let s = (3.0 * (var[i] / m).sqrt()).max(opts.init_gyr_bias_rad_s);
            f.p[(BG + i, BG + i)] = s * s;
        }
    }
    if let Some(mag) = mag_ut {
        let mean_m = mag[init.clone()].iter().sum::<Vector3<f64>>() / len;
        f.mag_ref = MagReference::from_body(&q0, &mean_m);
    }
    let mut out = EskfTrack {
        mag_ref: f.mag_ref,
        position_m: Vec::with_capacity(n),
        velocity_mps: Vec::with_capacity(n),
        orientation: Vec::with_capacity(n),
        ..Default::default()
    };
    out.position_m.push(f.nav.p_m);
    out.velocity_mps.push(f.nav.v_mps);
    out.orientation.push(f.nav.q);
    let mut floor = opts
        .level_floor
        .map(|lf| LevelFloor::new(lf, f.nav.p_m.z, still_at_start));
    let mut history = History {
        steps: Vec::with_capacity(if opts.smooth { n } else { 0 }),
        updates: Vec::new(),
    };
    if opts.smooth {
        f.record = Some(Vec::new());
        record_step(&mut history, &mut f);
    }
    let mut field = StanceField::default();
    let mut hde = opts.drift_elimination.map(DriftElimination::new);
    for k in 1..n {
        if k % 4096 == 0 && !report(k) {
            return None;
        }
        let dt = t_s[k] - t_s[k - 1];
        f.predict(&acc_mps2[k], &gyr_rad_s[k], dt);
        let still = stance.get(k).copied().unwrap_or(false);
        // The stance's last sample: the magnetometer's and drift elimination's one judgement per stance.
        let stance_ends = still && !stance.get(k + 1).copied().unwrap_or(false);
        if still {
            if f.update_still(&gyr_rad_s[k]) {
                out.zupt_yaw_rad += f.last_yaw_rad;
            }
            f.update_yaw_rate(&gyr_rad_s[k]);
        }
        if let Some(fl) = floor.as_mut() {
            // Judged on the height after this sample's zero-velocity update: the prediction at a
            // stance's first sample still carries the swing's velocity error (4-9 cm of height after a
            // 4 m/s stride), which that update removes.
            if let Some(z) = fl.step(still, f.nav.p_m.z) {
                f.reset_height(z, fl.opts.sigma_m);
                out.height_updates += 1;
            }
            if still {
                fl.settled(f.nav.p_m.z);
            }
        }
        if let (Some(mag), Some(reference)) = (mag_ut, f.mag_ref) {
            // One heading update per stance, at its last sample, from the field over all of it.
            if still {
                if let Some(m) = mag.get(k) {
                    field.add(&f.nav.q, m);
                }
                if stance_ends && !field.is_empty() {
                    match field.judge(&reference, &opts.mag_gate) {
                        Verdict::Clean { heading_rad } => {
                            if f.update_heading(heading_rad) {
                                out.heading.taken += 1;
                                if k >= still_run.end {
                                    out.heading_confirmations += 1;
                                }
                            } else {
                                out.heading.gated += 1;
                            }
                        }
                        Verdict::NormOff => out.heading.norm_off += 1,
                        Verdict::DipOff => out.heading.dip_off += 1,
                        Verdict::Unsteady => out.heading.unsteady += 1,
                        Verdict::TooShort => out.heading.too_short += 1,
                    }
                    field = StanceField::default();
                }
            }
        }
        if let Some(h) = hde.as_mut() {
            // One judgement per stance, at its last sample, of the stride since the previous one.
            if stance_ends {
                if let HdeVerdict::Along {
                    axis_rad,
                    measured_rad,
                } = h.stance(&f.nav.p_m)
                {
                    let var = h.opts().sigma_rad.powi(2);
                    if f.update_heading_against(axis_rad, measured_rad, var, f64::INFINITY) {
                        h.counts.taken += 1;
                    }
                }
            }
        }
        out.position_m.push(f.nav.p_m);
        out.velocity_mps.push(f.nav.v_mps);
        out.orientation.push(f.nav.q);
        if opts.smooth {
            record_step(&mut history, &mut f);
        }
    }
    if opts.smooth {
        if !report(n) {
            return None;
        }
        out.smoothed = rts_smoother::smooth(
            &history,
            opts.level_floor.is_none(),
            &mut out.position_m,
            &mut out.velocity_mps,
        );
    }
    if let Some(h) = hde {
        out.drift_elimination = h.counts;
        if opts.smooth {
            // Offline, after the RTS pass (which adds its corrections in the forward track's frame): the
            // strides already walked go onto the axes too (`drift_elimination::straighten`).
            out.drift_elimination.straightened = straighten(
                t_s,
                &mut out.position_m,
                &mut out.velocity_mps,
                stance,
                h.opts(),
            );
        }
    }
    out.bias_a = f.bias_a;
    out.bias_g = f.bias_g;
    out.position_sigma_m = (f.p[(0, 0)] + f.p[(1, 1)] + f.p[(2, 2)]).max(0.0).sqrt();
    Some(out)
}

/// Appends the step just finished (its P rows, Phi linearisation and updates) to the smoother's history.
fn record_step(h: &mut History, f: &mut ZuptEskf) {
    let first_update = h.updates.len();
    if let Some(rec) = f.record.as_mut() {
        h.updates.append(rec);
    }
    let mut p_rows = [[0.0; 15]; 6];
    for (i, row) in p_rows.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = f.p[(i, j)];
        }
    }
    h.steps.push(StepRecord {
        p_rows,
        r: f.last_r,
        fs: f.last_fs,
        dt_s: f.last_dt,
        first_update,
        n_updates: h.updates.len() - first_update,
    });
}

/// The samples used for the initial alignment: the whole first still run when the recording starts
/// still (a longer average levels better), else the first 20 samples, as PyShoe does.
pub fn initial_window(stance: &[bool], n: usize) -> std::ops::Range<usize> {
    if stance.first().copied().unwrap_or(false) {
        let end = stance
            .iter()
            .position(|s| !s)
            .unwrap_or(stance.len())
            .min(n);
        0..end.max(1)
    } else {
        0..n.min(20)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigation::strapdown::G_MPS2;

    /// Phi applied by blocks equals the dense I + F dt.
    #[test]
    fn sparse_phi_matches_dense() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let r = *q.to_rotation_matrix().matrix();
        let f = Vector3::new(0.4, -1.2, 9.7);
        let fs = skew(&f);
        let dt = 0.01;
        let mut phi = Cov15::identity();
        phi.fixed_view_mut::<3, 3>(P, V)
            .copy_from(&(nalgebra::Matrix3::identity() * dt));
        phi.fixed_view_mut::<3, 3>(V, TH).copy_from(&(-fs * dt));
        phi.fixed_view_mut::<3, 3>(V, BA).copy_from(&(-r * dt));
        phi.fixed_view_mut::<3, 3>(TH, BG).copy_from(&(-r * dt));
        let m = Cov15::from_fn(|i, j| ((i * 31 + j * 17) % 11) as f64 - 5.0);
        let mut got = m;
        phi_left(&mut got, &r, &fs, dt);
        assert!((got - phi * m).norm() < 1e-12);
    }

    /// `pivot_lever_m`: a foot turning at |w| in stance lets the IMU move at up to |w| r, so the
    /// zero-velocity update's variance is sigma_v^2 + (|w| r)^2: with the velocity's own variance alone in P,
    /// the update keeps v R / (P + R) of the velocity. Still (w = 0), the lever changes nothing.
    #[test]
    fn a_rolling_foot_pulls_the_velocity_less_by_its_pivot_lever() {
        let after = |lever: f64, w: Vector3<f64>| {
            let mut opts = EskfOptions::default();
            opts.noise.pivot_lever_m = lever;
            let mut f = ZuptEskf::new(UnitQuaternion::identity(), Vector3::zeros(), opts);
            f.p = Cov15::identity() * 1e-12;
            for i in 0..3 {
                f.p[(V + i, V + i)] = 0.02f64.powi(2);
            }
            f.nav.v_mps = Vector3::new(0.1, -0.05, 0.02);
            assert!(f.update_still(&w));
            f.nav.v_mps
        };
        let kept = |r: f64| r / (0.02f64.powi(2) + r);
        let sv = EskfNoise::default().zero_velocity_mps;
        let w: Vector3<f64> = Vector3::new(0.3, -2.0, 0.4);
        for lever in [0.0_f64, 0.05, 0.1] {
            let r = sv * sv + (w.norm() * lever).powi(2);
            let v = after(lever, w);
            let want = Vector3::new(0.1, -0.05, 0.02) * kept(r);
            assert!(
                (v - want).norm() < 1e-9,
                "lever {lever}: {v} against {want}"
            );
        }
        // 5 cm at 2.06 rad/s (a heel strike's roll): the update keeps 96 % of the velocity, 20 % without.
        assert!(
            (after(0.05, w).x / 0.1 - 0.964).abs() < 0.001,
            "{}",
            after(0.05, w)
        );
        assert!((after(0.0, w).x / 0.1 - 0.2).abs() < 0.01);
        assert_eq!(after(0.1, Vector3::zeros()), after(0.0, Vector3::zeros()));
    }

    /// `zupt_leaves_yaw`: a zero-velocity update after a swing whose heading error shows in its velocity
    /// corrects velocity but not yaw, and its P is the Joseph form of the gain with the yaw row zeroed,
    /// computed densely here; the optimal update does turn yaw.
    #[test]
    fn zupt_leaving_yaw_is_the_joseph_form_of_a_yawless_gain() {
        let q0 = UnitQuaternion::identity();
        let run_swing = |leave: bool| {
            let opts = EskfOptions {
                zupt_leaves_yaw: leave,
                ..EskfOptions::default()
            };
            let mut f = ZuptEskf::new(q0, Vector3::zeros(), opts);
            // Let yaw become uncertain, then a forward push: the yaw-velocity cross-covariance grows.
            f.p[(TH + 2, TH + 2)] = 0.05f64.powi(2);
            for k in 0..200 {
                let a = if k < 100 { 2.0 } else { -1.9 };
                f.predict(
                    &Vector3::new(a, 0.0, G_MPS2),
                    &Vector3::new(0.0, 0.0, 0.01),
                    0.005,
                );
            }
            f.nav.v_mps.y += 0.02;
            f
        };
        let before = run_swing(true);
        assert!(before.p[(V + 1, TH + 2)].abs() > 1e-6, "{}", before.p);
        let mut f = before.clone();
        let yaw0 = f.nav.q.euler_angles().2;
        assert!(f.update_still(&Vector3::zeros()));
        // No rotation about world z (the tilt correction Exp([dx, dy, 0]) moves Euler yaw by second order only).
        assert_eq!(f.last_yaw_rad, 0.0);
        let still_yaw = (f.nav.q.euler_angles().2 - yaw0).abs();
        assert!(f.nav.v_mps.norm() < 0.2 * before.nav.v_mps.norm());
        // Dense Joseph form: K' = P H^T S^-1 with row TH+2 zeroed.
        let p = before.p;
        let mut h = nalgebra::SMatrix::<f64, 3, 15>::zeros();
        for i in 0..3 {
            h[(i, V + i)] = 1.0;
        }
        let r = nalgebra::Matrix3::identity() * before.opts.noise.zero_velocity_mps.powi(2);
        let s = h * p * h.transpose() + r;
        let mut k = p * h.transpose() * s.try_inverse().unwrap();
        for a in 0..3 {
            k[(TH + 2, a)] = 0.0;
        }
        let ikh = Cov15::identity() - k * h;
        let joseph = ikh * p * ikh.transpose() + k * r * k.transpose();
        let scale = p.norm();
        assert!((f.p - joseph).norm() < 1e-9 * scale, "{}", f.p - joseph);
        assert_eq!(f.p[(TH + 2, TH + 2)], p[(TH + 2, TH + 2)]);
        // The optimal update turns the heading.
        let mut g = run_swing(false);
        g.update_still(&Vector3::zeros());
        let turned = (g.nav.q.euler_angles().2 - yaw0).abs();
        println!("yaw moved by the update: optimal {turned:e} rad, yaw left {still_yaw:e} rad");
        assert!(g.last_yaw_rad.abs() > 1e-4, "{}", g.last_yaw_rad);
        // Measured: 3.3e-6 against 3.2e-4 rad.
        assert!(still_yaw < 0.05 * turned, "{still_yaw} vs {turned}");
    }

    /// Classical coning, a body rate of fixed magnitude whose axis turns in the body x-y plane at 10 Hz,
    /// sampled as each interval's mean rate at 200 Hz: the end-sample step drifts about the cone's axis
    /// (the non-commutativity it ignores); the two-sample coning term (`coning`) removes most of it.
    #[test]
    fn coning_term_removes_the_coning_drift() {
        let (a, w, dt) = (5.0, std::f64::consts::TAU * 10.0, 0.005);
        let rate = |t: f64| Vector3::new(a * (w * t).cos(), a * (w * t).sin(), 0.0);
        let (n, sub) = (400, 400);
        let h = dt / sub as f64;
        let mut truth = UnitQuaternion::identity();
        let mut samples = Vec::with_capacity(n);
        for k in 0..n {
            let mut inc = Vector3::zeros();
            for j in 0..sub {
                let t = k as f64 * dt + (j as f64 + 0.5) * h;
                truth *= UnitQuaternion::from_scaled_axis(rate(t) * h);
                inc += rate(t) * h;
            }
            samples.push(inc / dt);
        }
        let err = |coning: bool| {
            let opts = EskfOptions {
                coning,
                ..EskfOptions::default()
            };
            let mut f = ZuptEskf::new(UnitQuaternion::identity(), Vector3::zeros(), opts);
            for s in &samples {
                f.predict(&Vector3::new(0.0, 0.0, G_MPS2), s, dt);
            }
            f.nav.q.angle_to(&truth).to_degrees()
        };
        let (plain, coned) = (err(false), err(true));
        println!(
            "attitude error after 2 s of coning: end sample {plain} deg, coning term {coned} deg"
        );
        // Measured: 0.372 deg against 0.008 deg.
        assert!(plain > 0.3, "{plain}");
        assert!(coned < 0.05 * plain, "{coned} vs {plain}");
    }

    /// A still IMU with a gyro bias: the zero-rate updates find the bias, and position stays at zero.
    #[test]
    fn still_imu_estimates_gyro_bias() {
        let b = Vector3::new(0.01, -0.02, 0.005);
        let q0 = UnitQuaternion::identity();
        let d = EskfOptions::default();
        let opts = EskfOptions {
            zero_rate: true,
            init_gyr_bias_rad_s: 2f64.to_radians(),
            noise: EskfNoise {
                zero_rate_rad_s: 0.01,
                ..d.noise
            },
            ..d
        };
        let mut f = ZuptEskf::new(q0, Vector3::zeros(), opts);
        let acc = Vector3::new(0.0, 0.0, G_MPS2);
        for _ in 0..2000 {
            f.predict(&acc, &b, 0.005);
            f.update_still(&b);
        }
        assert!((f.bias_g - b).norm() < 1e-4, "bias {:?}", f.bias_g);
        assert!(f.nav.p_m.norm() < 1e-3, "position {:?}", f.nav.p_m);
    }

    /// A push along x between two still periods with a constant 0.3 m/s^2 error on the accelerometer during
    /// the push only (a model error the filter cannot see beforehand): the forward velocity drifts through
    /// the push and is corrected only when the stance comes; the smoothed one leans on both stances and is
    /// closer to the truth throughout the push.
    #[test]
    fn smoothing_beats_the_forward_filter_on_a_disturbed_push() {
        let dt = 0.005;
        let (mut t, mut acc, mut gyr, mut still, mut truth) =
            (vec![], vec![], vec![], vec![], vec![]);
        let mut v = 0.0;
        for k in 0..1200 {
            let ts = k as f64 * dt;
            // Still 0-2 s, a 1 s push (sine acceleration, 0.5 m), still 3-6 s.
            let push = (2.0..3.0).contains(&ts);
            let a = if push {
                std::f64::consts::PI * (std::f64::consts::TAU * (ts - 2.0)).sin()
            } else {
                0.0
            };
            t.push(ts);
            acc.push(Vector3::new(a + if push { 0.3 } else { 0.0 }, 0.0, G_MPS2));
            gyr.push(Vector3::zeros());
            still.push(!(2.0..3.05).contains(&ts));
            v += a * dt;
            truth.push(v);
        }
        let err = |smooth: bool| {
            let o = run(
                &t,
                &acc,
                &gyr,
                None,
                &still,
                &EskfOptions {
                    smooth,
                    ..EskfOptions::default()
                },
                &mut |_| true,
            )
            .unwrap();
            assert_eq!(o.smoothed, smooth);
            (400..610)
                .map(|k| (o.velocity_mps[k].x - truth[k]).abs())
                .sum::<f64>()
                / 210.0
        };
        let (fwd, sm) = (err(false), err(true));
        println!("mean velocity error during the push: forward {fwd} m/s, smoothed {sm} m/s");
        assert!(sm < 0.5 * fwd, "smoothed {sm} m/s, forward {fwd} m/s");
    }

    /// A board standing on a level floor with a 0.5 deg/s vertical gyro bias (as uncertain to the filter),
    /// "still" for 0.5 s of every
    /// second (a stance), in a clean field: without the magnetometer the heading drifts by the bias over
    /// the 30 s (15 deg); with it every stance gives one update and the heading holds within 1 deg. Where
    /// the field is 10 % stronger (steel nearby) the stances are refused as such and counted.
    #[test]
    fn magnetometer_holds_heading_in_clean_stances_only() {
        let dt = 0.005;
        let n = 6000;
        let bias = Vector3::new(0.0, 0.0, 0.5f64.to_radians());
        let world = 49.0 * Vector3::new(0.39, 0.0, -0.92);
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let acc = vec![Vector3::new(0.0, 0.0, G_MPS2); n];
        let gyr = vec![bias; n];
        let still: Vec<bool> = t.iter().map(|t| t < &1.0 || t.fract() < 0.5).collect();
        let stances = crate::navigation::stance_detector::still_runs(&still).len();
        // A gyro the filter is told is uncalibrated (a 0.5 deg/s bias sigma).
        let opts = EskfOptions {
            init_gyr_bias_rad_s: 0.5f64.to_radians(),
            ..EskfOptions::default()
        };
        let yaw_end = |mag: Option<&[Vector3<f64>]>| {
            let o = run(&t, &acc, &gyr, mag, &still, &opts, &mut |_| true).unwrap();
            (
                o.orientation[n - 1].euler_angles().2.to_degrees(),
                o.heading,
            )
        };
        let (free, none) = yaw_end(None);
        assert!((free - 15.0).abs() < 0.5, "free heading {free} deg");
        assert_eq!(none, MagCounts::default());
        let clean = vec![world; n];
        let (held, counts) = yaw_end(Some(&clean));
        assert!(held.abs() < 1.0, "held heading {held} deg");
        assert_eq!((counts.taken, counts.refused()), (stances, 0));
        // Steel near the second half of the walk: the field 10 % stronger there.
        let disturbed: Vec<Vector3<f64>> = t
            .iter()
            .map(|t| if *t < 15.0 { world } else { 1.1 * world })
            .collect();
        let (_, c) = yaw_end(Some(&disturbed));
        assert_eq!(c.taken + c.norm_off, stances);
        assert!((14..=16).contains(&c.norm_off), "{c}");
    }

    /// A smooth tumble about three axes (rates up to about 6 rad/s), sampled at t_k: a point-sampled gyro.
    struct Wobble;

    impl crate::simulation::trajectory::Trajectory for Wobble {
        fn duration_s(&self) -> f64 {
            20.0
        }
        fn orientation(&self, t: f64) -> UnitQuaternion<f64> {
            use std::f64::consts::TAU;
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 1.2 * (TAU * 0.7 * t).sin())
                * UnitQuaternion::from_axis_angle(
                    &Vector3::x_axis(),
                    0.8 * (TAU * 1.3 * t + 0.4).sin(),
                )
                * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.5 * (TAU * 0.5 * t).sin())
        }
    }

    /// RMS over the samples of the attitude error, deg, of the filter's attitude propagated (no updates)
    /// over a noise-free simulated stream, the gyro read as `stamp`.
    fn attitude_rms_deg(sim: &crate::simulation::Simulated, stamp: GyroStamp) -> f64 {
        let rec = &sim.recording;
        let (acc, gyr) = (rec.acc.as_ref().unwrap(), rec.gyr.as_ref().unwrap());
        let truth = &sim.truth.orientation;
        let opts = EskfOptions {
            gyro_stamp: stamp,
            ..EskfOptions::default()
        };
        let mut f = ZuptEskf::new(truth[0], Vector3::zeros(), opts);
        f.start_gyro(&gyr[0]);
        let mut sum = 0.0;
        for k in 1..rec.len() {
            f.predict(&acc[k], &gyr[k], rec.t_s[k] - rec.t_s[k - 1]);
            sum += f.nav.q.angle_to(&truth[k]).to_degrees().powi(2);
        }
        (sum / (rec.len() - 1) as f64).sqrt()
    }

    /// Each gyro stream integrates more exactly read as what it is: the thesis's Eq. 6.1 angle signal
    /// (`Scenario::Rotations`, sample k the mean rate over (t_k-1, t_k]) with the interval mean (exact: the
    /// rate is constant over each step), a trajectory sampled at t_k (`Scenario::Custom`) with the point
    /// convention (the trapezoid: its error is second order where the end sample's is a half-sample lead).
    #[test]
    fn each_gyro_stream_integrates_best_read_as_what_it_is() {
        use crate::simulation::{simulate, Scenario, SimConfig};
        let means = simulate(&SimConfig {
            duration_s: 20.0,
            ..SimConfig::preset(Scenario::Rotations, 3)
        })
        .unwrap();
        assert_eq!(Scenario::Rotations.gyro_stamp(), GyroStamp::IntervalMean);
        let (m_int, m_pt) = (
            attitude_rms_deg(&means, GyroStamp::IntervalMean),
            attitude_rms_deg(&means, GyroStamp::Instant),
        );
        let wobble = Scenario::Custom(std::sync::Arc::new(Wobble));
        assert_eq!(wobble.gyro_stamp(), GyroStamp::Instant);
        let points = simulate(&SimConfig {
            scenario: wobble,
            ..SimConfig::default()
        })
        .unwrap();
        let (p_int, p_pt) = (
            attitude_rms_deg(&points, GyroStamp::IntervalMean),
            attitude_rms_deg(&points, GyroStamp::Instant),
        );
        println!(
            "attitude RMS error, deg: Eq. 6.1 interval means read as interval means {m_int:.2e}, as point \
             samples {m_pt:.2e}; point samples read as interval means {p_int:.2e}, as point samples {p_pt:.2e}"
        );
        assert!(m_int < 1e-6, "{m_int}");
        assert!(m_pt > 100.0 * m_int.max(1e-9), "{m_pt}");
        assert!(p_pt < 0.1 * p_int, "{p_pt} against {p_int}");
        assert!(p_int > 0.05, "{p_int}");
    }
}
