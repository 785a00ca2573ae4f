//! Camera images into the match log, on the operator's request (the
//! robot's-eye viewer's "Log images"): the station asks the chosen
//! humanoid for one image of the chosen camera every period and logs each
//! that comes back as `foxglove.CompressedImage` on
//! `/robot/<N>/camera/<top|bottom>`, so that Foxglove and other MCAP tools
//! show them beside Touchline's own channels.

use std::time::{Duration, Instant};
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::CameraImageMessage;

/// What to log: one robot's camera, an image every `period_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageLogRequest {
    pub robot: RobotId,
    pub camera: CameraId,
    pub period_s: f64,
}

/// The fastest rate an operator may ask for: the NAO's cameras give 30 frames a second.
pub const MIN_PERIOD_S: f64 = 1.0 / 30.0;

/// The request in force and how it is going.
#[derive(Clone, Debug, Default)]
pub struct ImageLog {
    request: Option<ImageLogRequest>,
    last_asked: Option<Instant>,
    /// Images logged since the request began.
    pub logged: u64,
    /// Request ids of images already logged, so a repeated image is logged once.
    last_logged: Option<(RobotId, u32)>,
}

impl ImageLog {
    /// Starts, changes or (with `None`) stops logging.
    pub fn set(&mut self, request: Option<ImageLogRequest>) {
        let request = request
            .filter(|r| r.period_s.is_finite())
            .map(|r| ImageLogRequest { period_s: r.period_s.max(MIN_PERIOD_S), ..r });
        if request != self.request {
            self.request = request;
            self.last_asked = None;
            self.logged = 0;
        }
    }

    pub fn request(&self) -> Option<ImageLogRequest> {
        self.request
    }

    /// The robot and camera to ask for an image now, once a period.
    pub fn due(&mut self, now: Instant) -> Option<(RobotId, CameraId)> {
        let r = self.request?;
        let period = Duration::from_secs_f64(r.period_s);
        if self.last_asked.is_some_and(|t| now.duration_since(t) < period) {
            return None;
        }
        self.last_asked = Some(now);
        Some((r.robot, r.camera))
    }

    /// Whether `image` should go into the log (and notes that it did).
    pub fn take(&mut self, image: &CameraImageMessage) -> bool {
        let Some(r) = self.request else { return false };
        let key = (image.robot, image.request);
        if image.robot != r.robot || image.camera != r.camera || self.last_logged == Some(key) {
            return false;
        }
        self.last_logged = Some(key);
        self.logged += 1;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::humanoid::camera_pose::ImuAngles;

    fn image(robot: RobotId, camera: CameraId, request: u32) -> CameraImageMessage {
        CameraImageMessage {
            robot,
            camera,
            request,
            capture_time: 1.0,
            neck: [0.0; 2],
            imu: ImuAngles::default(),
            png: vec![1],
        }
    }

    #[test]
    fn asks_once_a_period_and_logs_only_the_chosen_camera_once() {
        let mut log = ImageLog::default();
        let t0 = Instant::now();
        assert_eq!(log.due(t0), None, "nothing asked");
        log.set(Some(ImageLogRequest { robot: 2, camera: CameraId::Top, period_s: 0.5 }));
        assert_eq!(log.due(t0), Some((2, CameraId::Top)));
        assert_eq!(log.due(t0 + Duration::from_millis(400)), None);
        assert_eq!(log.due(t0 + Duration::from_millis(500)), Some((2, CameraId::Top)));
        assert!(log.take(&image(2, CameraId::Top, 7)));
        assert!(!log.take(&image(2, CameraId::Top, 7)), "the same image twice");
        assert!(!log.take(&image(2, CameraId::Bottom, 8)), "the other camera");
        assert!(!log.take(&image(3, CameraId::Top, 9)), "another robot");
        assert_eq!(log.logged, 1);
        // Faster than the camera is clamped; stopping stops.
        log.set(Some(ImageLogRequest { robot: 2, camera: CameraId::Top, period_s: 0.0 }));
        assert_eq!(log.request().unwrap().period_s, MIN_PERIOD_S);
        log.set(None);
        assert_eq!(log.due(t0 + Duration::from_secs(9)), None);
        assert!(!log.take(&image(2, CameraId::Top, 10)));
    }
}
