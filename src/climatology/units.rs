//! Sites and the units of work: one unit is one site's profiles of one calendar year (UTC), so a
//! run is split the same way every time it starts, whatever the machine, and `--shard K/N` takes
//! every N-th unit of that fixed order (site-major, then year).

use super::plan::ClimatologyError;
use std::fmt;

/// Version of the part files' layout; a part of another version is not reused.
pub const PART_FORMAT_VERSION: u32 = 1;

/// A point the climatology is computed at.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    /// Its name (a grid point's is `39.250N_8.500W`); unique within a run.
    pub name: String,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Winch altitude, m (default: the scenario's `site.ground_altitude_m`).
    pub ground_altitude_m: f64,
}

impl Site {
    /// The name of the grid point at `latitude_deg`, `longitude_deg`: `39.250N_8.500W`.
    pub fn grid_name(latitude_deg: f64, longitude_deg: f64) -> String {
        let (ns, ew) = (if latitude_deg < 0.0 { 'S' } else { 'N' }, if longitude_deg < 0.0 { 'W' } else { 'E' });
        format!("{:.3}{ns}_{:.3}{ew}", latitude_deg.abs(), longitude_deg.abs())
    }

    /// The name as a file-name part: letters, digits, `.`, `-` and `_` kept, the rest `_`.
    pub fn file_stem(&self) -> String {
        self.name.chars().map(|c| if c.is_ascii_alphanumeric() || "._-".contains(c) { c } else { '_' }).collect()
    }
}

/// One unit of work: a site's profiles of one calendar year (UTC).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Unit {
    /// Index of the site in the run's site list.
    pub site: usize,
    /// The year.
    pub year: i32,
}

/// The K-th of N shards (K from 1): the units whose ordinal in the run's fixed order is
/// K − 1 modulo N.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 1 … count.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 1, count: 1 }
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = ClimatologyError;

    /// `K/N` with 1 ≤ K ≤ N.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || ClimatologyError::Input(format!("shard `{text}`: expected K/N with 1 ≤ K ≤ N (e.g. 3/16)"));
        let (k, n) = text.trim().split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) =
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

/// Every unit of `sites` sites over the years `years`, in the fixed order: site-major, then year.
pub fn all_units(sites: usize, years: std::ops::RangeInclusive<i32>) -> Vec<Unit> {
    (0..sites).flat_map(|site| years.clone().map(move |year| Unit { site, year })).collect()
}

/// The units of `units` (in the fixed order) that `shard` runs.
pub fn shard_units(units: &[Unit], shard: Shard) -> Vec<Unit> {
    units.iter().enumerate().filter(|(k, _)| k % shard.count == shard.index - 1).map(|(_, u)| *u).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_unit_once() {
        let units = all_units(3, 2000..=2004);
        assert_eq!(units.len(), 15);
        assert_eq!(units[5], Unit { site: 1, year: 2000 });
        let mut seen: Vec<Unit> = (1..=4).flat_map(|k| shard_units(&units, Shard { index: k, count: 4 })).collect();
        seen.sort();
        assert_eq!(seen, units);
        assert_eq!(shard_units(&units, Shard { index: 2, count: 4 })[..2], [units[1], units[5]]);
    }

    #[test]
    fn shard_text() {
        assert_eq!("3/16".parse::<Shard>().unwrap(), Shard { index: 3, count: 16 });
        for bad in ["0/4", "5/4", "3", "a/b", "1/0"] {
            assert!(bad.parse::<Shard>().unwrap_err().to_string().contains(bad), "{bad}");
        }
    }

    #[test]
    fn grid_names() {
        assert_eq!(Site::grid_name(39.25, -8.5), "39.250N_8.500W");
        assert_eq!(Site::grid_name(-0.0, 111.9), "0.000N_111.900E");
        let site = Site { name: "a b/c".into(), latitude_deg: 0.0, longitude_deg: 0.0, ground_altitude_m: 0.0 };
        assert_eq!(site.file_stem(), "a_b_c");
    }
}
