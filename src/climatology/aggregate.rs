//! The statistics per site × month × hour of day (UTC), computed from every profile's row so
//! that they merge exactly: the rows of a site's units are put back in time order and the
//! statistics computed once, whatever the order, the chunking or the number of workers that
//! produced them.
//!
//! - fractions: safe, marginal, dangerous launches and held profiles over the profiles of the
//!   bucket;
//! - K_SF and θ(h_gnd) percentiles over the held profiles of the bucket, by the type-7 empirical
//!   quantile ([`crate::weather::stats::quantile`]); absent where none held;
//! - launch windows: runs of consecutive safe profiles (consecutive: one time step apart, the
//!   smallest spacing of the site's series), each profile standing for one step, so six safe
//!   hourly profiles are a 6 h window. A day has a window if a safe run of at least
//!   `window_h` hours starts on it (at any of its profiles, running on past midnight if it does);
//!   `days_with_window` is the mean over the month's years of its days with a window, and
//!   `longest_window_h` the longest run starting in the month over all years. Both are
//!   properties of the month and repeat in its hour rows.

use super::evaluate::{ProfileRow, UnitResult};
use super::plan::{ClimatologyError, ClimatologySettings};
use super::units::Site;
use crate::launch::screen::LaunchClass;
use crate::weather::stats::quantile;
use crate::weather::time::utc_text;
use chrono::{Datelike, Timelike};
use std::collections::{BTreeMap, BTreeSet};

/// One row of the aggregate: a site, a month and an hour of day.
#[derive(Debug, Clone, PartialEq)]
pub struct AggregateRow {
    /// The site's name.
    pub site: String,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Month, 1 … 12.
    pub month: u32,
    /// Hour of day, UTC, 0 … 23.
    pub hour_utc: u32,
    /// Profiles in the bucket.
    pub profiles: u64,
    /// Fraction classed safe.
    pub safe_launch_fraction: f64,
    /// Fraction classed marginal.
    pub marginal_launch_fraction: f64,
    /// Fraction classed dangerous.
    pub dangerous_launch_fraction: f64,
    /// Fraction held at the target (fresh fill).
    pub hold_fraction: f64,
    /// K_SF at each of the settings' percentiles, over the held profiles (`None`: none held).
    pub ksf: Vec<Option<f64>>,
    /// θ(h_gnd), degrees, at each percentile over the held profiles.
    pub theta_ground_deg: Vec<Option<f64>>,
    /// Mean number of days of the month (over its years) on which a safe window of at least
    /// `window_h` hours starts.
    pub days_with_window: f64,
    /// Longest safe window starting in the month, over all its years, hours.
    pub longest_window_h: f64,
    /// Years that have profiles in the month.
    pub years: u32,
}

/// The aggregate of a climatology.
#[derive(Debug, Clone, PartialEq)]
pub struct Aggregate {
    /// The percentiles of the K_SF and θ columns, per cent.
    pub percentiles: Vec<f64>,
    /// The window length of `days_with_window`, hours.
    pub window_h: f64,
    /// Rows by site (in the order sites were given), month, hour; buckets without profiles have
    /// no row.
    pub rows: Vec<AggregateRow>,
}

#[derive(Default)]
struct Bucket {
    profiles: u64,
    safe: u64,
    marginal: u64,
    dangerous: u64,
    held: u64,
    ksf: Vec<f64>,
    theta: Vec<f64>,
}

/// The statistics of one site from all its rows (any order; sorted here). Two rows at the same
/// time are an error (overlapping parts).
pub fn aggregate_site(
    site: &Site,
    mut rows: Vec<ProfileRow>,
    settings: &ClimatologySettings,
) -> Result<Vec<AggregateRow>, ClimatologyError> {
    rows.sort_by_key(|r| r.time);
    if let Some(pair) = rows.windows(2).find(|w| w[0].time == w[1].time) {
        return Err(ClimatologyError::DuplicateTime { site: site.name.clone(), time: utc_text(pair[0].time) });
    }
    let mut buckets: BTreeMap<(u32, u32), Bucket> = BTreeMap::new();
    for row in &rows {
        let b = buckets.entry((row.time.month(), row.time.hour())).or_default();
        b.profiles += 1;
        match row.class {
            LaunchClass::Safe => b.safe += 1,
            LaunchClass::Marginal => b.marginal += 1,
            LaunchClass::Dangerous => b.dangerous += 1,
        }
        if row.held {
            b.held += 1;
            b.ksf.extend(row.ksf);
            b.theta.extend(row.theta_ground_deg);
        }
    }
    let months = windows_by_month(&rows, settings.window_h);
    let percentile = |values: &[f64], p: f64| (!values.is_empty()).then(|| quantile(values, p / 100.0));
    Ok(buckets
        .into_iter()
        .map(|((month, hour_utc), b)| {
            let n = b.profiles as f64;
            let m = months.get(&month).copied().unwrap_or_default();
            AggregateRow {
                site: site.name.clone(),
                latitude_deg: site.latitude_deg,
                longitude_deg: site.longitude_deg,
                month,
                hour_utc,
                profiles: b.profiles,
                safe_launch_fraction: b.safe as f64 / n,
                marginal_launch_fraction: b.marginal as f64 / n,
                dangerous_launch_fraction: b.dangerous as f64 / n,
                hold_fraction: b.held as f64 / n,
                ksf: settings.percentiles.iter().map(|&p| percentile(&b.ksf, p)).collect(),
                theta_ground_deg: settings.percentiles.iter().map(|&p| percentile(&b.theta, p)).collect(),
                days_with_window: m.days_with_window,
                longest_window_h: m.longest_window_h,
                years: m.years,
            }
        })
        .collect())
}

#[derive(Clone, Copy, Default)]
struct MonthWindows {
    days_with_window: f64,
    longest_window_h: f64,
    years: u32,
}

/// The window statistics of each month from a site's rows in time order.
fn windows_by_month(rows: &[ProfileRow], window_h: f64) -> BTreeMap<u32, MonthWindows> {
    let step = rows.windows(2).map(|w| w[1].time - w[0].time).min();
    let step_h = step.map_or(1.0, |s| s.num_milliseconds() as f64 / 3.6e6);
    // The safe time from each profile to the end of its run, hours (from the end backwards).
    let mut remaining_h = vec![0.0; rows.len()];
    for k in (0..rows.len()).rev() {
        if rows[k].class == LaunchClass::Safe {
            let continues = k + 1 < rows.len() && Some(rows[k + 1].time - rows[k].time) == step;
            remaining_h[k] = step_h + if continues { remaining_h[k + 1] } else { 0.0 };
        }
    }
    let mut years: BTreeMap<u32, BTreeSet<i32>> = BTreeMap::new();
    let mut window_days: BTreeMap<u32, BTreeSet<(i32, u32)>> = BTreeMap::new();
    let mut longest: BTreeMap<u32, f64> = BTreeMap::new();
    for (k, row) in rows.iter().enumerate() {
        let (year, month) = (row.time.year(), row.time.month());
        years.entry(month).or_default().insert(year);
        if remaining_h[k] >= window_h {
            window_days.entry(month).or_default().insert((year, row.time.day()));
        }
        let starts = k == 0 || remaining_h[k - 1] == 0.0 || Some(row.time - rows[k - 1].time) != step;
        if remaining_h[k] > 0.0 && starts {
            let l = longest.entry(month).or_default();
            *l = l.max(remaining_h[k]);
        }
    }
    years
        .into_iter()
        .map(|(month, ys)| {
            let days = window_days.get(&month).map_or(0, BTreeSet::len) as f64;
            let m = MonthWindows {
                days_with_window: days / ys.len() as f64,
                longest_window_h: longest.get(&month).copied().unwrap_or(0.0),
                years: ys.len() as u32,
            };
            (month, m)
        })
        .collect()
}

/// Merges unit results (any order, any chunking) into the aggregate: each site's rows together,
/// sites in the order they first appear.
pub fn merge(parts: Vec<UnitResult>, settings: &ClimatologySettings) -> Result<Aggregate, ClimatologyError> {
    let mut order: Vec<Site> = Vec::new();
    let mut by_site: BTreeMap<String, Vec<ProfileRow>> = BTreeMap::new();
    for part in parts {
        if let Some(known) = order.iter().find(|s| s.name == part.site.name) {
            if known != &part.site {
                return Err(ClimatologyError::Input(format!(
                    "site {}: two parts give it different coordinates or ground altitudes",
                    known.name
                )));
            }
        } else {
            order.push(part.site.clone());
        }
        by_site.entry(part.site.name).or_default().extend(part.rows);
    }
    let mut rows = Vec::new();
    for site in &order {
        let site_rows = by_site.remove(&site.name).unwrap_or_default();
        rows.extend(aggregate_site(site, site_rows, settings)?);
    }
    Ok(Aggregate { percentiles: settings.percentiles.clone(), window_h: settings.window_h, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use chrono::{DateTime, TimeDelta, TimeZone, Utc};

    fn row(time: DateTime<Utc>, class: LaunchClass, ksf: Option<f64>) -> ProfileRow {
        ProfileRow {
            time,
            class,
            reason: "tension",
            ratio_to_allowable: Some(0.5),
            max_tension_n: Some(1.0),
            quasi_static_class: class,
            surface_wind_m_s: 1.0,
            low_level_wind_m_s: 1.0,
            held: ksf.is_some(),
            hold_failure: ksf.is_none().then(|| "tether_horizontal".to_string()),
            ksf,
            theta_ground_deg: ksf.map(|k| 10.0 * k),
            middle_altitude_m: None,
        }
    }

    fn site() -> Site {
        Site { name: "s".into(), latitude_deg: 1.0, longitude_deg: 2.0, ground_altitude_m: 0.0 }
    }

    /// Hourly rows from 2001-01-31 20:00 with the given classes (S safe, M marginal, D dangerous).
    fn rows(classes: &str) -> Vec<ProfileRow> {
        let t0 = Utc.with_ymd_and_hms(2001, 1, 31, 20, 0, 0).unwrap();
        classes
            .chars()
            .enumerate()
            .map(|(k, c)| {
                let class = match c {
                    'S' => LaunchClass::Safe,
                    'M' => LaunchClass::Marginal,
                    _ => LaunchClass::Dangerous,
                };
                row(t0 + TimeDelta::hours(k as i64), class, (c != 'D').then_some(3.0 + k as f64))
            })
            .collect()
    }

    #[test]
    fn windows_run_past_midnight_and_count_the_day_they_start() {
        // 20:00 S, 21 S, 22 S, 23 S | Feb 1: 00 S, 01 S, 02 D, 03 S.
        let settings = ClimatologySettings { window_h: 6.0, ..Default::default() };
        let agg = aggregate_site(&site(), rows("SSSSSSDS"), &settings).unwrap();
        let jan = agg.iter().find(|r| r.month == 1).unwrap();
        let feb = agg.iter().find(|r| r.month == 2).unwrap();
        assert_eq!((jan.days_with_window, jan.longest_window_h), (1.0, 6.0));
        // February's own runs: 00–01 (2 h, starts in January's run) and 03 (1 h).
        assert_eq!((feb.days_with_window, feb.longest_window_h), (0.0, 1.0));
        assert_eq!(jan.years, 1);
    }

    #[test]
    fn fractions_and_percentiles_by_hand() {
        let settings = ClimatologySettings { percentiles: vec![0.0, 50.0, 100.0], ..Default::default() };
        // Four days at 00 UTC: safe, marginal, dangerous (not held), safe.
        let t0 = Utc.with_ymd_and_hms(2001, 3, 1, 0, 0, 0).unwrap();
        let classes = [LaunchClass::Safe, LaunchClass::Marginal, LaunchClass::Dangerous, LaunchClass::Safe];
        let ksf = [Some(3.0), Some(4.0), None, Some(6.0)];
        let rows: Vec<ProfileRow> =
            (0..4).map(|k| row(t0 + TimeDelta::days(k), classes[k as usize], ksf[k as usize])).collect();
        let agg = aggregate_site(&site(), rows, &settings).unwrap();
        assert_eq!(agg.len(), 1);
        let r = &agg[0];
        assert_eq!((r.month, r.hour_utc, r.profiles), (3, 0, 4));
        assert_eq!(
            (r.safe_launch_fraction, r.marginal_launch_fraction, r.dangerous_launch_fraction),
            (0.5, 0.25, 0.25)
        );
        assert_eq!(r.hold_fraction, 0.75);
        assert_eq!(r.ksf, vec![Some(3.0), Some(4.0), Some(6.0)]);
        assert_eq!(r.theta_ground_deg[1], Some(40.0));
        // Daily rows: each safe profile is a 1-day window (the step is a day).
        assert_eq!(r.longest_window_h, 24.0);
    }

    #[test]
    fn merging_in_any_order_and_chunking_gives_the_same_aggregate() {
        let settings = ClimatologySettings::default();
        let all = rows("SSDSSSSSSMDSSSSSSSSD");
        let whole = merge(vec![UnitResult { site: site(), rows: all.clone() }], &settings).unwrap();
        let mut parts: Vec<UnitResult> = all.chunks(3).map(|c| UnitResult { site: site(), rows: c.to_vec() }).collect();
        parts.reverse();
        assert_eq!(merge(parts, &settings).unwrap(), whole);
        let twice = vec![UnitResult { site: site(), rows: all.clone() }, UnitResult { site: site(), rows: all }];
        assert!(merge(twice, &settings).unwrap_err().to_string().contains("two results at 2001-01-31T20:00Z"));
    }
}
