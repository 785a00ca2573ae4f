//! The one MCAP writer of Touchline's logs (thesis §6.1.1; DESIGN.md "Files
//! and formats"): zstd chunks, a channel and a JSON Schema per topic, added
//! on first use. The recorder's segments, manual recordings, merged match
//! files and recovered files all come out of it.

use crate::log_message::{LogRecord, MESSAGE_ENCODING, PROFILE, SCHEMA_ENCODING, Topic};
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
}

/// A Touchline MCAP being written to `W`.
pub struct LogWriter<W: Write + Seek> {
    inner: mcap::Writer<W>,
    channels: HashMap<Topic, u16>,
    schemas: HashMap<&'static str, u16>,
    sequence: u32,
    messages: u64,
}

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
                let id = self.inner.add_schema(schema.name, SCHEMA_ENCODING, schema.text.as_bytes())?;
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

    pub fn write(&mut self, record: &LogRecord) -> Result<(), LogWriteError> {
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
            assert_eq!(m.channel.message_encoding, "json");
            let schema = m.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "jsonschema");
            assert_eq!(m.log_time, r.log_time_ns);
            assert_eq!(m.publish_time, 900);
            assert_eq!(&m.data[..], &r.payload[..]);
        }
        // Two robots: two channels sharing one schema.
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.channels.len(), 2);
        assert_eq!(summary.schemas.len(), 1);
    }
}
