//! Writing recordings: an MCAP of CDR messages with their `ros2msg` schemas (the estimates of
//! `objloc localize --out-bag`, and test bags), and a small ROS 1 bag v2.0 writer (test
//! bags: uncompressed or lz4 chunks). Both build the file in memory and write it atomically
//! (a temporary file, then a rename), so a failed run never leaves half a file.

use crate::driver::Event;
use crate::msg::{Message, Time};
use crate::schemas;
use crate::wire::Encoding;
use objloc_core::FormatError;
use std::collections::{BTreeMap, HashMap};
use std::io::Cursor;
use std::path::Path;

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The MCAP library refused a record.
    #[error("{path}: writing MCAP: {what}")]
    Mcap {
        /// The file.
        path: String,
        /// Why.
        what: String,
    },
    /// The file could not be written.
    #[error(transparent)]
    Format(#[from] FormatError),
}

/// An MCAP being built in memory; [`McapOut::finish`] writes it atomically.
pub struct McapOut {
    path: std::path::PathBuf,
    writer: mcap::Writer<Cursor<Vec<u8>>>,
    channels: HashMap<String, u16>,
    sequence: u32,
}

impl std::fmt::Debug for McapOut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapOut").field("path", &self.path).finish()
    }
}

impl McapOut {
    /// An empty MCAP to be written to `path` (profile `ros2`, zstd chunks).
    pub fn new(path: &Path) -> Result<Self, WriteError> {
        Self::with_compression(path, true)
    }

    /// [`McapOut::new`], with zstd chunks or uncompressed ones.
    pub fn with_compression(path: &Path, zstd: bool) -> Result<Self, WriteError> {
        let compression = zstd.then_some(mcap::Compression::Zstd);
        let writer = mcap::WriteOptions::new()
            .compression(compression)
            .profile("ros2")
            .library("objloc")
            .create(Cursor::new(Vec::new()))
            .map_err(|e| mcap_error(path, &e))?;
        Ok(McapOut {
            path: path.into(),
            writer,
            channels: HashMap::new(),
            sequence: 0,
        })
    }

    /// Adds topic `topic` of ROS 2 type `type_name` (`geometry_msgs/msg/PoseArray`) with its
    /// `ros2msg` definition; CDR-encoded.
    pub fn add_topic(
        &mut self,
        topic: &str,
        type_name: &str,
        definition: &str,
    ) -> Result<(), WriteError> {
        let path = self.path.clone();
        let schema = self
            .writer
            .add_schema(type_name, "ros2msg", definition.as_bytes())
            .map_err(|e| mcap_error(&path, &e))?;
        let channel = self
            .writer
            .add_channel(schema, topic, "cdr", &BTreeMap::new())
            .map_err(|e| mcap_error(&path, &e))?;
        self.channels.insert(topic.into(), channel);
        Ok(())
    }

    /// Writes one serialized message on `topic` (added before) at log time `time`.
    ///
    /// # Panics
    /// When `topic` was not added.
    pub fn write(&mut self, topic: &str, time: Time, data: &[u8]) -> Result<(), WriteError> {
        let channel_id = self.channels[topic];
        let t = u64::try_from(time.as_nanos()).unwrap_or(0);
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: t,
            publish_time: t,
        };
        let path = self.path.clone();
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| mcap_error(&path, &e))
    }

    /// Finishes the file and writes it (atomically).
    pub fn finish(mut self) -> Result<(), WriteError> {
        self.writer
            .finish()
            .map_err(|e| mcap_error(&self.path, &e))?;
        let bytes = self.writer.into_inner().into_inner();
        objloc_core::error::write_atomic(&self.path, &bytes)?;
        Ok(())
    }
}

fn mcap_error(path: &Path, e: &mcap::McapError) -> WriteError {
    WriteError::Mcap {
        path: path.display().to_string(),
        what: e.to_string(),
    }
}

/// The `ros2msg` definition of a message type objloc reads (empty for those it has none of).
fn definition(m: &Message) -> String {
    match m {
        Message::Odometry(_) => schemas::odometry(),
        Message::Tf(_) => schemas::tf_message(),
        Message::LaserScan(_) => schemas::laser_scan(),
        _ => String::new(),
    }
}

/// Writes `events` as a ROS 2 MCAP bag (CDR, zstd chunks), log time = stamp.
pub fn write_mcap_events(path: &Path, events: &[Event]) -> Result<(), WriteError> {
    write_mcap(McapOut::new(path)?, events)
}

/// [`write_mcap_events`] with uncompressed chunks.
pub fn write_mcap_events_uncompressed(path: &Path, events: &[Event]) -> Result<(), WriteError> {
    write_mcap(McapOut::with_compression(path, false)?, events)
}

fn write_mcap(mut out: McapOut, events: &[Event]) -> Result<(), WriteError> {
    for e in events {
        if !out.channels.contains_key(&e.topic) {
            out.add_topic(&e.topic, e.message.type_name(), &definition(&e.message))?;
        }
        out.write(&e.topic, e.stamp(), &e.message.encode(Encoding::Cdr))?;
    }
    out.finish()
}

/// Chunk compression of a ROS 1 bag written by [`write_ros1_events`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ros1Compression {
    /// `none`.
    None,
    /// `lz4` (LZ4 frames).
    Lz4,
}

fn field(out: &mut Vec<u8>, name: &str, value: &[u8]) {
    out.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
    out.extend_from_slice(name.as_bytes());
    out.push(b'=');
    out.extend_from_slice(value);
}

fn record(out: &mut Vec<u8>, header: &[u8], data: &[u8]) {
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(header);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
}

/// Writes `events` as a ROS 1 bag v2.0: one chunk of connection and message records, every
/// `time` = the message's stamp. No index section (objloc reads bags linearly); the bag
/// header says `index_pos = 0`, as an unindexed bag does.
pub fn write_ros1_events(
    path: &Path,
    events: &[Event],
    compression: Ros1Compression,
) -> Result<(), WriteError> {
    let mut chunk = Vec::new();
    let mut conns: HashMap<&str, u32> = HashMap::new();
    for e in events {
        let n = conns.len() as u32;
        let conn = *conns.entry(e.topic.as_str()).or_insert_with(|| {
            let mut h = Vec::new();
            field(&mut h, "op", &[0x07]);
            field(&mut h, "conn", &n.to_le_bytes());
            field(&mut h, "topic", e.topic.as_bytes());
            let mut d = Vec::new();
            field(&mut d, "topic", e.topic.as_bytes());
            field(
                &mut d,
                "type",
                e.message.type_name().replace("/msg/", "/").as_bytes(),
            );
            field(&mut d, "md5sum", b"*");
            field(&mut d, "message_definition", b"");
            record(&mut chunk, &h, &d);
            n
        });
        let t = e.stamp();
        let mut time = (t.sec as u32).to_le_bytes().to_vec();
        time.extend_from_slice(&t.nsec.to_le_bytes());
        let mut h = Vec::new();
        field(&mut h, "op", &[0x02]);
        field(&mut h, "conn", &conn.to_le_bytes());
        field(&mut h, "time", &time);
        record(&mut chunk, &h, &e.message.encode(Encoding::Ros1));
    }
    let mut out = crate::recording::ROS1_MAGIC.to_vec();
    let mut h = Vec::new();
    field(&mut h, "op", &[0x03]);
    field(&mut h, "index_pos", &0u64.to_le_bytes());
    field(&mut h, "conn_count", &(conns.len() as u32).to_le_bytes());
    field(&mut h, "chunk_count", &1u32.to_le_bytes());
    let pad = 4096usize.saturating_sub(h.len() + 8);
    record(&mut out, &h, &vec![b' '; pad]);
    let (name, data): (&[u8], Vec<u8>) = match compression {
        Ros1Compression::None => (b"none", chunk.clone()),
        Ros1Compression::Lz4 => {
            let mut enc = lz4::EncoderBuilder::new()
                .build(Vec::new())
                .map_err(|e| FormatError::io(path, e))?;
            std::io::Write::write_all(&mut enc, &chunk).map_err(|e| FormatError::io(path, e))?;
            let (data, r) = enc.finish();
            r.map_err(|e| FormatError::io(path, e))?;
            (b"lz4", data)
        }
    };
    let mut h = Vec::new();
    field(&mut h, "op", &[0x05]);
    field(&mut h, "compression", name);
    field(&mut h, "size", &(chunk.len() as u32).to_le_bytes());
    record(&mut out, &h, &data);
    objloc_core::error::write_atomic(path, &out)?;
    Ok(())
}
