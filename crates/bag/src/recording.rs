//! Reading a recording's container: an MCAP file (ROS 2 bags, through Foxglove's `mcap`
//! crate) or a ROS 1 bag v2.0 (read here: uncompressed and lz4 chunks), told apart by their
//! magic bytes. What comes out is the same for both: the topics with their types, counts and
//! times, and the raw messages of the topics asked for, which [`crate::msg`] decodes.
//!
//! Memory is bounded by the file: every length read from the file is checked against the
//! bytes left in it before anything is allocated, and a compressed chunk's decompressed size
//! against [`ReadOptions::max_record_bytes`].

use crate::error::BagError;
use crate::msg::MessageType;
use crate::wire::Encoding;
use std::collections::HashMap;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// MCAP's magic: `0x89 M C A P 0 \r \n`.
pub const MCAP_MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";
/// A ROS 1 bag's first line.
pub const ROS1_MAGIC: &[u8; 13] = b"#ROSBAG V2.0\n";

/// The container of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// MCAP (rosbag2's default storage since Iron).
    Mcap,
    /// ROS 1 bag, format 2.0.
    Ros1,
}

impl Format {
    /// `MCAP` or `ROS 1 bag`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Format::Mcap => "MCAP",
            Format::Ros1 => "ROS 1 bag v2.0",
        }
    }
}

/// How a recording is read.
#[derive(Debug, Clone, Copy)]
pub struct ReadOptions {
    /// The largest record or decompressed chunk accepted (bytes).
    pub max_record_bytes: usize,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            max_record_bytes: 1 << 30,
        }
    }
}

/// One topic of a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Topic {
    /// Its name (`/scan`).
    pub name: String,
    /// Its message type as the recording names it (`sensor_msgs/msg/LaserScan`).
    pub type_name: String,
    /// Its message encoding (`cdr`, `ros1`, or what the MCAP says).
    pub encoding: String,
    /// Messages on it.
    pub count: u64,
    /// Log time of its first message (nanoseconds).
    pub first_ns: u64,
    /// Log time of its last message (nanoseconds).
    pub last_ns: u64,
}

impl Topic {
    /// The type, if objloc reads it.
    #[must_use]
    pub fn message_type(&self) -> Option<MessageType> {
        MessageType::from_name(&self.type_name)
    }

    /// The wire format, if objloc decodes it.
    #[must_use]
    pub fn wire(&self) -> Option<Encoding> {
        match self.encoding.as_str() {
            "cdr" => Some(Encoding::Cdr),
            "ros1" => Some(Encoding::Ros1),
            _ => None,
        }
    }

    /// Messages per second over its span (0 with fewer than two messages).
    #[must_use]
    pub fn rate_hz(&self) -> f64 {
        let span = self.last_ns.saturating_sub(self.first_ns) as f64 * 1e-9;
        if self.count < 2 || span <= 0.0 {
            0.0
        } else {
            (self.count - 1) as f64 / span
        }
    }
}

/// One message as stored: its topic (an index into [`Recording::topics`]), log time and
/// serialized bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct RawMessage {
    /// Index into [`Recording::topics`].
    pub topic: usize,
    /// Log time (nanoseconds).
    pub log_ns: u64,
    /// The serialized message.
    pub data: Vec<u8>,
}

/// A recording read: its topics and the messages of the topics kept, in file order.
#[derive(Debug, Clone)]
pub struct Recording {
    /// The file.
    pub path: PathBuf,
    /// Its container.
    pub format: Format,
    /// Every topic, in order of first appearance.
    pub topics: Vec<Topic>,
    /// Messages of the kept topics, in file order.
    pub messages: Vec<RawMessage>,
}

impl Recording {
    /// The topic named `name`.
    #[must_use]
    pub fn topic(&self, name: &str) -> Option<&Topic> {
        self.topics.iter().find(|t| t.name == name)
    }

    /// Every topic as `name (type)`, for error messages.
    #[must_use]
    pub fn available(&self) -> Vec<String> {
        self.topics
            .iter()
            .map(|t| format!("{} ({})", t.name, t.type_name))
            .collect()
    }
}

/// The container of `path`, from its first bytes.
pub fn detect(path: &Path) -> Result<Format, BagError> {
    let mut head = [0u8; 13];
    let mut file = std::fs::File::open(path).map_err(|e| BagError::io(path, e))?;
    let mut n = 0;
    while n < head.len() {
        match file.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) => return Err(BagError::io(path, e)),
        }
    }
    if head[..n].starts_with(MCAP_MAGIC) {
        Ok(Format::Mcap)
    } else if head[..n].starts_with(ROS1_MAGIC) {
        Ok(Format::Ros1)
    } else if head[..n].starts_with(b"#ROSBAG V") {
        Err(BagError::Unsupported {
            path: path.into(),
            what: format!(
                "ROS bag format `{}`: only version 2.0 is read",
                String::from_utf8_lossy(&head[..n]).trim()
            ),
        })
    } else {
        Err(BagError::UnknownFormat {
            path: path.into(),
            what: if n == 0 {
                "the file is empty".into()
            } else {
                format!(
                    "starts with {:02x?}, neither MCAP's magic nor `#ROSBAG V2.0`",
                    &head[..n.min(8)]
                )
            },
        })
    }
}

/// Reads `path` (MCAP or ROS 1 bag), keeping the messages of the topics for which `keep`
/// says yes; every topic is counted.
pub fn read(
    path: &Path,
    keep: &dyn Fn(&str) -> bool,
    options: &ReadOptions,
) -> Result<Recording, BagError> {
    let format = detect(path)?;
    let mut rec = Recording {
        path: path.into(),
        format,
        topics: Vec::new(),
        messages: Vec::new(),
    };
    match format {
        Format::Mcap => read_mcap(&mut rec, keep, options)?,
        Format::Ros1 => read_ros1(&mut rec, keep, options)?,
    }
    Ok(rec)
}

/// Topics by name, as records name them.
#[derive(Default)]
struct TopicTable {
    by_name: HashMap<String, usize>,
}

impl TopicTable {
    fn add(&mut self, rec: &mut Recording, name: &str, type_name: &str, encoding: &str) -> usize {
        if let Some(&i) = self.by_name.get(name) {
            return i;
        }
        rec.topics.push(Topic {
            name: name.into(),
            type_name: type_name.into(),
            encoding: encoding.into(),
            count: 0,
            first_ns: 0,
            last_ns: 0,
        });
        self.by_name.insert(name.into(), rec.topics.len() - 1);
        rec.topics.len() - 1
    }
}

fn count(topic: &mut Topic, log_ns: u64) {
    if topic.count == 0 {
        topic.first_ns = log_ns;
        topic.last_ns = log_ns;
    }
    topic.first_ns = topic.first_ns.min(log_ns);
    topic.last_ns = topic.last_ns.max(log_ns);
    topic.count += 1;
}

fn file_len(path: &Path, file: &std::fs::File) -> Result<u64, BagError> {
    Ok(file.metadata().map_err(|e| BagError::io(path, e))?.len())
}

fn read_mcap(
    rec: &mut Recording,
    keep: &dyn Fn(&str) -> bool,
    options: &ReadOptions,
) -> Result<(), BagError> {
    use mcap::records::Record;
    use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let path = rec.path.clone();
    let mut file = std::fs::File::open(&path).map_err(|e| BagError::io(&path, e))?;
    let mut left = file_len(&path, &file)?;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_validate_chunk_crcs(true)
            .with_prevalidate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_record_length_limit(options.max_record_bytes),
    );
    let mut schemas: HashMap<u16, (String, String)> = HashMap::new();
    let mut channels: HashMap<u16, usize> = HashMap::new();
    let mut table = TopicTable::default();
    let mut consumed = 0u64;
    while let Some(event) = reader.next_event() {
        let event = event.map_err(|e| mcap_error(&path, &e, consumed))?;
        match event {
            LinearReadEvent::ReadRequest(need) => {
                // Never allocate past the end of the file, whatever a record claims.
                let n = need.min(usize::try_from(left).unwrap_or(usize::MAX));
                if n == 0 {
                    reader.notify_read(0);
                    continue;
                }
                let got = file
                    .read(reader.insert(n))
                    .map_err(|e| BagError::io(&path, e))?;
                left -= got as u64;
                consumed += got as u64;
                reader.notify_read(got);
            }
            LinearReadEvent::Record { opcode, data } => {
                let record = mcap::parse_record(opcode, data)
                    .map_err(|e| mcap_error(&path, &e, consumed))?;
                match record {
                    Record::Schema { header, .. } => {
                        schemas.insert(header.id, (header.name, header.encoding));
                    }
                    Record::Channel(c) => {
                        let type_name = if c.schema_id == 0 {
                            String::from("(no schema)")
                        } else {
                            schemas
                                .get(&c.schema_id)
                                .map(|s| s.0.clone())
                                .ok_or_else(|| {
                                    BagError::corrupt(
                                        &path,
                                        format!(
                                            "channel {} ({}) names schema {}, which no Schema record before it defines",
                                            c.id, c.topic, c.schema_id
                                        ),
                                    )
                                })?
                        };
                        let i = table.add(rec, &c.topic, &type_name, &c.message_encoding);
                        channels.insert(c.id, i);
                    }
                    Record::Message { header, data } => {
                        let &i = channels.get(&header.channel_id).ok_or_else(|| {
                            BagError::corrupt(
                                &path,
                                format!(
                                    "a message at log time {} names channel {}, which no Channel record before it defines",
                                    header.log_time, header.channel_id
                                ),
                            )
                        })?;
                        count(&mut rec.topics[i], header.log_time);
                        if keep(&rec.topics[i].name) {
                            rec.messages.push(RawMessage {
                                topic: i,
                                log_ns: header.log_time,
                                data: data.into_owned(),
                            });
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(())
}

fn mcap_error(path: &Path, e: &mcap::McapError, consumed: u64) -> BagError {
    use mcap::McapError as E;
    match e {
        E::UnexpectedEof | E::UnexpectedEoc => BagError::corrupt(
            path,
            format!("truncated MCAP: the file ends inside a record (after {consumed} bytes)"),
        ),
        E::BadChunkCrc { saved, calculated } => BagError::corrupt(
            path,
            format!(
                "a chunk's CRC does not match its data (stored {saved:08x}, computed {calculated:08x}): the file is damaged"
            ),
        ),
        E::UnsupportedCompression(c) => BagError::Unsupported {
            path: path.into(),
            what: format!("chunk compression `{c}` (objloc reads none, zstd and lz4)"),
        },
        other => BagError::corrupt(path, format!("MCAP: {other} (after {consumed} bytes)")),
    }
}

/// A ROS 1 record's header fields (`name=value` pairs).
struct Fields<'a>(Vec<(&'a [u8], &'a [u8])>);

impl<'a> Fields<'a> {
    fn parse(mut b: &'a [u8]) -> Result<Self, String> {
        let mut out = Vec::new();
        while !b.is_empty() {
            if b.len() < 4 {
                return Err("a header field is cut short".into());
            }
            let n = u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize;
            b = &b[4..];
            if n > b.len() {
                return Err(format!(
                    "a header field claims {n} bytes, {} are left",
                    b.len()
                ));
            }
            let (field, rest) = b.split_at(n);
            let eq = field
                .iter()
                .position(|&c| c == b'=')
                .ok_or("a header field has no `=`")?;
            out.push((&field[..eq], &field[eq + 1..]));
            b = rest;
        }
        Ok(Fields(out))
    }
    fn get(&self, name: &str) -> Option<&'a [u8]> {
        self.0
            .iter()
            .find(|(k, _)| *k == name.as_bytes())
            .map(|(_, v)| *v)
    }
    fn str(&self, name: &str) -> Result<String, String> {
        let v = self
            .get(name)
            .ok_or_else(|| format!("field `{name}` is missing"))?;
        String::from_utf8(v.to_vec()).map_err(|_| format!("field `{name}` is not UTF-8"))
    }
    fn u32(&self, name: &str) -> Result<u32, String> {
        match self.get(name) {
            Some(v) if v.len() == 4 => Ok(u32::from_le_bytes([v[0], v[1], v[2], v[3]])),
            Some(v) => Err(format!("field `{name}` has {} bytes, expected 4", v.len())),
            None => Err(format!("field `{name}` is missing")),
        }
    }
    fn op(&self) -> Result<u8, String> {
        match self.get("op") {
            Some([op]) => Ok(*op),
            _ => Err("record has no one-byte `op` field".into()),
        }
    }
}

const OP_MESSAGE: u8 = 0x02;
const OP_BAG_HEADER: u8 = 0x03;
const OP_CHUNK: u8 = 0x05;
const OP_CONNECTION: u8 = 0x07;

/// What the ROS 1 reader keeps between records.
struct Ros1State<'k> {
    table: TopicTable,
    connections: HashMap<u32, usize>,
    keep: &'k dyn Fn(&str) -> bool,
}

fn read_ros1(
    rec: &mut Recording,
    keep: &dyn Fn(&str) -> bool,
    options: &ReadOptions,
) -> Result<(), BagError> {
    let path = rec.path.clone();
    let file = std::fs::File::open(&path).map_err(|e| BagError::io(&path, e))?;
    let size = file_len(&path, &file)?;
    let mut r = BufReader::new(file);
    r.seek(SeekFrom::Start(ROS1_MAGIC.len() as u64))
        .map_err(|e| BagError::io(&path, e))?;
    let mut pos = ROS1_MAGIC.len() as u64;
    let mut state = Ros1State {
        table: TopicTable::default(),
        connections: HashMap::new(),
        keep,
    };
    let io = |e: std::io::Error| BagError::io(&path, e);
    if pos >= size {
        return Err(BagError::corrupt(
            &path,
            "truncated bag: the file ends after its first line, before the bag header record",
        ));
    }
    while pos < size {
        let at = pos;
        let header_len = read_len(&mut r, &mut pos, size, at, "header", &path)?;
        let mut header = vec![0u8; header_len];
        r.read_exact(&mut header).map_err(io)?;
        pos += header_len as u64;
        let data_len = read_len(&mut r, &mut pos, size, at, "data", &path)?;
        let fields = Fields::parse(&header)
            .map_err(|e| BagError::corrupt(&path, format!("record at byte {at}: {e}")))?;
        let op = fields
            .op()
            .map_err(|e| BagError::corrupt(&path, format!("record at byte {at}: {e}")))?;
        match op {
            OP_CHUNK | OP_CONNECTION | OP_MESSAGE => {
                let mut data = vec![0u8; data_len];
                r.read_exact(&mut data).map_err(io)?;
                pos += data_len as u64;
                if op == OP_CHUNK {
                    let chunk = decompress_chunk(&path, at, &fields, &data, options)?;
                    let mut b: &[u8] = &chunk;
                    while !b.is_empty() {
                        let (f, d, rest) = split_record(b).map_err(|e| {
                            BagError::corrupt(
                                &path,
                                format!("chunk at byte {at}: {e}: the chunk is damaged"),
                            )
                        })?;
                        b = rest;
                        ros1_record(rec, &mut state, &path, at, &f, d)?;
                    }
                } else {
                    ros1_record(rec, &mut state, &path, at, &fields, &data)?;
                }
            }
            OP_BAG_HEADER => {
                // A finished bag's header points at its index, after the last chunk: a file
                // that ends before it was cut (a bag still being recorded writes 0 there).
                if let Some(v) = fields.get("index_pos")
                    && let Ok(b) = <[u8; 8]>::try_from(v)
                {
                    let index_pos = u64::from_le_bytes(b);
                    if index_pos > size {
                        return Err(BagError::corrupt(
                            &path,
                            format!(
                                "truncated bag: its header puts the index at byte {index_pos}, the file has {size} bytes"
                            ),
                        ));
                    }
                }
                r.seek_relative(data_len as i64).map_err(io)?;
                pos += data_len as u64;
            }
            0x04 | 0x06 => {
                r.seek_relative(data_len as i64).map_err(io)?;
                pos += data_len as u64;
            }
            other => {
                return Err(BagError::corrupt(
                    &path,
                    format!("record at byte {at} has unknown op {other:#04x}"),
                ));
            }
        }
    }
    Ok(())
}

/// Reads a record's `u32` length, checked against the bytes left in the file.
fn read_len(
    r: &mut impl Read,
    pos: &mut u64,
    size: u64,
    at: u64,
    what: &str,
    path: &Path,
) -> Result<usize, BagError> {
    if size - *pos < 4 {
        return Err(BagError::corrupt(
            path,
            format!("truncated bag: the record at byte {at} ends before its {what} length"),
        ));
    }
    let mut b = [0u8; 4];
    r.read_exact(&mut b).map_err(|e| BagError::io(path, e))?;
    *pos += 4;
    let n = u64::from(u32::from_le_bytes(b));
    if n > size - *pos {
        return Err(BagError::corrupt(
            path,
            format!(
                "truncated bag: the record at byte {at} claims {n} {what} bytes, the file has {} left",
                size - *pos
            ),
        ));
    }
    Ok(n as usize)
}

/// Splits one record off an in-memory chunk: its fields, its data, the rest.
fn split_record(b: &[u8]) -> Result<(Fields<'_>, &[u8], &[u8]), String> {
    let take = |b: &[u8]| -> Result<(usize, usize), String> {
        if b.len() < 4 {
            return Err("a record is cut short".into());
        }
        let n = u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize;
        if n > b.len() - 4 {
            return Err(format!(
                "a record claims {n} bytes, {} are left",
                b.len() - 4
            ));
        }
        Ok((4, n))
    };
    let (o, hn) = take(b)?;
    let header = &b[o..o + hn];
    let b = &b[o + hn..];
    let (o, dn) = take(b)?;
    Ok((Fields::parse(header)?, &b[o..o + dn], &b[o + dn..]))
}

fn decompress_chunk(
    path: &Path,
    at: u64,
    fields: &Fields<'_>,
    data: &[u8],
    options: &ReadOptions,
) -> Result<Vec<u8>, BagError> {
    let bad = |e: String| BagError::corrupt(path, format!("chunk at byte {at}: {e}"));
    let compression = fields.str("compression").map_err(bad)?;
    let size = fields.u32("size").map_err(bad)? as usize;
    if size > options.max_record_bytes {
        return Err(bad(format!(
            "claims {size} decompressed bytes, more than the {} accepted",
            options.max_record_bytes
        )));
    }
    let out = match compression.as_str() {
        "none" => data.to_vec(),
        "lz4" => {
            let mut out = Vec::with_capacity(size.min(data.len().saturating_mul(8)));
            lz4::Decoder::new(data)
                .and_then(|d| d.take(size as u64 + 1).read_to_end(&mut out))
                .map_err(|e| bad(format!("lz4: {e}: the chunk is damaged")))?;
            out
        }
        other => {
            return Err(BagError::Unsupported {
                path: path.into(),
                what: format!(
                    "chunk at byte {at}: compression `{other}` (objloc reads none and lz4; `rosbag compress --lz4` converts a bz2 bag)"
                ),
            });
        }
    };
    if out.len() != size {
        return Err(bad(format!(
            "holds {} bytes, its header says {size}",
            out.len()
        )));
    }
    Ok(out)
}

fn ros1_record(
    rec: &mut Recording,
    state: &mut Ros1State<'_>,
    path: &Path,
    at: u64,
    fields: &Fields<'_>,
    data: &[u8],
) -> Result<(), BagError> {
    let bad = |e: String| BagError::corrupt(path, format!("record in or at byte {at}: {e}"));
    match fields.op().map_err(bad)? {
        OP_CONNECTION => {
            let conn = fields.u32("conn").map_err(bad)?;
            let topic = fields.str("topic").map_err(bad)?;
            let info = Fields::parse(data).map_err(bad)?;
            let type_name = info.str("type").map_err(bad)?;
            let i = state.table.add(rec, &topic, &type_name, "ros1");
            state.connections.insert(conn, i);
        }
        OP_MESSAGE => {
            let conn = fields.u32("conn").map_err(bad)?;
            let time = match fields.get("time") {
                Some(t) if t.len() == 8 => {
                    let sec = u32::from_le_bytes([t[0], t[1], t[2], t[3]]);
                    let nsec = u32::from_le_bytes([t[4], t[5], t[6], t[7]]);
                    u64::from(sec) * 1_000_000_000 + u64::from(nsec)
                }
                _ => return Err(bad("message without an 8-byte `time` field".into())),
            };
            let &i = state.connections.get(&conn).ok_or_else(|| {
                bad(format!(
                    "a message names connection {conn}, which no connection record before it defines"
                ))
            })?;
            count(&mut rec.topics[i], time);
            if (state.keep)(&rec.topics[i].name) {
                rec.messages.push(RawMessage {
                    topic: i,
                    log_ns: time,
                    data: data.to_vec(),
                });
            }
        }
        _ => {}
    }
    Ok(())
}
