//! The two wire formats of ROS messages, behind one reader and one writer:
//!
//! - **CDR** (ROS 2, `message_encoding = "cdr"`): a 4-byte encapsulation header (`00 01 00 00`
//!   for little-endian XCDR1), then each primitive aligned to its own size (up to 8) counted
//!   from the end of that header; strings are a `u32` length that counts a trailing NUL.
//! - **ROS 1** (`.bag`): plain little-endian, no header, no alignment; strings are a `u32`
//!   length and the bytes, no NUL.
//!
//! Both lay a message out field by field in declaration order, sequences as a `u32` count
//! then the elements, fixed arrays without a count. Every length read is checked against the
//! bytes left before anything is allocated, so a hostile message costs at most its own size.

/// Which wire format a message is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// ROS 2 CDR (little-endian XCDR1 with its encapsulation header).
    Cdr,
    /// ROS 1 serialization.
    Ros1,
}

impl Encoding {
    /// The name MCAP and `objloc bag info` use: `cdr` or `ros1`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Cdr => "cdr",
            Encoding::Ros1 => "ros1",
        }
    }
}

/// Why a message could not be decoded: what was being read and what went wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DecodeError(pub String);

/// A cursor over one serialized message.
#[derive(Debug)]
pub struct WireReader<'a> {
    buf: &'a [u8],
    pos: usize,
    base: usize,
    encoding: Encoding,
}

impl<'a> WireReader<'a> {
    /// A reader of `buf` in `encoding`; CDR checks and skips the encapsulation header (only
    /// little-endian plain CDR, `00 01`, is accepted).
    pub fn new(buf: &'a [u8], encoding: Encoding) -> Result<Self, DecodeError> {
        let base = match encoding {
            Encoding::Ros1 => 0,
            Encoding::Cdr => {
                if buf.len() < 4 {
                    return Err(DecodeError(format!(
                        "{} bytes, shorter than the 4-byte CDR encapsulation header",
                        buf.len()
                    )));
                }
                match [buf[0], buf[1]] {
                    [0, 1] => 4,
                    [0, 0] => {
                        return Err(DecodeError(
                            "big-endian CDR is not supported (encapsulation 00 00)".into(),
                        ));
                    }
                    [a, b] => {
                        return Err(DecodeError(format!(
                            "unsupported CDR encapsulation {a:02x} {b:02x} (only 00 01, little-endian XCDR1)"
                        )));
                    }
                }
            }
        };
        Ok(WireReader {
            buf,
            pos: base,
            base,
            encoding,
        })
    }

    /// Bytes not read yet.
    #[must_use]
    pub fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn align(&mut self, n: usize) -> Result<(), DecodeError> {
        if self.encoding == Encoding::Cdr {
            let pad = (n - (self.pos - self.base) % n) % n;
            if pad > self.remaining() {
                return Err(self.short(pad, "padding"));
            }
            self.pos += pad;
        }
        Ok(())
    }

    fn short(&self, need: usize, what: &str) -> DecodeError {
        DecodeError(format!(
            "message ends at byte {} of {}: {what} needs {need} more",
            self.pos,
            self.buf.len()
        ))
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], DecodeError> {
        if n > self.remaining() {
            return Err(self.short(n, what));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn fixed<const N: usize>(&mut self, what: &str) -> Result<[u8; N], DecodeError> {
        self.align(N)?;
        let s = self.take(N, what)?;
        let mut out = [0u8; N];
        out.copy_from_slice(s);
        Ok(out)
    }

    /// A `uint8`.
    pub fn u8(&mut self, what: &str) -> Result<u8, DecodeError> {
        Ok(self.fixed::<1>(what)?[0])
    }
    /// A `bool` (one byte, non-zero = true).
    pub fn bool(&mut self, what: &str) -> Result<bool, DecodeError> {
        Ok(self.u8(what)? != 0)
    }
    /// A `uint32`.
    pub fn u32(&mut self, what: &str) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.fixed(what)?))
    }
    /// An `int32`.
    pub fn i32(&mut self, what: &str) -> Result<i32, DecodeError> {
        Ok(i32::from_le_bytes(self.fixed(what)?))
    }
    /// A `float32`.
    pub fn f32(&mut self, what: &str) -> Result<f32, DecodeError> {
        Ok(f32::from_le_bytes(self.fixed(what)?))
    }
    /// A `float64`.
    pub fn f64(&mut self, what: &str) -> Result<f64, DecodeError> {
        Ok(f64::from_le_bytes(self.fixed(what)?))
    }
    /// `N` `float64`s (a fixed array).
    pub fn f64_array<const N: usize>(&mut self, what: &str) -> Result<[f64; N], DecodeError> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.f64(what)?;
        }
        Ok(out)
    }

    /// A string.
    pub fn string(&mut self, what: &str) -> Result<String, DecodeError> {
        let n = self.u32(what)? as usize;
        let bytes = self.take(n, what)?;
        let bytes = match (self.encoding, bytes) {
            (Encoding::Cdr, [head @ .., 0]) => head,
            (Encoding::Cdr, []) => bytes,
            (Encoding::Cdr, _) => {
                return Err(DecodeError(format!("{what}: CDR string without its NUL")));
            }
            (Encoding::Ros1, b) => b,
        };
        String::from_utf8(bytes.to_vec())
            .map_err(|_| DecodeError(format!("{what}: string is not UTF-8")))
    }

    /// A sequence's element count, checked against the bytes left at `min_size` bytes per
    /// element (so the caller's allocation is bounded by the message).
    pub fn count(&mut self, min_size: usize, what: &str) -> Result<usize, DecodeError> {
        let n = self.u32(what)? as usize;
        if n.saturating_mul(min_size.max(1)) > self.remaining() {
            return Err(DecodeError(format!(
                "{what}: claims {n} elements, more than the {} bytes left hold",
                self.remaining()
            )));
        }
        Ok(n)
    }

    /// A `float32[]`.
    pub fn f32_seq(&mut self, what: &str) -> Result<Vec<f32>, DecodeError> {
        let n = self.count(4, what)?;
        self.align(4)?;
        let bytes = self.take(4 * n, what)?;
        Ok(bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// A `float64[]`.
    pub fn f64_seq(&mut self, what: &str) -> Result<Vec<f64>, DecodeError> {
        let n = self.count(8, what)?;
        (0..n).map(|_| self.f64(what)).collect()
    }

    /// A `uint8[]` (or `int8[]`).
    pub fn bytes(&mut self, what: &str) -> Result<Vec<u8>, DecodeError> {
        let n = self.count(1, what)?;
        Ok(self.take(n, what)?.to_vec())
    }
}

/// Builds one serialized message.
#[derive(Debug, Clone)]
pub struct WireWriter {
    buf: Vec<u8>,
    base: usize,
    encoding: Encoding,
}

impl WireWriter {
    /// An empty message in `encoding` (CDR starts with its little-endian header).
    #[must_use]
    pub fn new(encoding: Encoding) -> Self {
        let buf = match encoding {
            Encoding::Cdr => vec![0, 1, 0, 0],
            Encoding::Ros1 => Vec::new(),
        };
        let base = buf.len();
        WireWriter {
            buf,
            base,
            encoding,
        }
    }

    /// The encoding written.
    #[must_use]
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// The serialized bytes.
    #[must_use]
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }

    fn align(&mut self, n: usize) {
        if self.encoding == Encoding::Cdr {
            while !(self.buf.len() - self.base).is_multiple_of(n) {
                self.buf.push(0);
            }
        }
    }

    /// A `uint8`.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    /// A `bool`.
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }
    /// A `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// Fixed-array `float64`s.
    pub fn f64s(&mut self, v: &[f64]) {
        for &x in v {
            self.f64(x);
        }
    }
    /// A sequence's element count.
    ///
    /// # Panics
    /// On more than `u32::MAX` elements, which no ROS message can carry.
    pub fn count(&mut self, n: usize) {
        self.u32(u32::try_from(n).expect("a ROS sequence holds at most u32::MAX elements"));
    }
    /// A string.
    pub fn string(&mut self, s: &str) {
        match self.encoding {
            Encoding::Cdr => {
                self.count(s.len() + 1);
                self.buf.extend_from_slice(s.as_bytes());
                self.buf.push(0);
            }
            Encoding::Ros1 => {
                self.count(s.len());
                self.buf.extend_from_slice(s.as_bytes());
            }
        }
    }
    /// A `float32[]`.
    pub fn f32_seq(&mut self, v: &[f32]) {
        self.count(v.len());
        for &x in v {
            self.f32(x);
        }
    }
    /// A `float64[]`.
    pub fn f64_seq(&mut self, v: &[f64]) {
        self.count(v.len());
        self.f64s(v);
    }
    /// A `uint8[]` (or `int8[]`).
    pub fn bytes(&mut self, v: &[u8]) {
        self.count(v.len());
        self.buf.extend_from_slice(v);
    }
}
