//! A humanoid's body and agent on the local RTDB: the service pair
//! `{domain}/robot-{team}-{id}/humanoid-sensors` (body → agent: each camera
//! frame as its own datagram, then the [`HumanoidSensorFrame`] of the cycle)
//! and `…/humanoid-actuators` (agent → body, [`HumanoidCommand`]). The
//! names differ from the wheeled robot's, so a humanoid agent never takes an
//! MSL body's frames for its own (docs/ROBOTS.md lists both pairs).

use super::{Channel, Endpoint, RtdbError, Shutdown};
use crate::codec::{self, Body, CameraChunk};
use crate::team::unix_now_us;
use std::time::Duration;
use touchline_agent::humanoid::humanoid_io::{HumanoidCommand, HumanoidSensorFrame};
use touchline_agent::humanoid::vision_frame::VisionFrame;
use touchline_agent::worldstate::{RobotId, TeamColour};

/// Room for a few cycles of frames and camera frames, and one whole
/// camera image's chunks besides.
const HUMANOID_SENSORS: Channel = Channel { name: "humanoid-sensors", buffer: 12 + crate::codec::MAX_CHUNKS };
const HUMANOID_ACTUATORS: Channel = Channel { name: "humanoid-actuators", buffer: 4 };

/// The body's end: publishes sensor frames, takes commands.
pub struct HumanoidBodyLink {
    endpoint: Endpoint,
}

impl HumanoidBodyLink {
    /// Opens humanoid `id` of `team` in `domain`, whether or not its agent is up.
    pub fn open(domain: &str, team: TeamColour, id: RobotId) -> Result<Self, RtdbError> {
        let endpoint = Endpoint::open(domain, team, id, "humanoid-body", HUMANOID_SENSORS, HUMANOID_ACTUATORS)?;
        Ok(Self { endpoint })
    }

    /// Publishes the frame's camera frames, then the frame, stamped with the wall clock.
    pub fn publish(&self, frame: &HumanoidSensorFrame) -> Result<(), RtdbError> {
        let now = unix_now_us();
        for v in &frame.vision {
            self.endpoint.publish(&codec::encode_vision_frame(frame.robot, v, now))?;
        }
        self.endpoint.publish(&codec::encode_humanoid_sensors(frame, now))
    }

    /// One camera image's chunks, asked for by the station through the agent.
    pub fn publish_chunks(&self, chunks: &[CameraChunk]) -> Result<(), RtdbError> {
        let now = unix_now_us();
        for c in chunks {
            self.endpoint.publish(&codec::encode_camera_chunk(c, now))?;
        }
        Ok(())
    }

    /// The commands since the last call, oldest first; malformed samples are counted in [`Self::rejected`].
    pub fn take_commands(&mut self) -> Result<Vec<HumanoidCommand>, RtdbError> {
        self.endpoint.drain(|body| match body {
            Body::HumanoidCommand(c) => Some(c),
            _ => None,
        })
    }

    pub fn rejected(&self) -> u64 {
        self.endpoint.rejected
    }

    /// Sleeps for `period`; `Err(Shutdown)` once SIGINT or SIGTERM arrived.
    pub fn wait(&self, period: Duration) -> Result<(), Shutdown> {
        self.endpoint.wait(period)
    }
}

/// The agent's end: publishes commands, takes sensor frames with their camera frames.
pub struct HumanoidAgentLink {
    endpoint: Endpoint,
    robot: RobotId,
    /// Camera frames that arrived ahead of their sensor frame.
    pending: Vec<VisionFrame>,
    /// Camera images' chunks, for the station.
    chunks: Vec<CameraChunk>,
}

enum Sample {
    Frame(HumanoidSensorFrame),
    Vision(VisionFrame),
    Chunk(CameraChunk),
}

impl HumanoidAgentLink {
    pub fn open(domain: &str, team: TeamColour, id: RobotId) -> Result<Self, RtdbError> {
        let endpoint = Endpoint::open(domain, team, id, "humanoid-agent", HUMANOID_ACTUATORS, HUMANOID_SENSORS)?;
        Ok(Self { endpoint, robot: id, pending: Vec::new(), chunks: Vec::new() })
    }

    pub fn publish_command(&self, command: &HumanoidCommand) -> Result<(), RtdbError> {
        self.endpoint.publish(&codec::encode_humanoid_command(command, unix_now_us()))
    }

    /// The newest sensor frame since the last call, carrying every camera
    /// frame that arrived since the previous one returned (none is lost
    /// when frames are skipped). Another robot's samples are rejected.
    pub fn latest_sensors(&mut self) -> Result<Option<HumanoidSensorFrame>, RtdbError> {
        let robot = self.robot;
        let samples = self.endpoint.drain(|body| match body {
            Body::HumanoidSensors(f) if f.robot == robot => Some(Sample::Frame(f)),
            Body::HumanoidVision(r, v) if r == robot => Some(Sample::Vision(v)),
            Body::CameraChunk(c) if c.robot == robot => Some(Sample::Chunk(c)),
            _ => None,
        })?;
        let mut newest = None;
        for s in samples {
            match s {
                Sample::Vision(v) => self.pending.push(v),
                Sample::Chunk(c) => self.chunks.push(c),
                Sample::Frame(f) => newest = Some(f),
            }
        }
        Ok(newest.map(|mut f| {
            f.vision = std::mem::take(&mut self.pending);
            f
        }))
    }

    pub fn rejected(&self) -> u64 {
        self.endpoint.rejected
    }

    /// Camera images' chunks that came since the last call (read with the frames).
    pub fn take_camera_chunks(&mut self) -> Vec<CameraChunk> {
        std::mem::take(&mut self.chunks)
    }

    /// Sleeps for `period`; `Err(Shutdown)` once SIGINT or SIGTERM arrived.
    pub fn wait(&self, period: Duration) -> Result<(), Shutdown> {
        self.endpoint.wait(period)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::humanoid::body_model::CameraId;
    use touchline_agent::humanoid::humanoid_io::JointReading;
    use touchline_agent::humanoid::projection::Pixel;

    #[test]
    fn frames_reach_the_agent_with_their_camera_frames_and_commands_reach_the_body() {
        let domain = format!("hl-{}", std::process::id());
        let mut body = HumanoidBodyLink::open(&domain, TeamColour::Cyan, 2).unwrap();
        let mut agent = HumanoidAgentLink::open(&domain, TeamColour::Cyan, 2).unwrap();
        let vision = |t: f64| VisionFrame {
            camera: CameraId::Top,
            capture_time: t,
            line_pixels: vec![Pixel { u: 1.0, v: 2.0 }],
            ball: None,
            posts: Vec::new(),
        };
        for (k, t) in [0.01, 0.02].into_iter().enumerate() {
            let frame = HumanoidSensorFrame {
                robot: 2,
                time: t,
                joints: vec![JointReading::default(); 26],
                battery: 1.0,
                vision: vec![vision(t - 0.005); k + 1],
                ..HumanoidSensorFrame::default()
            };
            body.publish(&frame).unwrap();
        }
        let got = agent.latest_sensors().unwrap().expect("a frame");
        assert_eq!(got.time, 0.02);
        assert_eq!(got.vision.len(), 3, "the skipped frame's camera frame comes along");
        assert!(agent.latest_sensors().unwrap().is_none());
        agent.publish_command(&HumanoidCommand::safe(2)).unwrap();
        assert_eq!(body.take_commands().unwrap(), vec![HumanoidCommand::safe(2)]);
        assert_eq!((body.rejected(), agent.rejected()), (0, 0));
        drop((body, agent));
        let _ = super::super::remove_domain_files(&domain);
    }
}
