//! The observation file: what a robot perceived from one place ([`Observation`]), as JSON with
//! a `version` field ([`OBSERVATION_FORMAT_VERSION`]), read with typed errors naming the file,
//! the field and what was expected, written atomically. `objloc hybrid localize
//! --observation FILE` localizes from one; `objloc experiment hybrid --out DIR` writes one per
//! test position, so that each is replayed by the command its `runs.json` records.
//!
//! ```json
//! { "version": 1,
//!   "features": [ { "descriptor": [36 floats], "point": [x, y, z], "range_m": 2.1 } ],
//!   "depth_map": [2.31, null, …360 entries] }
//! ```
//! Points are in the robot frame {R} (x forward, y left, z up, metres); ranges in metres;
//! `depth_map[h]` is the range at h degrees counter-clockwise from x.

use crate::map_file::check_version;
use crate::observation::Observation;
use objloc_core::FormatError;
use objloc_core::error::{from_json_str, read_text_limited, write_atomic};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The version of the observation file format.
pub const OBSERVATION_FORMAT_VERSION: u32 = 1;

/// Largest observation file accepted (bytes).
pub const OBSERVATION_FILE_LIMIT: u64 = 1 << 28;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObservationFile {
    version: u32,
    #[serde(flatten)]
    observation: Observation,
}

impl Observation {
    /// Reads and validates an observation file.
    ///
    /// # Errors
    /// [`FormatError`] for an unreadable file, bad JSON, a wrong version or invalid content.
    pub fn load(path: &Path) -> Result<Self, FormatError> {
        let text = read_text_limited(path, OBSERVATION_FILE_LIMIT)?;
        check_version(&text, path, OBSERVATION_FORMAT_VERSION)?;
        let file: ObservationFile = from_json_str(&text, path)?;
        let obs = file.observation;
        if let Some((field, what)) = obs.invalid_field() {
            return Err(FormatError::field(path, field, what));
        }
        Ok(obs)
    }

    /// Writes the observation as JSON, atomically.
    ///
    /// # Errors
    /// [`FormatError`] when the file cannot be written.
    pub fn save(&self, path: &Path) -> Result<(), FormatError> {
        let file = ObservationFile {
            version: OBSERVATION_FORMAT_VERSION,
            observation: self.clone(),
        };
        let text =
            serde_json::to_string(&file).map_err(|e| FormatError::file(path, e.to_string()))?;
        write_atomic(path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::ObservedFeature;
    use objloc_scanmatch::DepthMap360;

    fn observation() -> Observation {
        let mut ranges = vec![None; 360];
        ranges[0] = Some(2.0);
        ranges[90] = Some(1.0 / 3.0);
        Observation {
            features: vec![ObservedFeature {
                descriptor: vec![0.1, 0.7, 1.0 / 3.0],
                point: [1.5, -0.25, 0.8],
                range_m: 1.52,
                truth: (3, 9),
            }],
            depth_map: DepthMap360::from_ranges(&ranges),
        }
    }

    #[test]
    fn an_observation_round_trips_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("obs.json");
        let obs = observation();
        obs.save(&path).unwrap();
        assert_eq!(Observation::load(&path).unwrap(), obs);
    }

    #[test]
    fn bad_files_name_the_field() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("obs.json");
        let good = serde_json::to_value(ObservationFile {
            version: 1,
            observation: observation(),
        })
        .unwrap();
        type Edit = Box<dyn Fn(&mut serde_json::Value)>;
        let cases: [(&str, Edit); 4] = [
            ("version", Box::new(|v| v["version"] = 2.into())),
            (
                "depth_map",
                Box::new(|v| v["depth_map"] = serde_json::json!([1.0, 2.0])),
            ),
            (
                "features[0]",
                Box::new(|v| v["features"][0]["range_m"] = (-1.0).into()),
            ),
            ("unknown field", Box::new(|v| v["extra"] = 1.into())),
        ];
        for (want, edit) in cases {
            let mut v = good.clone();
            edit(&mut v);
            std::fs::write(&path, v.to_string()).unwrap();
            let e = Observation::load(&path).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("obs.json"), "{want}: {e}");
        }
    }
}
