//! Memory is bounded by the file: a recording whose records or chunks claim far more bytes
//! than the file holds is refused (exit status 3, one line) without allocating what they
//! claim. `objloc bag info` reads each file with its address space limited to 256 MiB
//! (`ulimit -v`), so an allocation of the 900 MB–1 TB claimed would abort it instead.

use std::path::Path;
use std::process::Command;

/// The address-space limit (KiB): far above what reading a small recording takes, far below
/// what the damaged lengths claim.
const LIMIT_KIB: u64 = 256 * 1024;

/// Runs `objloc bag info FILE` under the limit: exit status and standard error.
fn bag_info_limited(file: &Path) -> (Option<i32>, String) {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {LIMIT_KIB} && exec \"$0\" bag info \"$1\""
        ))
        .arg(env!("CARGO_BIN_EXE_objloc"))
        .arg(file)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn mcap_string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn mcap_record(out: &mut Vec<u8>, op: u8, body: &[u8]) {
    out.push(op);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
}

/// An MCAP with a Header and one chunk that claims `uncompressed` bytes of `compression`
/// holding `records` (no footer).
fn mcap_with_chunk(compression: &str, uncompressed: u64, records: &[u8]) -> Vec<u8> {
    let mut out = b"\x89MCAP0\r\n".to_vec();
    let mut header = Vec::new();
    mcap_string(&mut header, "ros2");
    mcap_string(&mut header, "test");
    mcap_record(&mut out, 0x01, &header);
    let mut chunk = Vec::new();
    chunk.extend_from_slice(&1u64.to_le_bytes());
    chunk.extend_from_slice(&2u64.to_le_bytes());
    chunk.extend_from_slice(&uncompressed.to_le_bytes());
    chunk.extend_from_slice(&0u32.to_le_bytes());
    mcap_string(&mut chunk, compression);
    chunk.extend_from_slice(&(records.len() as u64).to_le_bytes());
    chunk.extend_from_slice(records);
    mcap_record(&mut out, 0x06, &chunk);
    out
}

fn ros1_field(out: &mut Vec<u8>, name: &str, value: &[u8]) {
    out.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
    out.extend_from_slice(name.as_bytes());
    out.push(b'=');
    out.extend_from_slice(value);
}

/// A ROS 1 bag holding one chunk that claims `size` decompressed bytes.
fn ros1_with_chunk(compression: &str, size: u32, data: &[u8]) -> Vec<u8> {
    let mut out = b"#ROSBAG V2.0\n".to_vec();
    let mut h = Vec::new();
    ros1_field(&mut h, "op", &[0x05]);
    ros1_field(&mut h, "compression", compression.as_bytes());
    ros1_field(&mut h, "size", &size.to_le_bytes());
    out.extend_from_slice(&(h.len() as u32).to_le_bytes());
    out.extend_from_slice(&h);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    out
}

fn read_refused(path: &Path, bytes: &[u8], what: &str) {
    std::fs::write(path, bytes).unwrap();
    let (code, err) = bag_info_limited(path);
    assert_eq!(code, Some(3), "{what}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
}

#[test]
fn the_fixtures_read_under_the_limit() {
    for name in ["tiny.mcap", "tiny.bag"] {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../bag/tests/data")
            .join(name);
        let (code, err) = bag_info_limited(&p);
        assert_eq!(code, Some(0), "{name}: {err}");
    }
}

#[test]
fn lengths_beyond_the_file_allocate_nothing_like_what_they_claim() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("r");
    // An lz4 frame's magic and a few bytes of nonsense.
    let lz4ish = b"\x04\x22\x4d\x18\x64\x40\xa7garbage garbage";
    let zstdish = b"\x28\xb5\x2f\xfd\x00\x58garbage garbage";
    let big = 900_000_000u64;

    // MCAP: a Header record claiming 2^40 bytes; one claiming 900 MB in a 40-byte file.
    let mut m = b"\x89MCAP0\r\n".to_vec();
    m.push(0x01);
    m.extend_from_slice(&(1u64 << 40).to_le_bytes());
    m.extend_from_slice(&[0; 16]);
    read_refused(&p, &m, "MCAP record of 2^40 bytes");
    let mut m = b"\x89MCAP0\r\n".to_vec();
    m.push(0x01);
    m.extend_from_slice(&big.to_le_bytes());
    m.extend_from_slice(&[0; 16]);
    read_refused(&p, &m, "MCAP record of 900 MB");
    // MCAP chunks that claim 900 MB decompressed, of each compression.
    for (c, data) in [
        ("lz4", &lz4ish[..]),
        ("zstd", &zstdish[..]),
        ("", &b"short"[..]),
    ] {
        read_refused(
            &p,
            &mcap_with_chunk(c, big, data),
            &format!("MCAP {c:?} chunk"),
        );
    }
    // ROS 1: a header length of 4 GB; chunks claiming 900 MB decompressed.
    let mut r = b"#ROSBAG V2.0\n".to_vec();
    r.extend_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    r.extend_from_slice(b"op=\x03");
    read_refused(&p, &r, "ROS 1 header of 4 GB");
    read_refused(
        &p,
        &ros1_with_chunk("lz4", big as u32, lz4ish),
        "ROS 1 lz4 chunk",
    );
    read_refused(
        &p,
        &ros1_with_chunk("none", big as u32, b"tiny"),
        "ROS 1 plain chunk",
    );
}
