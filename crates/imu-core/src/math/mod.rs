//! The mathematics the calibrations and the navigation stand on (thesis ch. 3, 5.3, 5.5, 5.6): rotations
//! (small-angle and exact), Gram-Schmidt orthonormalisation, quadratures, the generic extended Kalman
//! filter, Levenberg-Marquardt and particle swarm optimisation. Nothing here knows about sensors.

pub mod ekf;
pub mod gram_schmidt;
pub mod lm;
pub mod pso;
pub mod quadrature;
pub mod rotation;
