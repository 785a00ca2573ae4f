//! Fuzz entry points (issue 8, "Fuzzing"): every decoder and parser of what
//! crosses a process or machine boundary, each behind one function that takes
//! arbitrary bytes. The cargo-fuzz targets in `fuzz/` call these, and a stable
//! test replays the kept corpus through them, so CI needs no nightly.
//!
//! Each entry returns normally for every input: bad input must be an error
//! value. It panics only where the code under it panicked, or where a
//! property that must hold for every accepted input broke (what was decoded
//! encodes back to the same bytes).

use crate::codec;
use crate::command_auth::{AuthParams, CommandSigner, CommandVerifier, TeamKey};
use crate::log::reader::LogReader;
use crate::log::recover;
use crate::referee::gamecontroller;
use crate::referee::refbox::{self, FrameDecoder};

pub use touchline_agent::fuzzing::Target;

/// Every target of this crate.
pub const TARGETS: &[Target] = &[
    Target { name: "team_datagram", run: team_datagram },
    Target { name: "signed_command", run: signed_command },
    Target { name: "gamecontroller_control", run: gamecontroller_control },
    Target { name: "gamecontroller_return", run: gamecontroller_return },
    Target { name: "gamecontroller_v18", run: gamecontroller_v18 },
    Target { name: "gamecontroller_v19", run: gamecontroller_v19 },
    Target { name: "gamecontroller_v20", run: gamecontroller_v20 },
    Target { name: "refbox_json", run: refbox_json },
    Target { name: "log_reader", run: log_reader },
    Target { name: "log_recover", run: log_recover },
    Target { name: "lola_sensors", run: lola_sensors },
    Target { name: "net_configs", run: net_configs },
];

/// The link and recorder config files, each with the shipped file that
/// seeds it; the first input byte picks the parser (as `agent_configs`).
pub const NET_CONFIGS: &[touchline_agent::fuzzing::ConfigParser] = &[
    ("assets/referee/gamecontroller.toml", |t| {
        crate::referee::gamecontroller_link::GameControllerParams::from_toml(t, "fuzz.toml").is_ok()
    }),
    ("assets/referee/refbox.toml", |t| crate::referee::refbox_link::RefBoxParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/log/recorder.toml", |t| crate::log::recorder::RecorderParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/team/command_auth.toml", |t| AuthParams::from_toml(t, "fuzz.toml").is_ok()),
    ("assets/robot/lola.toml", |t| crate::lola::LolaLinkParams::from_toml(t, "fuzz.toml").is_ok()),
];

/// The first byte picks one of [`NET_CONFIGS`], the rest is its file.
pub fn net_configs(data: &[u8]) {
    let Some((&pick, rest)) = data.split_first() else { return };
    if let Ok(t) = std::str::from_utf8(rest) {
        (NET_CONFIGS[usize::from(pick) % NET_CONFIGS.len()].1)(t);
    }
}

/// A team datagram (codec/): what decodes must encode back to itself.
pub fn team_datagram(data: &[u8]) {
    if let Ok(d) = codec::decode(data) {
        let again = codec::encode(&d.body, d.sent_unix_us).expect("what decodes encodes");
        let twice = codec::decode(&again).expect("an encoded datagram decodes");
        assert_eq!(codec::encode(&twice.body, twice.sent_unix_us).ok(), Some(again), "encoding is stable");
    }
}

/// The fuzzing key: fixed, so that the corpus can hold correctly signed commands.
const FUZZ_KEY: &str = "00112233445566778899aabbccddeeff";
const FUZZ_TEAM: u8 = 7;
/// The verifier's clock: the corpus' signed commands are stamped near it.
pub const FUZZ_NOW_US: u64 = 1_700_000_000_000_000;

fn fuzz_key() -> TeamKey {
    TeamKey::from_hex(FUZZ_KEY).expect("the fuzzing key is valid hex")
}

/// A signed command (command_auth.rs) fed to one verifier, split at NUL-free
/// 0xFF 0xFF markers into several datagrams so that replay and ordering
/// state is exercised; then a freshly signed command of the last part must
/// be taken.
pub fn signed_command(data: &[u8]) {
    // Parsed once: re-reading the TOML every run was most of the run's time.
    static PARAMS: std::sync::OnceLock<AuthParams> = std::sync::OnceLock::new();
    let params = PARAMS.get_or_init(AuthParams::builtin).clone();
    let mut verifier = CommandVerifier::new(FUZZ_TEAM, fuzz_key(), params);
    let mut parts = 0;
    for part in split_parts(data) {
        parts += 1;
        if let Ok(v) = verifier.verify(part, FUZZ_NOW_US) {
            assert!(v.command.len() <= part.len(), "the command lies inside the datagram");
        }
    }
    let taken_or_refused = verifier.accepted() + verifier.rejected().total();
    assert_eq!(taken_or_refused, parts, "every datagram is taken or counted as refused");
    // A command signed now, past every sequence the corpus could have used.
    let command = split_parts(data).last().unwrap_or(&[]);
    let mut signer = CommandSigner::new(FUZZ_TEAM, fuzz_key(), u64::MAX - 1);
    let signed = signer.sign(command, FUZZ_NOW_US);
    assert!(verifier.verify(&signed, FUZZ_NOW_US).is_ok(), "a fresh, correctly signed command is taken");
}

fn split_parts(data: &[u8]) -> impl Iterator<Item = &[u8]> {
    // Split on the two-byte marker 0xFF 0xFE (rare inside real commands).
    let mut rest = Some(data);
    std::iter::from_fn(move || {
        let r = rest?;
        match r.windows(2).position(|w| w == [0xFF, 0xFE]) {
            Some(i) => {
                rest = Some(&r[i + 2..]);
                Some(&r[..i])
            }
            None => {
                rest = None;
                Some(r)
            }
        }
    })
}

/// A GameController control packet: what decodes encodes back to itself.
pub fn gamecontroller_control(data: &[u8]) {
    if let Ok(p) = gamecontroller::decode_control(data) {
        let bytes = gamecontroller::encode_control(&p).expect("what decodes encodes");
        assert_eq!(bytes.as_slice(), data, "a decoded packet encodes back to its bytes");
        assert_eq!(gamecontroller::decode_control(&bytes).as_ref(), Ok(&p));
    }
}

/// A control packet of one version: the header and version byte are fixed,
/// so that every input is a candidate packet of that version's layout.
fn gamecontroller_version(version: u8, data: &[u8]) {
    let mut bytes = Vec::with_capacity(gamecontroller::CONTROL_PREFIX_LEN + data.len());
    bytes.extend_from_slice(&gamecontroller::CONTROL_HEADER);
    bytes.push(version);
    bytes.extend_from_slice(data);
    gamecontroller_control(&bytes);
}

/// The SPL's version 18, behind its header.
pub fn gamecontroller_v18(data: &[u8]) {
    gamecontroller_version(18, data);
}

/// The HSL's version 19, behind its header.
pub fn gamecontroller_v19(data: &[u8]) {
    gamecontroller_version(19, data);
}

/// The HSL's version 20, behind its header.
pub fn gamecontroller_v20(data: &[u8]) {
    gamecontroller_version(20, data);
}

/// A GameController return packet: what decodes encodes back to itself; and
/// the same for a monitor's request and a status packet forwarded to one.
pub fn gamecontroller_return(data: &[u8]) {
    use gamecontroller::monitor;
    if let Ok(f) = monitor::decode_forwarded_status(data) {
        assert_eq!(monitor::decode_forwarded_status(&monitor::encode_forwarded_status(&f)), Ok(f));
    }
    if let Ok(r) = monitor::decode_monitor_request(data) {
        assert_eq!(monitor::encode_monitor_request(&r).as_slice(), data);
    }
    if let Ok(p) = gamecontroller::decode_return(data) {
        let bytes = gamecontroller::encode_return(&p);
        let again = gamecontroller::decode_return(&bytes).expect("an encoded return packet decodes");
        assert_eq!(gamecontroller::encode_return(&again), bytes, "encoding is stable");
    }
}

/// The RefBox's TCP stream: framed by NUL in pieces of varying size, each
/// frame parsed as a command and as a world state.
pub fn refbox_json(data: &[u8]) {
    const MAX_FRAME: usize = 4096;
    let mut decoder = FrameDecoder::new(MAX_FRAME);
    // The first byte sets the piece size, so that frames straddle reads.
    let (piece, stream) = match data.split_first() {
        Some((&p, rest)) => (usize::from(p % 64) + 1, rest),
        None => return,
    };
    for chunk in stream.chunks(piece) {
        for frame in decoder.feed(chunk).into_iter().flatten() {
            assert!(frame.len() <= MAX_FRAME, "a frame within the limit");
            if let Ok(c) = refbox::parse_command(&frame) {
                let wire = refbox::encode_command(&c);
                let text = String::from_utf8_lossy(wire.strip_suffix(&[0]).unwrap_or(&wire));
                assert_eq!(refbox::parse_command(&text).ok(), Some(c), "an encoded command parses back");
            }
            if let Ok(w) = refbox::parse_worldstate(&frame) {
                let _ = refbox::encode_worldstate(&w);
            }
        }
        assert!(decoder.buffered() <= MAX_FRAME, "the decoder holds at most one frame");
    }
}

/// A complete MCAP log opened by the log player, every message read, and a
/// seek to its start, middle and end.
pub fn log_reader(data: &[u8]) {
    let Ok(mut reader) = LogReader::from_bytes(data.to_vec()) else { return };
    let info = reader.info();
    for topic in reader.topics() {
        // Bounded: a fuzzed index may claim many messages.
        for i in 0..reader.times(topic).len().min(64) {
            if let Ok(Some(record)) = reader.message(topic, i) {
                let _ = record.decode();
            }
        }
    }
    for channel in 0..info.foreign_channels.len() {
        for i in 0..reader.foreign_times(channel).len().min(16) {
            let _ = reader.foreign_message(channel, i);
        }
    }
    if let (Some(start), Some(end)) = (info.start_ns, info.end_ns) {
        for t in [start, start / 2 + end / 2, end] {
            let _ = reader.seek(t);
        }
    }
}

/// LoLA's sensor stream (lola/): the first byte sets the piece size, the
/// rest arrives in pieces through the framer, and every frame it cuts goes
/// through the sensor decoder. The rest is also decoded as one message, as
/// the actuator decoder too. What decodes encodes back to the same frame.
pub fn lola_sensors(data: &[u8]) {
    use crate::lola::{LolaActuators, LolaSensors, framer::Framer};
    const MAX_FRAME: usize = 4096;
    let Some((&p, stream)) = data.split_first() else { return };
    let round_trip = |bytes: &[u8]| {
        if let Ok((s, _)) = LolaSensors::decode(bytes) {
            assert_eq!(LolaSensors::decode(&s.encode()), Ok((s, 0)), "a decoded frame encodes back to itself");
        }
    };
    round_trip(stream);
    if let Ok((a, _)) = LolaActuators::decode(stream) {
        assert_eq!(LolaActuators::decode(&a.encode()), Ok((a, 0)));
    }
    let piece = usize::from(p) * 8 + 1;
    let mut framer = Framer::new(MAX_FRAME);
    for chunk in stream.chunks(piece) {
        framer.push(chunk);
        while let Some(frame) = framer.next_frame() {
            if let Ok(f) = frame {
                round_trip(&f);
            }
        }
        assert!(framer.buffered() <= MAX_FRAME + piece, "the framer holds at most one frame and a piece");
    }
}

/// A crashed recording's bytes, scanned for what can be kept.
pub fn log_recover(data: &[u8]) {
    if let Ok(scan) = recover::scan_bytes(data, "fuzz") {
        for record in scan.records.iter().take(64) {
            let _ = record.decode();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::Body;
    use crate::codec::tests::{sample_actuator_command, sample_sensor_frame};
    use crate::log::message::{LogRecord, MESSAGE_ENCODING, PROFILE, SCHEMA_ENCODING, Topic};
    use crate::log::writer::{LogWriter, WriterOptions};
    use crate::referee::gamecontroller::ReturnPacket;
    use crate::referee::gamecontroller_link::GameControllerParams;
    use crate::referee::gamecontroller_sim::GameControllerSimulator;
    use crate::referee::refbox::tests::sample_worldstate;
    use crate::referee::refbox::{Command, RefBoxCommand};
    use crate::team::TeamMessage;
    use std::collections::BTreeMap;
    use std::io::Cursor;

    fn body(m: &TeamMessage) -> Body {
        match m {
            TeamMessage::Shared(s) => Body::SharedState(s.clone()),
            TeamMessage::Detail(d) => Body::Detail(d.clone()),
            TeamMessage::Coach(c) => Body::Coach(c.clone()),
            TeamMessage::Referee(r) => Body::Referee(*r),
            TeamMessage::Setup(s) => Body::Setup(*s),
            TeamMessage::Joints(j) => Body::Joints(j.clone()),
            TeamMessage::SlotPlay(p) => Body::SlotPlay(p.clone()),
            TeamMessage::HumanoidTelemetry(t) => Body::HumanoidTelemetry(t.clone()),
            TeamMessage::Cursor(c) => Body::Cursor(c.clone()),
            TeamMessage::MslTelemetry(t) => Body::MslTelemetry(t.clone()),
            TeamMessage::CameraRequest(r) => Body::CameraRequest(*r),
        }
    }

    fn records() -> Vec<LogRecord> {
        let samples = crate::log::message::tests::samples();
        (0..12u64).map(|i| LogRecord::new(&samples[i as usize % samples.len()], 1_000 + i * 50, 990 + i * 50)).collect()
    }

    /// A small log the way the station writes it: zstd chunks, indexed.
    fn zstd_log() -> Vec<u8> {
        let options = WriterOptions { zstd_level: 3, chunk_bytes: 1024 };
        let mut w = LogWriter::new(Cursor::new(Vec::new()), options).unwrap();
        for r in records() {
            w.write(&r).unwrap();
        }
        w.finish().unwrap().into_inner()
    }

    /// The same with uncompressed chunks, so that a fuzzer can reach the
    /// records inside them.
    fn plain_log() -> Vec<u8> {
        let opts = mcap::WriteOptions::new().profile(PROFILE).compression(None).chunk_size(Some(1024));
        let mut w = opts.create(Cursor::new(Vec::new())).unwrap();
        let mut channels = BTreeMap::new();
        for (seq, r) in records().iter().enumerate() {
            let channel = *channels.entry(r.topic).or_insert_with(|| {
                let schema = r.topic.schema();
                let schema_id = w.add_schema(schema.name, SCHEMA_ENCODING, schema.data()).unwrap();
                w.add_channel(schema_id, &r.topic.name(), MESSAGE_ENCODING, &BTreeMap::new()).unwrap()
            });
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: seq as u32,
                log_time: r.log_time_ns,
                publish_time: r.publish_time_ns,
            };
            w.write_to_known_channel(&header, &r.payload).unwrap();
        }
        w.finish().unwrap();
        w.into_inner().into_inner()
    }

    /// The seed corpus of every target: real encodings of each message kind.
    fn seeds() -> Vec<(&'static str, Vec<Vec<u8>>)> {
        let mut datagrams: Vec<Vec<u8>> = crate::log::message::tests::samples()
            .iter()
            .map(|m| codec::encode(&body(m), 1_700_000_000_000_000).unwrap())
            .collect();
        datagrams.push(codec::encode(&Body::SensorFrame(sample_sensor_frame()), 5).unwrap());
        datagrams.push(codec::encode(&Body::ActuatorCommand(sample_actuator_command()), 6).unwrap());
        datagrams.extend(humanoid_body_seeds());

        let mut signer = CommandSigner::new(FUZZ_TEAM, fuzz_key(), 10);
        let signed: Vec<Vec<u8>> = datagrams.iter().take(3).map(|d| signer.sign(d, FUZZ_NOW_US)).collect();
        let mut commands = signed.clone();
        // Replayed, out of order and stale in one stream.
        commands.push(
            [signed[1].clone(), vec![0xFF, 0xFE], signed[0].clone(), vec![0xFF, 0xFE], signed[1].clone()].concat(),
        );
        commands.push(signer.sign(&datagrams[0], FUZZ_NOW_US - 60_000_000));

        let params = GameControllerParams::builtin();
        let mut game = GameControllerSimulator::new(&params.game).unwrap();
        let mut control = vec![gamecontroller::encode_control(&game.packet()).unwrap()];
        for t in [30.0, 400.0, 700.0] {
            game.advance(t);
            control.push(gamecontroller::encode_control(&game.next_packet()).unwrap());
        }
        // The HSL's game in both its versions, at a set play under a stop and with cautions.
        let hsl = GameControllerParams::from_toml(
            include_str!("../../assets/referee/gamecontroller_hsl.toml"),
            "gamecontroller_hsl.toml",
        )
        .unwrap();
        let mut by_version: Vec<Vec<Vec<u8>>> = vec![control.clone()];
        for version in [gamecontroller::GcVersion::V19, gamecontroller::GcVersion::V20] {
            let mut game = GameControllerSimulator::new(&crate::referee::gamecontroller_sim::GameSimParams {
                version,
                ..hsl.game.clone()
            })
            .unwrap();
            let mut packets = Vec::new();
            for t in [0.0, 100.0, 160.0, 420.0, 900.0] {
                game.advance(t);
                packets.push(gamecontroller::encode_control(&game.next_packet()).unwrap());
            }
            control.extend(packets.iter().cloned());
            by_version.push(packets);
        }
        let behind_header = |packets: &[Vec<u8>]| -> Vec<Vec<u8>> {
            packets.iter().map(|p| p[gamecontroller::CONTROL_PREFIX_LEN..].to_vec()).collect()
        };
        let ret = ReturnPacket {
            player_number: 3,
            team_number: 12,
            fallen: false,
            pose: [1500.0, -300.0, 0.5],
            ball_age: -1.0,
            ball: [200.0, 10.0],
        };

        let mut refbox_stream = vec![7u8];
        for c in [
            RefBoxCommand::both(Command::ALL[0]),
            RefBoxCommand::team(Command::ALL[5], "224.5.23.1").with_robot(3),
            RefBoxCommand::both(Command::ALL[Command::ALL.len() - 1]),
        ] {
            refbox_stream.extend(refbox::encode_command(&c));
        }
        refbox_stream.extend(refbox::encode_worldstate(&sample_worldstate()).unwrap());
        refbox_stream.push(0);

        let zstd = zstd_log();
        let plain = plain_log();
        let torn = |b: &[u8]| b[..b.len() * 2 / 3].to_vec();
        vec![
            ("team_datagram", datagrams),
            ("signed_command", commands),
            ("gamecontroller_control", control),
            (
                "gamecontroller_return",
                vec![
                    gamecontroller::encode_return(&ret).to_vec(),
                    gamecontroller::monitor::encode_forwarded_status(&gamecontroller::monitor::ForwardedStatus {
                        robot_address: std::net::Ipv4Addr::new(127, 0, 0, 7),
                        status: ret,
                    })
                    .to_vec(),
                    gamecontroller::monitor::encode_monitor_request(&gamecontroller::monitor::MonitorRequest {
                        version: 0,
                    })
                    .to_vec(),
                ],
            ),
            ("gamecontroller_v18", behind_header(&by_version[0])),
            ("gamecontroller_v19", behind_header(&by_version[1])),
            ("gamecontroller_v20", behind_header(&by_version[2])),
            ("refbox_json", vec![refbox_stream]),
            ("log_reader", vec![zstd.clone(), plain.clone()]),
            ("log_recover", vec![torn(&zstd), torn(&plain), zstd, plain]),
            ("lola_sensors", lola_seeds()),
        ]
    }

    /// A humanoid body's frame, camera frame and command, and an image chunk (the RTDB's kinds 13 to 17).
    fn humanoid_body_seeds() -> Vec<Vec<u8>> {
        use touchline_agent::humanoid::body_model::CameraId;
        use touchline_agent::humanoid::humanoid_io::{CameraShot, HumanoidCommand, HumanoidSensorFrame, JointReading};
        use touchline_agent::humanoid::projection::Pixel;
        use touchline_agent::humanoid::vision_frame::VisionFrame;
        let frame = HumanoidSensorFrame {
            robot: 2,
            time: 3.5,
            joints: vec![JointReading { position: 0.25, stiffness: 1.0, current: 0.1, temperature: 30.0 }; 26],
            battery: 0.75,
            touch: 1,
            fallen: true,
            cursor_applied: Some(touchline_agent::messages::CursorApplied { stamp_unix_us: 1, at_unix_us: 2 }),
            ..HumanoidSensorFrame::default()
        };
        let vision = VisionFrame {
            camera: CameraId::Bottom,
            capture_time: 3.25,
            line_pixels: (0..20).map(|i| Pixel { u: f64::from(i) * 8.0, v: 200.0 }).collect(),
            ball: Some(Pixel { u: 320.0, v: 400.0 }),
            posts: vec![Pixel { u: 10.0, v: 100.0 }],
        };
        let mut command = HumanoidCommand::safe(2);
        command.camera_request = Some(CameraShot { camera: CameraId::Top, request: 4 });
        let mut puppet = HumanoidCommand { robot: 2, ..HumanoidCommand::default() };
        puppet.joints =
            Some(vec![touchline_agent::humanoid::joint_control::JointDrive { target: 0.5, stiffness: 0.5 }; 26]);
        let image = codec::CameraImageMessage {
            robot: 2,
            camera: CameraId::Top,
            request: 4,
            capture_time: 3.5,
            neck: [0.25, -0.125],
            imu: Default::default(),
            png: vec![0x89, b'P', b'N', b'G', 1, 2, 3],
        };
        let chunk = codec::chunk_image(&image).unwrap().remove(0);
        [
            Body::HumanoidSensors(frame),
            Body::HumanoidVision(2, vision),
            Body::HumanoidCommand(command),
            Body::HumanoidCommand(puppet),
            Body::CameraChunk(chunk),
        ]
        .iter()
        .map(|b| codec::encode(b, 7).unwrap())
        .collect()
    }

    /// LoLA streams: one real-sized frame whole and in small pieces, two
    /// frames with garbage between, a cut frame, a NaN, a garbled key.
    fn lola_seeds() -> Vec<Vec<u8>> {
        let frame = crate::lola::tests::sample_sensors().encode();
        let with = |piece: u8, parts: &[&[u8]]| -> Vec<u8> { [&[piece][..], &parts.concat()].concat() };
        let mut nan = frame.clone();
        let at = nan.windows(5).position(|w| w == b"Sonar").unwrap() + 5 + 2;
        nan[at..at + 4].copy_from_slice(&f32::NAN.to_bits().to_be_bytes());
        let mut garbled = frame.clone();
        garbled[3] ^= 0x20;
        let actuators = crate::lola::LolaActuators::safe(None, 0.0).encode();
        vec![
            with(255, &[&frame]),
            with(0, &[&frame]),
            with(12, &[&frame, &[0x01, 0xC1, 0x7F], &frame]),
            with(255, &[&frame[..frame.len() / 2]]),
            with(40, &[&nan, &frame]),
            with(255, &[&garbled]),
            with(255, &[&actuators]),
        ]
    }

    #[test]
    fn every_shipped_link_config_parses_through_its_dispatch_byte() {
        touchline_agent::fuzzing::check_dispatch_seeds("net_configs", NET_CONFIGS, net_configs);
    }

    /// Every seed goes through its target; with `TOUCHLINE_WRITE_CORPUS=<dir>`
    /// the seeds are also written there (`fuzz/corpus/`) to start fuzzing from.
    #[test]
    fn seeds_pass_through_their_targets() {
        let seeds = seeds();
        // `net_configs` seeds from the shipped files, in its own test.
        let encoded: Vec<&Target> = TARGETS.iter().filter(|t| t.name != "net_configs").collect();
        assert_eq!(seeds.len(), encoded.len());
        for ((name, files), target) in seeds.iter().zip(encoded) {
            assert_eq!(*name, target.name);
            assert!(!files.is_empty());
            for f in files {
                (target.run)(f);
            }
        }
        if let Ok(dir) = std::env::var("TOUCHLINE_WRITE_CORPUS") {
            for (name, files) in &seeds {
                let d = std::path::Path::new(&dir).join(name);
                std::fs::create_dir_all(&d).unwrap();
                for (i, f) in files.iter().enumerate() {
                    std::fs::write(d.join(format!("seed-{i}")), f).unwrap();
                }
            }
        }
    }

    #[test]
    fn the_seed_logs_open_and_hold_every_record() {
        for log in [zstd_log(), plain_log()] {
            let reader = LogReader::from_bytes(log.clone()).unwrap();
            assert_eq!(reader.info().messages, 12);
            assert_eq!(recover::scan_bytes(&log, "seed").unwrap().records.len(), 12);
        }
    }

    #[test]
    fn seed_packets_decode() {
        let seeds = seeds();
        for f in &seeds[0].1 {
            assert!(codec::decode(f).is_ok());
        }
        for f in &seeds[2].1 {
            assert!(gamecontroller::decode_control(f).is_ok());
        }
        assert!(Topic::parse("not a topic").is_none());
    }

    #[test]
    fn split_parts_cuts_at_markers() {
        let parts: Vec<&[u8]> = split_parts(&[1, 0xFF, 0xFE, 2, 3, 0xFF, 0xFE]).collect();
        assert_eq!(parts, vec![&[1u8][..], &[2, 3][..], &[][..]]);
        assert_eq!(split_parts(&[]).count(), 1);
    }

    #[test]
    fn a_signed_command_in_the_corpus_form_is_taken() {
        let mut signer = CommandSigner::new(FUZZ_TEAM, fuzz_key(), 5);
        let signed = signer.sign(b"command", FUZZ_NOW_US);
        let mut verifier = CommandVerifier::new(FUZZ_TEAM, fuzz_key(), AuthParams::builtin());
        assert!(verifier.verify(&signed, FUZZ_NOW_US).is_ok());
        // Replayed: refused, and the entry still holds.
        signed_command(&[signed.clone(), vec![0xFF, 0xFE], signed].concat());
    }
}
