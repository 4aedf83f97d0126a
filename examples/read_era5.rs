//! Read a real ERA5 download (the CDS's NetCDF-4, tests/data/era5) at a site and replay the
//! scenario through it (docs/guide/wind-data.md): the reader detects the format by content
//! (NetCDF-3/4, GRIB 1/2, CSV), interpolates the grid to the site, turns geopotential into
//! altitude, and the replay plan flies the file as `stratotether replay --wind FILE` does.
//!
//! `cargo run --release --example read_era5`

use std::path::Path;
use std::sync::atomic::AtomicBool;
use stratotether::io::era5::{Era5Options, Era5Site};
use stratotether::io::wind_file::read_wind_file;
use stratotether::plan::flight::WindInput;
use stratotether::plan::replay::{ReplayOverrides, ReplayPlan};
use stratotether::scenario::load::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("tests/data/era5/euroc-2022-10-new-cds.nc");
    // The EuRoC launch site, Ponte de Sor (scenarios/euroc.toml).
    let site = Era5Site { latitude_deg: 39.389, longitude_deg: -8.288, ground_altitude_m: 100.0 };
    let read = read_wind_file(&file, Some(&site), &Era5Options::default())?;
    let series = &read.series;
    println!("{} profiles from {} to {}", series.len(), series.start(), series.end());
    if let Some(info) = &read.info {
        println!("{} with {} pressure levels", info.format, info.levels_hpa.len());
    }
    let first = &series.instants()[0];
    let wind = first.profile.wind_m_s(20_000.0);
    println!("wind at 20 km on {}: {:.1} m/s", first.time, wind.xy().norm());

    // T1 at the same site (its [site] is the one read above).
    let scenario = Scenario::load(&root.join("scenarios/euroc.toml"))?;
    let mut overrides = ReplayOverrides::default();
    overrides.flight.wind = WindInput::File(file);
    let plan = ReplayPlan::new(&scenario, overrides)?;
    let done = plan.run(&mut (), &AtomicBool::new(false))?;
    let report = done.report(None);
    println!("held {} of {} instants", report.held, report.instants);
    if let Some(t) = report.max_tension_kgf {
        println!("max tension {:.1} … {:.1} kgf", t.min, t.max);
    }
    Ok(())
}
