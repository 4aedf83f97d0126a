//! The sun's position at a site and time, and whether a balloon aloft sees it (the day
//! and night of the gas temperature).
//!
//! Solar elevation and azimuth by NOAA's solar-calculator equations (the spreadsheet of the NOAA
//! Global Monitoring Laboratory, after Meeus, *Astronomical Algorithms*, 1991, ch. 25 and 28):
//! Julian century T from the UTC time (ΔT neglected: < 0.001°), the sun's geometric mean longitude
//! and anomaly, equation of centre, apparent longitude, corrected obliquity, declination δ, the
//! equation of time, the true solar time at the site's longitude and the hour angle H; then
//! sin(e) = sin φ·sin δ + cos φ·cos δ·cos H. The stated accuracy is about 0.01° for years 1800–2100.
//! Elevations here are geometric (no refraction: a balloon at 20–30 km sees the sun through
//! little air); [`refraction_deg`] gives NOAA's standard refraction for comparison with ground
//! observations.
//!
//! A balloon at altitude h sees the sun down to the dip of its horizon, −acos(R/(R + h)):
//! −4.5° at 20 km, −5.5° at 30 km. [`daylight_fraction`] ramps from 0 to 1 over
//! [`TWILIGHT_BAND_DEG`] centred on that horizon (the sun crosses 2° in about 12 minutes at the
//! paper's site, the order of an envelope's thermal time constant).

use chrono::{DateTime, Timelike, Utc};

/// Mean Earth radius, m (for the horizon dip).
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;
/// Width of the sunrise/sunset ramp of [`daylight_fraction`], degrees of solar elevation.
pub const TWILIGHT_BAND_DEG: f64 = 2.0;

/// A place on the Earth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoPosition {
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
}

/// The sun seen from a site at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunPosition {
    /// Geometric elevation above the horizontal, degrees (negative: below).
    pub elevation_deg: f64,
    /// Azimuth, degrees clockwise from north.
    pub azimuth_deg: f64,
    /// Declination, degrees.
    pub declination_deg: f64,
    /// Equation of time, minutes (apparent minus mean solar time).
    pub equation_of_time_min: f64,
}

/// Julian day of a UTC time.
pub fn julian_day(time: &DateTime<Utc>) -> f64 {
    // Days since the Unix epoch, 1970-01-01T00:00Z = JD 2440587.5.
    time.timestamp_millis() as f64 / 86_400_000.0 + 2_440_587.5
}

/// The sun's position at `time` seen from latitude `latitude_deg` (north) and longitude
/// `longitude_deg` (east), NOAA's equations.
pub fn sun_position(time: &DateTime<Utc>, latitude_deg: f64, longitude_deg: f64) -> SunPosition {
    let t = (julian_day(time) - 2_451_545.0) / 36_525.0;
    let l0 = (280.46646 + t * (36000.76983 + t * 0.000_303_2)).rem_euclid(360.0);
    let m = 357.52911 + t * (35999.05029 - 0.000_153_7 * t);
    let e = 0.016_708_634 - t * (0.000_042_037 + 0.000_000_126_7 * t);
    let mr = m.to_radians();
    let centre = mr.sin() * (1.914_602 - t * (0.004_817 + 0.000_014 * t))
        + (2.0 * mr).sin() * (0.019_993 - 0.000_101 * t)
        + (3.0 * mr).sin() * 0.000_289;
    let true_longitude = l0 + centre;
    let omega = (125.04 - 1934.136 * t).to_radians();
    let apparent_longitude = (true_longitude - 0.005_69 - 0.004_78 * omega.sin()).to_radians();
    let mean_obliquity = 23.0 + (26.0 + (21.448 - t * (46.815 + t * (0.000_59 - t * 0.001_813))) / 60.0) / 60.0;
    let obliquity = (mean_obliquity + 0.002_56 * omega.cos()).to_radians();
    let declination = (obliquity.sin() * apparent_longitude.sin()).asin();
    let y = (obliquity / 2.0).tan().powi(2);
    let l0r = l0.to_radians();
    let equation_of_time_min = 4.0
        * (y * (2.0 * l0r).sin() - 2.0 * e * mr.sin() + 4.0 * e * y * mr.sin() * (2.0 * l0r).cos()
            - 0.5 * y * y * (4.0 * l0r).sin()
            - 1.25 * e * e * (2.0 * mr).sin())
        .to_degrees();
    let minutes = f64::from(time.hour()) * 60.0
        + f64::from(time.minute())
        + (f64::from(time.second()) + f64::from(time.nanosecond()) * 1e-9) / 60.0;
    let true_solar_min = (minutes + equation_of_time_min + 4.0 * longitude_deg).rem_euclid(1440.0);
    let hour_angle = (true_solar_min / 4.0 - 180.0).to_radians();
    let lat = latitude_deg.to_radians();
    let cos_zenith =
        (lat.sin() * declination.sin() + lat.cos() * declination.cos() * hour_angle.cos()).clamp(-1.0, 1.0);
    let zenith = cos_zenith.acos();
    let denominator = lat.cos() * zenith.sin();
    let azimuth_deg = if denominator.abs() < 1e-12 {
        if lat >= declination {
            180.0
        } else {
            0.0
        }
    } else {
        let a = ((lat.sin() * zenith.cos() - declination.sin()) / denominator).clamp(-1.0, 1.0).acos().to_degrees();
        if hour_angle > 0.0 {
            (a + 180.0).rem_euclid(360.0)
        } else {
            (540.0 - a).rem_euclid(360.0)
        }
    };
    SunPosition {
        elevation_deg: 90.0 - zenith.to_degrees(),
        azimuth_deg,
        declination_deg: declination.to_degrees(),
        equation_of_time_min,
    }
}

/// NOAA's standard atmospheric refraction, degrees, at geometric elevation `elevation_deg`
/// (sea-level air; to add to the geometric elevation for a ground observer).
pub fn refraction_deg(elevation_deg: f64) -> f64 {
    let e = elevation_deg;
    let te = e.to_radians().tan();
    let arcsec = if e > 85.0 {
        0.0
    } else if e > 5.0 {
        58.1 / te - 0.07 / te.powi(3) + 0.000_086 / te.powi(5)
    } else if e > -0.575 {
        1735.0 + e * (-518.2 + e * (103.4 + e * (-12.79 + e * 0.711)))
    } else {
        -20.774 / te
    };
    arcsec / 3600.0
}

/// Dip of the horizon seen from `altitude_m` above the sea, degrees (positive; 0 at the surface).
pub fn horizon_dip_deg(altitude_m: f64) -> f64 {
    (EARTH_RADIUS_M / (EARTH_RADIUS_M + altitude_m.max(0.0))).acos().to_degrees()
}

/// How much of the day's heating a balloon at `altitude_m` receives with the sun at geometric
/// elevation `elevation_deg`: 0 with the sun below its horizon, 1 above, a linear ramp over
/// [`TWILIGHT_BAND_DEG`] centred on the horizon's dip.
pub fn daylight_fraction(elevation_deg: f64, altitude_m: f64) -> f64 {
    ((elevation_deg + horizon_dip_deg(altitude_m)) / TWILIGHT_BAND_DEG + 0.5).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use chrono::TimeZone;

    #[test]
    fn julian_day_of_j2000() {
        // J2000.0 = 2000-01-01T12:00 TT ≈ JD 2451545.0 (Meeus ch. 7).
        assert_abs_diff_eq!(
            julian_day(&Utc.with_ymd_and_hms(2000, 1, 1, 12, 0, 0).unwrap()),
            2_451_545.0,
            epsilon = 1e-9
        );
    }

    #[test]
    fn nrel_spa_reference_example() {
        // Reda & Andreas, "Solar Position Algorithm for Solar Radiation Applications", NREL/TP-560-34302
        // (2003, rev. 2008), Table A4.1: 2003-10-17 12:30:30 local time (UTC−7), 39.742476° N,
        // 105.1786° W: declination −9.31434°, topocentric elevation without refraction
        // e0 = 39.872046°, topocentric azimuth 194.34024°.
        let time = Utc.with_ymd_and_hms(2003, 10, 17, 19, 30, 30).unwrap();
        let sun = sun_position(&time, 39.742_476, -105.1786);
        assert_abs_diff_eq!(sun.declination_deg, -9.31434, epsilon = 0.01);
        assert_abs_diff_eq!(sun.elevation_deg, 39.872_046, epsilon = 0.02);
        assert_abs_diff_eq!(sun.azimuth_deg, 194.340_24, epsilon = 0.02);
        // SPA's refraction there was 0.016332° at 820 hPa, 11 °C: NOAA's sea-level value scaled
        // by (820/1010)·(283/284) agrees to 5 % (the two use different refraction fits).
        assert_abs_diff_eq!(
            refraction_deg(sun.elevation_deg) * 820.0 / 1010.0 * 283.0 / 284.0,
            0.016_332,
            epsilon = 0.001
        );
    }

    #[test]
    fn meeus_example_25a_and_28b() {
        // Meeus (1991) example 25.a, 1992-10-13 0h TD: apparent declination −7.78507°; example
        // 28.b, the same instant: equation of time 13 min 42.6 s.
        let time = Utc.with_ymd_and_hms(1992, 10, 12, 23, 59, 1).unwrap(); // ΔT ≈ 59 s
        let sun = sun_position(&time, 0.0, 0.0);
        assert_abs_diff_eq!(sun.declination_deg, -7.785_07, epsilon = 0.005);
        assert_abs_diff_eq!(sun.equation_of_time_min, 13.71, epsilon = 0.05);
    }

    #[test]
    fn declination_at_the_2019_solstice_and_equinox() {
        // USNO, "Earth's Seasons" 2019: March equinox 03-20 21:58 UTC (δ = 0), June solstice
        // 06-21 15:54 UTC (δ = obliquity, 23.437°).
        let equinox = sun_position(&Utc.with_ymd_and_hms(2019, 3, 20, 21, 58, 0).unwrap(), 0.0, 0.0);
        assert_abs_diff_eq!(equinox.declination_deg, 0.0, epsilon = 0.01);
        let solstice = sun_position(&Utc.with_ymd_and_hms(2019, 6, 21, 15, 54, 0).unwrap(), 0.0, 0.0);
        assert_abs_diff_eq!(solstice.declination_deg, 23.437, epsilon = 0.005);
    }

    #[test]
    fn noon_elevation_at_the_paper_site() {
        // At local apparent noon the elevation is 90° − |φ − δ|: find noon at Siziwangqi on
        // 2019-07-15 by the equation of time and check the identity and the azimuth (south).
        let (lat, lon) = (41.78, 111.9);
        let first = sun_position(&Utc.with_ymd_and_hms(2019, 7, 15, 4, 0, 0).unwrap(), lat, lon);
        let noon_min = 720.0 - 4.0 * lon - first.equation_of_time_min;
        let noon = Utc.with_ymd_and_hms(2019, 7, 15, 0, 0, 0).unwrap()
            + chrono::Duration::milliseconds((noon_min * 60_000.0) as i64);
        let sun = sun_position(&noon, lat, lon);
        assert_abs_diff_eq!(sun.elevation_deg, 90.0 - (lat - sun.declination_deg).abs(), epsilon = 0.01);
        assert_abs_diff_eq!(sun.azimuth_deg, 180.0, epsilon = 0.5);
        // Midnight, twelve hours on: the sun is as far below the horizon, −(90° − |φ + δ|)... to
        // within the day's change of declination.
        let midnight = sun_position(&(noon + chrono::Duration::hours(12)), lat, lon);
        assert_abs_diff_eq!(midnight.elevation_deg, -(90.0 - lat - midnight.declination_deg), epsilon = 0.1);
    }

    #[test]
    fn daylight_fraction_follows_the_balloon_horizon() {
        // Small-angle dip √(2h/R): 5.560° at 30 km, 4.540° at 20 km.
        assert_abs_diff_eq!(horizon_dip_deg(30_000.0), 5.560, epsilon = 0.015);
        assert_abs_diff_eq!(horizon_dip_deg(20_000.0), 4.540, epsilon = 0.01);
        assert_eq!(daylight_fraction(10.0, 30_000.0), 1.0);
        assert_eq!(daylight_fraction(-10.0, 30_000.0), 0.0);
        // The sun on the balloon's horizon: half way.
        assert_abs_diff_eq!(daylight_fraction(-horizon_dip_deg(30_000.0), 30_000.0), 0.5, epsilon = 1e-12);
        // Still lit at −5° from 30 km, already dark at −5° from 20 km... up to the ramp.
        assert!(daylight_fraction(-5.0, 30_000.0) > daylight_fraction(-5.0, 20_000.0));
    }
}
