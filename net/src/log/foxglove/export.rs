//! `touchline log export --foxglove`: a copy of a match log that Foxglove
//! and rerun draw without plug-ins, streamed through one message at a time
//! (memory stays at a chunk or two, whatever the log's length).
//!
//! The copy keeps every channel of the source as it is (unless told not
//! to), so that nothing is lost and Touchline's own tools still read it,
//! and adds the topics of [`super`] beside them. Each added message has its
//! source message's log and publish times; the field, once, the log's
//! first log time. A metadata record `touchline.foxglove_export` names the
//! source and the league whose field is drawn.

use super::field::{field_points, field_scene};
use super::image::{compressed_image, is_camera_topic};
use super::messages::SceneUpdate;
use super::robot::{line_points, robot_scene, robot_transform};
use super::{
    COMPRESSED_IMAGE, FIELD_POINTS_TOPIC, FIELD_TOPIC, FRAME_TRANSFORM, POINT_CLOUD, SCENE_UPDATE, camera_topic,
    robot_topic,
};
use crate::log::message::{LogRecord, Topic};
use crate::log::writer::{LogWriteError, LogWriter, WriterOptions};
use crate::team::TeamMessage;
use mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader};
use serde::Serialize;
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;
use touchline_agent::league::LeagueProfile;

/// The name of the export's metadata record.
pub const EXPORT_METADATA: &str = "touchline.foxglove_export";

#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("{path}: {source}")]
    Input { path: String, source: std::io::Error },
    #[error("{0}: not a complete MCAP file ({1}); a crashed recording needs `touchline log recover` first")]
    NotIndexed(String, String),
    #[error("{0}: not an MCAP file: it does not begin with the MCAP magic")]
    NotMcap(String),
    #[error("{0}: the log has no messages")]
    Empty(String),
    #[error("{path}: reading the log: {source}")]
    Read { path: String, source: mcap::McapError },
    #[error(transparent)]
    Write(#[from] LogWriteError),
    #[error("{path}: {source}")]
    Output { path: String, source: std::io::Error },
}

/// What to write besides the Foxglove topics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExportOptions {
    /// Copy every channel of the source too.
    pub keep_original: bool,
    pub writer: WriterOptions,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ExportChannel {
    pub topic: String,
    pub schema: String,
    pub messages: u64,
}

/// What [`export_foxglove`] read and wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExportReport {
    pub input: String,
    pub output: String,
    /// The league whose field is drawn.
    pub league: String,
    pub kept_original: bool,
    pub messages_in: u64,
    pub messages_out: u64,
    pub bytes_in: u64,
    pub bytes_out: u64,
    pub seconds: f64,
    /// The source's channels, by topic.
    pub input_channels: Vec<ExportChannel>,
    /// The copy's channels, by topic: the added ones and, when kept, the source's.
    pub output_channels: Vec<ExportChannel>,
    /// Messages of Touchline's channels that did not decode, and messages
    /// of camera channels that are no image file: copied when the source is
    /// kept, but not drawn.
    pub not_drawn: u64,
}

/// The summary of a complete MCAP file, read from its end.
pub fn read_summary(path: &Path) -> Result<mcap::Summary, ExportError> {
    let name = path.display().to_string();
    let input = |source| ExportError::Input { path: name.clone(), source };
    let mut file = File::open(path).map_err(input)?;
    let mut magic = [0u8; 8];
    let n = file.read(&mut magic).map_err(input)?;
    if magic[..n] != *mcap::MAGIC {
        return Err(ExportError::NotMcap(name));
    }
    let mut reader = SummaryReader::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| ExportError::NotIndexed(name.clone(), e.to_string()))? {
            SummaryReadEvent::ReadRequest(n) => {
                let read = file.read(reader.insert(n)).map_err(input)?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => reader.notify_seeked(file.seek(to).map_err(input)?),
        }
    }
    reader.finish().ok_or_else(|| ExportError::NotIndexed(name, "no summary".into()))
}

/// Whether a log's channels are those of humanoids (whose field is the SPL's).
pub fn is_humanoid_log(summary: &mcap::Summary) -> bool {
    summary.channels.values().any(|c| matches!(Topic::parse(&c.topic), Some(Topic::Humanoid(_))))
}

/// Counts the bytes read through it, for progress.
struct Counting<R> {
    inner: R,
    read: Arc<std::sync::atomic::AtomicU64>,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.read.fetch_add(n as u64, std::sync::atomic::Ordering::Relaxed);
        Ok(n)
    }
}

/// The copy's channels, added on first use.
struct Channels {
    schemas: HashMap<&'static str, Arc<mcap::Schema<'static>>>,
    ids: HashMap<String, u16>,
    counts: BTreeMap<String, ExportChannel>,
}

impl Channels {
    fn schema(&mut self, name: &'static str) -> Arc<mcap::Schema<'static>> {
        self.schemas
            .entry(name)
            .or_insert_with(|| {
                let data = super::descriptor::descriptor_set_bytes(name).unwrap_or_default();
                Arc::new(mcap::Schema { id: 0, name: name.into(), encoding: "protobuf".into(), data: Cow::Owned(data) })
            })
            .clone()
    }

    /// Writes `message` on `topic` (schema `schema`).
    fn write<W: std::io::Write + Seek>(
        &mut self,
        w: &mut LogWriter<W>,
        topic: String,
        schema: &'static str,
        message: &impl prost::Message,
        times: (u64, u64),
    ) -> Result<(), ExportError> {
        let id = match self.ids.get(&topic) {
            Some(&id) => id,
            None => {
                let channel = mcap::Channel {
                    id: 0,
                    topic: topic.clone(),
                    schema: Some(self.schema(schema)),
                    message_encoding: "protobuf".into(),
                    metadata: BTreeMap::new(),
                };
                let id = w.add_foreign_channel(&channel)?;
                self.ids.insert(topic.clone(), id);
                id
            }
        };
        w.write_foreign(id, times.0, times.1, &message.encode_to_vec())?;
        self.count(topic, schema);
        Ok(())
    }

    fn count(&mut self, topic: String, schema: &str) {
        self.counts
            .entry(topic.clone())
            .or_insert_with(|| ExportChannel { topic, schema: schema.into(), messages: 0 })
            .messages += 1;
    }
}

/// Writes the Foxglove copy of the log at `input` to `output`, drawing the
/// field of `league` (`league_name` in the report). `progress` hears the
/// fraction of the source read so far, now and then.
pub fn export_foxglove(
    input: &Path,
    output: &Path,
    league: &LeagueProfile,
    options: ExportOptions,
    progress: &mut dyn FnMut(f64),
) -> Result<ExportReport, ExportError> {
    let started = Instant::now();
    let name = input.display().to_string();
    let summary = read_summary(input)?;
    let start_ns = summary
        .stats
        .as_ref()
        .filter(|s| s.message_count > 0)
        .map(|s| s.message_start_time)
        .or_else(|| summary.chunk_indexes.iter().map(|c| c.message_start_time).min())
        .ok_or_else(|| ExportError::Empty(name.clone()))?;
    let bytes_in = std::fs::metadata(input).map_err(|source| ExportError::Input { path: name.clone(), source })?.len();

    // Written beside the target and renamed: a failed export leaves nothing.
    let partial = output.with_extension("mcap.partial");
    let out_err = |path: &Path| {
        let path = path.display().to_string();
        move |source| ExportError::Output { path, source }
    };
    let file = File::create(&partial).map_err(out_err(&partial))?;
    let written = write_copy(input, file, league, options, start_ns, bytes_in, progress);
    let (messages_in, input_channels, channels, not_drawn) = match written {
        Ok(w) => w,
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            return Err(e);
        }
    };
    std::fs::rename(&partial, output).map_err(out_err(output))?;
    let bytes_out = std::fs::metadata(output).map_err(out_err(output))?.len();
    let output_channels: Vec<ExportChannel> = channels.counts.into_values().collect();
    Ok(ExportReport {
        input: name,
        output: output.display().to_string(),
        league: league.league.name().into(),
        kept_original: options.keep_original,
        messages_in,
        messages_out: output_channels.iter().map(|c| c.messages).sum(),
        bytes_in,
        bytes_out,
        seconds: started.elapsed().as_secs_f64(),
        input_channels,
        output_channels,
        not_drawn,
    })
}

type Written = (u64, Vec<ExportChannel>, Channels, u64);

fn write_copy(
    input: &Path,
    file: File,
    league: &LeagueProfile,
    options: ExportOptions,
    start_ns: u64,
    bytes_in: u64,
    progress: &mut dyn FnMut(f64),
) -> Result<Written, ExportError> {
    let name = input.display().to_string();
    let mut w = LogWriter::new(BufWriter::new(file), options.writer)?;
    w.write_metadata(
        EXPORT_METADATA,
        BTreeMap::from([
            ("source".to_string(), name.clone()),
            ("league".to_string(), league.league.name().to_string()),
            ("kept_original".to_string(), options.keep_original.to_string()),
        ]),
    )?;
    let mut channels = Channels { schemas: HashMap::new(), ids: HashMap::new(), counts: BTreeMap::new() };
    let at_start = (start_ns, start_ns);
    channels.write(&mut w, FIELD_TOPIC.into(), SCENE_UPDATE, &field_scene(league, start_ns), at_start)?;
    channels.write(&mut w, FIELD_POINTS_TOPIC.into(), POINT_CLOUD, &field_points(league, start_ns), at_start)?;

    let source = File::open(input).map_err(|source| ExportError::Input { path: name.clone(), source })?;
    let read = Arc::new(std::sync::atomic::AtomicU64::new(0));
    let counting = Counting { inner: BufReader::with_capacity(1 << 20, source), read: read.clone() };
    let mut copied: HashMap<u16, u16> = HashMap::new();
    let mut inputs: BTreeMap<String, ExportChannel> = BTreeMap::new();
    let (mut messages_in, mut not_drawn) = (0u64, 0u64);
    let mut reported = Instant::now();
    for message in mcap::io::MessageReader::new(counting) {
        let m = message.map_err(|source| ExportError::Read { path: name.clone(), source })?;
        let topic = &m.channel.topic;
        let schema_name = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        messages_in += 1;
        inputs
            .entry(topic.clone())
            .or_insert_with(|| ExportChannel { topic: topic.clone(), schema: schema_name.into(), messages: 0 })
            .messages += 1;
        if options.keep_original {
            let id = match copied.get(&m.channel.id) {
                Some(&id) => id,
                None => {
                    let id = w.add_foreign_channel(&m.channel)?;
                    copied.insert(m.channel.id, id);
                    id
                }
            };
            w.write_foreign(id, m.log_time, m.publish_time, &m.data)?;
            channels.count(topic.clone(), schema_name);
        }
        let times = (m.log_time, m.publish_time);
        match Topic::parse(topic) {
            Some(t @ (Topic::Shared(_) | Topic::Detail(_))) => {
                let record = LogRecord {
                    topic: t,
                    log_time_ns: m.log_time,
                    publish_time_ns: m.publish_time,
                    payload: m.data.to_vec(),
                };
                match record.decode() {
                    Ok(TeamMessage::Shared(s)) => {
                        let id = s.robot.id;
                        let scene: SceneUpdate = robot_scene(&s, league, m.log_time);
                        channels.write(&mut w, robot_topic(id, "scene"), SCENE_UPDATE, &scene, times)?;
                        let pose = robot_transform(&s, m.log_time);
                        channels.write(&mut w, robot_topic(id, "pose"), FRAME_TRANSFORM, &pose, times)?;
                    }
                    Ok(TeamMessage::Detail(d)) => {
                        let cloud = line_points(&d, m.log_time);
                        channels.write(&mut w, robot_topic(d.robot, "line_points"), POINT_CLOUD, &cloud, times)?;
                    }
                    _ => not_drawn += 1,
                }
            }
            // A station's own camera images are Foxglove's messages already.
            Some(Topic::Image(..)) => match <super::messages::CompressedImage as prost::Message>::decode(&m.data[..]) {
                Ok(image) => channels.write(&mut w, camera_topic(topic), COMPRESSED_IMAGE, &image, times)?,
                Err(_) => not_drawn += 1,
            },
            Some(_) => {}
            None if is_camera_topic(topic) => match compressed_image(topic, &m.data, m.log_time) {
                Some(image) => channels.write(&mut w, camera_topic(topic), COMPRESSED_IMAGE, &image, times)?,
                None => not_drawn += 1,
            },
            None => {}
        }
        if reported.elapsed().as_secs_f64() >= 1.0 {
            reported = Instant::now();
            progress(read.load(std::sync::atomic::Ordering::Relaxed) as f64 / bytes_in.max(1) as f64);
        }
    }
    if messages_in == 0 {
        return Err(ExportError::Empty(name));
    }
    w.finish()?;
    progress(1.0);
    Ok((messages_in, inputs.into_values().collect(), channels, not_drawn))
}
