//! The typed error every objloc file reader returns.
//!
//! A reader names the file, where in it (line, or a field path such as `objects[2].theta`),
//! what is wrong, and what was expected, so that the CLI can print it as one line.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in a file a problem is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// The whole file.
    File,
    /// A 1-based line (and optional 1-based column).
    Line(usize, Option<usize>),
    /// A field path, e.g. `objects[2].theta`.
    Field(String),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::File => Ok(()),
            Location::Line(l, None) => write!(f, ":{l}"),
            Location::Line(l, Some(c)) => write!(f, ":{l}:{c}"),
            Location::Field(name) => write!(f, ": field `{name}`"),
        }
    }
}

/// An error reading or validating one of objloc's files.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file could not be opened or read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than the reader accepts.
    #[error("{}: file is {size} bytes, more than the {limit} bytes this reader accepts", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size.
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// The file's content is wrong at `location`.
    #[error("{}{location}: {problem}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Where.
        location: Location,
        /// What is wrong and what was expected.
        problem: String,
    },
}

impl FormatError {
    /// An [`FormatError::Invalid`] at a field path.
    pub fn field(path: &Path, field: impl Into<String>, problem: impl Into<String>) -> Self {
        FormatError::Invalid {
            path: path.to_path_buf(),
            location: Location::Field(field.into()),
            problem: problem.into(),
        }
    }

    /// An [`FormatError::Invalid`] at a 1-based line.
    pub fn line(path: &Path, line: usize, problem: impl Into<String>) -> Self {
        FormatError::Invalid {
            path: path.to_path_buf(),
            location: Location::Line(line, None),
            problem: problem.into(),
        }
    }

    /// An [`FormatError::Invalid`] about the whole file.
    pub fn file(path: &Path, problem: impl Into<String>) -> Self {
        FormatError::Invalid {
            path: path.to_path_buf(),
            location: Location::File,
            problem: problem.into(),
        }
    }

    /// Wraps an I/O error.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        FormatError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Converts a `serde_json` error that [`from_json_str`] tracked to a field: a wrong value
    /// is named by its field path (`objects[2].theta`), as the TOML readers name it; a syntax
    /// error, or one at the top level, keeps its line and column. So does a path that starts
    /// with an index (`[1]`): objloc's files are objects, and a top-level array read as a
    /// struct field by field names no field the user wrote.
    pub fn json_field(path: &Path, e: &serde_path_to_error::Error<serde_json::Error>) -> Self {
        let field = e.path().to_string();
        let inner = e.inner();
        if field == "." || field.is_empty() || field.starts_with('[') || !inner.is_data() {
            return FormatError::json(path, inner);
        }
        let msg = inner.to_string();
        let problem = match msg.rfind(" at line ") {
            Some(i) => msg[..i].to_string(),
            None => msg,
        };
        FormatError::field(path, field, problem)
    }

    /// Converts a `serde_json` error into a line/column error.
    pub fn json(path: &Path, e: &serde_json::Error) -> Self {
        // serde_json appends " at line L column C"; keep the message, move the place up front.
        let msg = e.to_string();
        let problem = match msg.rfind(" at line ") {
            Some(i) => msg[..i].to_string(),
            None => msg,
        };
        FormatError::Invalid {
            path: path.to_path_buf(),
            location: Location::Line(e.line(), Some(e.column())),
            problem,
        }
    }
}

/// Parses the JSON text of the file `path` as `T`, like `serde_json::from_str`, but a value of
/// the wrong type or range is named by its field path:
/// ``map.json: field `objects[2].theta`: invalid type: string "x", expected f64``.
pub fn from_json_str<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
) -> Result<T, FormatError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value =
        serde_path_to_error::deserialize(&mut de).map_err(|e| FormatError::json_field(path, &e))?;
    // As serde_json::from_str: nothing but whitespace may follow the value.
    de.end().map_err(|e| FormatError::json(path, &e))?;
    Ok(value)
}

/// [`from_json_str`] for an already parsed JSON value of the file `path`.
pub fn from_json_value<T: serde::de::DeserializeOwned>(
    value: serde_json::Value,
    path: &Path,
) -> Result<T, FormatError> {
    serde_path_to_error::deserialize(value).map_err(|e| FormatError::json_field(path, &e))
}

/// Reads a whole file as bytes, refusing files larger than `limit` before allocating.
pub fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>, FormatError> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| FormatError::io(path, e))?;
    let size = file.metadata().map_err(|e| FormatError::io(path, e))?.len();
    if size > limit {
        return Err(FormatError::TooLarge {
            path: path.to_path_buf(),
            size,
            limit,
        });
    }
    let mut buf = Vec::with_capacity(usize::try_from(size).unwrap_or(0));
    // take() keeps the bound even if the file grows while it is read.
    file.take(limit + 1)
        .read_to_end(&mut buf)
        .map_err(|e| FormatError::io(path, e))?;
    if buf.len() as u64 > limit {
        return Err(FormatError::TooLarge {
            path: path.to_path_buf(),
            size: buf.len() as u64,
            limit,
        });
    }
    Ok(buf)
}

/// Reads a UTF-8 text file with [`read_limited`].
pub fn read_text_limited(path: &Path, limit: u64) -> Result<String, FormatError> {
    let bytes = read_limited(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        FormatError::file(
            path,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Writes a file atomically: to a temporary sibling, then renamed over the target, so that a
/// crash or an error never leaves a user's file half-written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    use std::io::Write;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(FormatError::io(path, e));
    }
    Ok(())
}

/// 64 MiB: the default limit for JSON and text files.
pub const TEXT_LIMIT: u64 = 64 << 20;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_value_errors_name_the_field() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Item {
            theta: f64,
        }
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct File {
            objects: Vec<Item>,
        }
        let p = Path::new("m.json");
        let text = "{\"objects\": [{\"theta\": 1.0}, {\"theta\": \"x\"}]}";
        let e = from_json_str::<File>(text, p).unwrap_err().to_string();
        assert_eq!(
            e,
            "m.json: field `objects[1].theta`: invalid type: string \"x\", expected f64"
        );
        let v: serde_json::Value = serde_json::from_str(text).unwrap();
        let e = from_json_value::<File>(v, p).unwrap_err().to_string();
        assert!(e.starts_with("m.json: field `objects[1].theta`: "), "{e}");
        // Syntax errors, trailing characters and a wrong top level keep line and column.
        for (bad, at) in [
            ("{\n  \"objects\": }", "m.json:2:"),
            ("{\"objects\": []} x", "m.json:1:"),
            ("[1]", "m.json:1:"),
        ] {
            let e = from_json_str::<File>(bad, p).unwrap_err().to_string();
            assert!(e.starts_with(at), "{bad}: {e}");
        }
    }

    #[test]
    fn json_errors_carry_line_and_column() {
        let e: serde_json::Error =
            serde_json::from_str::<serde_json::Value>("{\n  \"a\": }").unwrap_err();
        let err = FormatError::json(Path::new("m.json"), &e);
        let s = err.to_string();
        assert!(s.starts_with("m.json:2:"), "{s}");
    }

    #[test]
    fn read_limited_refuses_large_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.txt");
        std::fs::write(&p, vec![b'a'; 100]).unwrap();
        assert!(matches!(
            read_limited(&p, 10),
            Err(FormatError::TooLarge { .. })
        ));
        assert_eq!(read_limited(&p, 100).unwrap().len(), 100);
    }

    #[test]
    fn write_atomic_replaces_whole_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
