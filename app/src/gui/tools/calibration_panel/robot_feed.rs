//! The calibration panel's frames from a humanoid robot over the team
//! network (thesis §6.2.2, "a live feed from a NAO robot's camera"; issue
//! 21): a robot process (`touchline agent --league spl` on the simulator's
//! body, or a robot's own) is asked for one image of the chosen camera every
//! frame period, and its newest image comes with the head's joints and the
//! torso's angles at capture, which are group (a) of the panel.

use super::decode_image;
use crate::station::RemoteCommand;
use crate::station::view::StationView;
use std::time::{Duration, Instant};
use touchline_agent::frames::Pose2;
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::CameraImageMessage;
use touchline_sim::sensors::camera_render::CameraImage;

/// The humanoid robot the panel shows, and its newest image.
#[derive(Default)]
pub struct RobotFeed {
    /// The robot chosen; the first humanoid heard until one is.
    pub robot: Option<RobotId>,
    /// Humanoids the station hears.
    pub heard: Vec<RobotId>,
    /// The newest image of the chosen robot and camera.
    pub latest: Option<CameraImageMessage>,
    /// Where the robot believes it stands (its shared state): the field-line overlay's pose.
    pub pose: Option<Pose2>,
    decoded: Option<(u32, Result<CameraImage, String>)>,
    asked: Option<Instant>,
    outbox: Vec<RemoteCommand>,
    /// Why a request could not be sent, from the station.
    pub error: Option<String>,
}

impl RobotFeed {
    /// Once a UI frame: the humanoids heard, the newest image of the chosen
    /// one, and a request for the next once `period` has passed. True when
    /// a new image came.
    pub fn update(&mut self, view: &StationView, camera: CameraId, period: Duration, now: Instant) -> bool {
        let humanoid_league = view.league.league.is_humanoid();
        self.heard = view
            .robots
            .keys()
            .copied()
            .filter(|id| humanoid_league || view.humanoid.contains_key(id))
            .chain(view.camera_images.keys().copied())
            .collect();
        self.heard.sort_unstable();
        self.heard.dedup();
        let robot = match self.robot.filter(|r| self.heard.contains(r)).or(self.heard.first().copied()) {
            Some(r) => r,
            None => return false,
        };
        self.robot = Some(robot);
        self.pose = view.robots.get(&robot).map(|e| e.shared.robot.pose);
        if self.asked.is_none_or(|t| now.duration_since(t) >= period) {
            self.outbox.push(RemoteCommand::Camera { robot, camera });
            self.asked = Some(now);
        }
        let newer = view.camera_images.get(&robot).filter(|i| {
            i.camera == camera && self.latest.as_ref().is_none_or(|l| l.robot != robot || l.request != i.request)
        });
        match newer {
            Some(img) => {
                self.latest = Some(img.clone());
                true
            }
            None => false,
        }
    }

    /// The requests to send (the window sends them through its source).
    pub fn take_commands(&mut self) -> Vec<RemoteCommand> {
        std::mem::take(&mut self.outbox)
    }

    /// The newest image, decoded once.
    pub fn image(&mut self) -> Result<CameraImage, String> {
        let Some(latest) = &self.latest else {
            return Err(match self.robot {
                None => "no humanoid heard: start one (touchline sim --league spl, touchline agent --league spl \
                         --robot 1) with this station's team set-up"
                    .into(),
                Some(r) => format!("waiting for robot {r}'s camera: a robot on LoLA alone sends none"),
            });
        };
        if self.decoded.as_ref().is_none_or(|(request, _)| *request != latest.request) {
            self.decoded = Some((latest.request, decode_image(&latest.png)));
        }
        self.decoded.as_ref().map(|(_, img)| img.clone()).unwrap_or_else(|| Err("no image".into()))
    }

    /// HeadYaw and HeadPitch at the newest image's capture.
    pub fn neck(&self) -> Option<[f64; 2]> {
        self.latest.as_ref().map(|l| l.neck)
    }

    /// Forgets the image (another robot or camera was chosen).
    pub fn clear(&mut self) {
        self.latest = None;
        self.decoded = None;
        self.asked = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use touchline_agent::humanoid::camera_pose::ImuAngles;
    use touchline_agent::league::LeagueProfile;

    fn png() -> Vec<u8> {
        let img = image::RgbImage::from_pixel(4, 3, image::Rgb([10, 200, 30]));
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Png).unwrap();
        out.into_inner()
    }

    #[test]
    fn it_asks_each_period_and_takes_the_newest_image_of_its_robot() {
        let spl = LeagueProfile::from_toml(crate::runtime::match_run::BUILTIN_SPL_LEAGUE, "spl.toml").unwrap();
        let mut view = StationView::empty(Arc::new(spl));
        let mut feed = RobotFeed::default();
        let t0 = Instant::now();
        let period = Duration::from_millis(500);
        assert!(!feed.update(&view, CameraId::Top, period, t0));
        assert!(feed.take_commands().is_empty(), "nobody to ask");
        assert!(feed.image().unwrap_err().contains("no humanoid heard"));
        view.robots.insert(4, Default::default());
        feed.update(&view, CameraId::Top, period, t0);
        assert!(matches!(feed.take_commands()[..], [RemoteCommand::Camera { robot: 4, camera: CameraId::Top }]));
        feed.update(&view, CameraId::Top, period, t0 + Duration::from_millis(100));
        assert!(feed.take_commands().is_empty(), "not before the period");
        let image = CameraImageMessage {
            robot: 4,
            camera: CameraId::Top,
            request: 1,
            capture_time: 2.0,
            neck: [0.3, 0.1],
            imu: ImuAngles::default(),
            png: png(),
        };
        view.camera_images.insert(4, image);
        assert!(feed.update(&view, CameraId::Top, period, t0 + Duration::from_millis(600)));
        assert_eq!(feed.take_commands().len(), 1);
        assert!(!feed.update(&view, CameraId::Top, period, t0 + Duration::from_millis(700)), "the same image");
        assert_eq!((feed.image().unwrap().width, feed.neck()), (4, Some([0.3, 0.1])));
        // An image of the other camera is not this one's.
        feed.clear();
        assert!(!feed.update(&view, CameraId::Bottom, period, t0 + Duration::from_millis(800)));
    }
}
