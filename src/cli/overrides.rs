//! The flags of the flight commands as the plans' overrides, and their outputs checked before any
//! work: shared by one series and by every ensemble member, so that neither path builds a run its
//! own way.

use super::args::{LaunchArgs, ReplayArgs};
use super::common::{flight_overrides, flight_plan};
use anyhow::Result;
use std::path::{Path, PathBuf};
use stratotether::plan::replay::ReplayOverrides;
use stratotether::plan::screen::{DynamicOverrides, ScreenOverrides};

/// The MCAP file when `-o` is not given: the scenario's name with `suffix` (`.mcap`, or
/// `-ensemble.mcap` for `--members all`), in the current folder.
fn default_output(scenario: &Path, suffix: &str) -> PathBuf {
    let stem = scenario.file_stem().map_or("replay".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}{suffix}"))
}

/// The replay's overrides from the flags.
pub(super) fn replay_overrides(args: &ReplayArgs) -> Result<ReplayOverrides> {
    Ok(ReplayOverrides {
        flight: flight_overrides(&args.flight)?,
        leak: !args.no_leak,
        theta_warning_deg: args.theta_warning_deg,
        profile_every: usize::try_from(args.profile_every).unwrap_or(usize::MAX),
    })
}

/// The screen's overrides from the flags.
pub(super) fn screen_overrides(args: &LaunchArgs) -> Result<ScreenOverrides> {
    Ok(ScreenOverrides {
        flight: flight_overrides(&args.flight)?,
        step_m: args.classes.step_m,
        design_ksf: args.classes.design_ksf,
        safe_factor: args.classes.safe_factor,
        marginal_factor: args.classes.marginal_factor,
        dynamic: args.dynamic.then(|| DynamicOverrides {
            payout_rate_m_s: args.payout_rate_m_s,
            max_segment_m: args.max_segment_m,
            steady_wind: args.steady_wind,
            payout_schedule: args.payout_schedule.clone(),
            turbulence: args.turbulence.clone(),
            turbulence_seeds: args.turbulence_seeds,
            turbulence_percentile: args.turbulence_percentile,
            optimize_max_rate_m_s: args.optimize_payout.then_some(args.optimize_max_rate_m_s),
        }),
    })
}

/// The replay's MCAP log (`-o`, default SCENARIO.mcap or SCENARIO-ensemble.mcap) with every
/// output checked before any work and before any file is touched.
pub(super) fn replay_outputs(args: &ReplayArgs) -> Result<PathBuf> {
    let suffix = if args.members.is_some() { "-ensemble.mcap" } else { ".mcap" };
    let output = args.output.clone().unwrap_or_else(|| default_output(&args.flight.scenario, suffix));
    let mut outputs = flight_plan(&args.flight)?;
    outputs.seekable_output("-o", &output);
    if let Some(csv) = &args.csv {
        outputs.output("--csv", csv);
    }
    outputs.check()?;
    Ok(output)
}

/// The launch screen's outputs checked before any work.
pub(super) fn launch_outputs(args: &LaunchArgs) -> Result<()> {
    let mut outputs = flight_plan(&args.flight)?;
    if let Some(path) = &args.csv {
        outputs.output("--csv", path);
    }
    if let Some(path) = &args.mcap {
        outputs.seekable_output("--mcap", path);
    }
    outputs.check()?;
    Ok(())
}
