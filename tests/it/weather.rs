//! Wind data: the bundled synthetic month's properties, ERA5 NetCDF in both CDS layouts (fixtures
//! written here with netcdf-writer), the CSV round trip, and bad input.

#[path = "../fixtures/era5.rs"]
pub(crate) mod fixtures;

use crate::cli::{json, scratch, stderr, stratotether};
use crate::common::envelope;
use chrono::{TimeDelta, TimeZone, Utc};
use fixtures::{fixture_wind, Era5Fixture};
use std::path::Path;
use stratotether::io::era5::{read_era5_bytes, Era5Site};
use stratotether::io::wind_csv::{read_wind_csv, read_wind_csv_path, write_wind_csv};
use stratotether::physics::atmosphere::us1976_altitude_of_pressure_m;
use stratotether::weather::series::WindSeries;
use stratotether::weather::stats::{lag_one_autocorrelation, quantile, speeds_and_directions_at};
use stratotether::weather::synth::{synthesize, SynthSettings};

const SYNTHETIC: &str = "scenarios/wind/siziwangqi-2019-07-synthetic.csv";

fn bundled() -> WindSeries {
    read_wind_csv_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join(SYNTHETIC)).unwrap().0
}

#[test]
fn bundled_month_matches_the_envelope_maxima_and_quantiles() {
    let series = bundled();
    assert_eq!(series.len(), 124);
    assert_eq!(series.start(), Utc.with_ymd_and_hms(2019, 7, 1, 0, 0, 0).unwrap());
    assert_eq!(series.end(), Utc.with_ymd_and_hms(2019, 7, 31, 18, 0, 0).unwrap());
    let e = envelope();
    for (k, &h) in e.altitudes_m().iter().enumerate() {
        let (speeds, _) = speeds_and_directions_at(&series, h);
        let max = e.max_speeds_m_s()[k];
        assert!((quantile(&speeds, 1.0) - max).abs() <= 0.01 * max, "maximum at {h} m");
        for (p, scale) in [(0.7, 0.508), (0.8, 0.610), (0.9, 0.745)] {
            let q = quantile(&speeds, p);
            assert!((q - scale * max).abs() <= 0.05 * scale * max, "{p} quantile {q} at {h} m vs {}", scale * max);
        }
    }
}

#[test]
fn bundled_month_is_correlated_in_time_and_altitude() {
    let series = bundled();
    let (jet, _) = speeds_and_directions_at(&series, 12_000.0);
    let r = lag_one_autocorrelation(&jet);
    assert!((0.6..=0.9).contains(&r), "lag-one autocorrelation of the 12 km speed: {r}");
    // Neighbouring levels of the envelope move together.
    let e = envelope();
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let correlation = |a: &[f64], b: &[f64]| {
        let (ma, mb) = (mean(a), mean(b));
        let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let var = |x: &[f64], m: f64| x.iter().map(|v| (v - m).powi(2)).sum::<f64>();
        cov / (var(a, ma) * var(b, mb)).sqrt()
    };
    let pairs: Vec<f64> = e
        .altitudes_m()
        .windows(2)
        .map(|w| correlation(&speeds_and_directions_at(&series, w[0]).0, &speeds_and_directions_at(&series, w[1]).0))
        .collect();
    assert!(mean(&pairs) > 0.5, "mean correlation of neighbouring levels {}: {pairs:?}", mean(&pairs));
    let (below, _) = speeds_and_directions_at(&series, 10_000.0);
    assert!(correlation(&jet, &below) > 0.3, "the jet moves as one: 10 km vs 12 km");
}

/// The altitude between 17 and 23 km where the eastward wind turns westward.
fn reversal_altitude_m(profile: &stratotether::physics::wind::WindProfile) -> Option<f64> {
    let (h, u) = (profile.altitudes_m(), profile.u_m_s());
    (0..h.len() - 1)
        .find(|&i| h[i] >= 17_000.0 && h[i + 1] <= 23_000.0 && u[i] > 0.0 && u[i + 1] <= 0.0)
        .map(|i| h[i] + u[i] / (u[i] - u[i + 1]) * (h[i + 1] - h[i]))
}

#[test]
fn bundled_month_directions_scatter_and_the_reversal_moves_between_19_and_20_5_km() {
    let series = bundled();
    let reversals: Vec<f64> =
        series.instants().iter().map(|i| reversal_altitude_m(&i.profile).expect("a reversal")).collect();
    let (lo, hi) = reversals.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(lo >= 19_000.0 && hi <= 20_500.0, "reversal between {lo} and {hi} m");
    assert!(hi - lo > 500.0, "the reversal moves: {lo}…{hi} m");
    let (_, directions) = speeds_and_directions_at(&series, 12_000.0);
    let spread = directions.iter().map(|d| (d - 270.0).abs()).fold(0.0, f64::max);
    assert!(spread > 5.0 && spread < 30.0, "jet directions scatter about 270° by up to {spread}°");
}

#[test]
fn bundled_month_is_what_its_command_makes() {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(SYNTHETIC)).unwrap();
    assert!(text.starts_with("# SYNTHETIC wind series"));
    assert!(text.contains("not ECMWF data"));
    let settings =
        SynthSettings::new(Utc.with_ymd_and_hms(2019, 7, 1, 0, 0, 0).unwrap(), 124, TimeDelta::hours(6), 2019);
    let series = synthesize(&envelope(), &settings).unwrap();
    assert_eq!(series, bundled(), "regenerating with seed 2019 gives the bundled month");
    let dir = scratch("synth");
    let out = dir.join("again.csv");
    let run = stratotether(&[
        "wind",
        "synth",
        "scenarios/wind/siziwangqi-2019-07-envelope.csv",
        "--start",
        "2019-07-01T00:00Z",
        "--count",
        "124",
        "--every",
        "6h",
        "--seed",
        "2019",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let again = std::fs::read_to_string(&out).unwrap();
    let data = |t: &str| t.lines().filter(|l| !l.starts_with('#')).collect::<Vec<_>>().join("\n");
    assert_eq!(data(&again), data(&text), "same seed, same file");
}

fn site() -> Era5Site {
    Era5Site { latitude_deg: 41.78, longitude_deg: 111.9, ground_altitude_m: 1440.0 }
}

/// The fixture's values at the site, to compare with what the reader gives.
fn check_against_fixture(series: &WindSeries, fixture: &Era5Fixture, tolerance: f64) {
    assert_eq!(series.len(), fixture.times_s.len());
    for (ti, instant) in series.instants().iter().enumerate() {
        assert_eq!(instant.time.timestamp(), fixture.times_s[ti]);
        let p = &instant.profile;
        let thermo = p.thermo().expect("ERA5 profiles carry temperature and pressure");
        for (k, &h) in p.altitudes_m().iter().enumerate() {
            assert!(h > 1440.0, "levels underground are dropped");
            let pressure_hpa = thermo.pressure_pa[k] / 100.0;
            let standard = us1976_altitude_of_pressure_m(pressure_hpa * 100.0);
            // Geopotential: standard altitude + 10 m per degree north of 41°, interpolated.
            assert!((h - (standard + 7.8)).abs() < 0.05 + tolerance * 100.0, "altitude {h} at {pressure_hpa} hPa");
            let (u, _) = fixture_wind(standard, ti, 41.78, 111.9);
            let v_site = (41.78 - 41.0) * 4.0 + (111.9 - 111.0) * 2.0;
            assert!((p.u_m_s()[k] - u).abs() < 1e-4 + tolerance, "u {} vs {u}", p.u_m_s()[k]);
            assert!((p.v_m_s()[k] - v_site).abs() < 1e-4 + tolerance, "v {} vs {v_site}", p.v_m_s()[k]);
        }
        assert!(p.altitudes_m().windows(2).all(|w| w[1] > w[0]));
        assert_eq!(p.altitudes_m().len(), 31, "levels 850 hPa and up are above 1440 m");
    }
}

#[test]
fn reads_the_new_cds_layout() {
    let fixture = Era5Fixture::new(8, 21_600, true);
    let series = read_era5_bytes(&fixture.new_cds(), "new.nc", &site()).unwrap();
    check_against_fixture(&series, &fixture, 0.0);
}

#[test]
fn reads_the_legacy_layout_with_packing_and_expver() {
    let fixture = Era5Fixture::new(8, 21_600, false);
    let plain = read_era5_bytes(&fixture.legacy(false), "old.nc", &site()).unwrap();
    // int16 packing: the scale is the field's range / 65,000.
    check_against_fixture(&plain, &fixture, 0.01);
    let mixed = read_era5_bytes(&fixture.legacy(true), "old-expver.nc", &site()).unwrap();
    assert_eq!(mixed, plain, "final ERA5 where present, else ERA5T");
}

fn era5_error(bytes: &[u8], site: &Era5Site) -> String {
    read_era5_bytes(bytes, "bad.nc", site).unwrap_err().to_string()
}

#[test]
fn era5_bad_input_gets_exact_messages() {
    let fixture = Era5Fixture::new(4, 21_600, true);
    let renamed = fixture.new_cds_with(|key, value| {
        if key == "u" {
            *value = "u_component".into();
        }
    });
    assert_eq!(era5_error(&renamed, &site()), "bad.nc: missing variable `u` (ERA5 short name `u`)");
    let units = fixture.new_cds_with(|key, value| {
        if key == "t.units" {
            *value = "degC".into();
        }
    });
    assert_eq!(era5_error(&units, &site()), "bad.nc: variable `t` has units `degC`, expected `K`");
    let far = Era5Site { latitude_deg: 45.0, ..site() };
    assert_eq!(
        era5_error(&fixture.new_cds(), &far),
        "bad.nc: the site (45° N, 111.9° E) is outside the file's grid (latitude 41.5…42, longitude 111.75…112.25)"
    );

    // A fill value inside the needed range (250 hPa, one grid corner) …
    let mut holes = Era5Fixture::new(4, 21_600, true);
    let l250 = holes.levels_hpa.iter().position(|&p| p == 250.0).unwrap();
    let i = holes.index(2, l250, 0, 1);
    holes.u[i] = f64::NAN;
    assert_eq!(
        era5_error(&holes.new_cds(), &site()),
        "bad.nc: variable `u` is missing (fill value or NaN) at 2019-07-01T12:00:00+00:00, 250 hPa, inside the needed altitude range"
    );
    // … but not underground (1000 hPa is below the 1440 m site).
    let mut underground = Era5Fixture::new(4, 21_600, true);
    let l1000 = underground.levels_hpa.iter().position(|&p| p == 1000.0).unwrap();
    let i = underground.index(1, l1000, 1, 1);
    underground.u[i] = f64::NAN;
    assert!(read_era5_bytes(&underground.new_cds(), "ok.nc", &site()).is_ok());

    let mut unsorted = Era5Fixture::new(4, 21_600, true);
    unsorted.times_s.swap(1, 2);
    assert_eq!(
        era5_error(&unsorted.new_cds(), &site()),
        "bad.nc: `valid_time`: valid times must increase: 2019-07-01 12:00:00 UTC is followed by 2019-07-01 06:00:00 UTC"
    );
    let mut duplicated = Era5Fixture::new(4, 21_600, true);
    duplicated.times_s[2] = duplicated.times_s[1];
    assert_eq!(
        era5_error(&duplicated.new_cds(), &site()),
        "bad.nc: `valid_time`: duplicate valid time 2019-07-01 06:00:00 UTC"
    );

    let bytes = fixture.new_cds();
    let truncated = era5_error(&bytes[..bytes.len() / 2], &site());
    assert!(truncated.starts_with("bad.nc: "), "{truncated}");
    assert!(era5_error(&[], &site()).starts_with("bad.nc: not a readable NetCDF file"));
    assert!(era5_error(b"time,altitude_m\n", &site()).starts_with("bad.nc: not a readable NetCDF file"));
    let legacy = fixture.legacy(false);
    assert!(era5_error(&legacy[..legacy.len() - 100], &site()).starts_with("bad.nc: "));
}

#[test]
fn convert_and_info_on_the_command_line() {
    let dir = scratch("convert");
    let fixture = Era5Fixture::new(6, 21_600, true);
    let nc = dir.join("era5.nc");
    std::fs::write(&nc, fixture.new_cds()).unwrap();
    let csv = dir.join("era5.csv");
    let run = stratotether(&[
        "wind",
        "convert",
        nc.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--scenario",
        "scenarios/t1.toml",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let (series, comments) = read_wind_csv_path(&csv).unwrap();
    check_against_fixture(&series, &fixture, 0.0);
    assert!(comments.iter().any(|c| c.contains("Copernicus")));
    let header = std::fs::read_to_string(&csv).unwrap();
    assert!(
        header.lines().find(|l| !l.starts_with('#')).unwrap()
            == "time,altitude_m,u_m_s,v_m_s,temperature_k,pressure_pa"
    );

    let info = stratotether(&[
        "wind",
        "info",
        nc.to_str().unwrap(),
        "--lat",
        "41.78",
        "--lon",
        "111.9",
        "--ground-altitude-m",
        "1440",
        "--format",
        "json",
    ]);
    assert_eq!(info.status.code(), Some(0), "{}", stderr(&info));
    let v = json(&info);
    assert_eq!(v["instants"], 6);
    assert_eq!(v["spacing_s"][0], 21_600);

    // The bundled month against T1: it reaches 30 km, so no warning; a 25 km cap warns.
    let v = json(&stratotether(&["wind", "info", SYNTHETIC, "--scenario", "scenarios/t1.toml", "--format", "json"]));
    assert_eq!(v["warnings"].as_array().unwrap().len(), 0);
    assert!(v["notices"][0].as_str().unwrap().contains("synthetic"));
    let (bundled, _) = read_wind_csv_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join(SYNTHETIC)).unwrap();
    let mut text = Vec::new();
    write_wind_csv(&mut text, &bundled, &[]).unwrap();
    let capped: String = String::from_utf8(text)
        .unwrap()
        .lines()
        .filter(|l| !l.contains(",26000,") && !l.contains(",30000,") && !l.contains(",32000,"))
        .map(|l| format!("{l}\n"))
        .collect();
    let capped_file = dir.join("capped.csv");
    std::fs::write(&capped_file, &capped).unwrap();
    let v = json(&stratotether(&[
        "wind",
        "info",
        capped_file.to_str().unwrap(),
        "--scenario",
        "scenarios/t1.toml",
        "--format",
        "json",
    ]));
    assert!(
        v["warnings"][0]
            .as_str()
            .unwrap()
            .starts_with("124 of 124 profiles end below the scenario's top altitude 30,000 m"),
        "{v}"
    );

    // Errors: a NetCDF file without a site; a bad output path leaves nothing behind.
    let run = stratotether(&["wind", "info", nc.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    assert!(stderr(&run).contains("a NetCDF or GRIB file is read at a site"));
    let missing = dir.join("no/such/dir/out.csv");
    let run = stratotether(&[
        "wind",
        "convert",
        nc.to_str().unwrap(),
        "-o",
        missing.to_str().unwrap(),
        "--scenario",
        "scenarios/t1.toml",
    ]);
    assert_eq!(run.status.code(), Some(2));
    let truncated = dir.join("truncated.nc");
    std::fs::write(&truncated, &fixture.new_cds()[..500]).unwrap();
    let out = dir.join("never.csv");
    let run = stratotether(&[
        "wind",
        "convert",
        truncated.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--scenario",
        "scenarios/t1.toml",
    ]);
    assert_eq!(run.status.code(), Some(2));
    assert!(stderr(&run).contains("truncated.nc"), "{}", stderr(&run));
    assert!(!out.exists(), "nothing half-written");
}

#[test]
fn csv_reader_errors_reach_the_user_with_file_and_line() {
    let dir = scratch("csv");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "time,altitude_m,u_m_s,v_m_s\n2019-07-01T00:00:00Z,0,1,1\n2019-07-01T00:00:00Z,10,1\n")
        .unwrap();
    let run = stratotether(&["wind", "info", bad.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    assert!(stderr(&run).contains("bad.csv: line 3: expected 4 fields, found 3"), "{}", stderr(&run));
    let empty = dir.join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    assert!(stderr(&stratotether(&["wind", "info", empty.to_str().unwrap()]))
        .contains("empty.csv: line 1: missing column `time`"));
    assert!(read_wind_csv("".as_bytes(), "x").is_err());
}
