//! The humanoid agent as its own process (issue 21), end to end:
//! `touchline sim --league spl` serving NAO bodies, `touchline agent
//! --league spl` running on them over the RTDB or through LoLA, the
//! station hearing them, `touchline drive --league spl` walking one, the
//! monitor restarting a killed one while its body goes soft, and an agent
//! on a LoLA socket that sends bad input.
//!
//! Figures (cycle times, latencies, the soft and restart times) are printed
//! to stderr (`--nocapture`); the release figures are in the note.

use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::process::Child;
use std::time::{Duration, Instant};
use touchline_net::lola::{LOLA_PERIOD_S, LolaActuators, LolaSensors, LolaServer, LolaServerConn};

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish, sigterm};

/// Longest any wait here lasts; only that long when something is broken.
const PATIENCE: Duration = Duration::from_secs(30);

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no number {key} in {v}"))
}

#[test]
fn humanoid_agents_play_on_simulated_bodies_the_station_hears_them_and_drive_walks_one() {
    let s = Scratch::new("hum-rtdb", 42_000);
    let sim = s.spawn(&["sim", "--league", "spl", "--seconds", "16", "--json"]);
    let agents: Vec<Child> = ["1", "2"]
        .iter()
        .map(|r| s.spawn(&["agent", "--league", "spl", "--robot", r, "--seconds", "14", "--json"]))
        .collect();
    let station = s.spawn(&["station", "--headless", "--seconds", "10", "--json"]);
    std::thread::sleep(Duration::from_secs(2));
    let drive = s.spawn(&["drive", "--league", "spl", "--robot", "1", "--vx", "0.8", "--seconds", "2", "--json"]);
    let d = finish(drive, "drive");
    let st = finish(station, "station");
    let reports: Vec<Value> = agents.into_iter().map(|a| finish(a, "agent")).collect();
    let sim = finish(sim, "sim");
    eprintln!("drive: {d}\nstation: {st}\nagents: {reports:?}\nsim: {sim}");

    // The walk reached the body, and the dead-man stop halted it.
    assert!(num(&d, "commands_accepted") > 0.0 && num(&d, "latency_samples") > 0.0, "{d}");
    assert!(d["deadman_latency_ms"].is_number() && d["stop_latency_ms"].is_number(), "{d}");
    assert!(num(&d, "moved_m") > 0.05, "the walk's odometry moved: {d}");
    // The station heard both, with nothing it could not decode.
    assert_eq!(st["robots_heard"], serde_json::json!([1, 2]), "{st}");
    assert_eq!(num(&st, "decode_errors"), 0.0, "{st}");
    for r in &reports {
        assert!(num(r, "cycles") > 500.0, "a cycle per body frame: {r}");
        assert_eq!((num(r, "cycle_errors"), num(r, "agent_errors")), (0.0, 0.0), "{r}");
        assert!(num(&r["team_messages"], "largest_bytes") <= 128.0, "within the SPL's size: {r}");
        assert!(num(r, "shared_sent") > 0.0 && num(r, "team_decode_errors") == 0.0, "{r}");
        assert!(num(r, "look_arounds") >= 1.0, "it localizes by looking around: {r}");
        assert_eq!(r["body"], "rtdb");
    }
    assert!(num(&reports[0], "cursor_taken") >= num(&d, "commands_accepted"), "{d}");
    assert!(num(&reports[0], "telemetry_sent") > 0.0, "telemetry while the cursor drove: {}", reports[0]);
    // When the agents stopped, the bodies went soft.
    let soft = sim["soft_stops"].as_array().unwrap();
    for robot in [1, 2] {
        assert!(soft.iter().any(|x| x["robot"] == robot), "robot {robot} went soft at the end: {sim}");
    }
    assert!(leftover(&s).is_empty(), "{:?}", leftover(&s));
}

fn leftover(s: &Scratch) -> Vec<std::path::PathBuf> {
    touchline_net::rtdb::leftover_service_files(&s.domain)
}

#[test]
fn a_killed_humanoid_agent_leaves_its_body_soft_and_the_monitor_brings_it_back() {
    let s = Scratch::new("hum-kill", 44_000);
    let sim = s.spawn(&["sim", "--league", "spl", "--seconds", "14", "--json"]);
    let mut monitor = s.spawn(&["monitor", "--league", "spl", "--robots", "1,2", "--seconds", "11", "--json"]);
    let (tx, events) = std::sync::mpsc::channel::<Value>();
    let out = BufReader::new(monitor.stdout.take().unwrap());
    std::thread::spawn(move || {
        for line in out.lines().map_while(Result::ok) {
            if let Ok(v) = serde_json::from_str(&line)
                && tx.send(v).is_err()
            {
                break;
            }
        }
    });
    let wait_for = |what: &str, pick: &dyn Fn(&Value) -> bool| {
        let end = Instant::now() + PATIENCE;
        loop {
            let v = events
                .recv_timeout(end.saturating_duration_since(Instant::now()))
                .unwrap_or_else(|_| panic!("no {what}"));
            if pick(&v) {
                return v;
            }
        }
    };
    let running =
        wait_for("robot 2 on its body", &|v| v["event"] == "body" && v["robot"] == 2 && v["state"] == "running");
    std::thread::sleep(Duration::from_secs(1));
    let pid = running["pid"].as_u64().unwrap();
    let killed_at = common_unix_us();
    assert!(std::process::Command::new("kill").args(["-KILL", &pid.to_string()]).status().unwrap().success());
    let back = wait_for("robot 2 beating again", &|v| {
        v["event"] == "beating" && v["robot"] == 2 && v["pid"].as_u64() != Some(pid)
    });
    let back_ms = (back["unix_us"].as_u64().unwrap().saturating_sub(killed_at)) as f64 / 1000.0;
    let _ = wait_for("the report", &|v| v.get("restarts").is_some());
    assert!(monitor.wait().unwrap().success());
    let sim = finish(sim, "sim");
    let soft = sim["soft_stops"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["robot"] == 2 && x["soft_unix_us"].as_u64().unwrap() > killed_at)
        .cloned()
        .unwrap_or_else(|| panic!("robot 2's body never went soft after the kill: {sim}"));
    let soft_ms = (soft["soft_unix_us"].as_u64().unwrap().saturating_sub(killed_at)) as f64 / 1000.0;
    eprintln!("kill -9: body soft {soft_ms:.1} ms after the kill ({soft}), agent back {back_ms:.1} ms after it");
    // Its command timeout, not a timed figure: it went soft before the agent was back.
    assert!(soft["soft_unix_us"].as_u64() < back["unix_us"].as_u64(), "{soft} {back}");
}

fn common_unix_us() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_micros() as u64
}

#[test]
fn humanoid_agents_answer_the_simulators_lola_frame_by_frame() {
    let s = Scratch::new("hum-lola", 46_000);
    let dir = s.dir.join("lola");
    std::fs::create_dir_all(&dir).unwrap();
    let sim = s.spawn(&["sim", "--league", "spl", "--lola", dir.to_str().unwrap(), "--seconds", "9", "--json"]);
    let body = format!("lola:{}/robocup-1", dir.display());
    let agent = s.spawn(&["agent", "--league", "spl", "--robot", "1", "--body", &body, "--seconds", "7", "--json"]);
    let a = finish(agent, "agent");
    let sim = finish(sim, "sim");
    eprintln!("agent: {a}\nsim: {sim}");
    let lola = &a["lola"];
    assert!(num(lola, "frames") > 200.0 && num(lola, "answered") == num(lola, "frames"), "{a}");
    assert_eq!((num(lola, "decode_errors"), num(lola, "framing_errors")), (0.0, 0.0), "{a}");
    let served = sim["lola"].as_array().unwrap().iter().find(|l| l["robot"] == 1).cloned().unwrap();
    assert!(num(&served, "answers") > 200.0 && num(&served, "connections") == 1.0, "{served}");
    assert!(served["errors"].as_array().unwrap().is_empty(), "{served}");
    assert!(!dir.join("robocup-1").exists(), "the simulator removed its sockets");
}

/// LoLA's side in the test: a frame every 12 ms, the answer read back.
fn exchange(conn: &mut LolaServerConn, frame: &LolaSensors) -> Option<LolaActuators> {
    conn.send_sensors(frame).ok()?;
    conn.receive_actuators(Duration::from_secs_f64(LOLA_PERIOD_S * 20.0)).ok()?
}

fn good_frame() -> LolaSensors {
    let mut f = LolaSensors::default();
    f.battery.charge = 0.9;
    f.accelerometer = [0.0, 0.0, 9.81];
    f.fsr = [1.3; 8];
    f.stiffness = [1.0; 25];
    f
}

#[test]
fn bad_input_from_lola_makes_the_agent_go_soft_and_a_closed_socket_is_reconnected() {
    let s = Scratch::new("hum-badlola", 48_000);
    let path = s.dir.join("robocup");
    let server = LolaServer::bind(&path).unwrap();
    let body = format!("lola:{}", path.display());
    let agent = s.spawn(&["agent", "--league", "spl", "--robot", "2", "--body", &body, "--seconds", "60", "--json"]);
    let mut conn = server.accept(16_384).unwrap();
    let held = (0..20).filter_map(|_| exchange(&mut conn, &good_frame())).last().expect("answers to good frames");
    assert!(held.stiffness.iter().any(|s| *s > 0.5), "a standing robot holds its joints: {:?}", held.stiffness);
    // A NaN: refused, and the robot goes soft.
    let mut nan = good_frame();
    nan.position[3] = f32::NAN;
    let soft = exchange(&mut conn, &nan).expect("an answer to a bad frame");
    assert!(soft.stiffness.iter().all(|s| *s == 0.0), "the safe state: {:?}", soft.stiffness);
    // A truncated map, then a good frame: the stream resynchronises and good frames are answered again.
    let bytes = good_frame().encode();
    conn.send_raw(&bytes[..bytes.len() / 2]).unwrap();
    let recovered = (0..30).filter_map(|_| exchange(&mut conn, &good_frame())).last().expect("answers after garbage");
    assert!(recovered.stiffness.iter().any(|s| *s > 0.5), "{:?}", recovered.stiffness);
    // LoLA goes away and comes back: the agent connects again.
    drop(conn);
    let mut again = server.accept(16_384).unwrap();
    assert!((0..20).filter_map(|_| exchange(&mut again, &good_frame())).count() > 0, "answers after reconnecting");
    sigterm(&agent);
    let a = finish(agent, "agent");
    eprintln!("agent: {a}");
    let lola = &a["lola"];
    assert!(num(lola, "reconnects") >= 1.0 && num(lola, "disconnects") >= 1.0, "{a}");
    assert!(num(lola, "decode_errors") + num(lola, "framing_errors") >= 2.0, "{a}");
    assert!(num(lola, "safe_states_sent") >= 2.0, "{a}");
}

/// The team's station on the SPL field, signing with the team's key, knowing where `robot` listens.
fn spl_station(s: &Scratch, robot: u8) -> touchline_app::station::Station {
    let setup = touchline_app::setup::Setup::load(Some(&s.dir.join("team.toml"))).unwrap();
    let spl = touchline_agent::league::LeagueProfile::from_toml(
        touchline_app::runtime::match_run::BUILTIN_SPL_LEAGUE,
        "spl.toml",
    )
    .unwrap();
    let mut station = touchline_app::station::Station::bind(s.station, std::sync::Arc::new(spl)).unwrap();
    station.set_signer(setup.team.command_signer());
    station.expect_robot(robot, setup.team.robot_addr(robot));
    station
}

#[test]
fn the_puppeteer_drives_a_humanoid_agent_process_over_the_team_network() {
    use touchline_agent::humanoid::body_model::BodyModel;
    use touchline_agent::humanoid::humanoid_remote::{JointsCommand, RemoteMode};
    use touchline_agent::humanoid::joint_control::JointSetpoint;
    use touchline_app::station::{RemoteCommand, Station};
    use touchline_net::codec::JointsRequest;
    let s = Scratch::new("hum-puppet", 50_000);
    let mut station = spl_station(&s, 1);
    let sim = s.spawn(&["sim", "--league", "spl", "--seconds", "30", "--json"]);
    let agent = s.spawn(&["agent", "--league", "spl", "--robot", "1", "--seconds", "28", "--json"]);
    let model = BodyModel::builtin_nao();
    let arm = model.joint_id("LShoulderPitch").unwrap().index();
    let mut joints = vec![JointSetpoint::default(); model.joints().len()];
    joints[arm] = JointSetpoint { target: Some(1.0), stiffness: Some(1.0) };
    let command = |connected: bool, motors: bool, joints: &[JointSetpoint]| {
        RemoteCommand::Joints(JointsRequest {
            robot: 1,
            command: JointsCommand { connected, motors, joints: joints.to_vec() },
        })
    };
    let until = |station: &mut Station, what: &str, send: &RemoteCommand, done: &dyn Fn(&mut Station) -> bool| {
        let end = Instant::now() + PATIENCE;
        while !done(station) {
            assert!(Instant::now() < end, "{what}: never happened");
            let _ = station.remote(send.clone());
            station.poll(Duration::from_millis(50));
            while station.poll(Duration::ZERO) {}
        }
    };
    let near = |st: &mut Station, angle: f64| {
        st.view().humanoid.get(&1).is_some_and(|t| {
            t.mode == RemoteMode::Puppeteer && t.joints.get(arm).is_some_and(|j| (j.angle - angle).abs() < 0.02)
        })
    };
    until(&mut station, "the arm at its target", &command(true, true, &joints), &|st| near(st, 1.0));
    until(&mut station, "limp", &command(true, false, &[]), &|st| {
        st.view().humanoid.get(&1).is_some_and(|t| !t.motors && t.joints.iter().all(|j| j.stiffness == 0.0))
    });
    // Let go: the robot plays on its own again.
    let _ = station.remote(command(false, false, &[]));
    sigterm(&agent);
    let a = finish(agent, "agent");
    sigterm(&sim);
    let _ = finish(sim, "sim");
    assert!(num(&a, "joints_taken") > 0.0 && num(&a["commands"], "rejected") == 0.0, "{a}");
}

#[test]
fn a_humanoid_process_sends_its_camera_image_on_request() {
    use touchline_agent::humanoid::body_model::CameraId;
    use touchline_app::station::RemoteCommand;
    let s = Scratch::new("hum-camera", 52_000);
    let log_dir = s.dir.join("log");
    let log = touchline_app::station::log::StationLog::open(
        &log_dir,
        touchline_net::log::recorder::RecorderParams::builtin(),
    )
    .unwrap();
    let mut station = spl_station(&s, 2).with_log(log);
    let sim = s.spawn(&["sim", "--league", "spl", "--seconds", "30", "--json"]);
    let agent = s.spawn(&["agent", "--league", "spl", "--robot", "2", "--seconds", "28", "--json"]);
    let mut images = Vec::new();
    for camera in [CameraId::Top, CameraId::Bottom] {
        let end = Instant::now() + PATIENCE;
        loop {
            if Instant::now() > end {
                sigterm(&agent);
                sigterm(&sim);
                let (a, sim) = (finish(agent, "agent"), finish(sim, "sim"));
                panic!("no {camera:?} image came: agent {a}\nsim {sim}");
            }
            let _ = station.remote(RemoteCommand::Camera { robot: 2, camera });
            station.poll(Duration::from_millis(100));
            while station.poll(Duration::ZERO) {}
            if let Some(img) = station.view().camera_images.get(&2).filter(|i| i.camera == camera) {
                images.push(img.clone());
                break;
            }
        }
    }
    // The robot's-eye viewer's "Log images": one bottom image every 0.2 s into the match log.
    station.set_image_log(Some(touchline_app::station::image_log::ImageLogRequest {
        robot: 2,
        camera: CameraId::Bottom,
        period_s: 0.2,
    }));
    let end = Instant::now() + PATIENCE;
    while station.image_log().1 < 3 && Instant::now() < end {
        station.poll(Duration::from_millis(20));
    }
    let logged = station.image_log().1;
    let merged = s.dir.join("match.mcap");
    let summary = station.finish_log(Some(&merged)).unwrap();
    sigterm(&agent);
    let a = finish(agent, "agent");
    sigterm(&sim);
    let sim = finish(sim, "sim");
    assert!(logged >= 3, "{logged} images logged; {summary:?}");
    let mut reader = touchline_net::log::reader::LogReader::open(&merged).unwrap();
    let topic = touchline_net::log::message::Topic::Image(2, CameraId::Bottom);
    let times = reader.times(topic);
    assert!(times.len() as u64 >= logged, "{} of {logged} images in the file", times.len());
    let first = reader.message(topic, 0).unwrap().unwrap().decode_image().unwrap();
    assert_eq!(first.format, "jpeg");
    let decoded = image::load_from_memory(&first.data).unwrap();
    assert_eq!((decoded.width(), decoded.height()), (640, 480));
    for img in &images {
        let decoded = image::load_from_memory_with_format(&img.png, image::ImageFormat::Jpeg).unwrap().to_rgb8();
        assert_eq!((decoded.width(), decoded.height()), (640, 480), "the NAO's resolution");
        // The simulator's realistic camera: a textured, noisy picture, the carpet's green filling its lower half.
        let colours: std::collections::BTreeSet<[u8; 3]> = decoded.pixels().map(|p| p.0).collect();
        assert!(colours.len() > 1000, "{} colours: not a flat rendering", colours.len());
        let lower: Vec<[u8; 3]> =
            decoded.enumerate_pixels().filter(|(_, y, _)| *y >= 240).map(|(_, _, p)| p.0).collect();
        let green = lower.iter().filter(|[r, g, b]| g > r && g > b).count();
        assert!(green * 2 > lower.len(), "{green} of {} lower pixels green", lower.len());
        assert!(img.capture_time >= 0.0 && img.neck.iter().all(|a| a.is_finite()));
    }
    eprintln!("images: {:?} bytes; agent {a}; sim {sim}", images.iter().map(|i| i.png.len()).collect::<Vec<_>>());
    assert!(num(&a, "camera_requests") >= 2.0 && num(&a, "camera_chunks_sent") >= 2.0, "{a}");
    assert!(num(&sim, "images_sent") >= 2.0, "{sim}");
}
