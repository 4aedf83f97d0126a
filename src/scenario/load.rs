//! Turning a scenario file into validated domain values.
//!
//! A scenario describes a site, its wind, a tether and either a fixed system in flight
//! (`[mission]`, `[top_balloon]`, optionally `[middle_balloon]`) or the inputs of the design
//! method (`[design]`), or both. Every number is checked here, and an error names the file, the
//! key and the value; paths inside the file are relative to the file.

use super::schema::{BalloonGasKeys, ScenarioFile, SiteSection, TetherSection, TopBalloonSection};
use crate::design::method::DesignSpec;
use crate::physics::atmosphere::{standard_air, STANDARD_GRAVITY_M_S2};
use crate::physics::balloon::{envelope_mass_kg, Balloon};
use crate::physics::environment::DensitySource;
use crate::physics::equilibrium::{MiddleBalloon, SolverSettings, TetherSystem};
use crate::physics::gas::{GasKind, GasModel, Superheat, DEFAULT_MAX_SUPERPRESSURE_PA};
use crate::physics::solar::GeoPosition;
use crate::physics::tether::Tether;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A scenario file that cannot be used.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{path}: cannot read: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The system error.
        error: std::io::Error,
    },
    /// The TOML does not parse or has unknown or missing keys.
    #[error("{path}: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line, column and key.
        message: String,
    },
    /// A key with a value out of range.
    #[error("{path}: `{key}` = {value} is not valid: {expected}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The key, `section.name`.
        key: String,
        /// The value given.
        value: f64,
        /// What is expected.
        expected: String,
    },
    /// A section needed by the command is missing.
    #[error("{path}: {message}")]
    Missing {
        /// The file.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
}

/// The launch site.
#[derive(Debug, Clone, PartialEq)]
pub struct Site {
    /// Site name.
    pub name: Option<String>,
    /// Winch altitude above mean sea level, m.
    pub ground_altitude_m: f64,
    /// Latitude, degrees north.
    pub latitude_deg: Option<f64>,
    /// Longitude, degrees east.
    pub longitude_deg: Option<f64>,
}

/// How a gridded wind file (ERA5 NetCDF or GRIB) is read at the site (`[wind]`); the command
/// line's flags add to it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WindReading {
    /// The nearest grid point instead of bilinear interpolation.
    pub nearest: bool,
    /// Without geopotential, altitudes from the pressure levels.
    pub altitude_from_pressure: bool,
    /// The ensemble member to read.
    pub member: Option<i64>,
}

/// A fixed system in flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// Altitude the winch holds the top balloon at, m.
    pub target_altitude_m: f64,
    /// K_SF the system was designed for.
    pub design_safety_factor: Option<f64>,
    /// The system with its balloons filled as stated.
    pub system: TetherSystem,
    /// Helium leak of the top balloon, kg/day.
    pub top_leak_kg_per_day: f64,
    /// Helium leak of the middle balloon, kg/day.
    pub middle_leak_kg_per_day: f64,
    /// Gas superheat of the top balloon by day and night.
    pub top_superheat: Superheat,
    /// Gas superheat of the middle balloon by day and night.
    pub middle_superheat: Superheat,
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The file it came from (for messages and relative paths).
    pub path: PathBuf,
    /// The TOML text it was read from (recorded in the provenance of every log; a scenario
    /// travels to other processes as this text).
    pub source_toml: String,
    /// Short name.
    pub name: String,
    /// Description.
    pub description: Option<String>,
    /// The site.
    pub site: Site,
    /// Envelope CSV, resolved against the scenario's folder.
    pub envelope_path: Option<PathBuf>,
    /// Wind series file, resolved against the scenario's folder.
    pub series_path: Option<PathBuf>,
    /// Density source.
    pub density: DensitySource,
    /// How a gridded wind file is read.
    pub wind_reading: WindReading,
    /// The tether.
    pub tether: Tether,
    /// Balloon drag coefficient C_bd.
    pub drag_coefficient: f64,
    /// Balloon lift coefficient C_bl.
    pub lift_coefficient: f64,
    /// Solver settings.
    pub solver: SolverSettings,
    /// The fixed system, if the file has one.
    pub flight: Option<Flight>,
    /// The design inputs, if the file has them.
    pub design: Option<DesignSpec>,
    /// θ(h_gnd) defining max K_SF, degrees.
    pub max_ksf_ground_angle_deg: f64,
    /// What the replay flags on `/events` (`[events]`).
    pub events: crate::mission::events::EventThresholds,
    /// Payout limits and launch wind limits (`[launch]`).
    pub launch: super::launch::LaunchConfig,
}

struct Checker<'a> {
    path: &'a Path,
}

impl Checker<'_> {
    fn check(&self, key: &str, value: f64, expected: &str, ok: impl Fn(f64) -> bool) -> Result<f64, ScenarioError> {
        if value.is_finite() && ok(value) {
            Ok(value)
        } else {
            Err(ScenarioError::Invalid {
                path: self.path.to_path_buf(),
                key: key.to_string(),
                value,
                expected: expected.to_string(),
            })
        }
    }

    fn positive(&self, key: &str, value: f64) -> Result<f64, ScenarioError> {
        self.check(key, value, "must be a finite number > 0", |v| v > 0.0)
    }

    fn non_negative(&self, key: &str, value: f64) -> Result<f64, ScenarioError> {
        self.check(key, value, "must be a finite number >= 0", |v| v >= 0.0)
    }

    fn altitude(&self, key: &str, value: f64) -> Result<f64, ScenarioError> {
        self.check(key, value, "must be a finite altitude between -500 m and 80,000 m", |v| {
            (-500.0..=80_000.0).contains(&v)
        })
    }

    fn above_ground(&self, key: &str, value: f64, ground_m: f64) -> Result<f64, ScenarioError> {
        let expected = format!("must be above the ground altitude {ground_m} m and below 80,000 m");
        self.check(key, value, &expected, |v| v > ground_m && v <= 80_000.0)
    }
}

impl Scenario {
    /// Reads and validates the scenario file at `path`.
    ///
    /// # Example
    /// ```
    /// let t1 = stratotether::scenario::load::Scenario::load("scenarios/t1.toml".as_ref())?;
    /// assert_eq!(t1.name, "T1");
    /// assert_eq!(t1.require_flight()?.target_altitude_m, 30_000.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text =
            std::fs::read_to_string(path).map_err(|error| ScenarioError::Io { path: path.to_path_buf(), error })?;
        Self::from_toml(&text, path)
    }

    /// Validates scenario `text`, read from `path` (used for messages and relative paths).
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
            path: path.to_path_buf(),
            message: shorten_lines(e.to_string().trim_end()),
        })?;
        let c = Checker { path };
        let ground_m = c.altitude("site.ground_altitude_m", file.site.ground_altitude_m)?;
        if let Some(lat) = file.site.latitude_deg {
            c.check("site.latitude_deg", lat, "must be within [-90, 90]", |v| (-90.0..=90.0).contains(&v))?;
        }
        if let Some(lon) = file.site.longitude_deg {
            c.check("site.longitude_deg", lon, "must be within [-180, 360]", |v| (-180.0..=360.0).contains(&v))?;
        }
        let mut tether = tether(&c, &file.tether)?;
        if let Some(ea) = file.tether.axial_stiffness_n {
            tether.axial_stiffness_n = c.positive("tether.axial_stiffness_n", ea)?;
        }
        let cbd =
            c.non_negative("aerodynamics.balloon_drag_coefficient", file.aerodynamics.balloon_drag_coefficient)?;
        let cbl = c.check(
            "aerodynamics.balloon_lift_coefficient",
            file.aerodynamics.balloon_lift_coefficient,
            "must be finite",
            |_| true,
        )?;
        let mut solver = SolverSettings::default();
        if let Some(r) = file.solver.relative_tolerance {
            solver.relative_tolerance =
                c.check("solver.relative_tolerance", r, "must be in [1e-14, 1e-3]", |v| (1e-14..=1e-3).contains(&v))?;
        }
        if let Some(a) = file.solver.absolute_tolerance {
            solver.absolute_tolerance =
                c.check("solver.absolute_tolerance", a, "must be in [1e-12, 1]", |v| (1e-12..=1.0).contains(&v))?;
        }
        solver.elastic_tether = file.tether.elastic;

        let flight = match (&file.mission, &file.top_balloon) {
            (Some(mission), Some(top)) => {
                let target_m = c.above_ground("mission.target_altitude_m", mission.target_altitude_m, ground_m)?;
                let design_safety_factor =
                    mission.design_safety_factor.map(|k| c.positive("mission.design_safety_factor", k)).transpose()?;
                let mut top_balloon = top_balloon(&c, top, target_m, ground_m, cbd, cbl)?;
                let (top_model, top_superheat) = gas_model(&c, "top_balloon", &top.gas_keys(), &file.site)?;
                top_balloon.gas = top_model;
                let (middle, middle_leak, middle_superheat) = match &file.middle_balloon {
                    Some(m) => {
                        let volume = c.positive("middle_balloon.volume_m3", m.volume_m3)?;
                        let mass = match m.envelope_mass_kg {
                            Some(v) => c.non_negative("middle_balloon.envelope_mass_kg", v)?,
                            None => envelope_mass_kg(volume),
                        };
                        let fill_m = c.above_ground("middle_balloon.fill_altitude_m", m.fill_altitude_m, ground_m)?;
                        let l12 =
                            c.positive("middle_balloon.tether_length_below_top_m", m.tether_length_below_top_m)?;
                        // L₁₂ beyond the longest tether the solver pays out puts the middle
                        // balloon nowhere on the tether.
                        let longest_m = solver.max_tether_length_m;
                        c.check(
                            "middle_balloon.tether_length_below_top_m",
                            l12,
                            &format!(
                                "must be shorter than the longest tether (solver limit {} m)",
                                crate::numerics::text::grouped(longest_m, 0)
                            ),
                            |v| v < longest_m,
                        )?;
                        let leak = leak_rate(&c, "middle_balloon", volume, &m.gas_keys())?;
                        let mut balloon = Balloon::filled(volume, mass, 0.0, &standard_air(fill_m), cbd, cbl);
                        let (model, superheat) = gas_model(&c, "middle_balloon", &m.gas_keys(), &file.site)?;
                        balloon.gas = model;
                        (Some(MiddleBalloon { balloon, tether_length_below_top_m: l12 }), leak, superheat)
                    }
                    None => (None, 0.0, Superheat::default()),
                };
                let top_leak = leak_rate(&c, "top_balloon", top.volume_m3, &top.gas_keys())?;
                Some(Flight {
                    target_altitude_m: target_m,
                    design_safety_factor,
                    system: TetherSystem { top: top_balloon, middle, tether },
                    top_leak_kg_per_day: top_leak,
                    middle_leak_kg_per_day: middle_leak,
                    top_superheat,
                    middle_superheat,
                })
            }
            (None, None) if file.middle_balloon.is_none() => None,
            _ => {
                return Err(ScenarioError::Missing {
                    path: path.to_path_buf(),
                    message: "a flight system needs both [mission] and [top_balloon] ([middle_balloon] is optional)"
                        .into(),
                })
            }
        };

        let mut max_ksf_ground_angle_deg = 10.0;
        let design = match &file.design {
            Some(d) => {
                let target_m = c.above_ground("design.target_altitude_m", d.target_altitude_m, ground_m)?;
                let middle = match d.middle_altitude_m {
                    Some(h) => {
                        let expected = format!(
                            "must lie between the ground ({ground_m} m) and the target altitude ({target_m} m)"
                        );
                        Some(c.check("design.middle_altitude_m", h, &expected, |v| v > ground_m && v < target_m)?)
                    }
                    None => None,
                };
                max_ksf_ground_angle_deg = c.check(
                    "design.max_ksf_ground_angle_deg",
                    d.max_ksf_ground_angle_deg,
                    "must be in (0, 90)",
                    |v| v > 0.0 && v < 90.0,
                )?;
                Some(DesignSpec {
                    target_altitude_m: target_m,
                    middle_altitude_m: middle,
                    ground_altitude_m: ground_m,
                    payload_mass_kg: c.non_negative("design.payload_mass_kg", d.payload_mass_kg)?,
                    safety_factor: c.positive("design.safety_factor", d.safety_factor)?,
                    tether,
                    drag_coefficient: cbd,
                    lift_coefficient: cbl,
                })
            }
            None => None,
        };
        if flight.is_none() && design.is_none() {
            return Err(ScenarioError::Missing {
                path: path.to_path_buf(),
                message: "the scenario has neither a flight system ([mission] + [top_balloon]) nor a [design] section"
                    .into(),
            });
        }

        let events = super::events::event_thresholds(
            file.events.as_ref(),
            flight.as_ref().and_then(|f| f.design_safety_factor),
            path,
        )?;
        let launch = super::launch::LaunchConfig::from_section(file.launch.as_ref(), path)?;
        if let Some(member) = file.wind.member {
            c.check("wind.member", member as f64, "must be an ensemble member number >= 0", |m| m >= 0.0)?;
        }
        let wind_reading = WindReading {
            nearest: file.wind.nearest,
            altitude_from_pressure: file.wind.altitude_from_pressure,
            member: file.wind.member,
        };
        let base = path.parent().unwrap_or(Path::new(""));
        Ok(Self {
            path: path.to_path_buf(),
            source_toml: text.to_string(),
            name: file.name,
            description: file.description,
            site: Site {
                name: file.site.name,
                ground_altitude_m: ground_m,
                latitude_deg: file.site.latitude_deg,
                longitude_deg: file.site.longitude_deg,
            },
            envelope_path: file.wind.envelope.map(|p| base.join(p)),
            series_path: file.wind.series.map(|p| base.join(p)),
            density: file.wind.density,
            wind_reading,
            tether,
            drag_coefficient: cbd,
            lift_coefficient: cbl,
            solver,
            flight,
            design,
            max_ksf_ground_angle_deg,
            events,
            launch,
        })
    }

    /// The scenario with each of `overrides` set — a dotted key (`mission.target_altitude_m`,
    /// `top_balloon.volume_m3`) and its value as TOML text (`29000.0`, `"zero-pressure"`, `true`) —
    /// and validated as a file with those values would be (same messages, same path).
    ///
    /// # Example
    /// ```
    /// let t1 = stratotether::scenario::load::Scenario::load("scenarios/t1.toml".as_ref())?;
    /// let lower = t1.with_overrides(&[("mission.target_altitude_m".into(), "29000.0".into())])?;
    /// assert_eq!(lower.require_flight()?.target_altitude_m, 29_000.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_overrides(&self, overrides: &[(String, String)]) -> Result<Self, ScenarioError> {
        let syntax = |message: String| ScenarioError::Syntax { path: self.path.clone(), message };
        let mut table: toml::Table = toml::from_str(&self.source_toml).map_err(|e| syntax(e.to_string()))?;
        for (key, literal) in overrides {
            let value = toml::from_str::<toml::Table>(&format!("value = {literal}"))
                .ok()
                .and_then(|mut t| t.remove("value"))
                .ok_or_else(|| syntax(format!("override `{key}`: `{literal}` is not a TOML value")))?;
            let mut parts: Vec<&str> = key.split('.').collect();
            let last =
                parts.pop().filter(|k| !k.is_empty()).ok_or_else(|| syntax(format!("override `{key}`: empty key")))?;
            let mut at = &mut table;
            for part in parts {
                let entry = at.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
                at = entry
                    .as_table_mut()
                    .ok_or_else(|| syntax(format!("override `{key}`: `{part}` is not a section")))?;
            }
            at.insert(last.to_string(), value);
        }
        let text = toml::to_string(&table).map_err(|e| syntax(e.to_string()))?;
        Self::from_toml(&text, &self.path)
    }

    /// The flight system, or an error naming what the file lacks.
    pub fn require_flight(&self) -> Result<&Flight, ScenarioError> {
        self.flight.as_ref().ok_or_else(|| ScenarioError::Missing {
            path: self.path.clone(),
            message: "this command needs a flight system: add [mission] and [top_balloon]".into(),
        })
    }

    /// The flight system as a mission (with the site's winch altitude), or an error naming what
    /// the file lacks.
    pub fn mission(&self) -> Result<crate::mission::flight::Mission, ScenarioError> {
        let flight = self.require_flight()?;
        Ok(crate::mission::flight::Mission {
            system: flight.system,
            target_altitude_m: flight.target_altitude_m,
            ground_altitude_m: self.site.ground_altitude_m,
            top_leak_kg_per_day: flight.top_leak_kg_per_day,
            middle_leak_kg_per_day: flight.middle_leak_kg_per_day,
            top_superheat: flight.top_superheat,
            middle_superheat: flight.middle_superheat,
            site: match (self.site.latitude_deg, self.site.longitude_deg) {
                (Some(latitude_deg), Some(longitude_deg)) => Some(GeoPosition { latitude_deg, longitude_deg }),
                _ => None,
            },
        })
    }

    /// The site as the ERA5 reader needs it, if the scenario gives latitude and longitude.
    pub fn era5_site(&self) -> Option<crate::io::era5::Era5Site> {
        Some(crate::io::era5::Era5Site {
            latitude_deg: self.site.latitude_deg?,
            longitude_deg: self.site.longitude_deg?,
            ground_altitude_m: self.site.ground_altitude_m,
        })
    }

    /// The design inputs, or an error naming what the file lacks.
    pub fn require_design(&self) -> Result<&DesignSpec, ScenarioError> {
        self.design.as_ref().ok_or_else(|| ScenarioError::Missing {
            path: self.path.clone(),
            message: "this command needs a [design] section".into(),
        })
    }
}

/// The leak rate, kg/day, given directly or as L/(m²·day) through the envelope area at a stated
/// helium density (docs/model.md §3).
fn leak_rate(c: &Checker<'_>, section: &str, volume_m3: f64, keys: &BalloonGasKeys) -> Result<f64, ScenarioError> {
    let key = |name: &str| format!("{section}.{name}");
    match (keys.helium_leak_kg_per_day, keys.helium_leak_l_per_m2_day, keys.leak_helium_density_kg_m3) {
        (Some(rate), None, None) => c.non_negative(&key("helium_leak_kg_per_day"), rate),
        (None, None, None) => Ok(0.0),
        (None, Some(litres), Some(density)) => {
            let litres = c.non_negative(&key("helium_leak_l_per_m2_day"), litres)?;
            let density = c.positive(&key("leak_helium_density_kg_m3"), density)?;
            Ok(crate::physics::balloon::leak_rate_kg_per_day(litres, volume_m3, density))
        }
        _ => Err(ScenarioError::Missing {
            path: c.path.to_path_buf(),
            message: format!(
                "[{section}] gives the helium leak either as helium_leak_kg_per_day, or as helium_leak_l_per_m2_day with leak_helium_density_kg_m3"
            ),
        }),
    }
}

fn tether(c: &Checker<'_>, t: &TetherSection) -> Result<Tether, ScenarioError> {
    let diameter_mm = c.positive("tether.diameter_mm", t.diameter_mm)?;
    let cn = c.non_negative("tether.normal_drag_coefficient", t.normal_drag_coefficient)?;
    match (t.linear_density_g_per_m, t.breaking_force_kgf) {
        (Some(g), Some(kgf)) => Ok(Tether {
            diameter_m: diameter_mm * 1e-3,
            linear_density_kg_m: c.positive("tether.linear_density_g_per_m", g)? * 1e-3,
            breaking_force_n: c.positive("tether.breaking_force_kgf", kgf)? * STANDARD_GRAVITY_M_S2,
            normal_drag_coefficient: cn,
            axial_stiffness_n: crate::physics::tether::dm20_axial_stiffness_n(g * 1e-3),
        }),
        (None, None) => Tether::from_catalogue(diameter_mm, cn).map_err(|e| ScenarioError::Invalid {
            path: c.path.to_path_buf(),
            key: "tether.diameter_mm".into(),
            value: diameter_mm,
            expected: format!("{e}, or give both linear_density_g_per_m and breaking_force_kgf"),
        }),
        _ => Err(ScenarioError::Missing {
            path: c.path.to_path_buf(),
            message: "[tether] needs both linear_density_g_per_m and breaking_force_kgf, or neither (catalogue)".into(),
        }),
    }
}

/// The top balloon, filled just full at its fill altitude in the standard atmosphere (as is the
/// middle balloon; docs/model.md §10).
fn top_balloon(
    c: &Checker<'_>,
    top: &TopBalloonSection,
    target_m: f64,
    ground_m: f64,
    cbd: f64,
    cbl: f64,
) -> Result<Balloon, ScenarioError> {
    let volume = c.positive("top_balloon.volume_m3", top.volume_m3)?;
    let mass = match top.envelope_mass_kg {
        Some(v) => c.non_negative("top_balloon.envelope_mass_kg", v)?,
        None => envelope_mass_kg(volume),
    };
    let payload = c.non_negative("top_balloon.payload_mass_kg", top.payload_mass_kg)?;
    let fill_m = match top.fill_altitude_m {
        Some(h) => c.above_ground("top_balloon.fill_altitude_m", h, ground_m)?,
        None => target_m,
    };
    Ok(Balloon::filled(volume, mass, payload, &standard_air(fill_m), cbd, cbl))
}

/// The gas model and superheat of `[section]`: the rating only for superpressure, superheat
/// within ±100 K and only with the site's latitude and longitude (the sun needs them).
fn gas_model(
    c: &Checker<'_>,
    section: &str,
    keys: &BalloonGasKeys,
    site: &SiteSection,
) -> Result<(GasModel, Superheat), ScenarioError> {
    let model = match (keys.gas, keys.max_superpressure_pa) {
        (GasKind::Superpressure, rating) => GasModel::Superpressure {
            max_superpressure_pa: match rating {
                Some(r) => c.positive(&format!("{section}.max_superpressure_pa"), r)?,
                None => DEFAULT_MAX_SUPERPRESSURE_PA,
            },
        },
        (GasKind::ZeroPressure, None) => GasModel::ZeroPressure,
        (GasKind::ZeroPressure, Some(r)) => {
            return Err(ScenarioError::Invalid {
                path: c.path.to_path_buf(),
                key: format!("{section}.max_superpressure_pa"),
                value: r,
                expected: "only with gas = \"superpressure\" (a zero-pressure envelope holds no overpressure)".into(),
            })
        }
    };
    let mut superheat = Superheat::default();
    for (key, value, slot) in [
        ("superheat_day_k", keys.superheat_day_k, &mut superheat.day_k),
        ("superheat_night_k", keys.superheat_night_k, &mut superheat.night_k),
    ] {
        if let Some(v) = value {
            let key = format!("{section}.{key}");
            *slot = c.check(&key, v, "must be within [-100, 100] K", |v| (-100.0..=100.0).contains(&v))?;
            if v != 0.0 && (site.latitude_deg.is_none() || site.longitude_deg.is_none()) {
                return Err(ScenarioError::Missing {
                    path: c.path.to_path_buf(),
                    message: format!("{key} follows the sun: [site] needs latitude_deg and longitude_deg"),
                });
            }
        }
    }
    Ok((model, superheat))
}

/// `text` with every line cut to 160 characters, so that an error on a huge line (a 200 MB
/// one-line file) does not echo the line.
fn shorten_lines(text: &str) -> String {
    const LIMIT: usize = 160;
    text.lines()
        .map(|line| match line.char_indices().nth(LIMIT) {
            Some((cut, _)) => format!("{} … ({} more characters)", &line[..cut], line[cut..].chars().count()),
            None => line.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    const T1: &str = r#"
name = "T1"
[site]
ground_altitude_m = 1440.0
[wind]
envelope = "wind/e.csv"
[tether]
diameter_mm = 12
[mission]
target_altitude_m = 30000.0
[top_balloon]
volume_m3 = 452062.0
envelope_mass_kg = 1695.0
payload_mass_kg = 500.0
[middle_balloon]
volume_m3 = 14147.0
tether_length_below_top_m = 10174.0
fill_altitude_m = 20000.0
"#;

    fn load(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(text, Path::new("scenarios/x.toml"))
    }

    #[test]
    fn reads_a_flight_scenario_with_defaults() {
        let s = load(T1).unwrap();
        assert_eq!(s.envelope_path, Some(PathBuf::from("scenarios/wind/e.csv")));
        assert_eq!(s.drag_coefficient, 0.53);
        let f = s.flight.unwrap();
        assert_eq!(f.system.tether.normal_drag_coefficient, 1.17);
        let middle = f.system.middle.unwrap();
        assert!((middle.balloon.envelope_mass_kg - 172.8).abs() < 0.1, "shape-law mass by default");
        assert!(s.design.is_none());
    }

    #[test]
    fn leak_rates_in_litres_per_square_metre_and_day() {
        let litres = T1.replace(
            "fill_altitude_m = 20000.0",
            "fill_altitude_m = 20000.0\nhelium_leak_l_per_m2_day = 5.0\nleak_helium_density_kg_m3 = 0.00333",
        );
        let f = load(&litres).unwrap().flight.unwrap();
        assert!((f.middle_leak_kg_per_day - 0.046).abs() < 0.001, "{}", f.middle_leak_kg_per_day);
        assert_eq!(f.top_leak_kg_per_day, 0.0);
        let both = litres.replace("helium_leak_l_per_m2_day", "helium_leak_kg_per_day = 0.1\nhelium_leak_l_per_m2_day");
        assert!(load(&both)
            .unwrap_err()
            .to_string()
            .contains("either as helium_leak_kg_per_day, or as helium_leak_l_per_m2_day"));
        let no_density =
            T1.replace("fill_altitude_m = 20000.0", "fill_altitude_m = 20000.0\nhelium_leak_l_per_m2_day = 5.0");
        assert!(load(&no_density).is_err());
    }

    #[test]
    fn errors_name_the_file_and_key() {
        let e = load(&T1.replace("volume_m3 = 14147.0", "volume_m3 = -1.0")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "scenarios/x.toml: `middle_balloon.volume_m3` = -1 is not valid: must be a finite number > 0"
        );
        let e = load(&T1.replace("diameter_mm = 12", "diameter_mm = 11")).unwrap_err();
        assert!(
            e.to_string().starts_with("scenarios/x.toml: `tether.diameter_mm` = 11 is not valid: no DM20 cable"),
            "{e}"
        );
        let e = load(&T1.replace("payload_mass_kg", "payload_kg")).unwrap_err();
        assert!(e.to_string().contains("unknown field `payload_kg`"), "{e}");
        assert!(e.to_string().contains("line 14"), "{e}");
        // A misspelt key among the leak and gas keys both balloon sections share is named too.
        let e = load(&T1.replace("[middle_balloon]", "[middle_balloon]\nhelium_leak_kg_per_dy = 0.1")).unwrap_err();
        assert!(e.to_string().contains("unknown field `helium_leak_kg_per_dy`"), "{e}");
        let e = load(&T1.replace("[top_balloon]", "[top_balloon]\nsuperheat_dy_k = 1.0")).unwrap_err();
        assert!(e.to_string().contains("unknown field `superheat_dy_k`"), "{e}");
        let e = load(&T1.replace("target_altitude_m = 30000.0", "target_altitude_m = 1000.0")).unwrap_err();
        assert!(
            e.to_string()
                .contains("`mission.target_altitude_m` = 1000 is not valid: must be above the ground altitude 1440 m"),
            "{e}"
        );
        let e = load(&T1.replace("target_altitude_m = 30000.0", "target_altitude_m = nan")).unwrap_err();
        assert!(e.to_string().contains("`mission.target_altitude_m` = NaN"), "{e}");
        let e = load(&T1.replace("[mission]\ntarget_altitude_m = 30000.0", "")).unwrap_err();
        assert!(e.to_string().contains("needs both [mission] and [top_balloon]"), "{e}");
    }

    #[test]
    fn a_syntax_error_on_a_huge_line_does_not_echo_it() {
        let text = format!("name = \"T1\"\ndescription = {}", "x".repeat(100_000));
        let message = Scenario::from_toml(&text, Path::new("big.toml")).unwrap_err().to_string();
        assert!(message.starts_with("big.toml"), "{message}");
        assert!(message.len() < 2_000, "{} characters", message.len());
        assert!(message.contains("more characters"), "{message}");
    }
}
