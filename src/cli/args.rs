//! Argument definitions (clap derive). The help texts are the user's first manual.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use stratotether::design::sweep::SweepParameter;

/// Static-equilibrium simulator for tandem ultra-high-altitude tethered balloons.
///
/// A top balloon held near 30 km by a ground winch through a 30-40 km tether, with a small middle
/// balloon in the weak-wind layer near 20 km. stratotether solves the 3-D static equilibrium of
/// the tether under a wind profile (Zhang et al.; the model: docs/model.md), designs balloons by the constant
/// tether safety factor (K_SF) method, and compares with the paper's tables.
///
/// Exit status: 0 done; 1 the system cannot hold its altitude or no design exists; 2 bad input.
#[derive(Debug, Parser)]
#[command(name = "stratotether", version, about, long_about, after_help = EXAMPLES)]
pub struct Cli {
    /// Options every subcommand takes.
    #[command(flatten)]
    pub global: GlobalArgs,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

const EXAMPLES: &str = "Examples:
  stratotether solve scenarios/t1.toml                  T1 at the maximum envelope wind
  stratotether solve scenarios/t1.toml --envelope p90   ... at the 90 % wind curve
  stratotether design scenarios/t1-design.toml          size the balloons for K_SF 3.1
  stratotether design scenarios/t1-design.toml --max-ksf   the K_SF where θ(h_gnd) = 10°
  stratotether compare                                  the paper's Tables 2-3 beside this model
  stratotether solve scenarios/t1.toml --format json    one JSON object for scripts";

/// Options shared by all subcommands.
#[derive(Debug, Clone, Args)]
pub struct GlobalArgs {
    /// Output: a readable table, or one JSON object on stdout for scripts.
    #[arg(long, value_enum, default_value_t = Format::Table, global = true)]
    pub format: Format,
    /// No progress output on stderr.
    #[arg(long, short, global = true)]
    pub quiet: bool,
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned human-readable tables.
    Table,
    /// One JSON object.
    Json,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Solve one static equilibrium of a scenario's system under an envelope wind.
    ///
    /// The winch holds the top balloon at the mission's target altitude; the tether is integrated
    /// from the top balloon to the ground. Prints the tether length paid out, the maximum tension
    /// and K_SF, the ground angle θ(h_gnd), the middle balloon's altitude and the offsets. A
    /// scenario with only a [design] section is designed first, then solved.
    Solve(SolveArgs),
    /// Size the balloons of a scenario's [design] section by the constant-K_SF method.
    ///
    /// T_max = F_break / K_SF; the top balloon pulls with T_max at the target altitude (Eq. 18);
    /// the middle balloon restores T_max at its altitude (Eq. 19); θ(h_gnd) measures the wind
    /// resistance. --max-ksf finds the K_SF at which θ(h_gnd) falls to 10°.
    Design(DesignArgs),
    /// The paper's Tables 2 and 3 side by side with this model for S1, S2, T1 and T2.
    Compare(CompareArgs),
    /// Replay a wind time series against a scenario's fixed system (the main job).
    ///
    /// At each instant the helium has leaked for the time elapsed, the winch pays out tether to
    /// hold the top balloon at the target altitude, and the equilibrium is solved. Prints the
    /// ranges of max tension, K_SF, θ(h_gnd), tether length and middle-balloon altitude, the
    /// failed instants, and the helium lost; writes an MCAP file for Foxglove (and a CSV with
    /// --csv). Ctrl-C stops after the current batch and still finishes both files.
    Replay(ReplayArgs),
    /// Screen launch windows: the quasi-static lift-off through every profile of a wind series.
    ///
    /// The top balloon rises from the ground to the target in steps (slack balloons, the middle
    /// balloon joining once the paid-out tether exceeds L₁₂); each profile is classed by its peak
    /// tension against F_break/K_SF_design: safe, marginal (≤ 1.2×), dangerous (above, or the
    /// ascent fails). Prints every instant and the launch windows (runs of safe instants).
    Launch(LaunchArgs),
    /// Sensitivity sweep of one parameter (the paper's Figs. 13, 15–28).
    ///
    /// Design stage: the design method re-run at each value (diameter, ksf, cn, cbd, cbl,
    /// altitude), giving volumes, L₁₂, θ(h_gnd) and max K_SF. Flight stage: the scenario's fixed
    /// system re-solved at the envelope maximum with cn, cbd or cbl changed. Infeasible points are
    /// listed with their reason.
    Sweep(SweepArgs),
    /// The paper's Table 4 (and Fig. 13's findings): the direction of each effect measured on the
    /// model by the sweeps, beside the paper's statement.
    Table4(Table4Args),
    /// Write a self-contained HTML report of a scenario's system (inline SVG, no network).
    ///
    /// Tether profiles and tensions at the 70–100 % envelope winds (Figs. 9–12), the month's
    /// replay (Figs. 29–30), the launch screen and one ascent (Figs. 33–34), the design and the
    /// tandem-versus-single tables (Tables 2–3), and the provenance of every input.
    Report(ReportArgs),
    /// Wind data: generate a synthetic month, inspect a series, convert ERA5 NetCDF to CSV.
    #[command(subcommand)]
    Wind(WindCommand),
    /// Tether dynamics in time: the system released from its elastic static solution.
    ///
    /// A lumped-mass model (N tether nodes with normal drag on the relative wind, axial
    /// elasticity and damping; the balloons as point bodies with added mass; the winch under rate
    /// and acceleration limits) integrated in time while the wind changes to another envelope
    /// level (--to-envelope) or a 1-cosine gust passes (--gust). Prints the state at the end
    /// (settled or not) and the peaks over the run, beside the quasi-static solutions.
    Simulate(SimulateArgs),
    /// Launch and operability climatology: every profile of decades of wind at many sites.
    ///
    /// Each profile is screened as `launch` screens it (quasi-static, or --dynamic) and checked
    /// for a hold at the target with a fresh fill; the results are aggregated per site × month ×
    /// hour of day (safe-launch and hold fractions, K_SF and θ(h_gnd) percentiles, days with a
    /// launch window, the longest window) into a Parquet file, with an HTML heatmap on request.
    /// Work is split into site × year units, each written as its own part file: a killed run
    /// resumes where it stopped, and --shard K/N runs every N-th unit (a Slurm array task);
    /// `climatology merge` combines the parts.
    Climatology(ClimatologyArgs),
}

/// `climatology`: a run, or `merge`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct ClimatologyArgs {
    /// `merge PARTS… -o FILE.parquet`: combine part files into the aggregate.
    #[command(subcommand)]
    pub command: Option<ClimatologyCommand>,
    #[command(flatten)]
    pub run: ClimatologyRunArgs,
}

/// `climatology` subcommands.
#[derive(Debug, Subcommand)]
pub enum ClimatologyCommand {
    /// Combine part files (or folders of them) into the aggregate Parquet file.
    Merge(ClimatologyMergeArgs),
}

/// `climatology SCENARIO --wind PATH…`.
#[derive(Debug, Args)]
pub struct ClimatologyRunArgs {
    /// Scenario TOML file with a flight system (its site gives the defaults).
    #[arg(required = true)]
    pub scenario: Option<PathBuf>,
    /// Wind input: ERA5 NetCDF/GRIB files (a list or a quoted glob, one a month over a region),
    /// one Zarr store (v2 or v3), or CSV series (one site each, named by the file's stem).
    #[arg(long, value_name = "PATH", num_args = 1.., required = true)]
    pub wind: Vec<PathBuf>,
    /// Every grid point in this box of a gridded input: LAT0:LAT1,LON0:LON1 in degrees.
    #[arg(long, value_name = "BOX", allow_hyphen_values = true, conflicts_with = "sites")]
    pub region: Option<String>,
    /// Named sites: CSV with name,latitude_deg,longitude_deg[,ground_altitude_m].
    #[arg(long, value_name = "FILE")]
    pub sites: Option<PathBuf>,
    /// The aggregate Parquet file (one row per site × month × hour); written when every unit's
    /// part is there.
    #[arg(short, long, value_name = "FILE.parquet")]
    pub output: Option<PathBuf>,
    /// Folder of the part files (default: OUTPUT with `.parts` appended; created if missing).
    #[arg(long, value_name = "DIR")]
    pub parts: Option<PathBuf>,
    /// Run every N-th unit only, starting with the K-th (K from 1): a Slurm array's task.
    #[arg(long, value_name = "K/N", default_value = "1/1")]
    pub shard: String,
    /// Also write every profile's row (class, reason, hold, K_SF, θ) to this Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub per_profile: Option<PathBuf>,
    /// Also write the HTML page (month × hour heatmaps, the region's map).
    #[arg(long, value_name = "FILE.html")]
    pub html: Option<PathBuf>,
    /// Shortest safe window a day must offer to count in days_with_window, hours.
    #[arg(long, default_value_t = 6.0, value_name = "H")]
    pub window_h: f64,
    /// Percentiles of K_SF and θ(h_gnd), per cent, comma-separated.
    #[arg(long, default_value = "5,50,95", value_name = "P,P,P", value_delimiter = ',')]
    pub percentiles: Vec<f64>,
    /// Class each profile by the dynamic lift-off (about a hundred times the work).
    #[arg(long)]
    pub dynamic: bool,
    /// Payout speed limit of the dynamic lift-off, m/s (default: the scenario's `[launch]`).
    #[arg(long, value_name = "M_S", requires = "dynamic")]
    pub payout_rate_m_s: Option<f64>,
    /// Longest tether segment of the dynamic lift-off, m.
    #[arg(long, default_value_t = 1000.0, value_name = "M", requires = "dynamic")]
    pub max_segment_m: f64,
    #[command(flatten)]
    pub classes: LaunchClassArgs,
    #[command(flatten)]
    pub read: WindReadArgs,
}

/// How a lift-off is classed: the ascent's scan step and the tension thresholds (`launch` and
/// `climatology` alike).
#[derive(Debug, Args)]
pub struct LaunchClassArgs {
    /// Altitude step of the coarse scan of the ascent, m (at most 1000). The peak tension is then
    /// located between the steps (on the wind and density seams, at the middle balloon's join,
    /// and by golden section to 0.05 m of top altitude), so the classes do not depend on it.
    #[arg(long, default_value_t = 500.0, value_name = "M")]
    pub step_m: f64,
    /// K_SF_design of the allowable tension (default: the scenario's mission.design_safety_factor).
    #[arg(long, value_name = "K")]
    pub design_ksf: Option<f64>,
    /// Safe up to this factor on the allowable tension.
    #[arg(long, default_value_t = 1.0, value_name = "F")]
    pub safe_factor: f64,
    /// Marginal up to this factor on the allowable tension.
    #[arg(long, default_value_t = 1.2, value_name = "F")]
    pub marginal_factor: f64,
}

/// `climatology merge`.
#[derive(Debug, Args)]
pub struct ClimatologyMergeArgs {
    /// Part files, or folders holding them (every `*.parquet` inside).
    #[arg(required = true, value_name = "PARTS")]
    pub parts: Vec<PathBuf>,
    /// The aggregate Parquet file.
    #[arg(short, long, value_name = "FILE.parquet")]
    pub output: PathBuf,
    /// Also write every profile's row to this Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub per_profile: Option<PathBuf>,
    /// Also write the HTML page.
    #[arg(long, value_name = "FILE.html")]
    pub html: Option<PathBuf>,
}

/// `simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Envelope level the system starts in, at rest on its static solution (max, p90, 0.85).
    #[arg(long, default_value = "max", value_name = "LEVEL")]
    pub envelope: String,
    /// Envelope level the wind changes to at --change-at-s, over --change-over-s.
    #[arg(long, value_name = "LEVEL")]
    pub to_envelope: Option<String>,
    /// When the wind change begins, s.
    #[arg(long, default_value_t = 10.0, value_name = "S")]
    pub change_at_s: f64,
    /// How long the wind change takes (a half-cosine ramp), s; 0 is a step.
    #[arg(long, default_value_t = 60.0, value_name = "S")]
    pub change_over_s: f64,
    /// A 1-cosine gust: AMPLITUDE_M_S,DURATION_S,BOTTOM_M,TOP_M[,START_S[,FROM_DEG]] (default
    /// start 10 s, direction that of the wind at the band's middle).
    #[arg(long, value_name = "SPEC")]
    pub gust: Option<String>,
    /// Simulated time, s.
    #[arg(long, default_value_t = 600.0, value_name = "S")]
    pub duration_s: f64,
    /// Tether segments N.
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub segments: usize,
    /// Time step, s (default: half the axial wave's Courant limit).
    #[arg(long, value_name = "S")]
    pub time_step_s: Option<f64>,
    /// Pay out (positive) or haul in (negative) this much tether during the run, m.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_name = "M")]
    pub payout_m: f64,
    /// Winch speed limit, m/s.
    #[arg(long, default_value_t = 2.0, value_name = "M_S")]
    pub winch_rate_m_s: f64,
    /// Winch acceleration limit, m/s².
    #[arg(long, default_value_t = 0.1, value_name = "M_S2")]
    pub winch_acceleration_m_s2: f64,
    /// Also write the motion as CSV, one row every --every-s.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Interval of the CSV rows, s.
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub every_s: f64,
    /// Wind series (CSV, ERA5 NetCDF or GRIB read at the site) to take the start wind from, at
    /// --at, instead of an envelope level.
    #[arg(long, value_name = "FILE", requires = "at", conflicts_with_all = ["envelope", "to_envelope"])]
    pub wind: Option<PathBuf>,
    /// Valid time of the --wind profile the system starts in, UTC (2019-07-10T00:00Z).
    #[arg(long, value_name = "TIME", requires = "wind")]
    pub at: Option<String>,
    /// Valid time of the --wind profile the wind changes to at --change-at-s, over --change-over-s.
    #[arg(long, value_name = "TIME", requires = "wind")]
    pub to_at: Option<String>,
    #[command(flatten)]
    pub read: WindReadArgs,
    /// Also write the motion as MCAP for Foxglove (the replay's topics and layout), log time =
    /// simulation time.
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Frames per second of simulated time in the --mcap file.
    #[arg(long, default_value_t = 10.0, value_name = "HZ")]
    pub mcap_rate_hz: f64,
}

/// A scenario's flight system and the stretch of its wind series to use.
#[derive(Debug, Clone, Args)]
pub struct FlightArgs {
    /// Scenario TOML file with a flight system and `[wind] series`.
    pub scenario: PathBuf,
    /// Wind series to use instead of the scenario's (CSV, or ERA5 NetCDF read at the site).
    #[arg(long, value_name = "FILE")]
    pub wind: Option<PathBuf>,
    /// First valid time to use, UTC (2019-07-10T00:00Z).
    #[arg(long, value_name = "TIME")]
    pub from: Option<String>,
    /// Last valid time to use, UTC.
    #[arg(long, value_name = "TIME")]
    pub to: Option<String>,
    #[command(flatten)]
    pub read: WindReadArgs,
}

/// How a gridded wind file (ERA5 NetCDF or GRIB) is read at the site.
#[derive(Debug, Clone, Default, Args)]
pub struct WindReadArgs {
    /// Use the nearest grid point instead of bilinear interpolation (a notice gives its distance).
    #[arg(long)]
    pub nearest: bool,
    /// For files without geopotential z: altitudes from the pressure levels (hypsometric with the
    /// file's temperature, else US-1976), with a notice of the expected error.
    #[arg(long)]
    pub altitude_from_pressure: bool,
    /// Ensemble member (`number`) to read from an ensemble file.
    #[arg(long, value_name = "N")]
    pub member: Option<i64>,
}

impl WindReadArgs {
    /// These flags as the plan's reading overrides.
    pub fn overrides(&self) -> stratotether::plan::flight::ReadOverrides {
        stratotether::plan::flight::ReadOverrides {
            nearest: self.nearest,
            altitude_from_pressure: self.altitude_from_pressure,
            member: self.member,
        }
    }
}

/// `replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    #[command(flatten)]
    pub flight: FlightArgs,
    /// MCAP output (default: the scenario's name with .mcap, in the current folder).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Also write one CSV row per instant.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// No helium leakage.
    #[arg(long)]
    pub no_leak: bool,
    /// Log θ(h_gnd) below this as an event, degrees (default: the scenario's
    /// `events.theta_warning_deg`, else 10).
    #[arg(long, value_name = "DEG")]
    pub theta_warning_deg: Option<f64>,
    /// Log the tether and wind profiles (`/tether/scene`, `/tether/profile`, `/wind/profile`)
    /// only at every Nth instant and at every instant that cannot hold; the state, events and
    /// frame stay at every instant. Default 1: Foxglove draws the last scene at or before the
    /// playhead, so with N > 1 the tether shown can be N − 1 instants older than the tension
    /// plotted beside it. 24 on an hourly decade keeps one tether a day and cuts the log ~6×.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub profile_every: u64,
    /// `all`: replay every ensemble member and report the per-instant spread (min/median/max) as
    /// a table, JSON or `--csv`, and log it to an MCAP file (`-o`, default
    /// SCENARIO-ensemble.mcap; Foxglove layout tools/foxglove-ensemble-layout.json).
    #[arg(long, value_name = "all", value_parser = ["all"], conflicts_with_all = ["member"])]
    pub members: Option<String>,
}

/// `launch`.
#[derive(Debug, Args)]
pub struct LaunchArgs {
    #[command(flatten)]
    pub flight: FlightArgs,
    #[command(flatten)]
    pub classes: LaunchClassArgs,
    /// Also write one CSV row per instant.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Log every ascent (tether scene and tension per step) to this MCAP file for Foxglove.
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Print the ascent at this valid time: its tension-versus-altitude table, and with
    /// --dynamic the lift-off's time history (flown again as screened; with --mcap, its motion
    /// logged as `simulate --mcap` logs one).
    #[arg(long, value_name = "TIME")]
    pub detail: Option<String>,
    /// `all`: screen every ensemble member and report per profile the fraction classed safe.
    #[arg(long, value_name = "all", value_parser = ["all"], conflicts_with_all = ["member", "csv", "mcap", "detail"])]
    pub members: Option<String>,
    /// Also fly every lift-off in time with the dynamic model (payout from `[launch]`) and class
    /// each instant by its dynamic peak tension. The wind changes in time between the series'
    /// profiles during the ascent (the lift-off starts at a profile's valid time; the last
    /// profile is held).
    #[arg(long)]
    pub dynamic: bool,
    /// Payout speed limit of the dynamic lift-off, m/s (default: the scenario's `[launch] payout_rate_m_s`, 5).
    #[arg(long, value_name = "M_S", requires = "dynamic", allow_hyphen_values = true)]
    pub payout_rate_m_s: Option<f64>,
    /// Longest tether segment of the dynamic lift-off, m (the mesh refines as the cable pays out).
    #[arg(long, default_value_t = 1000.0, value_name = "M", requires = "dynamic", allow_hyphen_values = true)]
    pub max_segment_m: f64,
    /// Hold each launch profile for the whole ascent instead of the wind changing in time.
    #[arg(long, requires = "dynamic")]
    pub steady_wind: bool,
    /// Payout rate by top-balloon altitude: `H:R,…`, R m/s until the top reaches H m, the last
    /// rate above (e.g. `8000:3,15000:6,30000:5`; each rate within the payout limit). Takes the
    /// `payout_schedule` that --optimize-payout reports, to fly it again.
    #[arg(long, value_name = "H:R,…", requires = "dynamic", conflicts_with = "optimize_payout")]
    pub payout_schedule: Option<String>,
    /// Search each lift-off's payout schedule (4 altitude bands, 1 m/s to
    /// --optimize-max-rate-m-s) of least peak tension and class it by that peak; reports the
    /// schedule (`payout_schedule`), its peak, climb time and climb rates. 57–80 lift-offs each.
    #[arg(long, requires = "dynamic")]
    pub optimize_payout: bool,
    /// The fastest payout rate the optimiser may choose, m/s (the winch the operator has).
    #[arg(long, default_value_t = 10.0, value_name = "M_S", requires = "optimize_payout", allow_hyphen_values = true)]
    pub optimize_max_rate_m_s: f64,
    /// Also fly each lift-off through seeded Dryden turbulence of this severity (`light`,
    /// `moderate`, `severe`, or a probability of exceedance 1e-2…1e-5 of MIL-F-8785C's intensity)
    /// and class it by a percentile of the seeds' peaks (reports p50 and p95).
    #[arg(long, value_name = "LEVEL|P", requires = "dynamic")]
    pub turbulence: Option<String>,
    /// Seeds flown through turbulence per lift-off (default: the scenario's, else 20).
    #[arg(long, value_name = "N", requires = "dynamic")]
    pub turbulence_seeds: Option<usize>,
    /// The seeds' peak percentile that classes a lift-off (default: the scenario's, else 95).
    #[arg(long, value_name = "P", requires = "dynamic", allow_hyphen_values = true)]
    pub turbulence_percentile: Option<f64>,
}

/// `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The parameter: diameter (mm), ksf, cn, cbd, cbl, altitude (m).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(SweepParameter::ALL.map(SweepParameter::name)))]
    pub param: String,
    /// Values, comma-separated (default: the paper's range for the parameter).
    #[arg(long, value_name = "A,B,C", conflicts_with = "range", allow_hyphen_values = true)]
    pub values: Option<String>,
    /// A range LO:HI:STEP.
    #[arg(long, value_name = "LO:HI:STEP", allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Design stage (the design re-run) or flight stage (the fixed system re-solved).
    #[arg(long, default_value = "design", value_parser = ["design", "flight"])]
    pub stage: String,
    /// Design wind direction: the envelope's mean (actual) or constant:DEG.
    #[arg(long, default_value = "actual", value_name = "actual|constant:DEG")]
    pub direction: String,
    /// Tether diameters for a K_SF × diameter grid (with --param ksf), comma-separated mm.
    #[arg(long, value_name = "D1,D2")]
    pub diameters: Option<String>,
    /// Also write the points as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

/// `table4`.
#[derive(Debug, Args)]
pub struct Table4Args {
    /// A scenario with both a flight system and a [design] section.
    #[arg(default_value = "scenarios/t1.toml")]
    pub scenario: PathBuf,
    /// Envelope CSV to use instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    pub wind_envelope: Option<PathBuf>,
}

/// `report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Scenario TOML file with a flight system, an envelope and a wind series.
    pub scenario: PathBuf,
    /// Wind series to use instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    pub wind: Option<PathBuf>,
    /// The HTML file to write.
    #[arg(short, long, value_name = "FILE", default_value = "report.html")]
    pub output: PathBuf,
    /// Also write every figure as DIR/<figure>.svg.
    #[arg(long, value_name = "DIR")]
    pub svg_dir: Option<PathBuf>,
    /// Also write every figure as DIR/<figure>.png (rendered with the system's fonts).
    #[arg(long, value_name = "DIR")]
    pub png_dir: Option<PathBuf>,
    /// The launch whose ascent is drawn (default: the one with the lowest peak tension).
    #[arg(long, value_name = "TIME")]
    pub ascent: Option<String>,
}

/// `wind` subcommands.
#[derive(Debug, Subcommand)]
pub enum WindCommand {
    /// Generate a synthetic wind series from an envelope (a Gaussian copula: the month's maximum
    /// and quantiles at every altitude are the envelope's, speeds correlated in time and altitude,
    /// the reversal layer moving up and down). The same seed gives the same file.
    Synth(SynthArgs),
    /// Summarise a wind series (CSV or ERA5 NetCDF): times, altitude coverage, per-altitude speed
    /// quantiles and mean direction; warns when a profile does not reach a scenario's top.
    Info(InfoArgs),
    /// Convert an ERA5 pressure-level file (NetCDF or GRIB) to the long CSV format at a site
    /// (u_m_s, v_m_s, temperature_k, pressure_pa at geometric altitudes above the ground).
    Convert(ConvertArgs),
}

/// The site a NetCDF file is read at: from a scenario, or given directly.
#[derive(Debug, Clone, Args)]
pub struct SiteArgs {
    /// Take the site (latitude, longitude, ground altitude) and top altitude from this scenario.
    #[arg(long, value_name = "SCENARIO", conflicts_with_all = ["lat", "lon", "ground_altitude_m"])]
    pub scenario: Option<PathBuf>,
    /// Site latitude, degrees north.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub lat: Option<f64>,
    /// Site longitude, degrees east.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub lon: Option<f64>,
    /// Ground (winch) altitude, m: levels at or below it are dropped.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub ground_altitude_m: Option<f64>,
    #[command(flatten)]
    pub read: WindReadArgs,
}

/// `wind synth`.
#[derive(Debug, Args)]
pub struct SynthArgs {
    /// Envelope CSV (for example scenarios/wind/siziwangqi-2019-07-envelope.csv).
    pub envelope: PathBuf,
    /// First valid time, UTC (2019-07-01T00:00Z).
    #[arg(long, value_name = "TIME")]
    pub start: String,
    /// Number of profiles.
    #[arg(long, default_value_t = 124)]
    pub count: usize,
    /// Time between profiles: 6h, 30m, 1d, 3600s.
    #[arg(long, default_value = "6h", value_name = "SPAN")]
    pub every: String,
    /// Seed of the random stream.
    #[arg(long, default_value_t = 2019)]
    pub seed: u64,
    /// Output CSV file (written whole or not at all).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
}

/// `wind info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Wind series: CSV, or ERA5 NetCDF or GRIB (recognised by content; needs a site).
    pub file: PathBuf,
    #[command(flatten)]
    pub site: SiteArgs,
}

/// `wind convert`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// ERA5 pressure-level file: NetCDF (new or legacy CDS layout, cfgrib) or GRIB edition 1 or 2.
    pub input: PathBuf,
    /// Output CSV file (written whole or not at all).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    #[command(flatten)]
    pub site: SiteArgs,
}

/// A scenario file and its wind.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario TOML file (see scenarios/README.md for every key).
    pub scenario: PathBuf,
    /// Envelope CSV to use instead of the scenario's [wind] envelope.
    #[arg(long, value_name = "FILE")]
    pub wind_envelope: Option<PathBuf>,
}

/// `solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Envelope level: max, a quantile of the envelope file (p90, p80, p70), or a scale factor
    /// on the maximum curve (0.85).
    #[arg(long, default_value = "max", value_name = "LEVEL")]
    pub envelope: String,
    /// Also write the tether profile (arc length, position, tension at each node) as CSV.
    #[arg(long, value_name = "FILE")]
    pub profile_csv: Option<PathBuf>,
    /// Stretch the tether by |T|/EA (as `[tether] elastic = true`; EA from `axial_stiffness_n`).
    #[arg(long)]
    pub elastic: bool,
}

/// `design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Design for this K_SF instead of the scenario's design.safety_factor.
    #[arg(long, value_name = "K")]
    pub ksf: Option<f64>,
    /// Find max K_SF: the K_SF whose design has θ(h_gnd) = design.max_ksf_ground_angle_deg (10°).
    #[arg(long, conflicts_with = "ksf")]
    pub max_ksf: bool,
    /// Design wind: envelope level (default max, as in the paper).
    #[arg(long, default_value = "max", value_name = "LEVEL")]
    pub envelope: String,
}

/// `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Folder with s1.toml, s2.toml, t1.toml, t2.toml and s1-design.toml, t1-design.toml,
    /// t2-design.toml.
    #[arg(long, default_value = "scenarios", value_name = "DIR")]
    pub scenario_dir: PathBuf,
    /// Envelope CSV to use instead of each scenario's.
    #[arg(long, value_name = "FILE")]
    pub wind_envelope: Option<PathBuf>,
}
