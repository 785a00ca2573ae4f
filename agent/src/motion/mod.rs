//! Motion (thesis §4.6, §4.7, §5.1.1.2): the trajectory generator mov2d
//! (Algorithms 7–9), sonar obstacle avoidance (Algorithms 5 and 6), the
//! actions of the role↔behaviour layer, the humanoid's walk primitives, and
//! actuation, the cycle's last stage.

pub mod actions;
pub mod actuation;
pub mod mov2d;
pub mod sonar;
pub mod walk_primitives;
