//! Where a run's numbers come from, recorded in the files it writes: the scenario (name, path,
//! contents), the wind file and its SHA-256, and the notices its users were shown.

use std::collections::BTreeMap;

/// Where a log's numbers come from: the metadata record of every flight command's MCAP file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Provenance {
    /// Scenario name.
    pub scenario_name: String,
    /// Scenario file.
    pub scenario_path: String,
    /// Scenario file contents.
    pub scenario_toml: String,
    /// Wind file.
    pub wind_path: String,
    /// SHA-256 of the wind file, hex.
    pub wind_sha256: String,
    /// Notices shown to users (synthetic or reconstructed data).
    pub notices: Vec<String>,
}

impl Provenance {
    /// The provenance as key-value metadata (an MCAP log's metadata record; its sink adds the
    /// program).
    pub fn metadata(&self) -> BTreeMap<String, String> {
        BTreeMap::from([
            ("scenario".into(), self.scenario_name.clone()),
            ("scenario_path".into(), self.scenario_path.clone()),
            ("scenario_toml".into(), self.scenario_toml.clone()),
            ("wind_path".into(), self.wind_path.clone()),
            ("wind_sha256".into(), self.wind_sha256.clone()),
            ("notices".into(), self.notices.join("; ")),
        ])
    }
}
