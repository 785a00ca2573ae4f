//! The one MCAP writer of Touchline's logs (thesis §6.1.1; DESIGN.md "Files
//! and formats"): zstd chunks, a channel and a protobuf schema (the
//! FileDescriptorSet of [`crate::log::schema`]) per topic, added on first use. The recorder's segments, manual recordings, merged match
//! files and recovered files all come out of it.

use crate::log::message::{LogMessageError, LogRecord, MESSAGE_ENCODING, PROFILE, SCHEMA_ENCODING, Topic};
use mcap::records::MessageHeader;
use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};

/// How a file is chunked and compressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriterOptions {
    pub zstd_level: u32,
    /// Uncompressed size at which a chunk is closed; flushes close it earlier.
    pub chunk_bytes: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum LogWriteError {
    #[error("writing the log: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("writing the log: {0}")]
    Io(#[from] std::io::Error),
    #[error("writing the log: {0}")]
    Message(#[from] LogMessageError),
}

/// A Touchline MCAP being written to `W`.
pub struct LogWriter<W: Write + Seek> {
    inner: mcap::Writer<W>,
    channels: HashMap<Topic, u16>,
    schemas: HashMap<&'static str, u16>,
    sequence: u32,
    messages: u64,
    chunk_bytes: u64,
}

/// A message record's bytes besides its payload: opcode, length, channel
/// id, sequence, log and publish times.
const MESSAGE_RECORD_OVERHEAD: u64 = 1 + 8 + 2 + 4 + 8 + 8;

impl<W: Write + Seek> LogWriter<W> {
    pub fn new(w: W, options: WriterOptions) -> Result<Self, LogWriteError> {
        let opts = mcap::WriteOptions::new()
            .profile(PROFILE)
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(options.zstd_level)
            // One thread: the station has other work, and the logs are small.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_bytes));
        Ok(LogWriter {
            inner: opts.create(w)?,
            channels: HashMap::new(),
            schemas: HashMap::new(),
            sequence: 0,
            messages: 0,
            chunk_bytes: options.chunk_bytes,
        })
    }

    fn channel(&mut self, topic: Topic) -> Result<u16, LogWriteError> {
        if let Some(&id) = self.channels.get(&topic) {
            return Ok(id);
        }
        let schema = topic.schema();
        let schema_id = match self.schemas.get(schema.name) {
            Some(&id) => id,
            None => {
                let id = self.inner.add_schema(schema.name, SCHEMA_ENCODING, schema.data())?;
                self.schemas.insert(schema.name, id);
                id
            }
        };
        let mut metadata = BTreeMap::new();
        if let Some(robot) = topic.robot() {
            metadata.insert("robot".to_string(), robot.to_string());
        }
        let id = self.inner.add_channel(schema_id, &topic.name(), MESSAGE_ENCODING, &metadata)?;
        self.channels.insert(topic, id);
        Ok(id)
    }

    /// Writes a record; one of an older JSON log is written as protobuf,
    /// so that every message of a file fits its channel's encoding.
    pub fn write(&mut self, record: &LogRecord) -> Result<(), LogWriteError> {
        if record.is_legacy_json() {
            return self.write(&record.to_current()?);
        }
        let channel_id = self.channel(record.topic)?;
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: record.log_time_ns,
            publish_time: record.publish_time_ns,
        };
        self.inner.write_to_known_channel(&header, &record.payload)?;
        self.messages += 1;
        Ok(())
    }

    /// Writes `records`, in time order, a chunk at a time, the messages of
    /// each chunk grouped by channel (in time order within a channel):
    /// alike messages side by side compress better. Each chunk still
    /// covers its own span of time, so a reader that orders by log time
    /// (ours, or Python's `log_time_order=True`) yields time order.
    pub fn write_grouped(&mut self, records: &[LogRecord]) -> Result<(), LogWriteError> {
        // Room for the schema and channel records a chunk may start with,
        // so that the writer never closes a chunk inside a batch.
        let budget = self.chunk_bytes - self.chunk_bytes / 16;
        let mut batch: Vec<&LogRecord> = Vec::new();
        let mut size = 0;
        for r in records {
            let cost = MESSAGE_RECORD_OVERHEAD + r.payload.len() as u64;
            if !batch.is_empty() && size + cost > budget {
                self.write_batch(&mut batch)?;
                size = 0;
            }
            batch.push(r);
            size += cost;
        }
        self.write_batch(&mut batch)
    }

    fn write_batch(&mut self, batch: &mut Vec<&LogRecord>) -> Result<(), LogWriteError> {
        if batch.is_empty() {
            return Ok(());
        }
        // A stable sort: time order stays within each channel.
        batch.sort_by_key(|r| r.topic);
        for r in batch.drain(..) {
            self.write(r)?;
        }
        self.flush()
    }

    /// A channel of another writer (camera frames, say), with its schema,
    /// message encoding and metadata as they are: its id for [`Self::write_foreign`].
    pub fn add_foreign_channel(&mut self, channel: &mcap::Channel<'_>) -> Result<u16, LogWriteError> {
        let schema_id = match &channel.schema {
            // The writer reuses the id of an identical schema.
            Some(s) => self.inner.add_schema(&s.name, &s.encoding, &s.data)?,
            None => 0,
        };
        Ok(self.inner.add_channel(schema_id, &channel.topic, &channel.message_encoding, &channel.metadata)?)
    }

    /// A message of a channel from [`Self::add_foreign_channel`], its bytes as they are.
    pub fn write_foreign(
        &mut self,
        channel_id: u16,
        log_time_ns: u64,
        publish_time_ns: u64,
        data: &[u8],
    ) -> Result<(), LogWriteError> {
        self.sequence = self.sequence.wrapping_add(1);
        let header =
            MessageHeader { channel_id, sequence: self.sequence, log_time: log_time_ns, publish_time: publish_time_ns };
        self.inner.write_to_known_channel(&header, data)?;
        self.messages += 1;
        Ok(())
    }

    /// A metadata record: named string pairs about the whole file.
    pub fn write_metadata(&mut self, name: &str, metadata: BTreeMap<String, String>) -> Result<(), LogWriteError> {
        Ok(self.inner.write_metadata(&mcap::records::Metadata { name: name.to_string(), metadata })?)
    }

    /// Closes the open chunk and hands its bytes to `W`: everything written
    /// so far survives a crash from here on.
    pub fn flush(&mut self) -> Result<(), LogWriteError> {
        Ok(self.inner.flush()?)
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Writes the summary and the footer: a complete, indexed MCAP.
    pub fn finish(mut self) -> Result<W, LogWriteError> {
        self.inner.finish()?;
        let mut w = self.inner.into_inner();
        w.flush()?;
        Ok(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::sample_shared_state;
    use crate::team::TeamMessage;
    use std::io::Cursor;

    pub(crate) const OPTIONS: WriterOptions = WriterOptions { zstd_level: 3, chunk_bytes: 1 << 20 };

    #[test]
    fn writes_a_file_the_mcap_reader_reads_back() {
        let mut w = LogWriter::new(Cursor::new(Vec::new()), OPTIONS).unwrap();
        let mut records = Vec::new();
        for (i, robot) in [1u8, 2, 1].into_iter().enumerate() {
            let mut s = sample_shared_state();
            s.robot.id = robot;
            s.cycle = i as u32;
            records.push(LogRecord::new(&TeamMessage::Shared(s), 1_000 + i as u64, 900));
        }
        for r in &records {
            w.write(r).unwrap();
        }
        w.flush().unwrap();
        assert_eq!(w.messages(), 3);
        let bytes = w.finish().unwrap().into_inner();
        let read: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap()).collect();
        assert_eq!(read.len(), 3);
        for (m, r) in read.iter().zip(&records) {
            assert_eq!(m.channel.topic, r.topic.name());
            assert_eq!(m.channel.message_encoding, "protobuf");
            let schema = m.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "protobuf");
            assert_eq!(schema.name, "touchline.log.SharedState");
            assert_eq!(&schema.data[..], crate::log::schema::descriptor_set_bytes());
            assert_eq!(m.log_time, r.log_time_ns);
            assert_eq!(m.publish_time, 900);
            assert_eq!(&m.data[..], &r.payload[..]);
        }
        // Two robots: two channels sharing one schema.
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.channels.len(), 2);
        assert_eq!(summary.schemas.len(), 1);
    }

    fn shares(n: u64) -> Vec<LogRecord> {
        (0..n)
            .map(|i| {
                let mut s = sample_shared_state();
                s.robot.id = 1 + (i % 3) as u8;
                s.cycle = i as u32;
                LogRecord::new(&TeamMessage::Shared(s), 1_000 + i, 900 + i)
            })
            .collect()
    }

    #[test]
    fn grouped_chunks_hold_each_channel_together_in_time_order() {
        let options = WriterOptions { zstd_level: 3, chunk_bytes: 32 << 10 };
        let mut w = LogWriter::new(Cursor::new(Vec::new()), options).unwrap();
        let records = shares(3000);
        w.write_grouped(&records).unwrap();
        let bytes = w.finish().unwrap().into_inner();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let chunks = summary.chunk_indexes.len();
        assert!(chunks > 3, "{chunks} chunks");
        // No chunk was closed inside a batch: each is under the chunk size
        // (but the first, which holds the schema too).
        assert!(summary.chunk_indexes.iter().skip(1).all(|c| c.uncompressed_size <= options.chunk_bytes));
        // In file order: each channel's messages side by side within a
        // chunk (at most three runs a chunk), and in time order per channel.
        let read: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap()).collect();
        assert_eq!(read.len(), records.len());
        let runs = 1 + read.windows(2).filter(|w| w[0].channel.id != w[1].channel.id).count();
        assert!(runs <= 3 * chunks, "{runs} runs in {chunks} chunks");
        assert!(runs >= 2 * chunks, "not grouped: {runs} runs in {chunks} chunks");
        for robot in 1..=3u8 {
            let topic = Topic::Shared(robot).name();
            let times: Vec<u64> = read.iter().filter(|m| m.channel.topic == topic).map(|m| m.log_time).collect();
            assert!(times.is_sorted() && times.len() == 1000, "{topic}");
        }
        // Our reader gives every message back, in time order.
        let mut reader = crate::log::reader::LogReader::from_bytes(bytes).unwrap();
        for robot in 1..=3u8 {
            let mine: Vec<&LogRecord> = records.iter().filter(|r| r.topic == Topic::Shared(robot)).collect();
            for (i, r) in mine.iter().enumerate() {
                assert_eq!(reader.message(Topic::Shared(robot), i).unwrap().as_ref(), Some(*r));
            }
        }
    }

    #[test]
    fn a_record_of_an_older_json_log_is_written_as_protobuf() {
        let current = shares(1).remove(0);
        let message = current.decode().unwrap();
        let old = LogRecord { payload: crate::log::json::legacy_payload(&message), ..current.clone() };
        let mut w = LogWriter::new(Cursor::new(Vec::new()), OPTIONS).unwrap();
        w.write(&old).unwrap();
        let torn = LogRecord { payload: b"{\"robot\"".to_vec(), ..current.clone() };
        assert!(matches!(w.write(&torn), Err(LogWriteError::Message(_))));
        let bytes = w.finish().unwrap().into_inner();
        let read: Vec<_> = mcap::MessageStream::new(&bytes).unwrap().map(|m| m.unwrap()).collect();
        assert_eq!(read.len(), 1);
        assert_eq!(&read[0].data[..], &current.payload[..]);
    }
}
