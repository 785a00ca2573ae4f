//! The simulated robot's kicker (thesis §6.1.4–6.1.5): a power command
//! gives the ball an exit speed through a saturating curve the agent does
//! not know, at an elevation set by the kicker's shape, with some spread
//! from kick to kick (the repeatability of thesis Fig. 6.8). A moving robot
//! passes the share `velocity_transfer` of its speed along the kick to the
//! ball's horizontal speed (the floor's: 1 with no friction).

use serde::{Deserialize, Serialize};
use touchline_agent::math::rng::SimRng;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KickerParams {
    /// Exit speed the kicker tends to at full power, m/s.
    pub max_speed: f64,
    /// Power over which the speed rises to 63% of the maximum (past the dead zone).
    pub power_scale: f64,
    /// Powers up to this leave the ball where it is.
    pub dead_power: f64,
    /// Exit elevation, rad.
    pub elevation: f64,
    /// Kick-to-kick spread of the exit speed, as a fraction of it.
    pub speed_noise_fraction: f64,
    /// Kick-to-kick spread of the elevation, rad.
    pub elevation_noise_std: f64,
    /// Share of the robot's speed along the kick that the ball inherits.
    pub velocity_transfer: f64,
}

/// The ball's exit velocity in the kick's vertical plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KickExit {
    /// Along the kick, m/s.
    pub horizontal: f64,
    /// Up, m/s.
    pub vertical: f64,
}

impl KickerParams {
    /// Exit speed of a kick at `power` from a robot at rest, without spread, m/s.
    pub fn nominal_speed(&self, power: f64) -> f64 {
        if power.is_nan() || power <= self.dead_power {
            return 0.0;
        }
        self.max_speed * (1.0 - (-(power - self.dead_power) / self.power_scale).exp())
    }

    /// One kick at `power` from a robot moving at `robot_speed` along the kick.
    pub fn kick(&self, power: f64, robot_speed: f64, rng: &mut SimRng) -> KickExit {
        let speed = self.nominal_speed(power) * (1.0 + rng.gaussian(self.speed_noise_fraction)).max(0.0);
        let elevation = self.elevation + rng.gaussian(self.elevation_noise_std);
        let (s, c) = elevation.sin_cos();
        KickExit { horizontal: speed * c + self.velocity_transfer * robot_speed, vertical: speed * s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kicker() -> KickerParams {
        KickerParams {
            max_speed: 10.0,
            power_scale: 40.0,
            dead_power: 5.0,
            elevation: 0.6,
            speed_noise_fraction: 0.0,
            elevation_noise_std: 0.0,
            velocity_transfer: 0.7,
        }
    }

    #[test]
    fn power_saturates_and_the_robot_speed_adds_its_share() {
        let k = kicker();
        assert_eq!(k.nominal_speed(5.0), 0.0);
        assert!((k.nominal_speed(45.0) - 10.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        assert!(k.nominal_speed(30.0) < k.nominal_speed(60.0) && k.nominal_speed(200.0) < 10.0);
        let mut rng = SimRng::seeded(1);
        let still = k.kick(45.0, 0.0, &mut rng);
        let moving = k.kick(45.0, 2.0, &mut rng);
        assert!((moving.horizontal - still.horizontal - 1.4).abs() < 1e-12);
        assert_eq!(moving.vertical, still.vertical);
        assert!((still.vertical / still.horizontal - 0.6f64.tan()).abs() < 1e-12);
    }
}
