//! ERA5 as users download it, on real CDS data (tests/data/era5, EuRoC site, attribution in its
//! README): both NetCDF layouts compared with netCDF4-python's values at the site (committed by
//! tools/era5_site_reference.py), GRIB1/GRIB2 written by ecCodes compared with the NetCDF path on
//! the same data, and the variants users meet (no `t`, no `z`, 1 × 1, ensemble, cfgrib).

use crate::cli::{json, scratch, stderr, stratotether};
use std::collections::HashMap;
use std::path::Path;
use stratotether::io::era5::{Era5Options, Era5Site};
use stratotether::io::wind_csv::read_wind_csv_path;
use stratotether::io::wind_file::{detect_format, read_wind_file, WindFormat};
use stratotether::numerics::text::grouped;
use stratotether::weather::series::WindSeries;

const DIR: &str = "tests/data/era5";
const SITE: Era5Site = Era5Site { latitude_deg: 39.389, longitude_deg: -8.288, ground_altitude_m: 100.0 };

fn path(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(DIR).join(name)
}

fn read(name: &str, options: Era5Options) -> stratotether::io::wind_file::WindRead {
    read_wind_file(&path(name), Some(&SITE), &options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// (file, time, level hPa) → (altitude, u, v, t) from netCDF4-python.
fn reference() -> HashMap<(String, String, i64), [f64; 4]> {
    let text = std::fs::read_to_string(path("euroc-site-reference.csv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("file,"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let n = |i: usize| f[i].parse::<f64>().unwrap();
            ((f[0].to_string(), f[1].to_string(), n(2) as i64), [n(3), n(4), n(5), n(6)])
        })
        .collect()
}

fn check_against_reference(file: &str, series: &WindSeries) -> usize {
    let reference = reference();
    let mut compared = 0;
    for instant in series.instants() {
        let time = instant.time.format("%Y-%m-%dT%H:%M:%SZ").to_string();
        let p = &instant.profile;
        let thermo = p.thermo().expect("temperature and pressure");
        // Every level above the ground is in the profile, and nothing else.
        let expected =
            reference.iter().filter(|((f, t, _), v)| f == file && *t == time && v[0] > SITE.ground_altitude_m).count();
        assert_eq!(p.altitudes_m().len(), expected, "{file} {time}");
        for k in 0..p.altitudes_m().len() {
            let level = (thermo.pressure_pa[k] / 100.0).round() as i64;
            let r = reference[&(file.to_string(), time.clone(), level)];
            // The reference is printed to 4, 6, 6 and 5 decimals.
            assert!((p.altitudes_m()[k] - r[0]).abs() < 1e-4 + 1e-9, "{file} {time} {level} hPa altitude");
            assert!((p.u_m_s()[k] - r[1]).abs() < 1e-6 + 1e-9, "{file} {time} {level} hPa u");
            assert!((p.v_m_s()[k] - r[2]).abs() < 1e-6 + 1e-9, "{file} {time} {level} hPa v");
            assert!((thermo.temperature_k[k] - r[3]).abs() < 1e-5 + 1e-9, "{file} {time} {level} hPa t");
            compared += 1;
        }
    }
    compared
}

#[test]
fn real_cds_files_match_netcdf4_python_at_the_site() {
    let new = read("euroc-2022-10-new-cds.nc", Era5Options::default());
    assert_eq!(new.series.len(), 40);
    let info = new.info.as_ref().unwrap();
    assert_eq!((info.format.as_str(), info.layout.as_str()), ("NetCDF-4/HDF5", "new CDS (valid_time, pressure_level)"));
    assert_eq!(info.levels_hpa.len(), 37);
    assert_eq!(check_against_reference("euroc-2022-10-new-cds.nc", &new.series), 40 * 37);
    let legacy = read("euroc-2023-10-legacy-cds.nc", Era5Options::default());
    assert_eq!(legacy.series.len(), 44);
    assert_eq!(legacy.info.as_ref().unwrap().format, "NetCDF-3 64-bit offset");
    // Some legacy 1000 hPa levels are underground at the 100 m site: fewer than 44 × 37.
    let n = check_against_reference("euroc-2023-10-legacy-cds.nc", &legacy.series);
    assert!(n > 44 * 36 && n <= 44 * 37, "{n}");
}

fn max_difference(a: &WindSeries, b: &WindSeries) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst: f64 = 0.0;
    for (x, y) in a.instants().iter().zip(b.instants()) {
        assert_eq!(x.time, y.time);
        let (p, q) = (&x.profile, &y.profile);
        assert_eq!(p.altitudes_m().len(), q.altitudes_m().len());
        let (tp, tq) = (p.thermo().unwrap(), q.thermo().unwrap());
        for k in 0..p.altitudes_m().len() {
            assert_eq!(tp.pressure_pa[k], tq.pressure_pa[k]);
            for (a, b) in [
                (p.altitudes_m()[k], q.altitudes_m()[k]),
                (p.u_m_s()[k], q.u_m_s()[k]),
                (p.v_m_s()[k], q.v_m_s()[k]),
                (tp.temperature_k[k], tq.temperature_k[k]),
            ] {
                worst = worst.max((a - b).abs());
            }
        }
    }
    worst
}

#[test]
fn grib1_and_grib2_give_the_netcdf_paths_series() {
    for name in ["euroc-sample.grib1", "euroc-sample.grib2"] {
        assert_eq!(detect_format(&path(name)).unwrap(), WindFormat::Grib);
    }
    let nc = read("euroc-sample-decoded.nc", Era5Options::default());
    let g1 = read("euroc-sample.grib1", Era5Options::default());
    let g2 = read("euroc-sample.grib2", Era5Options::default());
    assert_eq!(g1.info.as_ref().unwrap().format, "GRIB edition 1");
    assert_eq!(g2.info.as_ref().unwrap().format, "GRIB edition 2");
    assert_eq!(g1.series.len(), 4);
    // Same decoded values (ecCodes), same interpolation: equal to rounding.
    assert_eq!(max_difference(&g1.series, &nc.series), 0.0);
    assert!(max_difference(&g2.series, &nc.series) < 1e-9);
    // The CDS's float32 values were themselves unpacked from ERA5's 16-bit GRIB (cfgrib), so
    // re-packing the cell at 16 bits loses nothing: the original file's series, exactly.
    let original = read("euroc-2022-10-new-cds.nc", Era5Options::default()).series;
    let first4 = original.between(None, Some(g1.series.end())).unwrap();
    assert_eq!(max_difference(&g1.series, &first4), 0.0);
}

#[test]
fn grib_messages_in_any_order_and_concatenated_files() {
    let bytes = std::fs::read(path("euroc-sample.grib1")).unwrap();
    let dir = scratch("grib-concat");
    // The GRIB2 file appended: twice the fields of each time — refused as duplicates, by name.
    let mut both = bytes.clone();
    both.extend(std::fs::read(path("euroc-sample.grib2")).unwrap());
    let p = dir.join("both.grib");
    std::fs::write(&p, &both).unwrap();
    let e = read_wind_file(&p, Some(&SITE), &Era5Options::default()).unwrap_err().to_string();
    assert!(e.contains("different grids") || e.contains("two GRIB fields"), "{e}");
    // A truncated file names the message and byte.
    let p = dir.join("cut.grib");
    std::fs::write(&p, &bytes[..bytes.len() - 50]).unwrap();
    let e = read_wind_file(&p, Some(&SITE), &Era5Options::default()).unwrap_err().to_string();
    assert!(e.contains("GRIB message 593 at byte"), "{e}");
}

#[test]
fn files_without_t_or_z() {
    let full = read("euroc-2022-10-new-cds.nc", Era5Options::default()).series;
    let wind_only = read("euroc-wind-only.nc", Era5Options::default());
    assert!(wind_only.comments.iter().any(|c| c.starts_with("notice: the file has no temperature")));
    let p = &wind_only.series.instants()[0].profile;
    assert!(p.thermo().is_none());
    assert_eq!(p.u_m_s(), full.instants()[0].profile.u_m_s());
    assert_eq!(p.altitudes_m(), full.instants()[0].profile.altitudes_m());

    let e = read_wind_file(&path("euroc-no-z.nc"), Some(&SITE), &Era5Options::default()).unwrap_err().to_string();
    assert!(e.contains("no geopotential") && e.contains("from the pressure levels"), "{e}");
    // The command line offers the flag and the scenario key.
    let run = stratotether(&["replay", "scenarios/euroc.toml", "--wind", path("euroc-no-z.nc").to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2));
    let text = stderr(&run);
    assert!(
        text.contains("no geopotential")
            && text.contains("hint: pass --altitude-from-pressure or set `[wind] altitude_from_pressure = true`"),
        "{text}"
    );
    let from_pressure = Era5Options { altitude_from_pressure: true, ..Default::default() };
    for (name, notice, bound_m) in [("euroc-no-z.nc", "hypsometric", 125.0), ("euroc-uv-only.nc", "US-1976", 500.0)] {
        let r = read(name, from_pressure);
        assert!(r.comments.iter().any(|c| c.starts_with("notice: altitudes computed") && c.contains(notice)), "{name}");
        // The documented error, measured against geopotential below 30 km.
        let mut worst: f64 = 0.0;
        for (a, b) in r.series.instants().iter().zip(full.instants()) {
            for (k, &h) in b.profile.altitudes_m().iter().enumerate().filter(|(_, h)| **h < 30_000.0) {
                worst = worst.max((a.profile.altitudes_m()[k] - h).abs());
            }
        }
        assert!(worst > 10.0 && worst < bound_m, "{name}: {worst} m");
    }
}

#[test]
fn grib1_and_grib2_ensemble_members_give_the_netcdf_paths_series() {
    // tools/era5_grib_ensemble_fixture.py: ECMWF local definition 1 (GRIB1) and template 4.1
    // (GRIB2) carry each message's member; ecCodes' decoded values as an ensemble NetCDF file.
    use stratotether::io::wind_file::ensemble_members;
    for name in ["euroc-ensemble.grib1", "euroc-ensemble.grib2", "euroc-ensemble-grib-decoded.nc"] {
        assert_eq!(
            ensemble_members(&path(name), Some(&SITE), &Era5Options::default()).unwrap(),
            vec![0, 1, 2],
            "{name}"
        );
        let e = read_wind_file(&path(name), Some(&SITE), &Era5Options::default()).unwrap_err().to_string();
        assert!(e.ends_with("3 ensemble members (`number` 0, 1, 2): choose one"), "{name}: {e}");
        let run = stratotether(&["replay", "scenarios/euroc.toml", "--wind", path(name).to_str().unwrap()]);
        assert_eq!(run.status.code(), Some(2));
        assert!(stderr(&run).contains("hint: choose one with --member N or `[wind] member = N`"), "{}", stderr(&run));
    }
    let original = read("euroc-ensemble.nc", Era5Options { member: Some(1), ..Default::default() }).series;
    for member in 0..3 {
        let options = Era5Options { member: Some(member), ..Default::default() };
        let nc = read("euroc-ensemble-grib-decoded.nc", options);
        let g1 = read("euroc-ensemble.grib1", options);
        let g2 = read("euroc-ensemble.grib2", options);
        assert_eq!(g1.series.len(), 3);
        assert_eq!(max_difference(&g1.series, &nc.series), 0.0, "member {member}");
        assert!(max_difference(&g2.series, &nc.series) < 1e-9, "member {member}");
        if member == 1 {
            // As for the reanalysis sample: the float32 values came from 16-bit GRIB, so packing
            // them again at 16 bits loses nothing.
            assert_eq!(max_difference(&g1.series, &original), 0.0);
        }
    }
    // Each member differs from the others as the NetCDF fixture's do: u + 1 m/s for member 1.
    let m = |k| read("euroc-ensemble.grib1", Era5Options { member: Some(k), ..Default::default() }).series;
    let du = m(1).instants()[0].profile.u_m_s()[5] - m(0).instants()[0].profile.u_m_s()[5];
    assert!((du - 1.0).abs() < 2e-3, "{du}");
    let e = read_wind_file(
        &path("euroc-ensemble.grib1"),
        Some(&SITE),
        &Era5Options { member: Some(7), ..Default::default() },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no ensemble member 7: the file holds members 0, 1, 2"), "{e}");
    // The ensemble replay of the GRIB file is that of its decoded values.
    let spread = |wind: &Path| {
        let dir = scratch("grib-ensemble");
        let mcap = dir.join(format!("{}.mcap", wind.file_name().unwrap().to_string_lossy()));
        let wind = wind.to_str().unwrap();
        let run = stratotether(&[
            "--format",
            "json",
            "replay",
            "scenarios/euroc.toml",
            "--wind",
            wind,
            "--members",
            "all",
            "-o",
            mcap.to_str().unwrap(),
        ]);
        assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
        json(&run)["ensemble"]["spread"].clone()
    };
    assert_eq!(spread(&path("euroc-ensemble.grib1")), spread(&path("euroc-ensemble-grib-decoded.nc")));
}

#[test]
fn one_grid_point_nearest_ensemble_and_cfgrib() {
    let full = read("euroc-2022-10-new-cds.nc", Era5Options::default()).series;
    let one = read("euroc-1x1.nc", Era5Options::default());
    assert!(one
        .comments
        .iter()
        .any(|c| c.contains("the file's only grid point 39.5° N, -8.25° E, 12.8 km from the site")));
    // A site more than half a grid step (0.125°) from the point is outside.
    let far = Era5Site { latitude_deg: 39.3, ..SITE };
    let e = read_wind_file(&path("euroc-1x1.nc"), Some(&far), &Era5Options::default()).unwrap_err().to_string();
    assert!(e.contains("outside the file's grid"), "{e}");
    // --nearest on the full grid takes the same point (39.5 N, -8.25 E is nearest to the site).
    let nearest = read("euroc-2022-10-new-cds.nc", Era5Options { nearest: true, ..Default::default() });
    assert_eq!(max_difference(&one.series, &nearest.series.between(None, Some(one.series.end())).unwrap()), 0.0);
    assert!(max_difference(&one.series, &full.between(None, Some(one.series.end())).unwrap()) > 0.1);

    let e = read_wind_file(&path("euroc-ensemble.nc"), Some(&SITE), &Era5Options::default()).unwrap_err().to_string();
    assert!(e.ends_with("the file holds 3 ensemble members (`number` 0, 1, 2): choose one"), "{e}");
    let m0 = read("euroc-ensemble.nc", Era5Options { member: Some(0), ..Default::default() });
    let m1 = read("euroc-ensemble.nc", Era5Options { member: Some(1), ..Default::default() });
    let cut = full.between(None, Some(m0.series.end())).unwrap();
    assert_eq!(max_difference(&m0.series, &cut), 0.0);
    let du = m1.series.instants()[0].profile.u_m_s()[5] - m0.series.instants()[0].profile.u_m_s()[5];
    assert!((du - 1.0).abs() < 1e-5, "{du}");
    let e =
        read_wind_file(&path("euroc-ensemble.nc"), Some(&SITE), &Era5Options { member: Some(7), ..Default::default() })
            .unwrap_err()
            .to_string();
    assert!(e.ends_with("no ensemble member 7: the file holds members 0, 1, 2"), "{e}");

    let cf = read("euroc-cfgrib.nc", Era5Options::default());
    assert!(cf.info.as_ref().unwrap().layout.starts_with("cfgrib"));
    assert_eq!(max_difference(&cf.series, &full.between(None, Some(cf.series.end())).unwrap()), 0.0);
}

#[test]
fn zip_and_extensionless_files_by_content() {
    let dir = scratch("by-content");
    // A NetCDF file without an extension.
    let bare = dir.join("download");
    std::fs::copy(path("euroc-wind-only.nc"), &bare).unwrap();
    assert_eq!(read_wind_file(&bare, Some(&SITE), &Era5Options::default()).unwrap().series.len(), 3);
    // A stored (uncompressed) zip with a NetCDF member, as the CDS sends.
    let member = b"data_stream-oper_stepType-instant.nc";
    let mut zip = Vec::new();
    zip.extend(b"PK\x03\x04");
    zip.extend([0u8; 22]);
    zip.extend((member.len() as u16).to_le_bytes());
    zip.extend([0u8; 2]);
    zip.extend(member);
    let central = zip.len() as u32;
    zip.extend(b"PK\x01\x02");
    zip.extend([0u8; 20]);
    zip.extend(1234u32.to_le_bytes());
    zip.extend((member.len() as u16).to_le_bytes());
    zip.extend([0u8; 16]);
    zip.extend(member);
    zip.extend(b"PK\x05\x06");
    zip.extend([0u8; 6]);
    zip.extend(1u16.to_le_bytes());
    zip.extend([0u8; 4]);
    zip.extend(central.to_le_bytes());
    zip.extend([0u8; 2]);
    let z = dir.join("download.nc");
    std::fs::write(&z, &zip).unwrap();
    let e = read_wind_file(&z, Some(&SITE), &Era5Options::default()).unwrap_err().to_string();
    assert!(e.ends_with("unzip it and read its only member `data_stream-oper_stepType-instant.nc`"), "{e}");
}

#[test]
fn convert_info_and_replay_at_the_euroc_site() {
    let dir = scratch("euroc");
    for name in ["euroc-2022-10-new-cds.nc", "euroc-2023-10-legacy-cds.nc", "euroc-sample.grib1"] {
        let csv = dir.join(format!("{name}.csv"));
        let f = path(name);
        let run = stratotether(&[
            "wind",
            "convert",
            f.to_str().unwrap(),
            "-o",
            csv.to_str().unwrap(),
            "--scenario",
            "scenarios/euroc.toml",
        ]);
        assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
        let (series, comments) = read_wind_csv_path(&csv).unwrap();
        let direct = read(name, Era5Options::default()).series;
        assert_eq!(max_difference(&series, &direct), 0.0, "{name}");
        assert!(comments.iter().any(|c| c.contains("Copernicus")));
    }
    let info = stratotether(&[
        "--format",
        "json",
        "wind",
        "info",
        path("euroc-sample.grib2").to_str().unwrap(),
        "--scenario",
        "scenarios/euroc.toml",
    ]);
    assert_eq!(info.status.code(), Some(0), "{}", stderr(&info));
    let j = json(&info);
    assert_eq!(j["grid_file"]["format"], "GRIB edition 2");
    assert_eq!(j["grid_file"]["variables"], serde_json::json!(["u", "v", "z", "t"]));
    assert!(j["grid_file"]["cell"].as_str().unwrap().starts_with("bilinear: 39.5° N 351.5° E × 0.085"));
    // Single profile: no "every 0 s".
    let one = dir.join("one.csv");
    let run = stratotether(&[
        "wind",
        "convert",
        path("euroc-1x1.nc").to_str().unwrap(),
        "-o",
        one.to_str().unwrap(),
        "--scenario",
        "scenarios/euroc.toml",
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let replay_json = |wind: &str, mcap: &str| {
        let out = dir.join(mcap);
        let run = stratotether(&[
            "--format",
            "json",
            "replay",
            "scenarios/euroc.toml",
            "--wind",
            wind,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
        json(&run)
    };
    let a = replay_json(path("euroc-sample.grib1").to_str().unwrap(), "g1.mcap");
    let b = replay_json(path("euroc-sample-decoded.nc").to_str().unwrap(), "nc.mcap");
    assert_eq!(a["instants"], b["instants"]);
    assert_eq!(a["summary"]["instants"], 4);
    assert_eq!(a["summary"]["failed"], 0);
    // The scenario's own series: the real new-CDS month, every instant solved.
    let month = replay_json("tests/data/era5/euroc-2022-10-new-cds.nc", "month.mcap");
    assert_eq!(month["summary"]["instants"], 40);
    // Without z, the notice reaches the replay's outputs.
    let out = dir.join("noz.mcap");
    let run = stratotether(&[
        "--format",
        "json",
        "replay",
        "scenarios/euroc.toml",
        "--wind",
        path("euroc-no-z.nc").to_str().unwrap(),
        "--altitude-from-pressure",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let notices = json(&run)["summary"]["notices"].to_string();
    assert!(notices.contains("altitudes computed from the pressure levels"), "{notices}");

    // A scenario asking for profile density on a file without temperature: a clear error.
    let toml = std::fs::read_to_string("scenarios/euroc.toml").unwrap().replace(
        "series = \"../tests/data/era5/euroc-2022-10-new-cds.nc\"",
        &format!("series = \"{}\"\ndensity = \"profile\"", path("euroc-wind-only.nc").display()),
    );
    let scenario = dir.join("profile-density.toml");
    std::fs::write(&scenario, toml.replace("envelope = \"wind/", "envelope = \"../../../scenarios/wind/")).unwrap();
    std::fs::write(
        &scenario,
        std::fs::read_to_string(&scenario)
            .unwrap()
            .replace("envelope = \"../../../scenarios/wind/siziwangqi-2019-07-envelope.csv\"\n", ""),
    )
    .unwrap();
    let run = stratotether(&["replay", scenario.to_str().unwrap(), "-o", dir.join("pd.mcap").to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("`wind.density = \"profile\"` needs temperature_k and pressure_pa"),
        "{}",
        stderr(&run)
    );
}

#[test]
fn a_truncated_netcdf4_file_says_so() {
    let bytes = std::fs::read(path("euroc-2022-10-new-cds.nc")).unwrap();
    let dir = scratch("era5-truncated");
    for fraction in [0.1, 0.5, 0.9, 0.99] {
        let cut = (bytes.len() as f64 * fraction) as usize;
        let file = dir.join(format!("cut-{cut}.nc"));
        std::fs::write(&file, &bytes[..cut]).unwrap();
        let e = read_wind_file(&file, Some(&SITE), &Era5Options::default()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(&format!("cut-{cut}.nc")), "{cut}: {e}");
        assert!(e.contains("truncated"), "{cut}: {e}");
        assert!(e.contains(&format!("holds {} bytes", grouped(cut as f64, 0))), "{cut}: {e}");
        assert!(e.contains("superblock says 370,371 bytes"), "{cut}: {e}");
        assert!(!e.contains("missing variable"), "{cut}: {e}");
    }
}

#[test]
fn hdf5_superblock_end_of_file_address() {
    use stratotether::io::era5::hdf5_end_of_file_bytes;
    let bytes = std::fs::read(path("euroc-2022-10-new-cds.nc")).unwrap();
    assert_eq!(hdf5_end_of_file_bytes(&bytes[..64]), Some(370_371));
    // Behind a 512-byte user block.
    let mut shifted = vec![0u8; 512];
    shifted.extend_from_slice(&bytes[..64]);
    assert_eq!(hdf5_end_of_file_bytes(&shifted), Some(370_371));
    // NetCDF-3 has no superblock; the complete file reads.
    let classic = std::fs::read(path("euroc-2023-10-legacy-cds.nc")).unwrap();
    assert_eq!(hdf5_end_of_file_bytes(&classic[..64]), None);
    assert!(read_wind_file(&path("euroc-2022-10-new-cds.nc"), Some(&SITE), &Era5Options::default()).is_ok());
}

#[test]
fn a_time_beyond_year_9999_names_file_variable_and_value() {
    // The legacy file's `time` (int32 hours since 1900) starts at byte 2316 of its data.
    let mut bytes = std::fs::read(path("euroc-2023-10-legacy-cds.nc")).unwrap();
    assert_eq!(bytes[2316..2320], 1_085_024i32.to_be_bytes());
    let dir = scratch("era5-year");
    let file = dir.join("far-future.nc");
    for hours in [i32::MAX, i32::MIN, 80_000_000, -1] {
        bytes[2316..2320].copy_from_slice(&hours.to_be_bytes());
        std::fs::write(&file, &bytes).unwrap();
        let e = read_wind_file(&file, Some(&SITE), &Era5Options::default()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains("far-future.nc"), "{e}");
        assert!(e.contains(&format!("`time` holds the time value {hours} (`hours since 1900-01-01")), "{e}");
        assert!(e.contains("outside the years 1900…9999"), "{e}");
    }
}

#[test]
fn scenario_wind_keys_read_like_the_flags() {
    // `[wind] member`, `nearest` and `altitude_from_pressure` give what --member, --nearest and
    // --altitude-from-pressure give; a flag adds to the keys, and a negative member is refused.
    let dir = scratch("wind-keys");
    let t1 = std::fs::read_to_string("scenarios/euroc.toml").unwrap();
    let with = |name: &str, keys: &str| {
        let p = dir.join(name);
        std::fs::write(&p, t1.replace("[wind]\n", &format!("[wind]\n{keys}\n"))).unwrap();
        p
    };
    let replay = |scenario: &Path, wind: &str, extra: &[&str]| {
        let mcap = dir.join("x.mcap");
        let mut a = vec!["--format", "json", "replay", scenario.to_str().unwrap(), "--wind", wind];
        a.extend_from_slice(&["-o", mcap.to_str().unwrap()]);
        a.extend_from_slice(extra);
        let run = stratotether(&a);
        assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
        let mut j = json(&run);
        j["summary"]["mcap"] = serde_json::Value::Null;
        j["summary"]["scenario"] = serde_json::Value::Null;
        j
    };
    let ensemble = path("euroc-ensemble.nc");
    let ensemble = ensemble.to_str().unwrap();
    let keyed = with("member.toml", "member = 2\nnearest = true");
    let plain = Path::new("scenarios/euroc.toml");
    assert_eq!(replay(&keyed, ensemble, &[]), replay(plain, ensemble, &["--member", "2", "--nearest"]));
    assert_ne!(replay(&keyed, ensemble, &[]), replay(plain, ensemble, &["--member", "2"]), "nearest is used");
    // --member replaces the scenario's member.
    assert_eq!(replay(&keyed, ensemble, &["--member", "1"]), replay(plain, ensemble, &["--member", "1", "--nearest"]));
    let no_z = path("euroc-no-z.nc");
    let no_z = no_z.to_str().unwrap();
    let from_pressure = with("pressure.toml", "altitude_from_pressure = true");
    assert_eq!(replay(&from_pressure, no_z, &[]), replay(plain, no_z, &["--altitude-from-pressure"]));
    let bad = with("bad.toml", "member = -1");
    let run = stratotether(&["replay", bad.to_str().unwrap(), "--wind", ensemble]);
    assert_eq!(run.status.code(), Some(2));
    assert!(stderr(&run).contains("`wind.member` = -1"), "{}", stderr(&run));
}

/// ecCodes' reading of the local-definition fixtures: (file, member, time) → per level (hPa) the
/// short name's value at 39.5° N, 8.5° W, as `tools/era5_grib_local_definitions_fixture.py`
/// recorded it; and the local definitions each file uses.
type EccodesReading = (HashMap<(String, i64, String), HashMap<(i64, String), f64>>, HashMap<String, Vec<i64>>);

fn eccodes_reading() -> EccodesReading {
    let text = std::fs::read_to_string(path("euroc-ensemble-local-definitions-eccodes.csv")).unwrap();
    let (mut values, mut definitions): EccodesReading = Default::default();
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("file,")) {
        let f: Vec<&str> = line.split(',').collect();
        let (file, definition, member) = (f[0].to_string(), f[1].parse::<i64>().unwrap(), f[2].parse().unwrap());
        let time = format!("{}-{}-{}T{}:{}", &f[3][..4], &f[3][4..6], &f[3][6..8], &f[3][9..11], &f[3][11..13]);
        let level: i64 = f[4].parse().unwrap();
        values
            .entry((file.clone(), member, time))
            .or_default()
            .insert((level, f[5].to_string()), f[6].parse().unwrap());
        let seen = definitions.entry(file).or_default();
        if !seen.contains(&definition) {
            seen.push(definition);
        }
    }
    (values, definitions)
}

#[test]
fn grib1_members_of_every_ecmwf_local_definition_read_as_eccodes_reads_them() {
    // On the first grid point the site's profile is that point's values, unweighted.
    let site = Era5Site { latitude_deg: 39.5, longitude_deg: -8.5, ground_altitude_m: 0.0 };
    let (values, definitions) = eccodes_reading();
    assert_eq!(definitions["euroc-ensemble-local36.grib1"], vec![36]);
    let mut mixed = definitions["euroc-ensemble-localdefs.grib1"].clone();
    mixed.sort();
    assert_eq!(mixed, vec![1, 15, 26, 30, 36]);
    let mut checked = 0;
    for file in ["euroc-ensemble-local36.grib1", "euroc-ensemble-localdefs.grib1"] {
        let error = read_wind_file(&path(file), Some(&site), &Era5Options::default()).unwrap_err().to_string();
        assert!(error.contains("the file holds 3 ensemble members (`number` 0, 1, 2): choose one"), "{error}");
        for member in 0..3 {
            let options = Era5Options { member: Some(member), ..Default::default() };
            let read = read_wind_file(&path(file), Some(&site), &options).unwrap_or_else(|e| panic!("{file}: {e}"));
            let info = read.info.unwrap();
            assert_eq!((info.members, info.member), (vec![0, 1, 2], Some(member)), "{file}");
            assert_eq!(read.series.len(), 2, "{file}");
            for instant in read.series.instants() {
                let time = instant.time.format("%Y-%m-%dT%H:%M").to_string();
                let levels = &values[&(file.to_string(), member, time.clone())];
                let mut hpa: Vec<i64> = levels.keys().map(|(l, _)| *l).collect();
                hpa.sort_unstable_by(|a, b| b.cmp(a));
                hpa.dedup();
                let p = &instant.profile;
                assert_eq!(p.altitudes_m().len(), hpa.len(), "{file} {member} {time}: every level above the ground");
                for (k, level) in hpa.iter().enumerate() {
                    let at = |name: &str| levels[&(*level, name.to_string())];
                    let altitude = stratotether::io::era5::geometric_altitude_m(at("z"));
                    assert!((p.altitudes_m()[k] - altitude).abs() < 1e-9, "{file} {member} {time} {level} hPa");
                    assert!((p.u_m_s()[k] - at("u")).abs() < 1e-9, "{file} {member} {time} {level} hPa: u");
                    assert!((p.v_m_s()[k] - at("v")).abs() < 1e-9, "{file} {member} {time} {level} hPa: v");
                    assert!((p.thermo().unwrap().temperature_k[k] - at("t")).abs() < 1e-9, "{file} {level} hPa: t");
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 2 * 3 * 2 * 8);
    // The members are those the NetCDF ensemble holds: member 1's u is member 0's + 1 m/s there.
    let one = |m: i64| {
        let options = Era5Options { member: Some(m), ..Default::default() };
        read_wind_file(&path("euroc-ensemble-local36.grib1"), Some(&site), &options).unwrap().series
    };
    let (zero, first) = (one(0), one(1));
    let du = first.instants()[0].profile.u_m_s()[3] - zero.instants()[0].profile.u_m_s()[3];
    assert!((du - 1.0).abs() < 1e-2, "member 1 is u + 1 m/s: {du}");
}

#[test]
fn a_grib_file_without_wind_says_so() {
    let site = Era5Site { latitude_deg: 39.5, longitude_deg: -8.5, ground_altitude_m: 0.0 };
    let file = path("euroc-local36-no-wind.grib1");
    let error = read_wind_file(&file, Some(&site), &Era5Options::default()).unwrap_err().to_string();
    assert!(
        error.contains("missing variable `u` (no wind: the file has no `u` fields (ERA5 short name `u`, GRIB parameter 131), it holds t, z"),
        "{error}"
    );
    let out = stratotether(&["replay", "scenarios/euroc.toml", "--wind", file.to_str().unwrap(), "-o", "/dev/null"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no wind: the file has no `u` fields"), "{}", stderr(&out));
}
