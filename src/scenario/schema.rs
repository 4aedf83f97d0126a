//! The TOML layout of a scenario file, as written by users: every key carries its unit, unknown
//! keys are rejected, defaults are documented here and in `scenarios/README.md`.

use crate::physics::environment::DensitySource;
use serde::Deserialize;
use std::path::PathBuf;

/// A whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Short name shown in outputs.
    pub name: String,
    /// One line describing the scenario.
    #[serde(default)]
    pub description: Option<String>,
    /// The launch site.
    pub site: SiteSection,
    /// Where the wind comes from.
    pub wind: WindSection,
    /// The tether.
    pub tether: TetherSection,
    /// Aerodynamic coefficients of the balloons.
    #[serde(default)]
    pub aerodynamics: AerodynamicsSection,
    /// Integrator settings.
    #[serde(default)]
    pub solver: SolverSection,
    /// A fixed system in flight: the mission.
    #[serde(default)]
    pub mission: Option<MissionSection>,
    /// A fixed system in flight: the top balloon.
    #[serde(default)]
    pub top_balloon: Option<TopBalloonSection>,
    /// A fixed system in flight: the middle balloon (absent for a single balloon).
    #[serde(default)]
    pub middle_balloon: Option<MiddleBalloonSection>,
    /// Inputs of the design method.
    #[serde(default)]
    pub design: Option<DesignSection>,
    /// Thresholds of the replay's operator events (`/events`).
    #[serde(default)]
    pub events: Option<super::events::EventsSection>,
    /// Payout limits of the dynamic lift-off and the launch screen's wind limits.
    #[serde(default)]
    pub launch: Option<super::launch::LaunchSection>,
}

/// `[site]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteSection {
    /// Site name.
    #[serde(default)]
    pub name: Option<String>,
    /// Altitude of the winch above mean sea level, m.
    pub ground_altitude_m: f64,
    /// Latitude, degrees north.
    #[serde(default)]
    pub latitude_deg: Option<f64>,
    /// Longitude, degrees east.
    #[serde(default)]
    pub longitude_deg: Option<f64>,
}

/// `[wind]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSection {
    /// Envelope CSV, relative to the scenario file.
    #[serde(default)]
    pub envelope: Option<PathBuf>,
    /// Wind time series (CSV, or ERA5 NetCDF read at the site), relative to the scenario file.
    #[serde(default)]
    pub series: Option<PathBuf>,
    /// Density source: `standard` (default) or `profile`.
    #[serde(default)]
    pub density: DensitySource,
    /// Gridded files: the nearest grid point instead of bilinear interpolation (default false).
    #[serde(default)]
    pub nearest: bool,
    /// Gridded files without geopotential: altitudes from the pressure levels (default false).
    #[serde(default)]
    pub altitude_from_pressure: bool,
    /// Ensemble files: the member (`number`) to read (default: none; a file with several
    /// members then needs one).
    #[serde(default)]
    pub member: Option<i64>,
}

/// `[tether]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TetherSection {
    /// Diameter, mm; a Table 1 size unless both overrides below are given.
    pub diameter_mm: f64,
    /// Normal drag coefficient C_n (default 1.17).
    #[serde(default = "default_cn")]
    pub normal_drag_coefficient: f64,
    /// Linear density override, g/m.
    #[serde(default)]
    pub linear_density_g_per_m: Option<f64>,
    /// Breaking force override, kgf.
    #[serde(default)]
    pub breaking_force_kgf: Option<f64>,
    /// Axial stiffness EA, N (default: the DM20 braid estimate, 60 GPa over the fibre
    /// cross-section λ/970 kg/m³, 5.57 MN for 12 mm; see `physics::tether`).
    #[serde(default)]
    pub axial_stiffness_n: Option<f64>,
    /// The static solve stretches the tether by |T|/EA (default false: the paper's inextensible
    /// tether). The dynamic model is always elastic.
    #[serde(default)]
    pub elastic: bool,
}

fn default_cn() -> f64 {
    crate::physics::tether::DEFAULT_NORMAL_DRAG_COEFFICIENT
}

/// `[aerodynamics]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AerodynamicsSection {
    /// Balloon drag coefficient C_bd, both balloons (default 0.53).
    #[serde(default = "default_cbd")]
    pub balloon_drag_coefficient: f64,
    /// Balloon lift coefficient C_bl, both balloons (default 0.10).
    #[serde(default = "default_cbl")]
    pub balloon_lift_coefficient: f64,
}

impl Default for AerodynamicsSection {
    fn default() -> Self {
        Self { balloon_drag_coefficient: default_cbd(), balloon_lift_coefficient: default_cbl() }
    }
}

fn default_cbd() -> f64 {
    0.53
}

fn default_cbl() -> f64 {
    0.10
}

/// `[solver]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    /// Relative tolerance (default 5e-9).
    #[serde(default)]
    pub relative_tolerance: Option<f64>,
    /// Absolute tolerance, m and N (default 5e-7).
    #[serde(default)]
    pub absolute_tolerance: Option<f64>,
}

/// `[mission]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSection {
    /// Altitude the winch holds the top balloon at, m.
    pub target_altitude_m: f64,
    /// K_SF the system was designed for (default: none).
    #[serde(default)]
    pub design_safety_factor: Option<f64>,
}

/// A balloon section: its own keys, then the keys every balloon section shares (the helium leak,
/// §5.3, and the gas model) written out as keys of the same table. The shared keys are spliced in by this macro rather than a `#[serde(flatten)]` field
/// because serde's `flatten` is not supported together with `deny_unknown_fields` (serde's
/// attribute documentation): a misspelt key would no longer be rejected with its name.
/// `gas_keys()` hands the shared keys to the loader as one value.
macro_rules! balloon_section {
    ($(#[$meta:meta])* $name:ident { $($(#[$field_meta:meta])* $field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
            /// Helium leak, kg/day (default 0).
            #[serde(default)]
            pub helium_leak_kg_per_day: Option<f64>,
            /// Helium leak through the envelope, L/(m²·day) (instead of kg/day).
            #[serde(default)]
            pub helium_leak_l_per_m2_day: Option<f64>,
            /// Helium density converting the volumetric leak, kg/m³ (with helium_leak_l_per_m2_day).
            #[serde(default)]
            pub leak_helium_density_kg_m3: Option<f64>,
            /// Gas model: `superpressure` (default) or `zero-pressure` (docs/model.md, "Gas state").
            #[serde(default)]
            pub gas: crate::physics::gas::GasKind,
            /// Rated overpressure of a superpressure envelope, Pa (default 180).
            #[serde(default)]
            pub max_superpressure_pa: Option<f64>,
            /// Gas minus air temperature with the sun up, K (default 0).
            #[serde(default)]
            pub superheat_day_k: Option<f64>,
            /// Gas minus air temperature with the sun down, K (default 0).
            #[serde(default)]
            pub superheat_night_k: Option<f64>,
        }

        impl $name {
            /// The leak and gas keys of the section.
            pub fn gas_keys(&self) -> BalloonGasKeys {
                BalloonGasKeys {
                    helium_leak_kg_per_day: self.helium_leak_kg_per_day,
                    helium_leak_l_per_m2_day: self.helium_leak_l_per_m2_day,
                    leak_helium_density_kg_m3: self.leak_helium_density_kg_m3,
                    gas: self.gas,
                    max_superpressure_pa: self.max_superpressure_pa,
                    superheat_day_k: self.superheat_day_k,
                    superheat_night_k: self.superheat_night_k,
                }
            }
        }
    };
}

balloon_section! {
    /// The keys every balloon section shares, as one value for the loader (never read as a table
    /// of its own).
    #[derive(Copy, PartialEq)]
    BalloonGasKeys {}
}

balloon_section! {
    /// `[top_balloon]`.
    TopBalloonSection {
        /// Design volume, m³.
        volume_m3: f64,
        /// Envelope mass with fittings, kg (default: the shape law 0.14356·D² + 5).
        #[serde(default)]
        envelope_mass_kg: Option<f64>,
        /// Payload, kg.
        payload_mass_kg: f64,
        /// Altitude where the helium fills the balloon just full, m (default: the target altitude).
        #[serde(default)]
        fill_altitude_m: Option<f64>,
    }
}

balloon_section! {
    /// `[middle_balloon]`.
    MiddleBalloonSection {
        /// Design volume, m³.
        volume_m3: f64,
        /// Envelope mass with fittings, kg (default: the shape law).
        #[serde(default)]
        envelope_mass_kg: Option<f64>,
        /// Tether length from the top balloon down to the middle balloon, L₁₂, m.
        tether_length_below_top_m: f64,
        /// Altitude where the helium fills the balloon just full, m.
        fill_altitude_m: f64,
    }
}

/// `[design]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSection {
    /// Operating altitude of the top balloon, m.
    pub target_altitude_m: f64,
    /// Operating altitude of the middle balloon, m (absent: single balloon).
    #[serde(default)]
    pub middle_altitude_m: Option<f64>,
    /// Payload on the top balloon, kg.
    pub payload_mass_kg: f64,
    /// K_SF to design for.
    pub safety_factor: f64,
    /// θ(h_gnd) that defines max K_SF, degrees (default 10).
    #[serde(default = "default_max_ksf_angle")]
    pub max_ksf_ground_angle_deg: f64,
}

fn default_max_ksf_angle() -> f64 {
    10.0
}
