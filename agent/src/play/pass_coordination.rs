//! Set-piece pass coordination (thesis §6.1.1, §4.5.3): each receiver
//! judges the line from the ball to itself free or occupied and shares the
//! flag; the replacer chooses among the free receivers and shares its
//! choice. A team mate will not intercept our pass, so the corridor it must
//! leave clear is tighter than an opponent's.

use crate::frames::{Field, Point2};
use crate::worldstate::{FIRST_NON_TEAMMATE_ID, ObstacleRecord, PassLine, RobotId};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassCoordinationParams {
    /// Half-width of the corridor an opponent must leave clear, m (to its centre).
    pub opponent_corridor: f64,
    /// Half-width for a team mate, m: tighter, it will let the ball by.
    pub teammate_corridor: f64,
    /// Obstacles this close to the ball are the replacer and its marker, m.
    pub ball_clearance: f64,
    /// A receiver farther than this from the ball does not offer itself, m.
    pub max_pass_distance: f64,
    /// The ball should reach the receiver at this speed, m/s.
    pub arrival_speed: f64,
    /// The replacer waits this long for a free line before passing to the nearest receiver anyway, s.
    pub decision_timeout: f64,
    /// A receiver faster than this is still on its way to its spot: a pass
    /// aimed at it would meet it moving across the ball's line, m/s.
    pub settled_speed: f64,
}

/// A receiver as the replacer hears it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReceiverFlag {
    pub id: RobotId,
    pub position: Point2<Field>,
    /// Its own speed over the ground, m/s.
    pub speed: f64,
    pub line: PassLine,
}

/// A receiver's judgement of the line from `ball` to itself at `me`.
pub fn evaluate_pass_line(
    params: &PassCoordinationParams,
    ball: Point2<Field>,
    me: Point2<Field>,
    obstacles: &[ObstacleRecord],
) -> PassLine {
    if ball.distance(me) > params.max_pass_distance {
        return PassLine::Occupied;
    }
    let blocked = obstacles.iter().any(|o| {
        if o.position.distance(ball) < params.ball_clearance {
            return false;
        }
        let corridor = if o.id < FIRST_NON_TEAMMATE_ID { params.teammate_corridor } else { params.opponent_corridor };
        o.position.distance_to_segment(ball, me) < corridor
    });
    if blocked { PassLine::Occupied } else { PassLine::Free }
}

/// The replacer's choice: the free, settled receiver farthest up the field
/// (the most useful restart); with none after the timeout, the nearest receiver.
pub fn choose_receiver(
    params: &PassCoordinationParams,
    ball: Point2<Field>,
    receivers: &[ReceiverFlag],
    waited: f64,
) -> Option<RobotId> {
    let free = receivers
        .iter()
        .filter(|r| r.line == PassLine::Free && r.speed <= params.settled_speed)
        .max_by(|a, b| a.position.x.total_cmp(&b.position.x).then(b.id.cmp(&a.id)));
    if let Some(r) = free {
        return Some(r.id);
    }
    if waited < params.decision_timeout {
        return None;
    }
    receivers
        .iter()
        .min_by(|a, b| a.position.distance(ball).total_cmp(&b.position.distance(ball)).then(a.id.cmp(&b.id)))
        .map(|r| r.id)
}

/// Kick speed that brings a rolling ball to `distance` at the arrival speed.
pub fn pass_speed(params: &PassCoordinationParams, distance: f64, rolling_deceleration: f64) -> f64 {
    let v = params.arrival_speed;
    (v * v + 2.0 * rolling_deceleration * distance.max(0.0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> PassCoordinationParams {
        PassCoordinationParams {
            opponent_corridor: 0.7,
            teammate_corridor: 0.35,
            ball_clearance: 0.6,
            max_pass_distance: 7.0,
            arrival_speed: 1.5,
            decision_timeout: 2.0,
            settled_speed: 0.3,
        }
    }

    fn obstacle(x: f64, y: f64, id: u16) -> ObstacleRecord {
        ObstacleRecord { position: Point2::new(x, y), id, radius: 0.25, seen: true }
    }

    #[test]
    fn the_corridor_is_tighter_for_a_team_mate() {
        let ball = Point2::new(0.0, 0.0);
        let me = Point2::new(4.0, 0.0);
        // 0.5 m off the line: occupied by an opponent, free past a team mate.
        assert_eq!(evaluate_pass_line(&params(), ball, me, &[obstacle(2.0, 0.5, 120)]), PassLine::Occupied);
        assert_eq!(evaluate_pass_line(&params(), ball, me, &[obstacle(2.0, 0.5, 3)]), PassLine::Free);
        // Behind the receiver, or beside the ball (the replacer), it does not count.
        assert_eq!(evaluate_pass_line(&params(), ball, me, &[obstacle(5.0, 0.0, 120)]), PassLine::Free);
        assert_eq!(evaluate_pass_line(&params(), ball, me, &[obstacle(-0.4, 0.0, 120)]), PassLine::Free);
        // Too far for a pass.
        assert_eq!(evaluate_pass_line(&params(), ball, Point2::new(8.0, 0.0), &[]), PassLine::Occupied);
    }

    #[test]
    fn the_replacer_prefers_a_free_line_up_the_field() {
        let ball = Point2::new(0.0, 0.0);
        let r = |id, x, line| ReceiverFlag { id, position: Point2::new(x, 2.0), speed: 0.0, line };
        let flags = [r(2, 3.0, PassLine::Occupied), r(3, 1.0, PassLine::Free), r(4, -2.0, PassLine::Free)];
        assert_eq!(choose_receiver(&params(), ball, &flags, 0.0), Some(3));
        // Nobody free: wait, then the nearest.
        let blocked = [r(2, 3.0, PassLine::Occupied), r(4, -1.0, PassLine::Occupied)];
        assert_eq!(choose_receiver(&params(), ball, &blocked, 0.5), None);
        assert_eq!(choose_receiver(&params(), ball, &blocked, 2.5), Some(4));
        assert_eq!(choose_receiver(&params(), ball, &[], 9.0), None);
    }

    #[test]
    fn the_replacer_waits_for_a_receiver_to_settle_on_its_spot() {
        let ball = Point2::new(0.0, 0.0);
        let running = ReceiverFlag { id: 3, position: Point2::new(2.0, 2.0), speed: 1.5, line: PassLine::Free };
        let standing = ReceiverFlag { id: 4, position: Point2::new(-1.0, 2.0), speed: 0.1, ..running };
        assert_eq!(choose_receiver(&params(), ball, &[running], 0.5), None);
        assert_eq!(choose_receiver(&params(), ball, &[running, standing], 0.5), Some(4));
        assert_eq!(choose_receiver(&params(), ball, &[ReceiverFlag { speed: 0.2, ..running }], 0.5), Some(3));
        // Past the timeout it passes anyway.
        assert_eq!(choose_receiver(&params(), ball, &[running], 2.5), Some(3));
    }

    #[test]
    fn a_pass_arrives_at_the_wanted_speed() {
        let v0 = pass_speed(&params(), 5.0, 0.4);
        // v² = v0² − 2 a d.
        assert!(((v0 * v0 - 2.0 * 0.4 * 5.0).sqrt() - 1.5).abs() < 1e-9);
    }
}
