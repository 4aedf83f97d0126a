//! The paper's Table 4 (and the findings of Fig. 13) as measured by the sweeps: the direction of
//! each effect in this model, next to what the paper states. A trend is read from the end points
//! and the monotonicity of a swept curve; a change under 2 % end to end counts as "hardly
//! changes". Where the model with the reconstructed envelope does not show what the paper
//! states, the row says so — the model is never bent to the paper.

use super::sweep::{sweep, Stage, SweepBase, SweepError, SweepParameter, SweepPoint, WindDirection};
use serde::Serialize;

/// The shape of a swept curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trend {
    /// Grows throughout.
    Increasing,
    /// Falls throughout.
    Decreasing,
    /// Changes by less than 2 % end to end.
    Flat,
    /// Rises and falls.
    NonMonotonic,
    /// Too few feasible points.
    Undetermined,
    /// A comparison that holds at every swept value.
    HoldsEverywhere,
    /// A comparison that fails somewhere.
    NotEverywhere,
}

impl Trend {
    /// The trend of `y` (in sweep order; `None` points skipped).
    pub fn of(y: &[Option<f64>]) -> Self {
        let values: Vec<f64> = y.iter().flatten().copied().collect();
        if values.len() < 3 {
            return Self::Undetermined;
        }
        let (first, last) = (values[0], values[values.len() - 1]);
        let scale = values.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-12);
        if (last - first).abs() < 0.02 * scale && values.iter().all(|v| (v - first).abs() < 0.02 * scale) {
            return Self::Flat;
        }
        let tolerance = 1e-9 * scale;
        if values.windows(2).all(|w| w[1] >= w[0] - tolerance) {
            Self::Increasing
        } else if values.windows(2).all(|w| w[1] <= w[0] + tolerance) {
            Self::Decreasing
        } else {
            Self::NonMonotonic
        }
    }

    /// In words.
    pub fn words(self) -> &'static str {
        match self {
            Self::Increasing => "increases",
            Self::Decreasing => "decreases",
            Self::Flat => "hardly changes (< 2 %)",
            Self::NonMonotonic => "rises and falls",
            Self::Undetermined => "undetermined (too few feasible points)",
            Self::HoldsEverywhere => "holds at every altitude",
            Self::NotEverywhere => "fails at some altitude",
        }
    }
}

/// One effect: what the paper says and what the model shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EffectRow {
    /// Where the paper states it (Table 4 column, Fig. 13).
    pub source: &'static str,
    /// The parameter.
    pub parameter: &'static str,
    /// The output whose trend is measured.
    pub output: &'static str,
    /// The paper's statement.
    pub paper: &'static str,
    /// The trend the paper implies.
    pub paper_trend: Trend,
    /// The trend measured on the model.
    pub model_trend: Trend,
    /// Whether they agree.
    pub agrees: bool,
    /// The measured values: (swept value, output).
    pub values: Vec<(f64, Option<f64>)>,
}

fn row(
    source: &'static str,
    parameter: &'static str,
    output: &'static str,
    paper: &'static str,
    paper_trend: Trend,
    points: &[SweepPoint],
    pick: impl Fn(&SweepPoint) -> Option<f64>,
) -> EffectRow {
    let values: Vec<(f64, Option<f64>)> = points.iter().map(|p| (p.value, pick(p))).collect();
    let model_trend = Trend::of(&values.iter().map(|v| v.1).collect::<Vec<_>>());
    EffectRow { source, parameter, output, paper, paper_trend, model_trend, agrees: model_trend == paper_trend, values }
}

/// Altitudes of the two altitude sweeps of [`table4`], m.
fn table4_altitudes_m() -> Vec<f64> {
    (0..=12).map(|k| 24_000.0 + 500.0 * k as f64).collect()
}

/// How many sweep points [`table4`] solves (each one calls `progress` once).
pub fn table4_points() -> usize {
    use SweepParameter::*;
    let n = |p: SweepParameter| p.default_values().len();
    2 * (n(TetherDrag) + n(BalloonDrag) + n(BalloonLift)) + n(Diameter) + 2 * table4_altitudes_m().len()
}

/// Runs the sweeps behind Table 4 and Fig. 13 on `base` (which needs a flight system).
pub fn table4(base: &SweepBase<'_>, progress: &(dyn Fn() + Sync)) -> Result<Vec<EffectRow>, SweepError> {
    use SweepParameter::*;
    use Trend::*;
    let run = |parameter, stage| sweep(base, parameter, stage, &parameter.default_values(), progress);
    let (design_cn, design_cbd, design_cbl) =
        (run(TetherDrag, Stage::Design)?, run(BalloonDrag, Stage::Design)?, run(BalloonLift, Stage::Design)?);
    let (flight_cn, flight_cbd, flight_cbl) =
        (run(TetherDrag, Stage::Flight)?, run(BalloonDrag, Stage::Flight)?, run(BalloonLift, Stage::Flight)?);
    let diameters = run(Diameter, Stage::Design)?;
    let constant = SweepBase { direction: WindDirection::Constant(270.0), ..*base };
    let altitudes = table4_altitudes_m();
    let actual = sweep(base, Altitude, Stage::Design, &altitudes, progress)?;
    let steady = sweep(&constant, Altitude, Stage::Design, &altitudes, progress)?;
    let max_ksf = |p: &SweepPoint| p.max_ksf;
    let theta = |p: &SweepPoint| p.theta_ground_deg;
    let tension = |p: &SweepPoint| p.max_tension_kgf;
    let length = |p: &SweepPoint| p.tether_length_m;
    let single = |p: &SweepPoint| p.max_ksf_single;
    let mut rows = vec![
        row(
            "design stage",
            "tether diameter",
            "max K_SF",
            "the greater the diameter, the larger max(K_SF) (2.5 at 6 mm to 3.8 at 15 mm)",
            Increasing,
            &diameters,
            max_ksf,
        ),
        row(
            "design stage",
            "C_n",
            "max K_SF",
            "the smaller C_n is, the greater max(K_SF) is",
            Decreasing,
            &design_cn,
            max_ksf,
        ),
        row(
            "design stage",
            "C_bd",
            "max K_SF",
            "the greater C_bd is, the greater max(K_SF) is",
            Increasing,
            &design_cbd,
            max_ksf,
        ),
        row("design stage", "C_bl", "max K_SF", "C_bl does not affect max(K_SF)", Flat, &design_cbl, max_ksf),
        row(
            "flight stage",
            "C_n",
            "max tension",
            "C_n does not affect the maximum tension of the tether",
            Flat,
            &flight_cn,
            tension,
        ),
        row(
            "flight stage",
            "C_n",
            "θ(h_gnd)",
            "as C_n decreases, horizontal displacement becomes smaller (θ larger)",
            Decreasing,
            &flight_cn,
            theta,
        ),
        row(
            "flight stage",
            "C_bd",
            "max tension",
            "when C_bd increases, the maximum tension increases and K_SF decreases",
            Increasing,
            &flight_cbd,
            tension,
        ),
        row(
            "flight stage",
            "C_bd",
            "θ(h_gnd)",
            "when C_bd decreases, horizontal displacement increases (θ smaller)",
            Increasing,
            &flight_cbd,
            theta,
        ),
        row(
            "flight stage",
            "C_bd",
            "tether length",
            "the tether length is non-monotonic, smallest near C_bd ≈ 0.9",
            NonMonotonic,
            &flight_cbd,
            length,
        ),
        row(
            "flight stage",
            "C_bl",
            "max tension",
            "as C_bl increases, the maximum tension increases and K_SF decreases",
            Increasing,
            &flight_cbl,
            tension,
        ),
        row(
            "flight stage",
            "C_bl",
            "θ(h_gnd)",
            "when C_bl decreases, horizontal displacement increases (θ smaller)",
            Increasing,
            &flight_cbl,
            theta,
        ),
        row(
            "Fig. 13",
            "altitude (24–30 km), constant 270°",
            "single max K_SF",
            "for a single balloon, max(K_SF) decreases with operating altitude",
            Decreasing,
            &steady,
            single,
        ),
        row(
            "Fig. 13",
            "altitude (24–30 km), actual direction",
            "tandem max K_SF",
            "tandem in opposite winds: max(K_SF) increases with operating altitude",
            Increasing,
            &actual,
            max_ksf,
        ),
    ];
    // "Greater than" findings: 1 where it holds at an altitude, 0 where not (or not computed).
    let exceeds = |pairs: &[(Option<f64>, Option<f64>)]| -> Vec<Option<f64>> {
        pairs.iter().map(|(a, b)| Some(if matches!((a, b), (Some(a), Some(b)) if a > b) { 1.0 } else { 0.0 })).collect()
    };
    let tandem_over_single: Vec<_> = actual.iter().chain(&steady).map(|p| (p.max_ksf, p.max_ksf_single)).collect();
    let opposite_over_constant: Vec<_> = actual
        .iter()
        .zip(&steady)
        .flat_map(|(a, c)| [(a.max_ksf, c.max_ksf), (a.max_ksf_single, c.max_ksf_single)])
        .collect();
    for (output, paper, indicator) in [
        (
            "tandem > single max K_SF",
            "max(K_SF) of the tandem exceeds the single balloon's at every altitude (both directions)",
            exceeds(&tandem_over_single),
        ),
        (
            "opposite > constant direction",
            "opposite high and low winds give a higher max(K_SF) than a constant direction (single and tandem)",
            exceeds(&opposite_over_constant),
        ),
    ] {
        let everywhere = indicator.iter().all(|v| *v == Some(1.0));
        let model_trend = if everywhere { HoldsEverywhere } else { NotEverywhere };
        let values = (0..indicator.len()).map(|k| (altitudes[k % altitudes.len()], indicator[k])).collect();
        let paper_trend = HoldsEverywhere;
        rows.push(EffectRow {
            source: "Fig. 13",
            parameter: "altitude (24–30 km)",
            output,
            paper,
            paper_trend,
            model_trend,
            agrees: everywhere,
            values,
        });
    }
    Ok(rows)
}
