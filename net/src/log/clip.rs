//! Clip export for the log player's editor (thesis §6.1.1, the video
//! editor "to cut and save segments of a log"; issue 5 item 6): the part of
//! a match log between an in and an out time, as a new complete, indexed
//! MCAP.
//!
//! The clip holds every message of every channel whose log time is in
//! `[from, to]`, foreign channels (say, `camera/robotN` frames) with their
//! schema, message encoding and metadata as they are. So that its first
//! instant shows the whole state, it also holds, for each Touchline topic
//! whose newest message at `from` is older than `from`, that message
//! **stamped with log time `from`**; its publish time stays the sender's, so
//! `log_time − publish_time` still tells how old it was. A metadata record
//! `touchline.clip` names the source span and the in and out times.

use crate::log::message::{LogRecord, Topic};
use crate::log::reader::{LogReadError, LogReader};
use crate::log::recorder::RecorderParams;
use crate::log::writer::{LogWriteError, LogWriter, WriterOptions};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// The name of the clip's metadata record.
pub const CLIP_METADATA: &str = "touchline.clip";

#[derive(Debug, thiserror::Error)]
pub enum ClipError {
    #[error("the out time {to_ns} ns is before the in time {from_ns} ns")]
    Reversed { from_ns: u64, to_ns: u64 },
    #[error("no message has a log time in [{from_ns}, {to_ns}] ns: nothing to clip")]
    Empty { from_ns: u64, to_ns: u64 },
    #[error(transparent)]
    Read(#[from] LogReadError),
    #[error(transparent)]
    Write(#[from] LogWriteError),
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
}

/// One channel of the clip.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ClipChannel {
    pub topic: String,
    /// Messages written, the carried-in state included.
    pub messages: u64,
    /// Whether its newest message before `from` was carried in at `from`.
    pub carried: bool,
    /// A channel of another writer, copied as it is.
    pub foreign: bool,
}

/// What [`export_clip`] wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClipReport {
    pub output: String,
    /// The in and out times asked for, ns since the UNIX epoch.
    pub from_ns: u64,
    pub to_ns: u64,
    /// First and last log time in the clip.
    pub start_ns: u64,
    pub end_ns: u64,
    pub duration_s: f64,
    pub messages: u64,
    /// Of which state carried in at `from` (one per topic at most).
    pub carried: u64,
    pub channels: Vec<ClipChannel>,
    pub bytes: u64,
}

/// Where one message of the clip comes from.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Source {
    Ours(Topic),
    Foreign(usize),
}

/// Writes the clip `[from_ns, to_ns]` (log times, ns since the UNIX epoch)
/// of `reader`'s log to `out`, compressed like a merged match file.
pub fn export_clip(reader: &mut LogReader, from_ns: u64, to_ns: u64, out: &Path) -> Result<ClipReport, ClipError> {
    export_clip_with(reader, from_ns, to_ns, out, RecorderParams::builtin().merged_options())
}

/// [`export_clip`] with the chunking and compression of `options`.
pub fn export_clip_with(
    reader: &mut LogReader,
    from_ns: u64,
    to_ns: u64,
    out: &Path,
    options: WriterOptions,
) -> Result<ClipReport, ClipError> {
    if to_ns < from_ns {
        return Err(ClipError::Reversed { from_ns, to_ns });
    }
    let in_range = |times: &[u64]| times.partition_point(|&t| t < from_ns)..times.partition_point(|&t| t <= to_ns);
    // Every message in range, in log-time order (equal times: channel order, then file order).
    let mut plan: Vec<(u64, Source, usize)> = Vec::new();
    for topic in reader.topics() {
        let times = reader.times(topic);
        plan.extend(in_range(times).map(|i| (times[i], Source::Ours(topic), i)));
    }
    let foreign = reader.foreign_channels();
    for k in 0..foreign.len() {
        let times = reader.foreign_times(k);
        plan.extend(in_range(times).map(|i| (times[i], Source::Foreign(k), i)));
    }
    if plan.is_empty() {
        return Err(ClipError::Empty { from_ns, to_ns });
    }
    plan.sort_unstable();
    // The state at `from` that is older than `from`.
    let mut carried = Vec::new();
    for topic in reader.topics() {
        if let Some(i) = reader.index_at(topic, from_ns)
            && reader.times(topic)[i] < from_ns
            && let Some(r) = reader.message(topic, i)?
        {
            carried.push(LogRecord { log_time_ns: from_ns, ..r });
        }
    }

    // Written beside the target and renamed, as a merge is.
    let partial = out.with_extension("mcap.partial");
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| ClipError::Io { path, source }
    };
    let file = File::create(&partial).map_err(io(&partial))?;
    // A clip that fails half-way leaves nothing behind.
    let written = (|| -> Result<(u64, BTreeMap<Source, ClipChannel>), ClipError> {
        let mut w = LogWriter::new(BufWriter::new(file), options)?;
        let stamp = |v: Option<u64>| v.map_or_else(String::new, |t| t.to_string());
        w.write_metadata(
            CLIP_METADATA,
            BTreeMap::from([
                ("from_ns".to_string(), from_ns.to_string()),
                ("to_ns".to_string(), to_ns.to_string()),
                ("source_start_ns".to_string(), stamp(reader.start_ns())),
                ("source_end_ns".to_string(), stamp(reader.end_ns())),
                ("carried_state_stamped_at".to_string(), "from_ns".to_string()),
            ]),
        )?;
        let mut counts: BTreeMap<Source, ClipChannel> = BTreeMap::new();
        let mut count = |source: Source, name: String, carried: bool| {
            let c = counts.entry(source).or_insert_with(|| ClipChannel {
                topic: name,
                messages: 0,
                carried: false,
                foreign: matches!(source, Source::Foreign(_)),
            });
            c.messages += 1;
            c.carried |= carried;
        };
        for r in &carried {
            w.write(r)?;
            count(Source::Ours(r.topic), r.topic.name(), true);
        }
        let mut foreign_ids: BTreeMap<usize, u16> = BTreeMap::new();
        let damaged = |what: String| ClipError::Read(LogReadError::Damaged(what));
        for &(_, source, i) in &plan {
            match source {
                Source::Ours(topic) => {
                    let r =
                        reader.message(topic, i)?.ok_or_else(|| damaged(format!("{} message {i}", topic.name())))?;
                    w.write(&r)?;
                    count(source, topic.name(), false);
                }
                Source::Foreign(k) => {
                    let id = match foreign_ids.get(&k) {
                        Some(&id) => id,
                        None => {
                            let id = w.add_foreign_channel(&foreign[k])?;
                            foreign_ids.insert(k, id);
                            id
                        }
                    };
                    let m = reader
                        .foreign_message(k, i)?
                        .ok_or_else(|| damaged(format!("{} message {i}", foreign[k].topic)))?;
                    w.write_foreign(id, m.log_time_ns, m.publish_time_ns, &m.data)?;
                    count(source, foreign[k].topic.clone(), false);
                }
            }
        }
        let messages = w.messages();
        w.finish()?;
        Ok((messages, counts))
    })();
    let (messages, counts) = match written {
        Ok(w) => w,
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            return Err(e);
        }
    };
    std::fs::rename(&partial, out).map_err(io(out))?;
    let bytes = std::fs::metadata(out).map_err(io(out))?.len();

    let start_ns = if carried.is_empty() { plan[0].0 } else { from_ns };
    let end_ns = plan[plan.len() - 1].0;
    let mut channels: Vec<ClipChannel> = counts.into_values().collect();
    channels.sort_by(|a, b| a.topic.cmp(&b.topic));
    Ok(ClipReport {
        output: out.display().to_string(),
        from_ns,
        to_ns,
        start_ns,
        end_ns,
        duration_s: (end_ns - start_ns) as f64 / 1e9,
        messages,
        carried: carried.len() as u64,
        channels,
        bytes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::RefereeRelay;
    use crate::log::recorder::tests::S;
    use crate::log::synth::{SynthParams, SyntheticMatch};
    use crate::team::TeamMessage;
    use std::io::Cursor;

    const T0: u64 = 1_765_000_000 * S;
    const CAMERA_SCHEMA: &[u8] = b"syntax = \"proto3\"; message Frame { bytes jpeg = 1; }";

    fn options() -> WriterOptions {
        WriterOptions { zstd_level: 3, chunk_bytes: 64 << 10 }
    }

    /// 20 s of the synthetic five-robot team at 10 Hz, a referee call at
    /// 2 s, and robot 1's camera at 5 Hz on a foreign channel of binary frames.
    /// The file, our records, and the camera frames with their log times.
    type Fixture = (Vec<u8>, Vec<LogRecord>, Vec<(u64, Vec<u8>)>);

    fn source() -> Fixture {
        let mut w = LogWriter::new(Cursor::new(Vec::new()), options()).unwrap();
        let camera = mcap::Channel {
            id: 0,
            topic: "camera/robot1".into(),
            schema: Some(std::sync::Arc::new(mcap::Schema {
                id: 0,
                name: "camera.Frame".into(),
                encoding: "protobuf".into(),
                data: CAMERA_SCHEMA.into(),
            })),
            message_encoding: "protobuf".into(),
            metadata: BTreeMap::from([("robot".to_string(), "1".to_string())]),
        };
        let cam = w.add_foreign_channel(&camera).unwrap();
        let mut team = SyntheticMatch::new(SynthParams::MSL_FIVE, 5);
        let (mut ours, mut frames) = (Vec::new(), Vec::new());
        for step in 0..200u64 {
            let t = T0 + step * S / 10;
            for (k, m) in team.step().iter().enumerate() {
                let r = LogRecord::new(m, t + k as u64 * 1_000_000, t);
                w.write(&r).unwrap();
                ours.push(r);
            }
            if step == 20 {
                let r = LogRecord::new(
                    &TeamMessage::Referee(RefereeRelay { robot: 2, ..Default::default() }),
                    t + 50,
                    t + 50,
                );
                w.write(&r).unwrap();
                ours.push(r);
            }
            if step % 2 == 0 {
                let data: Vec<u8> = (0..300u32).map(|b| (b as u64 * 31 + step) as u8).collect();
                w.write_foreign(cam, t + 60, t + 40, &data).unwrap();
                frames.push((t + 60, data));
            }
        }
        (w.finish().unwrap().into_inner(), ours, frames)
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("touchline-clip-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_clip_holds_the_range_and_the_state_at_its_start() {
        let (bytes, ours, frames) = source();
        let mut reader = LogReader::from_bytes(bytes).unwrap();
        let dir = scratch("range");
        let out = dir.join("clip.mcap");
        // In between two cycles' messages, so every topic's state is older than `from`.
        let (from, to) = (T0 + 5 * S + 50 * 1_000_000, T0 + 12 * S);
        let report = export_clip_with(&mut reader, from, to, &out, options()).unwrap();

        let mut clip = LogReader::open(&out).unwrap();
        // Per channel: what the source has in range, plus one carried message for each of our topics.
        for topic in reader.topics() {
            let want = ours.iter().filter(|r| r.topic == topic && (from..=to).contains(&r.log_time_ns)).count();
            let carried = usize::from(ours.iter().any(|r| r.topic == topic && r.log_time_ns < from));
            assert_eq!(clip.times(topic).len(), want + carried, "{}", topic.name());
            let c = report.channels.iter().find(|c| c.topic == topic.name()).unwrap();
            assert_eq!((c.messages, c.carried, c.foreign), ((want + carried) as u64, carried == 1, false));
        }
        // The referee call of 2 s is the state at 5 s, carried in.
        assert_eq!(clip.times(Topic::Referee), &[from]);
        assert_eq!(report.carried, 11);
        // The first frame is the source's state at `from`, stamped `from`.
        let at_source = reader.seek(from).unwrap();
        let at_clip = clip.seek(from).unwrap();
        let restamped: Vec<LogRecord> =
            at_source.latest.iter().map(|r| LogRecord { log_time_ns: from, ..r.clone() }).collect();
        assert_eq!(at_clip.latest, restamped);
        assert_eq!(at_clip.latest.len(), 11);
        // Later frames agree too, the carried-in state (here the referee call) stamped `from`.
        for t in [from + S / 3, T0 + 9 * S, to] {
            let mut want = reader.seek(t).unwrap();
            for r in &mut want.latest {
                r.log_time_ns = r.log_time_ns.max(from);
            }
            assert_eq!(clip.seek(t).unwrap(), want, "{t}");
        }
        // The camera channel is carried through: schema, encoding, metadata and bytes.
        let info = clip.info();
        assert_eq!(info.foreign_channels, vec!["camera/robot1".to_string()]);
        let cam = &clip.foreign_channels()[0];
        let schema = cam.schema.as_ref().unwrap();
        assert_eq!((schema.name.as_str(), schema.encoding.as_str()), ("camera.Frame", "protobuf"));
        assert_eq!(&schema.data[..], CAMERA_SCHEMA);
        assert_eq!(cam.message_encoding, "protobuf");
        assert_eq!(cam.metadata.get("robot").map(String::as_str), Some("1"));
        let want: Vec<&(u64, Vec<u8>)> = frames.iter().filter(|f| (from..=to).contains(&f.0)).collect();
        assert_eq!(clip.foreign_times(0).len(), want.len());
        for (i, (t, data)) in want.iter().enumerate() {
            let m = clip.foreign_message(0, i).unwrap().unwrap();
            assert_eq!((m.log_time_ns, m.publish_time_ns, &m.data), (*t, *t - 20, data));
        }
        let cam_report = report.channels.iter().find(|c| c.topic == "camera/robot1").unwrap();
        assert!(cam_report.foreign && !cam_report.carried && cam_report.messages == want.len() as u64);
        // The totals, and the span from the in time to the last message.
        assert_eq!(report.messages, info.messages + want.len() as u64);
        assert_eq!(report.channels.iter().map(|c| c.messages).sum::<u64>(), report.messages);
        assert_eq!((report.start_ns, clip.start_ns()), (from, Some(from)));
        assert_eq!(report.end_ns, ours.iter().map(|r| r.log_time_ns).filter(|&t| t <= to).max().unwrap());
        assert_eq!(report.bytes, std::fs::metadata(&out).unwrap().len());
        // A standard reader reads it whole, with the clip's metadata record.
        let all = std::fs::read(&out).unwrap();
        assert_eq!(mcap::MessageStream::new(&all).unwrap().count() as u64, report.messages);
        let summary = mcap::Summary::read(&all).unwrap().unwrap();
        assert_eq!(summary.metadata_indexes.len(), 1);
        assert_eq!(summary.metadata_indexes[0].name, CLIP_METADATA);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_message_at_the_in_time_needs_no_carried_state() {
        let (bytes, ours, _) = source();
        let mut reader = LogReader::from_bytes(bytes).unwrap();
        let dir = scratch("exact");
        let out = dir.join("clip.mcap");
        // Robot 1's shared state arrives exactly at `from`: it is in the clip once, unmoved.
        let first = ours.iter().find(|r| r.topic == Topic::Shared(1) && r.log_time_ns >= T0 + 3 * S).unwrap();
        let from = first.log_time_ns;
        let report = export_clip_with(&mut reader, from, from + S, &out, options()).unwrap();
        let c = report.channels.iter().find(|c| c.topic == "/robot/1/shared").unwrap();
        assert!(!c.carried);
        let mut clip = LogReader::open(&out).unwrap();
        assert_eq!(clip.message(Topic::Shared(1), 0).unwrap().as_ref(), Some(first));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn reversed_and_empty_ranges_are_errors() {
        let (bytes, _, _) = source();
        let mut reader = LogReader::from_bytes(bytes).unwrap();
        let dir = scratch("bad");
        let out = dir.join("clip.mcap");
        let err = export_clip_with(&mut reader, T0 + 5 * S, T0 + 4 * S, &out, options()).unwrap_err();
        assert!(matches!(err, ClipError::Reversed { .. }), "{err}");
        assert!(err.to_string().contains("before the in time"), "{err}");
        // Before the first message, after the last, and between two messages.
        for (from, to) in [(T0 - 10 * S, T0 - S), (T0 + 100 * S, T0 + 200 * S), (T0 + S + 60 + 1, T0 + S + 60 + 2)] {
            let err = export_clip_with(&mut reader, from, to, &out, options()).unwrap_err();
            assert!(matches!(err, ClipError::Empty { .. }), "{err}");
        }
        assert!(!out.exists());
        // An output that cannot be written.
        let nowhere = dir.join("missing").join("clip.mcap");
        let err = export_clip_with(&mut reader, T0, T0 + S, &nowhere, options()).unwrap_err();
        assert!(matches!(err, ClipError::Io { .. }), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
