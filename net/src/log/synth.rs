//! A synthetic team for sizing the match logs (issue 5 "Figures"): robots
//! that run about an MSL field, see its lines, the ball and each other with
//! noise, and share at 10 Hz — the streams a real station receives, passed
//! through the team codec so they carry its precision. Deterministic from a
//! seed; nothing is constant that would compress away.

use crate::codec::{Body, decode, encode_detail, encode_shared_state};
use crate::team::TeamMessage;
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::frames::{Point2, Pose2, Robot, Vec2};
use touchline_agent::worldstate::{
    BallRecord, Behaviour, FieldVelocity, ObstacleRecord, RobotRecord, Role, SharedState,
};

/// What the synthetic team looks like.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthParams {
    pub robots: u8,
    pub opponents: u8,
    /// Share period, s (10 Hz).
    pub period_s: f64,
    /// Field half length and half width, m (MSL: 18 m × 12 m).
    pub half_length: f64,
    pub half_width: f64,
    /// How far a robot sees lines, the ball and obstacles, m.
    pub view_m: f64,
    /// Line points a robot's localization uses per cycle.
    pub line_points: usize,
    /// Noise of what a robot sees, m (1 σ).
    pub noise_m: f64,
    pub max_speed: f64,
}

impl SynthParams {
    /// Five robots and five opponents on an MSL field, as in the figure.
    pub const MSL_FIVE: SynthParams = SynthParams {
        robots: 5,
        opponents: 5,
        period_s: 0.1,
        half_length: 9.0,
        half_width: 6.0,
        view_m: 5.0,
        line_points: 48,
        noise_m: 0.02,
        max_speed: 2.0,
    };
}

/// A small deterministic generator (PCG-style LCG with an xorshift output).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let x = self.0;
        (x ^ (x >> 29)).wrapping_mul(0xbf58476d1ce4e5b9) ^ (x >> 32)
    }
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    fn gauss(&mut self, sigma: f64) -> f64 {
        let u = self.uniform().max(1e-12);
        let v = self.uniform();
        sigma * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

struct Mover {
    pose: Pose2,
    velocity: Vec2<touchline_agent::frames::Field>,
    target: Point2<touchline_agent::frames::Field>,
}

pub struct SyntheticMatch {
    params: SynthParams,
    rng: Rng,
    robots: Vec<Mover>,
    opponents: Vec<Mover>,
    ball: Point2<touchline_agent::frames::Field>,
    ball_velocity: Vec2<touchline_agent::frames::Field>,
    lines: Vec<Point2<touchline_agent::frames::Field>>,
    time: f64,
    cycle: u32,
    battery: f64,
}

impl SyntheticMatch {
    pub fn new(params: SynthParams, seed: u64) -> Self {
        let mut rng = Rng(seed ^ 0x9e3779b97f4a7c15);
        let spawn = |rng: &mut Rng| Mover {
            pose: Pose2::new(
                rng.range(-params.half_length, params.half_length),
                rng.range(-params.half_width, params.half_width),
                rng.range(-3.1, 3.1),
            ),
            velocity: Vec2::new(0.0, 0.0),
            target: Point2::new(0.0, 0.0),
        };
        let robots = (0..params.robots).map(|_| spawn(&mut rng)).collect();
        let opponents = (0..params.opponents).map(|_| spawn(&mut rng)).collect();
        SyntheticMatch {
            lines: field_lines(params.half_length, params.half_width),
            params,
            rng,
            robots,
            opponents,
            ball: Point2::new(0.0, 0.0),
            ball_velocity: Vec2::new(0.0, 0.0),
            time: 0.0,
            cycle: 0,
            battery: 1.0,
        }
    }

    /// One share period: every robot's shared state and world-model detail,
    /// as the station decodes them.
    pub fn step(&mut self) -> Vec<TeamMessage> {
        let dt = self.params.period_s;
        self.time += dt;
        self.cycle += 3;
        self.battery = (self.battery - 1e-5).max(0.2);
        let p = self.params;
        for m in self.robots.iter_mut().chain(self.opponents.iter_mut()) {
            let to = m.target - m.pose.position;
            if to.norm() < 0.3 || self.rng.uniform() < 0.01 {
                m.target = Point2::new(
                    self.rng.range(-p.half_length, p.half_length),
                    self.rng.range(-p.half_width, p.half_width),
                );
            }
            let dir = (m.target - m.pose.position).normalized();
            let want = dir * p.max_speed;
            m.velocity = m.velocity + (want - m.velocity) * (dt * 2.0).min(1.0);
            let heading = m.pose.heading + self.rng.gauss(0.05) + 0.3 * dt;
            m.pose = Pose2::new(m.pose.position.x + m.velocity.x * dt, m.pose.position.y + m.velocity.y * dt, heading);
        }
        if self.rng.uniform() < 0.02 {
            self.ball_velocity = Vec2::new(self.rng.range(-6.0, 6.0), self.rng.range(-4.0, 4.0));
        }
        self.ball_velocity = self.ball_velocity * 0.97;
        self.ball = Point2::new(
            (self.ball.x + self.ball_velocity.x * dt).clamp(-p.half_length, p.half_length),
            (self.ball.y + self.ball_velocity.y * dt).clamp(-p.half_width, p.half_width),
        );
        let mut out = Vec::with_capacity(2 * self.robots.len());
        for i in 0..self.robots.len() {
            let (shared, detail) = self.observe(i);
            out.push(wire(TeamMessage::Shared(shared)));
            out.push(wire(TeamMessage::Detail(detail)));
        }
        out
    }

    fn observe(&mut self, i: usize) -> (SharedState, WorldModelDetail) {
        let p = self.params;
        let pose = self.robots[i].pose;
        let id = i as u8 + 1;
        let noise = p.noise_m;
        let seen_ball = self.ball.distance(pose.position) < p.view_m;
        let ball_pos = Point2::new(self.ball.x + self.rng.gauss(noise), self.ball.y + self.rng.gauss(noise));
        let mut obstacles = Vec::new();
        let mut outlines = Vec::new();
        let others: Vec<(u16, Point2<touchline_agent::frames::Field>)> = self
            .robots
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(j, m)| (j as u16 + 1, m.pose.position))
            .chain(self.opponents.iter().enumerate().map(|(j, m)| (100 + j as u16, m.pose.position)))
            .collect();
        for (oid, at) in others {
            if at.distance(pose.position) > p.view_m {
                continue;
            }
            let seen = Point2::new(at.x + self.rng.gauss(noise * 2.0), at.y + self.rng.gauss(noise * 2.0));
            let radius = 0.25 + self.rng.gauss(0.01);
            obstacles.push(ObstacleRecord { position: seen, id: oid, radius, seen: true });
            let side = (seen - pose.position).normalized();
            let across = Vec2::new(-side.y, side.x) * radius;
            outlines.push(ObstacleOutline { left: seen + across, right: seen - across, id: oid });
        }
        let mut line_points: Vec<Point2<Robot>> = Vec::new();
        let near: Vec<Point2<touchline_agent::frames::Field>> =
            self.lines.iter().copied().filter(|q| q.distance(pose.position) < p.view_m).collect();
        if !near.is_empty() {
            for _ in 0..p.line_points.min(near.len()) {
                let q = near[(self.rng.next() % near.len() as u64) as usize];
                let r = pose.to_robot(q);
                line_points.push(Point2::new(r.x + self.rng.gauss(noise), r.y + self.rng.gauss(noise)));
            }
        }
        let relative = pose.to_robot(ball_pos);
        let m = &self.robots[i];
        let shared = SharedState {
            robot: RobotRecord {
                id,
                role: if i == 0 { Role::Goalie } else { [Role::Striker, Role::Midfielder][i % 2] },
                behaviour: Behaviour::ALL[(self.cycle as usize / 30 + i) % Behaviour::ALL.len()],
                pose: Pose2::new(
                    pose.position.x + self.rng.gauss(0.01),
                    pose.position.y + self.rng.gauss(0.01),
                    pose.heading + self.rng.gauss(0.005),
                ),
                velocity: FieldVelocity {
                    linear: Vec2::new(m.velocity.x + self.rng.gauss(0.02), m.velocity.y + self.rng.gauss(0.02)),
                    angular: 0.3 + self.rng.gauss(0.05),
                },
                battery: self.battery as f32,
                localization_quality: (0.85 + self.rng.gauss(0.05)).clamp(0.0, 1.0) as f32,
                ..RobotRecord::default()
            },
            ball: BallRecord {
                position: ball_pos,
                relative,
                velocity: Vec2::new(self.ball_velocity.x + self.rng.gauss(0.05), self.ball_velocity.y),
                visible: seen_ball,
                engaged: false,
            },
            obstacles,
            agent_time: self.time + i as f64 * 0.003,
            cycle: self.cycle,
            coordination: Default::default(),
        };
        let detail = WorldModelDetail {
            robot: id,
            agent_time: shared.agent_time,
            line_points,
            ball_measurements: if seen_ball { vec![relative] } else { Vec::new() },
            obstacles: outlines,
            trajectory: Vec::new(),
            crossing: None,
        };
        (shared, detail)
    }
}

/// A message as it arrives: through the codec, at its precision.
fn wire(message: TeamMessage) -> TeamMessage {
    let bytes = match &message {
        TeamMessage::Shared(s) => encode_shared_state(s, 0),
        TeamMessage::Detail(d) => encode_detail(d, 0),
        _ => return message,
    };
    match decode(&bytes).map(|d| d.body) {
        Ok(Body::SharedState(s)) => TeamMessage::Shared(s),
        Ok(Body::Detail(d)) => TeamMessage::Detail(d),
        _ => message,
    }
}

/// Points every 5 cm along an MSL field's lines: touch and goal lines, the
/// halfway line, the centre circle and the goal areas.
fn field_lines(hl: f64, hw: f64) -> Vec<Point2<touchline_agent::frames::Field>> {
    let step = 0.05;
    let mut out = Vec::new();
    let mut segment = |a: (f64, f64), b: (f64, f64)| {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let n = (len / step) as usize;
        for k in 0..=n {
            let t = k as f64 / n.max(1) as f64;
            out.push(Point2::new(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
        }
    };
    segment((-hl, -hw), (hl, -hw));
    segment((-hl, hw), (hl, hw));
    segment((-hl, -hw), (-hl, hw));
    segment((hl, -hw), (hl, hw));
    segment((0.0, -hw), (0.0, hw));
    for s in [-1.0, 1.0] {
        let x = s * hl;
        segment((x, -3.25), (x - s * 2.25, -3.25));
        segment((x - s * 2.25, -3.25), (x - s * 2.25, 3.25));
        segment((x - s * 2.25, 3.25), (x, 3.25));
    }
    let n = (std::f64::consts::TAU * 2.0 / step) as usize;
    for k in 0..n {
        let a = k as f64 / n as f64 * std::f64::consts::TAU;
        out.push(Point2::new(2.0 * a.cos(), 2.0 * a.sin()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_is_every_robots_share_and_detail_and_they_vary() {
        let mut m = SyntheticMatch::new(SynthParams::MSL_FIVE, 1);
        let a = m.step();
        let b = m.step();
        assert_eq!(a.len(), 10);
        let poses = |v: &[TeamMessage]| -> Vec<(f64, f64)> {
            v.iter()
                .filter_map(|x| match x {
                    TeamMessage::Shared(s) => Some((s.robot.pose.position.x, s.robot.pose.position.y)),
                    _ => None,
                })
                .collect()
        };
        assert_eq!(poses(&a).len(), 5);
        assert_ne!(poses(&a), poses(&b));
        let points: usize = a
            .iter()
            .map(|x| match x {
                TeamMessage::Detail(d) => d.line_points.len(),
                _ => 0,
            })
            .sum();
        assert!(points > 0);
        // Deterministic from the seed.
        let mut again = SyntheticMatch::new(SynthParams::MSL_FIVE, 1);
        assert_eq!(again.step(), a);
    }
}
