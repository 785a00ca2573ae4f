//! The ball (thesis §4.3): the ground ball's Kalman filter with hard
//! deviation and regression velocity (§4.3.1), and the airborne ball from the
//! frontal camera and the depth sensor with its ballistic trajectory
//! (§4.3.3, Algorithms 1 and 2).

pub mod airborne_ball;
pub mod ball_filter;
pub mod ball_trajectory;
pub mod frontal_ball_distance;
pub mod hard_deviation;
pub mod velocity_regression;
