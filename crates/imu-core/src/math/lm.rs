//! Levenberg-Marquardt for nonlinear least squares, min_p 1/2 ||r(p)||^2, used to polish the calibrations
//! (the improved magnetometer fit, the accelerometer after PSO, the gyrometer).

use nalgebra::{DMatrix, DVector};

/// A least-squares problem: residuals r(p) and their Jacobian dr/dp.
pub trait LeastSquares {
    fn n_params(&self) -> usize;
    fn n_residuals(&self) -> usize;
    /// Writes r(p) into `r` (length `n_residuals`).
    fn residuals(&self, p: &DVector<f64>, r: &mut DVector<f64>);
    /// Writes dr/dp into `j` (`n_residuals` x `n_params`). Default: central differences.
    fn jacobian(&self, p: &DVector<f64>, j: &mut DMatrix<f64>) {
        let n = self.n_params();
        let mut rp = DVector::zeros(self.n_residuals());
        let mut rm = DVector::zeros(self.n_residuals());
        let mut q = p.clone();
        for c in 0..n {
            let h = 1e-6 * p[c].abs().max(1e-3);
            q[c] = p[c] + h;
            self.residuals(&q, &mut rp);
            q[c] = p[c] - h;
            self.residuals(&q, &mut rm);
            q[c] = p[c];
            j.set_column(c, &((&rp - &rm) / (2.0 * h)));
        }
    }
}

/// Stopping rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmOptions {
    pub max_iterations: usize,
    /// Stop when the relative decrease of the cost falls below this.
    pub cost_tolerance: f64,
    /// Stop when the step is this small relative to the parameters.
    pub step_tolerance: f64,
    /// Initial damping.
    pub lambda0: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 100,
            cost_tolerance: 1e-14,
            step_tolerance: 1e-12,
            lambda0: 1e-3,
        }
    }
}

/// The result: parameters, final cost 1/2 ||r||^2, iterations done and whether a tolerance was met.
#[derive(Debug, Clone, PartialEq)]
pub struct LmReport {
    pub p: DVector<f64>,
    pub cost: f64,
    pub iterations: usize,
    pub converged: bool,
}

/// Minimises 1/2 ||r(p)||^2 from `p0` with Marquardt's scaled damping (J^T J + lambda diag(J^T J)).
pub fn levenberg_marquardt<P: LeastSquares + ?Sized>(
    problem: &P,
    p0: DVector<f64>,
    opts: &LmOptions,
) -> LmReport {
    let n = problem.n_params();
    let m = problem.n_residuals();
    let mut p = p0;
    let mut r = DVector::zeros(m);
    let mut j = DMatrix::zeros(m, n);
    problem.residuals(&p, &mut r);
    let mut cost = 0.5 * r.norm_squared();
    if !cost.is_finite() {
        return LmReport {
            p,
            cost,
            iterations: 0,
            converged: false,
        };
    }
    let mut lambda = opts.lambda0;
    let mut r_try = DVector::zeros(m);
    for it in 1..=opts.max_iterations {
        problem.jacobian(&p, &mut j);
        let jt = j.transpose();
        let jtj = &jt * &j;
        let g = &jt * &r;
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for d in 0..n {
                a[(d, d)] += lambda * jtj[(d, d)].max(1e-12);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-&g))) else {
                lambda *= 10.0;
                continue;
            };
            let p_try = &p + &step;
            problem.residuals(&p_try, &mut r_try);
            let cost_try = 0.5 * r_try.norm_squared();
            if cost_try.is_finite() && cost_try < cost {
                let rel = (cost - cost_try) / cost.max(f64::MIN_POSITIVE);
                let small_step =
                    step.norm() <= opts.step_tolerance * (p.norm() + opts.step_tolerance);
                p = p_try;
                std::mem::swap(&mut r, &mut r_try);
                cost = cost_try;
                lambda = (lambda / 3.0).max(1e-12);
                improved = true;
                if rel < opts.cost_tolerance || small_step || cost == 0.0 {
                    return LmReport {
                        p,
                        cost,
                        iterations: it,
                        converged: true,
                    };
                }
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            // No step lowers the cost: p is a (local) minimum to working precision.
            return LmReport {
                p,
                cost,
                iterations: it,
                converged: true,
            };
        }
    }
    LmReport {
        p,
        cost,
        iterations: opts.max_iterations,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10 (y - x^2), 1 - x); minimum at (1, 1).
    struct Rosenbrock;
    impl LeastSquares for Rosenbrock {
        fn n_params(&self) -> usize {
            2
        }
        fn n_residuals(&self) -> usize {
            2
        }
        fn residuals(&self, p: &DVector<f64>, r: &mut DVector<f64>) {
            r[0] = 10.0 * (p[1] - p[0] * p[0]);
            r[1] = 1.0 - p[0];
        }
    }

    #[test]
    fn finds_rosenbrock_minimum() {
        let rep = levenberg_marquardt(
            &Rosenbrock,
            DVector::from_vec(vec![-1.2, 1.0]),
            &LmOptions::default(),
        );
        assert!(rep.converged);
        assert!(
            (rep.p[0] - 1.0).abs() < 1e-6 && (rep.p[1] - 1.0).abs() < 1e-6,
            "{:?}",
            rep.p
        );
    }

    /// Fitting y = a exp(b t) to exact data recovers a and b.
    struct ExpFit(Vec<(f64, f64)>);
    impl LeastSquares for ExpFit {
        fn n_params(&self) -> usize {
            2
        }
        fn n_residuals(&self) -> usize {
            self.0.len()
        }
        fn residuals(&self, p: &DVector<f64>, r: &mut DVector<f64>) {
            for (i, (t, y)) in self.0.iter().enumerate() {
                r[i] = p[0] * (p[1] * t).exp() - y;
            }
        }
    }

    #[test]
    fn fits_exponential() {
        let data: Vec<(f64, f64)> = (0..20)
            .map(|i| (i as f64 * 0.1, 2.5 * (-0.7 * i as f64 * 0.1).exp()))
            .collect();
        let rep = levenberg_marquardt(
            &ExpFit(data),
            DVector::from_vec(vec![1.0, 0.0]),
            &LmOptions::default(),
        );
        assert!(
            (rep.p[0] - 2.5).abs() < 1e-8 && (rep.p[1] + 0.7).abs() < 1e-8,
            "{:?}",
            rep.p
        );
        assert!(rep.cost < 1e-20);
    }
}
