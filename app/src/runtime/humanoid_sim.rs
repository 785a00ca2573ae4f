//! `touchline sim --league spl`: the simulated SPL match's home bodies
//! served in real time to humanoid agents elsewhere (issue 21), every 10 ms:
//! over the local RTDB (`net/src/rtdb/humanoid_link.rs`: each body's frame
//! with its camera frames, the agent's command back), or as LoLA would
//! (`--lola DIR`: robot N's socket at `DIR/robocup-N`, a sensor frame every
//! 12 ms, the actuator frame back; a thread per socket, so that its answer
//! times are measured to the microsecond). A body whose agent falls silent
//! for the match's `command_timeout` goes soft and stands (the safe state),
//! and the report says when, after its last command.

use crate::runtime::StopWhen;
use crate::runtime::match_run::quantile;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use touchline_agent::humanoid::body_model::BodyModel;
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::humanoid_io::{CameraShot, HumanoidCommand, HumanoidSensorFrame};
use touchline_agent::humanoid::projection::{CameraConfig, Projector};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::messages::CursorApplied;
use touchline_agent::worldstate::{RobotId, TeamColour};
use touchline_net::codec::{CameraImageMessage, chunk_image};
use touchline_net::lola::humanoid_frames::{command_from_lola, lola_from_frame};
use touchline_net::lola::{LOLA_PERIOD_S, LolaJointMap, LolaLinkParams, LolaServer, LolaServerError};
use touchline_net::rtdb::HumanoidBodyLink;
use touchline_net::team::unix_now_us;
use touchline_sim::matches::spl_match::SplMatch;
use touchline_sim::sensors::camera_image::{CameraImageParams, CameraRenderer, FrameRequest};
use touchline_sim::sensors::camera_scene::OtherRobot;

/// How the bodies reach their agents.
#[derive(Clone, Debug, PartialEq)]
pub enum HumanoidBodies {
    /// The local RTDB's humanoid services, in this domain.
    Rtdb { domain: String },
    /// One LoLA socket per robot in this folder.
    Lola { dir: PathBuf },
}

/// Robot `robot`'s LoLA socket when the simulator serves LoLA in `dir`.
pub fn lola_socket(dir: &Path, robot: RobotId) -> PathBuf {
    dir.join(format!("robocup-{robot}"))
}

/// A body that went soft when its agent fell silent.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SoftStop {
    pub robot: RobotId,
    /// Wall clock of the last command it heard, µs since the Unix epoch.
    pub last_command_unix_us: u64,
    /// Wall clock of the step it went soft in.
    pub soft_unix_us: u64,
    pub soft_after_last_command_ms: f64,
}

/// One LoLA socket's traffic, as LoLA sees it.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LolaServed {
    pub robot: RobotId,
    pub socket: PathBuf,
    pub connections: u64,
    pub frames_sent: u64,
    pub answers: u64,
    /// Sensor frames with no actuator frame back before the next was due.
    pub frames_missed: u64,
    /// Ticks this side woke too late for (the simulator's own scheduling, not the agent's).
    pub late_ticks: u64,
    pub answer_ms_p50: f64,
    pub answer_ms_p99: f64,
    pub answer_ms_max: f64,
    /// Connections that ended in bad input or an I/O error, by message.
    pub errors: Vec<String>,
}

#[derive(Debug, Serialize)]
pub struct SplSimReport {
    pub league: String,
    pub transport: &'static str,
    pub robots: Vec<RobotId>,
    pub sim_seconds: f64,
    pub wall_seconds: f64,
    pub frames_published: u64,
    pub commands_received: u64,
    pub score: [u32; 2],
    pub interrupted: bool,
    pub soft_stops: Vec<SoftStop>,
    /// Camera images grabbed on request, and requests that got none (the
    /// robot lying down, or an image too large to send).
    pub images_sent: u64,
    pub images_refused: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lola: Option<Vec<LolaServed>>,
}

/// The newest command from a robot's agent and when it came (wall clock).
type CommandSlot = Arc<Mutex<Option<(HumanoidCommand, u64)>>>;

enum Served {
    Rtdb(Vec<(RobotId, HumanoidBodyLink)>),
    Lola(Vec<LolaThread>),
}

struct LolaThread {
    robot: RobotId,
    frame: Arc<Mutex<Option<HumanoidSensorFrame>>>,
    command: CommandSlot,
    thread: std::thread::JoinHandle<LolaServed>,
}

/// Serves `game`'s home robots `robots` as team `team` until `stop`.
pub fn run_spl_sim(
    mut game: SplMatch,
    team: TeamColour,
    robots: &[RobotId],
    bodies: &HumanoidBodies,
    stop: StopWhen,
) -> anyhow::Result<SplSimReport> {
    let ids: Vec<RobotId> = game.home().iter().map(|r| r.agent.id()).filter(|id| robots.contains(id)).collect();
    let quit = Arc::new(AtomicBool::new(false));
    let mut served = match bodies {
        HumanoidBodies::Rtdb { domain } => Served::Rtdb(
            ids.iter().map(|&id| Ok((id, HumanoidBodyLink::open(domain, team, id)?))).collect::<anyhow::Result<_>>()?,
        ),
        HumanoidBodies::Lola { dir } => {
            let model = game.kit.model.clone();
            let mut threads = Vec::new();
            for &robot in &ids {
                threads.push(spawn_lola(robot, &lola_socket(dir, robot), &model, quit.clone())?);
            }
            Served::Lola(threads)
        }
    };
    let dt = Duration::from_secs_f64(game.dt());
    let started = Instant::now();
    let mut next = started;
    let (mut frames, mut commands_received) = (0u64, 0u64);
    let mut latest: Vec<Option<(HumanoidCommand, f64)>> = vec![None; game.home().len()];
    let mut heard_us: Vec<Option<u64>> = vec![None; game.home().len()];
    let mut applied: Vec<Option<CursorApplied>> = vec![None; game.home().len()];
    let mut was_soft: Vec<bool> = vec![true; game.home().len()];
    let mut soft_stops = Vec::new();
    let mut interrupted = false;
    // The newest camera request each body answered, and the images sent.
    let mut shots: Vec<Option<u32>> = vec![None; game.home().len()];
    let (mut images_sent, mut images_refused) = (0u64, 0u64);
    let mut grabber = Grabber::spawn(game.kit.profile.clone())?;
    let index = |game: &SplMatch, id: RobotId| game.home().iter().position(|r| r.agent.id() == id);
    while !stop.due(started) {
        let now_sim = game.time();
        let mut take = |id: RobotId, cmd: HumanoidCommand, at_us: u64, game: &SplMatch| {
            if let Some(i) = index(game, id) {
                commands_received += 1;
                let stamp = cmd.cursor_stamp_unix_us;
                if stamp != 0 && applied[i].is_none_or(|a| a.stamp_unix_us != stamp) {
                    applied[i] = Some(CursorApplied { stamp_unix_us: stamp, at_unix_us: unix_now_us() });
                }
                heard_us[i] = Some(at_us);
                latest[i] = Some((cmd, now_sim));
            }
        };
        match &mut served {
            Served::Rtdb(links) => {
                for (id, link) in links.iter_mut() {
                    for cmd in link.take_commands()? {
                        take(*id, cmd, unix_now_us(), &game);
                    }
                }
            }
            Served::Lola(threads) => {
                for t in threads.iter() {
                    if let Some((cmd, at)) = t.command.lock().ok().and_then(|mut c| c.take()) {
                        take(t.robot, cmd, at, &game);
                    }
                }
            }
        }
        let mut out = game.step_served(&latest, team);
        let now_us = unix_now_us();
        for (i, r) in game.home().iter().enumerate() {
            let soft = r.soft_since().is_some();
            if soft
                && !was_soft[i]
                && let Some(last) = heard_us[i]
            {
                soft_stops.push(SoftStop {
                    robot: r.agent.id(),
                    last_command_unix_us: last,
                    soft_unix_us: now_us,
                    soft_after_last_command_ms: now_us.saturating_sub(last) as f64 / 1000.0,
                });
            }
            was_soft[i] = soft;
        }
        for (i, f) in out.iter_mut().enumerate() {
            f.cursor_applied = applied[i];
        }
        match &served {
            Served::Rtdb(links) => {
                for (id, link) in links {
                    if let Some(f) = out.iter().find(|f| f.robot == *id) {
                        link.publish(f)?;
                        frames += 1;
                    }
                    // A camera image asked for: rendered beside the loop, one at a time.
                    let Some(i) = index(&game, *id) else { continue };
                    let Some(shot) = latest[i].as_ref().and_then(|(c, _)| c.camera_request) else { continue };
                    if shots[i] == Some(shot.request) || grabber.busy {
                        continue;
                    }
                    shots[i] = Some(shot.request);
                    match grab_job(&game, i, shot) {
                        Some(job) => {
                            // The thread lives as long as the loop.
                            grabber.busy = grabber.jobs.send(job).is_ok();
                        }
                        None => images_refused += 1,
                    }
                }
                // An image done: its chunks to the robot's agent.
                if let Ok(done) = grabber.done.try_recv() {
                    grabber.busy = false;
                    let link = done.as_ref().and_then(|img| links.iter().find(|(id, _)| *id == img.robot));
                    match (done.as_ref().map(chunk_image), link) {
                        (Some(Ok(chunks)), Some((_, link))) => {
                            link.publish_chunks(&chunks)?;
                            images_sent += 1;
                        }
                        _ => images_refused += 1,
                    }
                }
            }
            Served::Lola(threads) => {
                for t in threads {
                    if let Some(f) = out.iter().find(|f| f.robot == t.robot)
                        && let Ok(mut slot) = t.frame.lock()
                    {
                        *slot = Some(f.clone());
                        frames += 1;
                    }
                }
            }
        }
        next += dt;
        let wait = next.saturating_duration_since(Instant::now());
        let signalled = match &served {
            Served::Rtdb(links) => links.first().is_some_and(|(_, l)| l.wait(wait).is_err()),
            Served::Lola(_) => {
                std::thread::sleep(wait);
                touchline_net::rtdb::poll_shutdown()
            }
        };
        if signalled {
            interrupted = true;
            break;
        }
    }
    quit.store(true, Ordering::Relaxed);
    let lola = match served {
        Served::Lola(threads) => Some(threads.into_iter().filter_map(|t| t.thread.join().ok()).collect()),
        Served::Rtdb(_) => None,
    };
    Ok(SplSimReport {
        league: game.kit.profile.league.name().to_string(),
        transport: match bodies {
            HumanoidBodies::Rtdb { .. } => "rtdb",
            HumanoidBodies::Lola { .. } => "lola",
        },
        robots: ids,
        sim_seconds: game.time(),
        wall_seconds: started.elapsed().as_secs_f64(),
        frames_published: frames,
        commands_received,
        score: game.score(),
        interrupted,
        soft_stops,
        images_sent,
        images_refused,
        lola,
    })
}

/// One camera image to grab: the true camera at its true pose now.
struct GrabJob {
    robot: RobotId,
    shot: CameraShot,
    config: CameraConfig,
    pose: CameraPose,
    robot_pose: touchline_agent::frames::Pose2,
    time: f64,
    neck: [f64; 2],
    imu: touchline_agent::humanoid::camera_pose::ImuAngles,
    /// What else is in the world: the ball and every other robot.
    ball: touchline_agent::frames::Point2<touchline_agent::frames::Field>,
    others: Vec<OtherRobot>,
}

/// What home robot `i`'s camera sees now, to render; `None` while it lies down.
fn grab_job(game: &SplMatch, i: usize, shot: CameraShot) -> Option<GrabJob> {
    let r = &game.home()[i];
    let model = r.body.model();
    let joint = |name| model.joint_id(name).and_then(|j| r.body.joints().get(j)).unwrap_or(0.0);
    let me = r.body.pose();
    let team = |team| move |pose: touchline_agent::frames::Pose2| OtherRobot { pose, team };
    let others = game
        .home()
        .iter()
        .map(|o| o.body.pose())
        .filter(|p| p.position.distance(me.position) > 0.0)
        .map(team(TeamColour::Cyan))
        .chain(game.away_poses().into_iter().map(team(TeamColour::Magenta)))
        .collect();
    Some(GrabJob {
        robot: r.agent.id(),
        ball: game.ball(),
        others,
        shot,
        config: r.body.true_camera(shot.camera).clone(),
        pose: r.body.true_camera_pose(shot.camera)?,
        robot_pose: r.body.pose(),
        time: game.time(),
        neck: [joint("HeadYaw"), joint("HeadPitch")],
        imu: r.body.torso(),
    })
}

/// Renders camera images beside the bodies' loop, one at a time, so that
/// a request never delays a body's 10 ms step; the image is a PNG.
struct Grabber {
    jobs: std::sync::mpsc::Sender<GrabJob>,
    done: std::sync::mpsc::Receiver<Option<CameraImageMessage>>,
    busy: bool,
}

impl Grabber {
    fn spawn(profile: Arc<LeagueProfile>) -> std::io::Result<Self> {
        let (jobs, inbox) = std::sync::mpsc::channel::<GrabJob>();
        let (outbox, done) = std::sync::mpsc::channel();
        std::thread::Builder::new().name("camera".into()).spawn(move || {
            // The same realistic camera as `match --vision images`, at the camera's full size.
            let mut renderer = CameraRenderer::new(&profile, &CameraImageParams::builtin());
            for job in inbox {
                let projector = Projector::new(&job.config);
                let request = FrameRequest {
                    robot: job.robot_pose,
                    projector: &projector,
                    pose: &job.pose,
                    ball: Some(renderer.ball_at(job.ball)),
                    others: &job.others,
                    head_rate: [0.0; 2],
                    time: job.time,
                };
                let mut rng = SimRng::seeded(u64::from(job.shot.request)).fork(u64::from(job.robot));
                let frame = renderer.render(&request, &mut rng);
                let (width, height) = (frame.image.width(), frame.image.height());
                // JPEG: a noisy frame as PNG would not fit one image's chunks.
                let quality = renderer.params().output.jpeg_quality;
                let png = image::RgbImage::from_raw(width, height, frame.image.to_rgb()).and_then(|rgb| {
                    let mut jpeg = Vec::new();
                    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, quality)
                        .encode_image(&rgb)
                        .ok()
                        .map(|_| jpeg)
                });
                let message = png.map(|png| CameraImageMessage {
                    robot: job.robot,
                    camera: job.shot.camera,
                    request: job.shot.request,
                    capture_time: job.time,
                    neck: job.neck,
                    imu: job.imu,
                    png,
                });
                if outbox.send(message).is_err() {
                    break;
                }
            }
        })?;
        Ok(Self { jobs, done, busy: false })
    }
}

/// Robot `robot`'s LoLA socket at `path`, served from its own thread.
fn spawn_lola(robot: RobotId, path: &Path, model: &BodyModel, quit: Arc<AtomicBool>) -> anyhow::Result<LolaThread> {
    let server = LolaServer::bind(path)?;
    let map = LolaJointMap::new(model)?;
    let frame: Arc<Mutex<Option<HumanoidSensorFrame>>> = Arc::default();
    let command: CommandSlot = Arc::default();
    let (f, c) = (frame.clone(), command.clone());
    let thread = std::thread::Builder::new()
        .name(format!("lola-{robot}"))
        .spawn(move || serve_lola(robot, &server, &map, &f, &c, &quit))?;
    Ok(LolaThread { robot, frame, command, thread })
}

/// LoLA's loop for one robot: a client at a time; every 12 ms the newest
/// body frame out, and whatever actuator frame comes back before the next
/// is due in as the body's command.
fn serve_lola(
    robot: RobotId,
    server: &LolaServer,
    map: &LolaJointMap,
    frame: &Mutex<Option<HumanoidSensorFrame>>,
    command: &Mutex<Option<(HumanoidCommand, u64)>>,
    quit: &AtomicBool,
) -> LolaServed {
    let params = LolaLinkParams::builtin();
    let period = Duration::from_secs_f64(LOLA_PERIOD_S);
    let mut report = LolaServed { robot, socket: server.path().to_path_buf(), ..LolaServed::default() };
    let mut answers_ms = Vec::new();
    while !quit.load(Ordering::Relaxed) {
        let mut conn = match server.try_accept(params.max_frame_bytes) {
            Ok(Some(c)) => c,
            Ok(None) => {
                std::thread::sleep(Duration::from_millis(5));
                continue;
            }
            Err(e) => {
                report.errors.push(e.to_string());
                std::thread::sleep(Duration::from_millis(50));
                continue;
            }
        };
        report.connections += 1;
        let mut next = Instant::now();
        'connected: while !quit.load(Ordering::Relaxed) {
            let Some(f) = frame.lock().ok().and_then(|f| f.clone()) else {
                std::thread::sleep(Duration::from_millis(1));
                next = Instant::now();
                continue;
            };
            if let Err(e) = conn.send_sensors(&lola_from_frame(map, &f)) {
                if !matches!(e, LolaServerError::Closed) {
                    report.errors.push(e.to_string());
                }
                break;
            }
            report.frames_sent += 1;
            // LoLA's clock ticks on: a thread woken late does not send the
            // frames it owes in a burst, it takes up the beat from now.
            next += period;
            if next < Instant::now() {
                report.late_ticks += 1;
                next = Instant::now() + period;
            }
            let mut answered = false;
            // Everything that comes back before the next frame is due.
            loop {
                let left = next.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    break;
                }
                match conn.receive_actuators(left) {
                    Ok(Some(a)) => {
                        if !answered && let Some(l) = conn.reply_latency() {
                            answers_ms.push(l.as_secs_f64() * 1e3);
                            report.answers += 1;
                        }
                        answered = true;
                        if let Ok(mut slot) = command.lock() {
                            *slot = Some((command_from_lola(map, robot, &a), unix_now_us()));
                        }
                    }
                    Ok(None) => break,
                    Err(LolaServerError::Closed) => {
                        report.frames_missed += u64::from(!answered);
                        break 'connected;
                    }
                    // Bad bytes from the agent: counted; the body keeps its last good command.
                    Err(e) => report.errors.push(e.to_string()),
                }
            }
            report.frames_missed += u64::from(!answered);
        }
    }
    report.answer_ms_p50 = quantile(&answers_ms, 0.5);
    report.answer_ms_p99 = quantile(&answers_ms, 0.99);
    report.answer_ms_max = answers_ms.iter().copied().fold(0.0, f64::max);
    report
}
