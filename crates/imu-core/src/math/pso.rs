//! Particle swarm optimisation, the basic constant-weight form of 5.6 (Eq. 5.49), as the thesis uses for the
//! accelerometer (5.1.1, 6.3.3: 1000 particles, every variable bounded to +-2, x0 = identity seeded in the swarm).
//!
//! Deterministic for a given seed (`StdRng::seed_from_u64`). Two details of the printed algorithm are read the
//! usual way: the position moves by the *new* velocity (Eq. 5.49 prints v(t), which would leave the first step at
//! zero velocity), and positions are clamped to the bounds (the thesis only says the solution area is +-2).

use crate::progress::Progress;
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use thiserror::Error;

/// Why the swarm could not run (`calibration` turns it into its `CalibrationError`).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum PsoError {
    #[error("the data cannot determine the calibration: {0}")]
    Degenerate(String),
    #[error("the calibration was cancelled")]
    Cancelled,
}

/// Settings of the swarm (5.6). The defaults are the thesis's: 1000 particles, constant weights.
#[derive(Debug, Clone, PartialEq)]
pub struct PsoOptions {
    /// Swarm size (thesis 6.3.3: 1000).
    pub particles: usize,
    /// Maximum number of iterations (step 5 of 5.6: "the predefined number of iterations").
    pub iterations: usize,
    /// Stop early when the global best improved by less than `stall_tolerance` (relative) over this many iterations.
    pub stall_iterations: usize,
    /// Relative improvement of the global best below which an iteration counts as stalled.
    pub stall_tolerance: f64,
    /// w, inertial weight (Eq. 5.49), constant.
    pub w: f64,
    /// c1, cognitive parameter (Eq. 5.49), constant.
    pub c1: f64,
    /// c2, social parameter (Eq. 5.49), constant.
    pub c2: f64,
    /// Seed of the random generator: the same seed gives the same result.
    pub seed: u64,
}

impl Default for PsoOptions {
    fn default() -> Self {
        // Constriction-equivalent constant weights (Clerc and Kennedy 2002), a common basic-PSO choice; the
        // thesis does not print its w, c1, c2.
        PsoOptions {
            particles: 1000,
            iterations: 500,
            stall_iterations: 40,
            stall_tolerance: 1e-9,
            w: 0.7298,
            c1: 1.49618,
            c2: 1.49618,
            seed: 1,
        }
    }
}

/// The search box and the start point seeded into the swarm.
#[derive(Debug, Clone, PartialEq)]
pub struct PsoBounds {
    /// Lower bound of each variable.
    pub lower: DVector<f64>,
    /// Upper bound of each variable.
    pub upper: DVector<f64>,
    /// Initial values placed as particle 0 (thesis: identity matrix and zero bias).
    pub x0: Option<DVector<f64>>,
}

impl PsoBounds {
    /// Every variable in [-b, b] (thesis: b = 2), with `x0` seeded.
    pub fn symmetric(b: f64, x0: DVector<f64>) -> Self {
        let n = x0.len();
        PsoBounds {
            lower: DVector::from_element(n, -b),
            upper: DVector::from_element(n, b),
            x0: Some(x0),
        }
    }
}

/// The swarm's answer: the global best, its cost and the iterations run.
#[derive(Debug, Clone, PartialEq)]
pub struct PsoReport {
    pub x: DVector<f64>,
    pub cost: f64,
    pub iterations: usize,
}

/// Minimises `cost` over the box with the basic PSO of 5.6 (steps 1-6, Eq. 5.49). Non-finite costs count as
/// +infinity. Returns `Cancelled` when `progress` asks to stop, `Degenerate` for an empty or inverted box.
pub fn pso_minimize(
    cost: &dyn Fn(&[f64]) -> f64,
    bounds: &PsoBounds,
    opts: &PsoOptions,
    progress: &mut dyn Progress,
) -> Result<PsoReport, PsoError> {
    let n = bounds.lower.len();
    if n == 0 || bounds.upper.len() != n || opts.particles == 0 {
        return Err(PsoError::Degenerate(
            "the particle swarm needs at least one variable and one particle".into(),
        ));
    }
    if (0..n).any(|d| {
        bounds.lower[d].partial_cmp(&bounds.upper[d]) == Some(std::cmp::Ordering::Greater)
            || !bounds.lower[d].is_finite()
            || !bounds.upper[d].is_finite()
    }) {
        return Err(PsoError::Degenerate(
            "the particle swarm's bounds are not a finite box (lower above upper)".into(),
        ));
    }
    let eval = |x: &[f64]| {
        let c = cost(x);
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    };
    let mut rng = StdRng::seed_from_u64(opts.seed);
    let np = opts.particles;
    // Step 1: random positions in the box, zero velocity; particle 0 is x0 when given.
    let mut pos = vec![0.0; np * n];
    for i in 0..np {
        for d in 0..n {
            pos[i * n + d] = rng.random_range(bounds.lower[d]..=bounds.upper[d]);
        }
    }
    if let Some(x0) = &bounds.x0 {
        for d in 0..n {
            pos[d] = x0[d].clamp(bounds.lower[d], bounds.upper[d]);
        }
    }
    let mut vel = vec![0.0; np * n];
    let span: Vec<f64> = (0..n).map(|d| bounds.upper[d] - bounds.lower[d]).collect();
    // Steps 2-3: costs, personal and global bests.
    let mut pbest = pos.clone();
    let mut pcost: Vec<f64> = (0..np).map(|i| eval(&pos[i * n..(i + 1) * n])).collect();
    let mut g = 0usize;
    for i in 1..np {
        if pcost[i] < pcost[g] {
            g = i;
        }
    }
    let mut gbest = pbest[g * n..(g + 1) * n].to_vec();
    let mut gcost = pcost[g];
    let mut last_progress_cost = gcost;
    let mut stalled = 0usize;
    let mut iterations = 0usize;
    for it in 0..opts.iterations {
        iterations = it + 1;
        // Step 4: move every particle except the one holding the global best (Eq. 5.49).
        for i in 0..np {
            if i == g {
                continue;
            }
            for d in 0..n {
                let k = i * n + d;
                let r1: f64 = rng.random();
                let r2: f64 = rng.random();
                let v = opts.w * vel[k]
                    + opts.c1 * r1 * (pbest[k] - pos[k])
                    + opts.c2 * r2 * (gbest[d] - pos[k]);
                // Velocity limited to the box width, the usual guard against explosion.
                vel[k] = v.clamp(-span[d], span[d]);
                pos[k] = (pos[k] + vel[k]).clamp(bounds.lower[d], bounds.upper[d]);
            }
            let c = eval(&pos[i * n..(i + 1) * n]);
            if c < pcost[i] {
                pcost[i] = c;
                pbest[i * n..(i + 1) * n].copy_from_slice(&pos[i * n..(i + 1) * n]);
            }
        }
        for (i, &c) in pcost.iter().enumerate() {
            if c < gcost {
                gcost = c;
                g = i;
            }
        }
        gbest.copy_from_slice(&pbest[g * n..(g + 1) * n]);
        // Step 5: stop at the iteration limit, or when the best has stalled.
        let rel = (last_progress_cost - gcost) / last_progress_cost.abs().max(f64::MIN_POSITIVE);
        if rel.is_finite() && rel > opts.stall_tolerance {
            last_progress_cost = gcost;
            stalled = 0;
        } else {
            stalled += 1;
        }
        if !progress.report(
            (it + 1) as f64 / opts.iterations as f64,
            &format!("PSO iteration {}/{}", it + 1, opts.iterations),
        ) {
            return Err(PsoError::Cancelled);
        }
        if gcost == 0.0 || stalled >= opts.stall_iterations {
            break;
        }
    }
    // Step 6: the global best.
    if !gcost.is_finite() {
        return Err(PsoError::Degenerate(
            "the cost is not finite anywhere the swarm looked: check the data".into(),
        ));
    }
    Ok(PsoReport {
        x: DVector::from_vec(gbest),
        cost: gcost,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    fn sphere(x: &[f64]) -> f64 {
        x.iter()
            .enumerate()
            .map(|(i, v)| (v - 0.1 * i as f64).powi(2))
            .sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }

    #[test]
    fn finds_shifted_sphere_minimum() {
        let opts = PsoOptions {
            particles: 200,
            ..Default::default()
        };
        let b = PsoBounds::symmetric(2.0, DVector::zeros(6));
        let r = pso_minimize(&sphere, &b, &opts, &mut Silent).unwrap();
        for i in 0..6 {
            assert!((r.x[i] - 0.1 * i as f64).abs() < 1e-4, "{:?}", r.x);
        }
        assert!(r.cost < 1e-8);
    }

    #[test]
    fn finds_rosenbrock_valley_minimum() {
        let opts = PsoOptions {
            particles: 300,
            iterations: 2000,
            stall_iterations: 200,
            ..Default::default()
        };
        let b = PsoBounds::symmetric(2.0, DVector::zeros(3));
        let r = pso_minimize(&rosenbrock, &b, &opts, &mut Silent).unwrap();
        for i in 0..3 {
            assert!((r.x[i] - 1.0).abs() < 1e-2, "{:?} cost {}", r.x, r.cost);
        }
    }

    #[test]
    fn same_seed_same_answer_other_seed_differs() {
        let opts = PsoOptions {
            particles: 50,
            iterations: 30,
            ..Default::default()
        };
        let b = PsoBounds::symmetric(2.0, DVector::from_element(4, 1.5));
        let a = pso_minimize(&rosenbrock, &b, &opts, &mut Silent).unwrap();
        let a2 = pso_minimize(&rosenbrock, &b, &opts, &mut Silent).unwrap();
        assert_eq!(a, a2);
        let other = PsoOptions { seed: 99, ..opts };
        let c = pso_minimize(&rosenbrock, &b, &other, &mut Silent).unwrap();
        assert_ne!(a.x, c.x);
    }

    #[test]
    fn seeded_x0_is_never_worse_than_the_start() {
        // With the exact optimum seeded as particle 0, the swarm keeps it.
        let x0 = DVector::from_vec(vec![0.0, 0.1, 0.2]);
        let opts = PsoOptions {
            particles: 20,
            iterations: 5,
            ..Default::default()
        };
        let r = pso_minimize(
            &sphere,
            &PsoBounds::symmetric(2.0, x0.clone()),
            &opts,
            &mut Silent,
        )
        .unwrap();
        assert_eq!(r.cost, 0.0);
        assert_eq!(r.x, x0);
    }

    #[test]
    fn cancel_and_bad_box_are_errors() {
        let b = PsoBounds::symmetric(2.0, DVector::zeros(2));
        let mut stop = |_: f64, _: &str| false;
        let e = pso_minimize(&sphere, &b, &PsoOptions::default(), &mut stop).unwrap_err();
        assert_eq!(e, PsoError::Cancelled);
        let bad = PsoBounds {
            lower: DVector::from_element(2, 1.0),
            upper: DVector::from_element(2, -1.0),
            x0: None,
        };
        assert!(matches!(
            pso_minimize(&sphere, &bad, &PsoOptions::default(), &mut Silent),
            Err(PsoError::Degenerate(_))
        ));
        let nan = |_: &[f64]| f64::NAN;
        assert!(pso_minimize(
            &nan,
            &b,
            &PsoOptions {
                particles: 5,
                iterations: 3,
                ..Default::default()
            },
            &mut Silent
        )
        .is_err());
    }
}
