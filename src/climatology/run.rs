//! The climatology run: the units of a shard, each skipped when its part file is already there
//! (same plan, same inputs), else its profiles streamed from the source, evaluated and written
//! as its part file. A part written under another plan or from other inputs is refused, not
//! overwritten. A stop flag ends the run between units; a killed run loses at most the units in
//! progress.

use super::evaluate::evaluate_unit;
use super::parts::{part_path, part_status, part_table, write_part, PartStatus};
use super::plan::{ClimatologyError, ClimatologyPlan};
use super::source::WindSource;
use super::units::{all_units, shard_units, Shard, Unit};
use crate::weather::series::WindInstant;
use chrono::Datelike;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// One unit finished or skipped, for a progress display.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitReport {
    /// The unit.
    pub unit: Unit,
    /// Its part file.
    pub path: PathBuf,
    /// Profiles evaluated (0 when skipped).
    pub profiles: usize,
    /// Whether it was computed now (false: its part was already there).
    pub computed: bool,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSummary {
    /// Units of the shard.
    pub units: usize,
    /// Units computed now.
    pub computed: usize,
    /// Units whose part was already there.
    pub skipped: usize,
    /// Profiles evaluated now.
    pub profiles: usize,
    /// The stop flag ended the run early.
    pub interrupted: bool,
    /// The part file of every unit of the whole run (all shards), in the fixed order.
    pub all_parts: Vec<PathBuf>,
}

/// Runs the units of `shard` of the climatology of `source` under `plan`, writing part files into
/// `parts_dir` (which must exist); `progress` is called after each unit.
pub fn run_units(
    plan: &ClimatologyPlan,
    source: &WindSource,
    parts_dir: &Path,
    shard: Shard,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&UnitReport),
) -> Result<RunSummary, ClimatologyError> {
    let sites = source.sites();
    let all = all_units(sites.len(), source.years());
    let mine = shard_units(&all, shard);
    let fingerprint = plan.fingerprint();
    let mut summary = RunSummary {
        units: mine.len(),
        all_parts: all.iter().map(|u| part_path(parts_dir, &sites[u.site], u.year)).collect(),
        ..RunSummary::default()
    };
    // Every unit's status first, so that a stale part is refused before any work.
    let mut todo: Vec<(Unit, String)> = Vec::new();
    for &unit in &mine {
        let inputs = source.unit_inputs(unit)?;
        match part_status(parts_dir, &sites[unit.site], unit, &fingerprint, &inputs) {
            PartStatus::Done => {
                summary.skipped += 1;
                let path = part_path(parts_dir, &sites[unit.site], unit.year);
                progress(&UnitReport { unit, path, profiles: 0, computed: false });
            }
            PartStatus::Missing => todo.push((unit, inputs)),
            PartStatus::Stale(why) => {
                return Err(ClimatologyError::Output(format!(
                    "{}: a part of another run ({why}); remove it, or write this run's parts into another folder",
                    part_path(parts_dir, &sites[unit.site], unit.year).display()
                )))
            }
        }
    }
    let mut k = 0;
    while k < todo.len() {
        // The site's units to compute, read in one stream from the first year to the last.
        let site = todo[k].0.site;
        let end = k + todo[k..].iter().take_while(|(u, _)| u.site == site).count();
        let units = &todo[k..end];
        k = end;
        let years = units[0].0.year..=units[units.len() - 1].0.year;
        let mut stream = source.profiles(site, years)?.peekable();
        for (unit, inputs) in units {
            if stop.load(Ordering::SeqCst) {
                summary.interrupted = true;
                return Ok(summary);
            }
            let mut year: Vec<WindInstant> = Vec::new();
            while let Some(next) = stream.next_if(|i| i.as_ref().map_or(true, |i| i.time.year() <= unit.year)) {
                let instant = next?;
                if instant.time.year() == unit.year {
                    year.push(instant);
                }
            }
            let profiles = year.len();
            let result = evaluate_unit(plan, &sites[site], year)?;
            let table = part_table(&result, unit.year, &fingerprint, &plan.scenario_name, &plan.settings, inputs);
            let path = write_part(parts_dir, &result.site, unit.year, &table)?;
            summary.computed += 1;
            summary.profiles += profiles;
            progress(&UnitReport { unit: *unit, path, profiles, computed: true });
        }
    }
    Ok(summary)
}
