//! The estimation and geometry tools the subsystems share (thesis ch. 2):
//! the Kalman filter (§2.1.2), least-squares lines and polynomials, ray
//! casting against the field's lines, and the seeded random generator that
//! the particle filter and every simulation draw from.

pub mod geometry;
pub mod kalman;
pub mod polynomial_fit;
pub mod regression;
pub mod rng;
