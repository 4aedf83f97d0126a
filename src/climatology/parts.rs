//! Part files and the merge: each unit's rows written atomically as its own Parquet file (a
//! temporary file beside it, synced, renamed), recognised on restart by the plan's and the
//! inputs' fingerprints in its key-value metadata, and merged into the aggregate a site at a
//! time (a region's parts are never all in memory). The aggregate and per-profile tables are
//! written here too, with the provenance in their metadata.

use super::aggregate::{aggregate_site, Aggregate, AggregateRow};
use super::evaluate::{class_named, reason_codes, ProfileRow, UnitResult};
use super::plan::{fnv1a64, ClimatologyError, ClimatologySettings};
use super::units::{Site, Unit, PART_FORMAT_VERSION};
use crate::io::parquet::{read_metadata, read_table, write_table, ColumnData, Table};
use chrono::{DateTime, Utc};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Metadata key prefix of every value the climatology records.
pub const META: &str = "stratotether.";

/// What a part file records about itself.
#[derive(Debug, Clone, PartialEq)]
pub struct PartInfo {
    /// The plan's fingerprint ([`super::plan::ClimatologyPlan::fingerprint`]).
    pub plan: String,
    /// The unit's inputs' fingerprint.
    pub inputs: String,
    /// The site.
    pub site: Site,
    /// The year.
    pub year: i32,
    /// The window length and percentiles the plan aggregates with.
    pub settings: ClimatologySettings,
}

/// Whether a unit's part is there to reuse.
#[derive(Debug, Clone, PartialEq)]
pub enum PartStatus {
    /// No part file.
    Missing,
    /// A part of the same plan and inputs.
    Done,
    /// A part of another plan, inputs or unit: what differs.
    Stale(String),
}

/// The part file of `site`'s `year` in `dir`.
pub fn part_path(dir: &Path, site: &Site, year: i32) -> PathBuf {
    dir.join(format!("{}-{year}.parquet", site.file_stem()))
}

/// The fingerprint of a unit's inputs' description.
pub fn inputs_fingerprint(description: &str) -> String {
    format!("{:016x}", fnv1a64(description.as_bytes()))
}

fn output_error(path: &Path, what: impl std::fmt::Display) -> ClimatologyError {
    ClimatologyError::Output(format!("{}: {what}", path.display()))
}

/// Writes `path` whole or not at all: a temporary file beside it, synced, then renamed over it.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> Result<(), String>,
) -> Result<(), ClimatologyError> {
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let temporary = folder.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut file = std::fs::File::create(&temporary).map_err(|e| format!("cannot create: {e}"))?;
        write(&mut file)?;
        file.flush().and_then(|()| file.sync_all()).map_err(|e| format!("cannot write: {e}"))?;
        std::fs::rename(&temporary, path).map_err(|e| format!("cannot rename into place: {e}"))
    })();
    if let Err(message) = result {
        let _ = std::fs::remove_file(&temporary);
        return Err(output_error(path, message));
    }
    // The rename is durable once the folder is synced (not every file system allows it).
    if let Ok(dir) = std::fs::File::open(folder) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// The provenance every climatology table carries: scenario, plan and settings.
fn settings_metadata(plan_fingerprint: &str, scenario: &str, settings: &ClimatologySettings) -> Vec<(String, String)> {
    let p: Vec<String> = settings.percentiles.iter().map(|p| p.to_string()).collect();
    vec![
        (format!("{META}version"), env!("CARGO_PKG_VERSION").to_string()),
        (format!("{META}format"), PART_FORMAT_VERSION.to_string()),
        (format!("{META}plan"), plan_fingerprint.to_string()),
        (format!("{META}scenario"), scenario.to_string()),
        (format!("{META}window_h"), settings.window_h.to_string()),
        (format!("{META}percentiles"), p.join(",")),
        (format!("{META}dynamic"), settings.dynamic.to_string()),
        (format!("{META}step_m"), settings.step_m.to_string()),
    ]
}

fn ms(time: DateTime<Utc>) -> i64 {
    time.timestamp_millis()
}

/// The per-profile table of `results` (one row per profile, each with its site).
pub fn profile_table(results: &[&UnitResult], metadata: Vec<(String, String)>) -> Table {
    let rows = || results.iter().flat_map(|r| r.rows.iter().map(move |row| (&r.site, row)));
    let f = |g: &dyn Fn(&Site, &ProfileRow) -> Option<f64>| ColumnData::F64(rows().map(|(s, r)| g(s, r)).collect());
    let t = |g: &dyn Fn(&ProfileRow) -> Option<String>| ColumnData::Text(rows().map(|(_, r)| g(r)).collect());
    let columns = vec![
        ("site".into(), ColumnData::Text(rows().map(|(s, _)| Some(s.name.clone())).collect())),
        ("latitude_deg".into(), f(&|s, _| Some(s.latitude_deg))),
        ("longitude_deg".into(), f(&|s, _| Some(s.longitude_deg))),
        ("time".into(), ColumnData::TimeMs(rows().map(|(_, r)| ms(r.time)).collect())),
        ("class".into(), t(&|r| Some(r.class.name().into()))),
        ("class_reason".into(), t(&|r| Some(r.reason.into()))),
        ("ratio_to_allowable".into(), f(&|_, r| r.ratio_to_allowable)),
        ("max_tension_n".into(), f(&|_, r| r.max_tension_n)),
        ("quasi_static_class".into(), t(&|r| Some(r.quasi_static_class.name().into()))),
        ("surface_wind_m_s".into(), f(&|_, r| Some(r.surface_wind_m_s))),
        ("low_level_wind_m_s".into(), f(&|_, r| Some(r.low_level_wind_m_s))),
        ("held".into(), ColumnData::Bool(rows().map(|(_, r)| r.held).collect())),
        ("hold_failure".into(), t(&|r| r.hold_failure.clone())),
        ("ksf".into(), f(&|_, r| r.ksf)),
        ("theta_ground_deg".into(), f(&|_, r| r.theta_ground_deg)),
        ("middle_altitude_m".into(), f(&|_, r| r.middle_altitude_m)),
    ];
    Table { columns, metadata }
}

/// The part table of `result` (the unit of `year`'s rows): its rows and, in its metadata, the
/// plan, the settings, the inputs and the unit, exactly as its part file holds them.
pub fn part_table(
    result: &UnitResult,
    year: i32,
    plan_fingerprint: &str,
    scenario: &str,
    settings: &ClimatologySettings,
    inputs: &str,
) -> Table {
    let site = &result.site;
    let mut metadata = settings_metadata(plan_fingerprint, scenario, settings);
    metadata.extend([
        (format!("{META}inputs"), inputs_fingerprint(inputs)),
        (format!("{META}inputs_text"), inputs.to_string()),
        (format!("{META}year"), year.to_string()),
        (format!("{META}site"), site.name.clone()),
        (format!("{META}site_latitude_deg"), site.latitude_deg.to_string()),
        (format!("{META}site_longitude_deg"), site.longitude_deg.to_string()),
        (format!("{META}site_ground_altitude_m"), site.ground_altitude_m.to_string()),
    ]);
    profile_table(&[result], metadata)
}

/// Writes `table` (the part of `site`'s `year`, [`part_table`]) as its part file in `dir`,
/// atomically.
pub fn write_part(dir: &Path, site: &Site, year: i32, table: &Table) -> Result<PathBuf, ClimatologyError> {
    let path = part_path(dir, site, year);
    let shown = path.display().to_string();
    write_atomically(&path, |file| {
        write_table(std::io::BufWriter::new(file), table, &shown).map_err(|e| e.to_string())
    })?;
    Ok(path)
}

/// What the part file at `path` records (its footer only).
pub fn part_info(path: &Path) -> Result<PartInfo, ClimatologyError> {
    let file = std::fs::File::open(path).map_err(|e| output_error(path, format!("cannot read: {e}")))?;
    let meta = read_metadata(file, &path.display().to_string()).map_err(|e| ClimatologyError::Output(e.to_string()))?;
    info_of(path, &meta)
}

/// The metadata value of `key` (without the prefix), or an error naming the file.
fn meta_value<'a>(path: &Path, meta: &'a [(String, String)], key: &str) -> Result<&'a str, ClimatologyError> {
    meta.iter()
        .find(|(k, _)| k.strip_prefix(META) == Some(key))
        .map(|(_, v)| v.as_str())
        .ok_or_else(|| output_error(path, format!("not a climatology table: no metadata `{META}{key}`")))
}

fn meta_number(path: &Path, meta: &[(String, String)], key: &str) -> Result<f64, ClimatologyError> {
    let text = meta_value(path, meta, key)?;
    text.parse().map_err(|_| output_error(path, format!("metadata `{META}{key}` = `{text}` is not a number")))
}

/// The settings a climatology table was made with (format, window, percentiles, screen).
fn settings_of(path: &Path, meta: &[(String, String)]) -> Result<ClimatologySettings, ClimatologyError> {
    let format = meta_value(path, meta, "format")?;
    if format != PART_FORMAT_VERSION.to_string() {
        return Err(output_error(path, format!("table format {format} (this build reads {PART_FORMAT_VERSION})")));
    }
    let text = meta_value(path, meta, "percentiles")?;
    let percentiles =
        text.split(',').map(|p| p.parse::<f64>()).collect::<Result<Vec<_>, _>>().map_err(|_| {
            output_error(path, format!("metadata `{META}percentiles` = `{text}` is not a list of numbers"))
        })?;
    Ok(ClimatologySettings {
        window_h: meta_number(path, meta, "window_h")?,
        percentiles,
        dynamic: meta_value(path, meta, "dynamic")? == "true",
        step_m: meta_number(path, meta, "step_m")?,
        ..ClimatologySettings::default()
    })
}

fn info_of(path: &Path, meta: &[(String, String)]) -> Result<PartInfo, ClimatologyError> {
    let get = |key: &str| meta_value(path, meta, key);
    let number = |key: &str| meta_number(path, meta, key);
    Ok(PartInfo {
        plan: get("plan")?.to_string(),
        inputs: get("inputs")?.to_string(),
        site: Site {
            name: get("site")?.to_string(),
            latitude_deg: number("site_latitude_deg")?,
            longitude_deg: number("site_longitude_deg")?,
            ground_altitude_m: number("site_ground_altitude_m")?,
        },
        year: number("year")? as i32,
        settings: settings_of(path, meta)?,
    })
}

/// Whether the part of `unit` (site `site`) in `dir` can be reused under `plan_fingerprint` and
/// inputs `inputs`.
pub fn part_status(dir: &Path, site: &Site, unit: Unit, plan_fingerprint: &str, inputs: &str) -> PartStatus {
    let path = part_path(dir, site, unit.year);
    if !path.exists() {
        return PartStatus::Missing;
    }
    match part_info(&path) {
        Err(e) => PartStatus::Stale(e.to_string()),
        Ok(info) if info.plan != plan_fingerprint => {
            PartStatus::Stale(format!("written under plan {}, this run's plan is {plan_fingerprint}", info.plan))
        }
        Ok(info) if info.inputs != inputs_fingerprint(inputs) => {
            PartStatus::Stale(format!("written from other inputs ({})", info.inputs))
        }
        Ok(info) if info.site != *site || info.year != unit.year => {
            PartStatus::Stale(format!("holds site {} year {}", info.site.name, info.year))
        }
        Ok(_) => PartStatus::Done,
    }
}

/// Reads the part file at `path`: its record and its rows.
pub fn read_part(path: &Path) -> Result<(PartInfo, UnitResult), ClimatologyError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| output_error(path, format!("cannot read: {e}")))?;
    let table = read_table(file, &shown).map_err(|e| ClimatologyError::Output(e.to_string()))?;
    part_from_table(&table, path)
}

/// A part's record and rows from its table ([`part_table`]), held in memory (a distributed
/// worker's part); `source` names it in errors.
pub fn part_from_table(table: &Table, source: &Path) -> Result<(PartInfo, UnitResult), ClimatologyError> {
    let info = info_of(source, &table.metadata)?;
    let rows = rows_of(source, table)?;
    Ok((info.clone(), UnitResult { site: info.site, rows }))
}

fn rows_of(path: &Path, table: &Table) -> Result<Vec<ProfileRow>, ClimatologyError> {
    let missing = |name: &str| output_error(path, format!("column `{name}` is missing or of another type"));
    let f64s = |name: &str| match table.column(name) {
        Some(ColumnData::F64(v)) => Ok(v.as_slice()),
        _ => Err(missing(name)),
    };
    let texts = |name: &str| match table.column(name) {
        Some(ColumnData::Text(v)) => Ok(v.as_slice()),
        _ => Err(missing(name)),
    };
    let Some(ColumnData::TimeMs(times)) = table.column("time") else { return Err(missing("time")) };
    let Some(ColumnData::Bool(held)) = table.column("held") else { return Err(missing("held")) };
    let (class, qs, reason, failure) =
        (texts("class")?, texts("quasi_static_class")?, texts("class_reason")?, texts("hold_failure")?);
    let (ratio, tension, surface, low) =
        (f64s("ratio_to_allowable")?, f64s("max_tension_n")?, f64s("surface_wind_m_s")?, f64s("low_level_wind_m_s")?);
    let (ksf, theta, middle) = (f64s("ksf")?, f64s("theta_ground_deg")?, f64s("middle_altitude_m")?);
    let codes = reason_codes();
    let bad = |k: usize, name: &str, value: &Option<String>| {
        output_error(path, format!("row {}: `{name}` = {value:?} is not a known value", k + 1))
    };
    (0..times.len())
        .map(|k| {
            let class_of = |column: &[Option<String>], name: &str| {
                column[k].as_deref().and_then(class_named).ok_or_else(|| bad(k, name, &column[k]))
            };
            let time = DateTime::<Utc>::from_timestamp_millis(times[k])
                .ok_or_else(|| output_error(path, format!("row {}: time {} ms is out of range", k + 1, times[k])))?;
            let reason_code = codes
                .iter()
                .find(|c| reason[k].as_deref() == Some(**c))
                .ok_or_else(|| bad(k, "class_reason", &reason[k]))?;
            Ok(ProfileRow {
                time,
                class: class_of(class, "class")?,
                reason: reason_code,
                ratio_to_allowable: ratio[k],
                max_tension_n: tension[k],
                quasi_static_class: class_of(qs, "quasi_static_class")?,
                surface_wind_m_s: surface[k].ok_or_else(|| missing("surface_wind_m_s"))?,
                low_level_wind_m_s: low[k].ok_or_else(|| missing("low_level_wind_m_s"))?,
                held: held[k],
                hold_failure: failure[k].clone(),
                ksf: ksf[k],
                theta_ground_deg: theta[k],
                middle_altitude_m: middle[k],
            })
        })
        .collect()
}

/// Merges the part files `paths` into the aggregate, a site at a time: all parts must come from
/// one plan (else an error names the two files); a site's parts must not overlap in time.
/// Returns the aggregate and the first part's record (for the provenance).
pub fn merge_parts(paths: &[PathBuf]) -> Result<(Aggregate, PartInfo), ClimatologyError> {
    let Some(first) = paths.first() else {
        return Err(ClimatologyError::Input("no part files given".into()));
    };
    let first_info = part_info(first)?;
    let mut by_site: BTreeMap<String, (usize, Vec<&PathBuf>)> = BTreeMap::new();
    for (k, path) in paths.iter().enumerate() {
        let info = part_info(path)?;
        if info.plan != first_info.plan {
            return Err(ClimatologyError::Input(format!(
                "{} was written under plan {}, {} under plan {}: merge parts of one climatology only",
                first.display(),
                first_info.plan,
                path.display(),
                info.plan
            )));
        }
        let entry = by_site.entry(info.site.name.clone()).or_insert((k, Vec::new()));
        if entry.1.contains(&path) {
            continue;
        }
        entry.1.push(path);
    }
    let mut sites: Vec<(usize, Vec<&PathBuf>)> = by_site.into_values().collect();
    sites.sort_by_key(|s| s.0);
    let settings = &first_info.settings;
    let mut rows: Vec<AggregateRow> = Vec::new();
    for (_, site_paths) in sites {
        let mut site: Option<Site> = None;
        let mut site_rows = Vec::new();
        for path in site_paths {
            let (_, part) = read_part(path)?;
            if site.as_ref().is_some_and(|s| *s != part.site) {
                return Err(output_error(
                    path,
                    format!("site {} with other coordinates than its other parts", part.site.name),
                ));
            }
            site = Some(part.site);
            site_rows.extend(part.rows);
        }
        if let Some(site) = site {
            rows.extend(aggregate_site(&site, site_rows, settings)?);
        }
    }
    let aggregate = Aggregate { percentiles: settings.percentiles.clone(), window_h: settings.window_h, rows };
    Ok((aggregate, first_info))
}

/// A percentile's column suffix: `5` → `p5`, `2.5` → `p2_5`.
pub fn percentile_suffix(p: f64) -> String {
    format!("p{}", p.to_string().replace('.', "_"))
}

/// The aggregate as a table, with `metadata` (provenance).
pub fn aggregate_table(aggregate: &Aggregate, metadata: Vec<(String, String)>) -> Table {
    let rows = &aggregate.rows;
    let f = |g: &dyn Fn(&AggregateRow) -> Option<f64>| ColumnData::F64(rows.iter().map(g).collect());
    let mut columns = vec![
        ("site".to_string(), ColumnData::Text(rows.iter().map(|r| Some(r.site.clone())).collect())),
        ("latitude_deg".into(), f(&|r| Some(r.latitude_deg))),
        ("longitude_deg".into(), f(&|r| Some(r.longitude_deg))),
        ("month".into(), ColumnData::I32(rows.iter().map(|r| r.month as i32).collect())),
        ("hour_utc".into(), ColumnData::I32(rows.iter().map(|r| r.hour_utc as i32).collect())),
        ("profiles".into(), ColumnData::I64(rows.iter().map(|r| r.profiles as i64).collect())),
        ("safe_launch_fraction".into(), f(&|r| Some(r.safe_launch_fraction))),
        ("marginal_launch_fraction".into(), f(&|r| Some(r.marginal_launch_fraction))),
        ("dangerous_launch_fraction".into(), f(&|r| Some(r.dangerous_launch_fraction))),
        ("hold_fraction".into(), f(&|r| Some(r.hold_fraction))),
    ];
    for (k, &p) in aggregate.percentiles.iter().enumerate() {
        columns.push((format!("ksf_{}", percentile_suffix(p)), f(&|r| r.ksf[k])));
    }
    for (k, &p) in aggregate.percentiles.iter().enumerate() {
        columns.push((format!("theta_ground_deg_{}", percentile_suffix(p)), f(&|r| r.theta_ground_deg[k])));
    }
    columns.extend([
        ("days_with_window".into(), f(&|r| Some(r.days_with_window))),
        ("longest_window_h".into(), f(&|r| Some(r.longest_window_h))),
        ("years".into(), ColumnData::I32(rows.iter().map(|r| r.years as i32).collect())),
    ]);
    Table { columns, metadata }
}

/// The provenance of an aggregate or per-profile file: the plan, scenario and settings, the
/// inputs, the units and sites it covers.
pub fn provenance(
    plan_fingerprint: &str,
    scenario: &str,
    settings: &ClimatologySettings,
    inputs: &str,
    extra: &[(&str, String)],
) -> Vec<(String, String)> {
    let mut metadata = settings_metadata(plan_fingerprint, scenario, settings);
    metadata.push((format!("{META}inputs_text"), inputs.to_string()));
    metadata.extend(extra.iter().map(|(k, v)| (format!("{META}{k}"), v.clone())));
    metadata
}

/// Writes `table` to `path` as Parquet, atomically.
pub fn write_table_file(path: &Path, table: &Table) -> Result<(), ClimatologyError> {
    let shown = path.display().to_string();
    write_atomically(path, |file| write_table(std::io::BufWriter::new(file), table, &shown).map_err(|e| e.to_string()))
}

/// Reads the aggregate Parquet file at `path` back (the columns [`aggregate_table`] writes).
pub fn read_aggregate(path: &Path) -> Result<Aggregate, ClimatologyError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| output_error(path, format!("cannot read: {e}")))?;
    let table = read_table(file, &shown).map_err(|e| ClimatologyError::Output(e.to_string()))?;
    let info_settings = settings_of(path, &table.metadata)?;
    let missing = |name: &str| output_error(path, format!("column `{name}` is missing or of another type"));
    let f64s = |name: &str| match table.column(name) {
        Some(ColumnData::F64(v)) => Ok(v.clone()),
        _ => Err(missing(name)),
    };
    let i32s = |name: &str| match table.column(name) {
        Some(ColumnData::I32(v)) => Ok(v.clone()),
        _ => Err(missing(name)),
    };
    let Some(ColumnData::Text(site)) = table.column("site") else { return Err(missing("site")) };
    let Some(ColumnData::I64(profiles)) = table.column("profiles") else { return Err(missing("profiles")) };
    let (lat, lon, month, hour) = (f64s("latitude_deg")?, f64s("longitude_deg")?, i32s("month")?, i32s("hour_utc")?);
    let (safe, marginal, dangerous, hold) = (
        f64s("safe_launch_fraction")?,
        f64s("marginal_launch_fraction")?,
        f64s("dangerous_launch_fraction")?,
        f64s("hold_fraction")?,
    );
    let percentiles = info_settings.percentiles.clone();
    let ksf: Vec<Vec<Option<f64>>> =
        percentiles.iter().map(|&p| f64s(&format!("ksf_{}", percentile_suffix(p)))).collect::<Result<_, _>>()?;
    let theta: Vec<Vec<Option<f64>>> = percentiles
        .iter()
        .map(|&p| f64s(&format!("theta_ground_deg_{}", percentile_suffix(p))))
        .collect::<Result<_, _>>()?;
    let (days, longest, years) = (f64s("days_with_window")?, f64s("longest_window_h")?, i32s("years")?);
    let rows = (0..table.rows())
        .map(|k| AggregateRow {
            site: site[k].clone().unwrap_or_default(),
            latitude_deg: lat[k].unwrap_or(f64::NAN),
            longitude_deg: lon[k].unwrap_or(f64::NAN),
            month: month[k] as u32,
            hour_utc: hour[k] as u32,
            profiles: profiles[k] as u64,
            safe_launch_fraction: safe[k].unwrap_or(f64::NAN),
            marginal_launch_fraction: marginal[k].unwrap_or(f64::NAN),
            dangerous_launch_fraction: dangerous[k].unwrap_or(f64::NAN),
            hold_fraction: hold[k].unwrap_or(f64::NAN),
            ksf: ksf.iter().map(|c| c[k]).collect(),
            theta_ground_deg: theta.iter().map(|c| c[k]).collect(),
            days_with_window: days[k].unwrap_or(f64::NAN),
            longest_window_h: longest[k].unwrap_or(f64::NAN),
            years: years[k] as u32,
        })
        .collect();
    Ok(Aggregate { percentiles, window_h: info_settings.window_h, rows })
}
