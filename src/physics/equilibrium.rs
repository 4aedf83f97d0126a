//! The static equilibrium of a tethered balloon system under one wind profile.
//!
//! The top balloon is held at the target altitude by the winch (docs/model.md §5). Since the wind
//! depends on altitude only, the top position fixes everything: the tether is integrated from the
//! top balloon (arc length s = 0, T(0) = F(top), Eq. 13) downward with dT/ds from Eqs. 6–7 and
//! dr/ds = −t (Eq. 14); at arc length L₁₂ the tension jumps by the middle balloon's pull evaluated
//! where the tether actually is (Eq. 12); the integration ends on the ground, and the arc length
//! there is the tether length paid out. θ(h_gnd) = atan(T_z/√(T_x²+T_y²)) at the ground (Eq. 17),
//! K_SF = F_break / max|T| (Eq. 16). If T_z falls to zero above the ground the system cannot hold
//! the altitude (§3.2): a [`Failure`], never a panic or a loop. A tether whose largest tension
//! exceeds F_break (K_SF < 1) parts: that too is a [`Failure`] ([`FailureReason::TetherBreaks`],
//! where the tension is largest), classified after the march, whose numbers it does not touch.
//!
//! Numerics: adaptive Dormand–Prince 8(5,3) (DOP853) in s. Steps land on every altitude where
//! the wind or density changes slope (profile samples and the density law's seams), on the
//! middle balloon's arc length, on the ground, and on T_z = 0. A step toward such an altitude is
//! aimed just short of it and the few metres left are crossed by one classical Runge–Kutta step
//! with the altitude as the independent variable, which ends exactly on it; where the tether is
//! nearly flat (and with the elastic option) the step is aimed just past it instead and the
//! crossing located on DOP853's seventh-order dense output, as T_z = 0 always is.
//! Between the balloons |T| falls by exactly λ·g·Δz (the drag is normal to the tether), so the
//! tension maximum is at the top balloon or just below the middle one.
//!
//! The march itself is public ([`TetherMarch`]): start at the top balloon ([`start_load`]),
//! advance to an altitude or an arc length ([`TetherMarch::run`], which says why it stopped:
//! [`SegmentEnd`]), apply a point force ([`TetherMarch::attach`], [`TetherMarch::apply_force`]),
//! and finish into a [`Solution`]. [`solve_equilibrium`] and the design method
//! (`design::method`) are both written on it.

use super::balloon::{Balloon, BalloonLoad};
use super::environment::{Environment, Piece, PieceLaw};
use super::tether::Tether;
use crate::numerics::mul_add;
use crate::numerics::ode::{Dense, Dop853, OdeError, OdeSystem, Tolerances};
use crate::numerics::text::grouped;
use nalgebra::{Vector2, Vector3};
use std::cell::Cell;
use thiserror::Error;

/// Settings of the static solve. Defaults give results that change by less than 1e-7 relative
/// when the tolerances are tightened tenfold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Relative tolerance of the adaptive integrator, dimensionless (default 5e-9: at 1e-8, one
    /// random profile in about a thousand changed by 1.1e-6 when tightened tenfold, past the
    /// convergence contract; at 5e-9 none of 982 did, the largest 3.1e-7).
    pub relative_tolerance: f64,
    /// Absolute tolerance, m for positions and N for tensions (default 5e-7).
    pub absolute_tolerance: f64,
    /// First step tried, m of arc length (default 5 km: the first step is aimed at the first seam
    /// below the top anyway, and an eighth-order step of a few km is usually accurate).
    pub initial_step_m: f64,
    /// Longest tether considered, m (default 500 km): a longer one is a failure, not a hang.
    pub max_tether_length_m: f64,
    /// Longest integrator step, m of arc length (default: unlimited). A finite value gives a
    /// profile with nodes at most this far apart, for drawing or quadrature.
    pub max_step_m: f64,
    /// Most accepted integrator steps (default 100,000).
    pub max_steps: usize,
    /// Keep the tether profile nodes (default true; root searches of the design switch it off).
    pub record_profile: bool,
    /// Stretch the tether by |T|/EA per unit unstretched length (default false: the paper's
    /// inextensible tether, docs/model.md §10). Arc lengths stay unstretched; positions stretch.
    pub elastic_tether: bool,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            relative_tolerance: 5e-9,
            absolute_tolerance: 5e-7,
            initial_step_m: 5000.0,
            max_tether_length_m: 500_000.0,
            max_step_m: f64::INFINITY,
            max_steps: 100_000,
            record_profile: true,
            elastic_tether: false,
        }
    }
}

impl SolverSettings {
    /// The same settings with both tolerances multiplied by `factor`.
    pub fn with_tolerance_scaled(self, factor: f64) -> Self {
        Self {
            relative_tolerance: self.relative_tolerance * factor,
            absolute_tolerance: self.absolute_tolerance * factor,
            ..self
        }
    }
}

/// The middle balloon and where it sits on the tether.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MiddleBalloon {
    /// The balloon.
    pub balloon: Balloon,
    /// Tether length from the top balloon down to the middle balloon, L₁₂, m.
    pub tether_length_below_top_m: f64,
}

/// A fixed tethered balloon system: top balloon, optional middle balloon, tether.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherSystem {
    /// The top balloon (with the payload).
    pub top: Balloon,
    /// The middle balloon, `None` for a single-balloon system.
    pub middle: Option<MiddleBalloon>,
    /// The tether.
    pub tether: Tether,
}

/// Why the system cannot hold the top balloon at the asked altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FailureReason {
    /// T_z fell to zero above the ground: the buoyancy cannot carry the tether (§3.2).
    TetherHorizontal,
    /// The top balloon pulls down or sideways only: no net lift at the top.
    NoNetLift {
        /// Vertical pull of the top balloon, N (≤ 0).
        vertical_force_n: f64,
    },
    /// The wind profile ends below the top balloon.
    ProfileTooLow {
        /// Highest altitude of the profile, m.
        profile_top_m: f64,
    },
    /// The tether grew longer than the solver's limit without reaching the ground.
    TetherTooLong {
        /// The limit, m.
        limit_m: f64,
    },
    /// The integrator could not continue (singular or non-finite state).
    IntegratorStalled,
    /// The integrator took more steps than allowed.
    TooManySteps {
        /// The limit.
        limit: usize,
    },
    /// The tether is pulled beyond its breaking force F_break: it parts (the [`Failure`]'s
    /// altitude and arc length are where the tension is largest). A K_SF above 1 but below the
    /// design value is no failure, only a warning of the replay's events.
    TetherBreaks {
        /// The largest tension along the tether, N.
        tension_n: f64,
        /// The tether's breaking force F_break, N.
        breaking_force_n: f64,
    },
}

impl FailureReason {
    /// A short machine-readable name.
    pub fn code(&self) -> &'static str {
        match self {
            Self::TetherHorizontal => "tether_horizontal",
            Self::NoNetLift { .. } => "no_net_lift",
            Self::ProfileTooLow { .. } => "profile_too_low",
            Self::TetherTooLong { .. } => "tether_too_long",
            Self::IntegratorStalled => "integrator_stalled",
            Self::TooManySteps { .. } => "too_many_steps",
            Self::TetherBreaks { .. } => "tether_breaks",
        }
    }
}

impl std::fmt::Display for FailureReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TetherHorizontal => {
                write!(f, "T_z fell to zero: buoyancy cannot carry the tether")
            }
            Self::NoNetLift { vertical_force_n } => {
                write!(f, "the top balloon has no net lift (vertical pull {vertical_force_n:.1} N)")
            }
            Self::ProfileTooLow { profile_top_m } => {
                write!(f, "the wind profile ends at {} m, below the top balloon", grouped(*profile_top_m, 0))
            }
            Self::TetherTooLong { limit_m } => {
                write!(f, "the tether exceeds {} m without reaching the ground", grouped(*limit_m, 0))
            }
            Self::IntegratorStalled => {
                write!(f, "the integrator stalled (singular or non-finite state)")
            }
            Self::TooManySteps { limit } => write!(f, "more than {} integrator steps", grouped(*limit as f64, 0)),
            Self::TetherBreaks { tension_n, breaking_force_n } => {
                let kgf = |n: f64| grouped(n / super::atmosphere::STANDARD_GRAVITY_M_S2, 1);
                write!(
                    f,
                    "the tether breaks: tension {} N ({} kgf) above its breaking force F_break {} N ({} kgf)",
                    grouped(*tension_n, 0),
                    kgf(*tension_n),
                    grouped(*breaking_force_n, 0),
                    kgf(*breaking_force_n)
                )
            }
        }
    }
}

/// A clean "cannot hold altitude" outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Failure {
    /// Why.
    pub reason: FailureReason,
    /// Altitude where it happened, m.
    pub altitude_m: f64,
    /// Arc length below the top balloon where it happened, m.
    pub arc_length_m: f64,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} at {} m altitude ({} m of tether below the top balloon)",
            self.reason,
            grouped(self.altitude_m, 0),
            grouped(self.arc_length_m, 0)
        )
    }
}

/// Inputs that make no sense (as opposed to a system that cannot hold).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum SolveError {
    /// The top altitude is not above the ground.
    #[error("top altitude {top_m} m must be above the ground at {ground_m} m")]
    TopBelowGround {
        /// Top altitude, m.
        top_m: f64,
        /// Ground altitude, m.
        ground_m: f64,
    },
    /// A parameter is NaN, infinite or out of range.
    #[error("`{name}` = {value} is not valid ({expected})")]
    InvalidParameter {
        /// Parameter name, with its unit.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
}

/// One point of the tether profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherNode {
    /// Arc length below the top balloon, m.
    pub arc_length_m: f64,
    /// Position: east and north of the winch, m, and geometric altitude, m.
    pub position_enu_m: Vector3<f64>,
    /// Tension T: the force of the tether above on the tether below, N, ENU.
    pub tension_n: Vector3<f64>,
}

/// Where the middle balloon ended up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MiddleBalloonState {
    /// Altitude, m.
    pub altitude_m: f64,
    /// Position east and north of the winch, m.
    pub offset_m: Vector2<f64>,
    /// Its gas volume and pull on the tether there.
    pub load: BalloonLoad,
}

/// A solved equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The tether profile from the top balloon to the ground (the middle balloon's node appears
    /// twice: above and below its pull). Empty unless [`SolverSettings::record_profile`].
    pub nodes: Vec<TetherNode>,
    /// Tether length paid out, m (unstretched: the length of cable off the winch).
    pub tether_length_m: f64,
    /// Tether length under its tension, m: ∫(1 + |T|/EA) ds with the elastic option, else equal
    /// to [`Solution::tether_length_m`].
    pub stretched_tether_length_m: f64,
    /// Altitude of the top balloon, m.
    pub top_altitude_m: f64,
    /// Top balloon position east and north of the winch, m.
    pub top_offset_m: Vector2<f64>,
    /// The top balloon's gas volume and pull.
    pub top_load: BalloonLoad,
    /// The middle balloon, if the system has one and it is above the ground.
    pub middle: Option<MiddleBalloonState>,
    /// Tension at the winch, N, ENU (the tether's pull on the winch is this vector).
    pub ground_tension_n: Vector3<f64>,
    /// Largest |T| along the tether, N.
    pub max_tension_n: f64,
    /// Arc length where |T| is largest, m.
    pub max_tension_arc_length_m: f64,
    /// Altitude where |T| is largest, m.
    pub max_tension_altitude_m: f64,
    /// Breaking force of the tether, N.
    pub breaking_force_n: f64,
}

impl Solution {
    /// Tether safety factor K_SF = F_break / max|T| (Eq. 16), dimensionless.
    pub fn safety_factor(&self) -> f64 {
        self.breaking_force_n / self.max_tension_n
    }

    /// The tether parting, if its largest tension exceeds its breaking force (K_SF < 1): a
    /// [`FailureReason::TetherBreaks`] where the tension is largest. A NaN tension is no break.
    pub fn tether_break(&self) -> Option<Failure> {
        (self.max_tension_n > self.breaking_force_n).then_some(Failure {
            reason: FailureReason::TetherBreaks {
                tension_n: self.max_tension_n,
                breaking_force_n: self.breaking_force_n,
            },
            altitude_m: self.max_tension_altitude_m,
            arc_length_m: self.max_tension_arc_length_m,
        })
    }

    /// Ground angle θ(h_gnd) = atan(T_z / |T_h|) at the winch (Eq. 17), degrees.
    pub fn ground_angle_deg(&self) -> f64 {
        let t = &self.ground_tension_n;
        t.z.atan2(t.x.hypot(t.y)).to_degrees()
    }
}

/// Result of one solve: held, or a clean failure.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveOutcome {
    /// The system holds the top balloon.
    Held(Solution),
    /// The system cannot hold it.
    CannotHold(Failure),
}

impl SolveOutcome {
    /// The solution, if held.
    pub fn solution(&self) -> Option<&Solution> {
        match self {
            Self::Held(s) => Some(s),
            Self::CannotHold(_) => None,
        }
    }

    /// Why it cannot hold, if it cannot.
    pub fn failure(&self) -> Option<&Failure> {
        match self {
            Self::Held(_) => None,
            Self::CannotHold(f) => Some(f),
        }
    }
}

/// Solves the static equilibrium of `system` in `environment` with the top balloon at
/// `top_altitude_m` above a winch at `ground_altitude_m`.
///
/// # Example
/// ```
/// use stratotether::physics::{atmosphere::standard_air, balloon::Balloon, environment::Environment,
///     equilibrium::{solve_equilibrium, SolveOutcome, SolverSettings, TetherSystem}, tether::Tether,
///     wind::WindProfile};
/// let calm = WindProfile::new(vec![0.0, 31_000.0], vec![0.0; 2], vec![0.0; 2]).unwrap();
/// let top = Balloon { volume_m3: 452_062.0, envelope_mass_kg: 1695.0, payload_mass_kg: 500.0,
///     helium_mass_kg: Balloon::fill_mass_kg(452_062.0, &standard_air(30_000.0), 0.0, 0.0),
///     drag_coefficient: 0.53, lift_coefficient: 0.1, gas_temperature_excess_k: 0.0,
///     gas: Default::default() };
/// let system = TetherSystem { top, middle: None, tether: Tether::from_catalogue(12.0, 1.17).unwrap() };
/// let outcome = solve_equilibrium(&system, &Environment::standard(&calm), 20_000.0, 1440.0,
///     &SolverSettings::default()).unwrap();
/// let SolveOutcome::Held(s) = outcome else { panic!() };
/// assert!((s.tether_length_m - 18_560.0).abs() < 1e-6);
/// ```
pub fn solve_equilibrium(
    system: &TetherSystem,
    environment: &Environment<'_>,
    top_altitude_m: f64,
    ground_altitude_m: f64,
    settings: &SolverSettings,
) -> Result<SolveOutcome, SolveError> {
    validate_inputs(system, top_altitude_m, ground_altitude_m)?;
    let top_load = match start_load(&system.top, environment, top_altitude_m) {
        Ok(load) => load,
        Err(failure) => return Ok(SolveOutcome::CannotHold(failure)),
    };
    let mut march = TetherMarch::new(&system.tether, environment, top_altitude_m, top_load.force_n, *settings);
    let run = (|| {
        let Some(m) = &system.middle else {
            march.run(ground_altitude_m, f64::INFINITY)?;
            return Ok(None);
        };
        // The middle balloon is on the tether only if the tether reaches L₁₂ above the ground.
        if march.run(ground_altitude_m, m.tether_length_below_top_m)? == SegmentEnd::Altitude {
            return Ok(None);
        }
        let middle = march.attach(&m.balloon);
        march.run(ground_altitude_m, f64::INFINITY)?;
        Ok(Some(middle))
    })();
    // Classified after the march (which is left as it is): a tether pulled past F_break parts.
    Ok(match run.map(|middle| march.finish(top_load, middle)) {
        Ok(solution) => match solution.tether_break() {
            Some(failure) => SolveOutcome::CannotHold(failure),
            None => SolveOutcome::Held(solution),
        },
        Err(failure) => SolveOutcome::CannotHold(failure),
    })
}

fn check_parameter(name: &'static str, value: f64, expected: &'static str, ok: bool) -> Result<(), SolveError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SolveError::InvalidParameter { name, value, expected })
    }
}

fn validate_balloon(b: &Balloon) -> Result<(), SolveError> {
    check_parameter("volume_m3", b.volume_m3, "> 0", b.volume_m3 > 0.0)?;
    check_parameter("envelope_mass_kg", b.envelope_mass_kg, ">= 0", b.envelope_mass_kg >= 0.0)?;
    check_parameter("payload_mass_kg", b.payload_mass_kg, ">= 0", b.payload_mass_kg >= 0.0)?;
    check_parameter("helium_mass_kg", b.helium_mass_kg, ">= 0", b.helium_mass_kg >= 0.0)?;
    check_parameter("drag_coefficient", b.drag_coefficient, ">= 0", b.drag_coefficient >= 0.0)?;
    check_parameter("lift_coefficient", b.lift_coefficient, "finite", true)?;
    check_parameter("gas_temperature_excess_k", b.gas_temperature_excess_k, "finite", true)
}

pub(crate) fn validate_tether(t: &Tether) -> Result<(), SolveError> {
    check_parameter("tether diameter_m", t.diameter_m, "> 0", t.diameter_m > 0.0)?;
    check_parameter("linear_density_kg_m", t.linear_density_kg_m, "> 0", t.linear_density_kg_m > 0.0)?;
    check_parameter("breaking_force_n", t.breaking_force_n, "> 0", t.breaking_force_n > 0.0)?;
    check_parameter("normal_drag_coefficient", t.normal_drag_coefficient, ">= 0", t.normal_drag_coefficient >= 0.0)
}

pub(crate) fn validate_altitudes(top_altitude_m: f64, ground_altitude_m: f64) -> Result<(), SolveError> {
    check_parameter("top_altitude_m", top_altitude_m, "finite", true)?;
    check_parameter("ground_altitude_m", ground_altitude_m, "finite", true)?;
    if top_altitude_m <= ground_altitude_m {
        return Err(SolveError::TopBelowGround { top_m: top_altitude_m, ground_m: ground_altitude_m });
    }
    Ok(())
}

fn validate_inputs(system: &TetherSystem, top_altitude_m: f64, ground_altitude_m: f64) -> Result<(), SolveError> {
    validate_altitudes(top_altitude_m, ground_altitude_m)?;
    validate_balloon(&system.top)?;
    validate_tether(&system.tether)?;
    if let Some(m) = &system.middle {
        validate_balloon(&m.balloon)?;
        let l12 = m.tether_length_below_top_m;
        check_parameter("tether_length_below_top_m", l12, "> 0", l12 > 0.0)?;
    }
    Ok(())
}

/// The top balloon's load at the start of the tether (T(0) = F(top), Eq. 13), or why there is
/// no tether to integrate (the profile ends below the top, or the balloon does not lift).
pub fn start_load(top: &Balloon, environment: &Environment<'_>, top_altitude_m: f64) -> Result<BalloonLoad, Failure> {
    let profile_top_m = environment.wind().top_altitude_m();
    let at_top = |reason| Failure { reason, altitude_m: top_altitude_m, arc_length_m: 0.0 };
    if top_altitude_m > profile_top_m * (1.0 + 1e-12) {
        return Err(at_top(FailureReason::ProfileTooLow { profile_top_m }));
    }
    let load = top.load(&environment.air(top_altitude_m), &environment.wind_m_s(top_altitude_m));
    if load.force_n.z.is_nan() || load.force_n.z <= 0.0 {
        return Err(at_top(FailureReason::NoNetLift { vertical_force_n: load.force_n.z }));
    }
    Ok(load)
}

/// The tether ODE of Eqs. 6, 7 and 14; state (x, y, z, T_x, T_y, T_z).
struct TetherOde<'a> {
    tether: &'a Tether,
    environment: &'a Environment<'a>,
    /// The smooth piece the current step evaluates (set before each step).
    piece: Cell<Piece>,
    /// Its formulas with precomputed coefficients, set with the piece.
    law: PieceLaw,
    /// 1/EA with the elastic option, else 0, 1/N: dr/ds = −t·(1 + |T|/EA).
    compliance_per_n: f64,
    /// ½·C_n·d of Eq. 7, m: the drag per length is this × ρ·|w_n|·w_n.
    half_drag_width_m: f64,
    /// λ·g, N/m.
    weight_n_m: f64,
}

impl<'a> TetherOde<'a> {
    fn new(tether: &'a Tether, environment: &'a Environment<'a>, piece: Piece, law: PieceLaw, elastic: bool) -> Self {
        Self {
            tether,
            environment,
            piece: Cell::new(piece),
            law,
            compliance_per_n: if elastic { 1.0 / tether.axial_stiffness_n } else { 0.0 },
            half_drag_width_m: 0.5 * tether.normal_drag_coefficient * tether.diameter_m,
            weight_n_m: tether.weight_per_length_n_m(),
        }
    }
}

impl OdeSystem<6> for TetherOde<'_> {
    #[inline(always)]
    fn derivative(&self, _s: f64, y: &[f64; 6]) -> [f64; 6] {
        self.load::<false>(y)
    }

    #[inline(always)]
    fn derivative_fused(&self, _s: f64, y: &[f64; 6]) -> [f64; 6] {
        self.load::<true>(y)
    }
}

impl TetherOde<'_> {
    /// [`Tether::load_per_length_n_m`] written out for the integrator in the tension T itself,
    /// so that the few long operations run side by side rather than one after another (the
    /// solve is bound by the latency of this chain, 12 times per step). With the wind w
    /// horizontal and t = T/|T|:
    /// - t = T/|T|, and beside it the reciprocal of |T|²;
    /// - w_n = w − T·(T·w)/|T|²;
    /// - |w_n| = √([`normal_part_squared`])/|T|, its root again beside the others.
    ///
    /// `FUSED`: with fused multiply-adds ([`mul_add`]). Inlined into every stage.
    #[inline(always)]
    fn load<const FUSED: bool>(&self, y: &[f64; 6]) -> [f64; 6] {
        let (wind, density) = self.law.wind_and_density_with::<FUSED>(y[2]);
        let (wx, wy) = (wind.x, wind.y);
        let squared = mul_add::<FUSED>(y[3], y[3], mul_add::<FUSED>(y[4], y[4], y[5] * y[5]));
        // Not "> 0": a NaN goes to the cold path too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(squared > 0.0) {
            return self.derivative_at_zero_tension(squared, wind, density);
        }
        let inverse_squared = 1.0 / squared;
        let magnitude = squared.sqrt();
        // 1/|T| itself, not |T|·|T|⁻²: a vertical tension then has t_z = 1 exactly.
        let inverse = 1.0 / magnitude;
        let along = mul_add::<FUSED>(y[3], wx, y[4] * wy) * inverse_squared;
        let (nx, ny, nz) = (mul_add::<FUSED>(-y[3], along, wx), mul_add::<FUSED>(-y[4], along, wy), -y[5] * along);
        let normal_times_magnitude = normal_part_squared::<FUSED>([y[3], y[4], y[5]], wx, wy).sqrt();
        let k = self.half_drag_width_m * density * normal_times_magnitude * inverse;
        let scale = inverse * mul_add::<FUSED>(magnitude, self.compliance_per_n, 1.0);
        [-y[3] * scale, -y[4] * scale, -y[5] * scale, nx * k, ny * k, mul_add::<FUSED>(nz, k, -self.weight_n_m)]
    }

    /// The derivative where T = 0, the tangent taken vertical (or NaN where |T|² is NaN, so
    /// that the step is refused).
    #[cold]
    #[inline(never)]
    fn derivative_at_zero_tension(&self, squared: f64, wind: Vector3<f64>, density: f64) -> [f64; 6] {
        if squared.is_nan() {
            return [f64::NAN; 6];
        }
        let load = self.tether.load_per_length_n_m(&Vector3::z(), &wind, density);
        [0.0, 0.0, -1.0, load.x, load.y, load.z]
    }
}

/// |T|²·|v_n|² for a horizontal v = (v_x, v_y, 0), where v_n = v − t·(t·v) is its part normal to
/// t = T/|T|: T_z²·|v|² + (T_x·v_y − T_y·v_x)² (|T × v|², a sum of squares: no cancellation where
/// t is nearly along v). `FUSED`: with fused multiply-adds ([`mul_add`]).
#[inline(always)]
fn normal_part_squared<const FUSED: bool>([tx, ty, tz]: [f64; 3], vx: f64, vy: f64) -> f64 {
    let cross = mul_add::<FUSED>(tx, vy, -(ty * vx));
    mul_add::<FUSED>(tz * tz, mul_add::<FUSED>(vx, vx, vy * vy), cross * cross)
}

/// Why [`TetherMarch::run`] stopped (it stops at the first of its two limits; a failure is an
/// `Err` instead).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentEnd {
    /// On the stop altitude.
    Altitude,
    /// On the stop arc length.
    ArcLength,
}

/// Steps land this far below a kink altitude, m, so the next step starts on the lower side.
const KINK_LANDING_OFFSET_M: f64 = 1e-6;
/// A step toward a kink is aimed this much past the estimated distance to it, so that it
/// crosses the kink (and lands on it on the dense output) despite the estimate's error: where
/// the tether is too flat for the short landing of [`TetherMarch::land_across_gap`].
const KINK_AIM_FACTOR: f64 = 1.02;
/// Otherwise a step toward a kink is aimed this much short of the estimated distance (whose
/// error is below 1e-3 where it matters: it over-estimates by ≤ 9.5e-4 and under-estimates by
/// ≤ 4.5e-3 on the T1 solve), and the gap left is crossed by one short step in altitude.
const KINK_AIM_SHORT: f64 = 0.998;
/// The gap below an aimed step is crossed in one short step only when it is at most this
/// fraction of the step's own descent (else another full step is aimed at the kink).
const MAX_GAP_FRACTION: f64 = 0.05;
/// The short step in altitude needs the tether this far from horizontal (t_z at least this):
/// dz/ds = −t_z is its divisor.
const MIN_GAP_TANGENT_Z: f64 = 0.05;
/// Fraction of the distance to the drag's nearest branch point a step may span
/// ([`TetherMarch::smooth_reach_m`]; DOP853 at the default tolerance accepts about 0.77 of it
/// where the wind turns between 19 and 20 km on the T1 envelope).
const REACH_FRACTION: f64 = 0.7;
/// The step cap of [`TetherMarch::smooth_reach_m`] never goes below this, m (a wind that really
/// vanishes is a kink the controller steps over by itself).
const MIN_REACH_M: f64 = 50.0;

/// The integration of the tether from the top down, one segment at a time, so the design method
/// can stop at the middle balloon's altitude and choose its volume before going on.
///
/// The stepping API of the solve: [`new`](Self::new) at the top balloon, [`run`](Self::run) to
/// an altitude or arc length, [`attach`](Self::attach) a balloon (or
/// [`apply_force`](Self::apply_force) any point force) where the tether is, and
/// [`finish`](Self::finish) on the ground. Steps land on every seam of the wind and density
/// (module docs); the settings' step and length limits apply across segments.
///
/// # Example
/// The T1 solve written out step by step gives exactly what [`solve_equilibrium`] gives.
/// ```
/// use stratotether::physics::equilibrium::{start_load, SegmentEnd, TetherMarch};
/// use stratotether::prelude::*;
///
/// let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
/// let envelope = read_envelope_path("scenarios/wind/siziwangqi-2019-07-envelope.csv".as_ref())?;
/// let flight = scenario.require_flight()?;
/// let (system, top_m, ground_m) = (&flight.system, flight.target_altitude_m, scenario.site.ground_altitude_m);
/// let environment = Environment::new(envelope.envelope.max_profile(), scenario.density)?;
///
/// let top_load = start_load(&system.top, &environment, top_m).map_err(|f| f.to_string())?;
/// let mut march = TetherMarch::new(&system.tether, &environment, top_m, top_load.force_n, scenario.solver);
/// let middle = system.middle.as_ref().expect("T1 is a tandem");
/// // Down to the middle balloon, L₁₂ below the top; the ground is not reached first.
/// let end = march.run(ground_m, middle.tether_length_below_top_m).map_err(|f| f.to_string())?;
/// assert_eq!(end, SegmentEnd::ArcLength);
/// let at_middle = march.attach(&middle.balloon);
/// let end = march.run(ground_m, f64::INFINITY).map_err(|f| f.to_string())?;
/// assert_eq!(end, SegmentEnd::Altitude);
/// let stepped = march.finish(top_load, Some(at_middle));
///
/// let solved = solve_equilibrium(system, &environment, top_m, ground_m, &scenario.solver)?;
/// assert_eq!(solved.solution(), Some(&stepped));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct TetherMarch<'a> {
    ode: TetherOde<'a>,
    stepper: Dop853<6>,
    settings: SolverSettings,
    /// Kink altitudes in two ascending sets (`Environment::breakpoint_sets_m`).
    kinks_m: [&'a [f64]; 2],
    s: f64,
    y: [f64; 6],
    dy: [f64; 6],
    steps: usize,
    nodes: Vec<TetherNode>,
    max_tension_n: f64,
    max_tension_at: (f64, f64),
    /// ∫|T|/EA ds so far with the elastic option (Simpson's rule on each step), m.
    stretch_m: f64,
    /// Altitude of the top balloon (where the march starts), m.
    top_altitude_m: f64,
    /// Derivative evaluations outside the stepper (start, landings, pieces, point forces).
    restarts: usize,
    /// The next step toward a kink is aimed past it (a gap step was refused: its tether turned
    /// slack or its result was not finite).
    aim_past: bool,
}

impl<'a> TetherMarch<'a> {
    /// Starts at the top balloon at `top_altitude_m` with T(0) = `top_force_n` (Eq. 13), at arc
    /// length 0 and horizontal position (0, 0).
    pub fn new(
        tether: &'a Tether,
        environment: &'a Environment<'a>,
        top_altitude_m: f64,
        top_force_n: Vector3<f64>,
        settings: SolverSettings,
    ) -> Self {
        let piece = environment.piece_at(top_altitude_m);
        let law = environment.piece_law(piece, top_altitude_m);
        let ode = TetherOde::new(tether, environment, piece, law, settings.elastic_tether);
        let y = [0.0, 0.0, top_altitude_m, top_force_n.x, top_force_n.y, top_force_n.z];
        let dy = ode.derivative(0.0, &y);
        let tolerances = Tolerances { relative: settings.relative_tolerance, absolute: settings.absolute_tolerance };
        let kinks_m = environment.breakpoint_sets_m();
        // At most a few steps per smooth piece: no reallocation while recording.
        let kink_count = kinks_m[0].len() + kinks_m[1].len();
        let nodes = if settings.record_profile { Vec::with_capacity(2 * kink_count + 32) } else { Vec::new() };
        let mut march = Self {
            ode,
            stepper: Dop853::new(tolerances, settings.initial_step_m),
            settings,
            kinks_m,
            s: 0.0,
            y,
            dy,
            steps: 0,
            nodes,
            max_tension_n: top_force_n.norm(),
            max_tension_at: (0.0, top_altitude_m),
            stretch_m: 0.0,
            top_altitude_m,
            restarts: 1,
            aim_past: false,
        };
        march.record();
        march
    }

    /// Tether integrated so far, from the top balloon, m.
    pub fn arc_length_m(&self) -> f64 {
        self.s
    }

    /// Integrator steps accepted so far, and right-hand-side evaluations made (all attempts,
    /// dense outputs and restarts): the work of the march, for tests and benchmarks.
    pub fn work(&self) -> (usize, usize) {
        (self.steps, self.stepper.evaluations() + self.restarts)
    }

    /// Tension where the march stands, ENU, N (pointing up along the tether).
    pub fn tension_n(&self) -> Vector3<f64> {
        Vector3::new(self.y[3], self.y[4], self.y[5])
    }

    fn record(&mut self) {
        if self.settings.record_profile {
            self.nodes.push(TetherNode {
                arc_length_m: self.s,
                position_enu_m: Vector3::new(self.y[0], self.y[1], self.y[2]),
                tension_n: self.tension_n(),
            });
        }
    }

    fn failure(&self, reason: FailureReason, altitude_m: f64, arc_length_m: f64) -> Failure {
        Failure { reason, altitude_m, arc_length_m }
    }

    /// The highest landing altitude strictly below the current altitude and not below `stop_m`.
    fn next_target_m(&self, stop_m: f64) -> (f64, bool) {
        let z = self.y[2];
        // The highest kink of each ascending set not at or above z (as offset), then the higher;
        // "not at or above" so that a NaN altitude finds what the descending search found.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let highest_below = |kinks: &[f64]| {
            let below = kinks.partition_point(|&k| !(k - KINK_LANDING_OFFSET_M >= z - KINK_LANDING_OFFSET_M));
            below.checked_sub(1).map(|i| kinks[i])
        };
        let next = match (highest_below(self.kinks_m[0]), highest_below(self.kinks_m[1])) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        match next {
            Some(k) if k - KINK_LANDING_OFFSET_M > stop_m => (k - KINK_LANDING_OFFSET_M, false),
            _ => (stop_m, true),
        }
    }

    /// Integrates down to altitude `stop_altitude_m` or arc length `stop_arc_length_m`
    /// (`f64::INFINITY`: none), whichever comes first, and says which; or to a failure (the
    /// tether horizontal, too long, too many steps), which ends the march.
    pub fn run(&mut self, stop_altitude_m: f64, stop_arc_length_m: f64) -> Result<SegmentEnd, Failure> {
        loop {
            let remaining = stop_arc_length_m - self.s;
            if stop_arc_length_m.is_finite() && remaining <= 1e-9 * stop_arc_length_m.max(1.0) {
                return Ok(SegmentEnd::ArcLength);
            }
            // A step that ended on the stop altitude up to rounding (a calm, straight tether).
            if self.y[2] - stop_altitude_m <= 1e-9 * stop_altitude_m.abs().max(1.0) {
                self.snap_to_altitude(stop_altitude_m);
                return Ok(SegmentEnd::Altitude);
            }
            if self.s >= self.settings.max_tether_length_m {
                let limit_m = self.settings.max_tether_length_m;
                return Err(self.failure(FailureReason::TetherTooLong { limit_m }, self.y[2], self.s));
            }
            if self.steps >= self.settings.max_steps {
                let limit = self.settings.max_steps;
                return Err(self.failure(FailureReason::TooManySteps { limit }, self.y[2], self.s));
            }
            // Each step integrates one smooth piece; entering a new one restarts the derivative.
            if self.enter_piece() {
                self.restart();
            }
            let (target_m, is_stop) = self.next_target_m(stop_altitude_m);
            // Aim the step just short of the next landing altitude (so that the controller never
            // tries, and rejects, steps straddling a kink), then cross the gap left in altitude;
            // where the tether is nearly flat, just past it, and land on the dense output.
            let short = self.ode.compliance_per_n == 0.0 && self.dy[2] <= -MIN_GAP_TANGENT_Z && !self.aim_past;
            self.aim_past = false;
            let aim = if short { KINK_AIM_SHORT } else { KINK_AIM_FACTOR };
            let to_target = aim * self.arc_length_to_descend(self.y[2] - target_m);
            let max_step = remaining
                .min(self.settings.max_tether_length_m - self.s)
                .min(self.settings.max_step_m)
                .min(to_target)
                .min(self.smooth_reach_m())
                .max(1e-9);
            let altitude_m = self.y[2];
            let step = self.stepper.advance(&self.ode, self.s, &self.y, &self.dy, max_step).map_err(
                |OdeError::StepUnderflow { s, .. }| Failure {
                    reason: FailureReason::IntegratorStalled,
                    altitude_m,
                    arc_length_m: s,
                },
            )?;
            self.steps += 1;

            let crosses_target = step.y1[2] <= target_m;
            let slack = step.y1[5] <= 0.0;
            if !(crosses_target || slack || self.ode.compliance_per_n > 0.0) {
                // The common step: nothing to locate, no stretch to integrate, no dense output.
                let (s, y, dy) = (step.s0 + step.h, step.y1, *step.dy1());
                let descent_m = altitude_m - y[2];
                (self.s, self.y, self.dy) = (s, y, dy);
                let gap_m = y[2] - target_m;
                // An aimed step (not cut by the controller or another limit) short of its kink,
                // whose gap ends clearly before the stop arc length (else the next step is cut
                // there).
                let aimed = short && step.h >= to_target;
                let gap_arc_m = gap_m / -dy[2];
                if aimed
                    && gap_m <= MAX_GAP_FRACTION * descent_m
                    && -dy[2] >= MIN_GAP_TANGENT_Z
                    && s + 1.01 * gap_arc_m < stop_arc_length_m
                {
                    if !self.land_across_gap(target_m) {
                        self.aim_past = true;
                        self.record();
                        continue;
                    }
                    if is_stop {
                        self.snap_to_altitude(stop_altitude_m);
                        self.record();
                        return Ok(SegmentEnd::Altitude);
                    }
                }
                self.record();
                continue;
            }
            self.stepper.extend(&self.ode);
            let dense = self.stepper.dense();
            // A crossing the dense output cannot locate is a failure of the solve, not a guess.
            let stalled = self.failure(FailureReason::IntegratorStalled, self.y[2], self.s);
            let theta_target = if crosses_target { dense.crossing(2, target_m).ok_or(stalled)? } else { f64::INFINITY };
            let theta_slack = if slack { dense.crossing(5, 0.0).ok_or(stalled)? } else { f64::INFINITY };

            if slack && theta_slack <= theta_target {
                let at = dense.state(theta_slack);
                return Err(self.failure(FailureReason::TetherHorizontal, at[2], dense.s0() + theta_slack * dense.h()));
            }
            let theta = if crosses_target { theta_target } else { 1.0 };
            let stretch_m = if self.ode.compliance_per_n > 0.0 {
                self.ode.compliance_per_n * tension_integral(&dense, theta)
            } else {
                0.0
            };
            let (s, y) = (dense.s0() + theta * dense.h(), dense.state(theta));
            self.stretch_m += stretch_m;
            if crosses_target {
                self.land(s, y);
                if is_stop {
                    self.snap_to_altitude(stop_altitude_m);
                    self.record();
                    return Ok(SegmentEnd::Altitude);
                }
            } else {
                let end = self.stepper.step();
                (self.s, self.y, self.dy) = (end.s0 + end.h, end.y1, *end.dy1());
            }
            self.record();
        }
    }

    /// Switches the right-hand side to the piece holding the current altitude; true if it changed.
    fn enter_piece(&mut self) -> bool {
        let piece = self.ode.environment.piece_at(self.y[2]);
        if piece == self.ode.piece.get() {
            return false;
        }
        self.ode.piece.set(piece);
        // Expanded about where the integration enters the piece (its top).
        self.ode.law = self.ode.environment.piece_law(piece, self.y[2]);
        true
    }

    /// Arc length over which the tether descends by `drop_m` from here, from the slope and the
    /// curvature of z(s) (the tangent's turn, dt_z/ds = (T_z' − t_z·(t·T'))/|T|); infinite if it
    /// does not descend that far on this estimate.
    fn arc_length_to_descend(&self, drop_m: f64) -> f64 {
        let rate = -self.dy[2];
        if rate <= 0.0 {
            return f64::INFINITY;
        }
        let tension = self.tension_n();
        let load = Vector3::new(self.dy[3], self.dy[4], self.dy[5]);
        // The same in T itself (t = T/|T|): one division, no root, before the step can start.
        let squared = tension.norm_squared();
        let turn = rate * (load.z * squared - tension.z * tension.dot(&load)) / (tension.z * squared);
        // rate·s + ½·turn·s² = drop, in the form without cancellation.
        let discriminant = rate * rate + 2.0 * turn * drop_m;
        if !(turn.is_finite() && discriminant > 0.0) {
            return drop_m / rate;
        }
        2.0 * drop_m / (rate + discriminant.sqrt())
    }

    /// Ends the march at (s, y), taken from an accepted step's dense output: the continuous
    /// extension is accurate to the step's tolerance, so the landing costs one derivative
    /// evaluation (in the piece below) instead of a repeated step.
    fn land(&mut self, s: f64, y: [f64; 6]) {
        (self.s, self.y) = (s, y);
        self.enter_piece();
        self.restart();
    }

    /// Lands on `altitude_m`, a little below the march (an aimed step's gap, at most a few
    /// metres to tens of metres): one classical Runge–Kutta step with the altitude as the
    /// independent variable, dy/dz = f/f_z (arc length included, ds/dz = 1/f_z), in the current
    /// piece. Its error, ∝ gap⁵, is far below the tolerance; it costs three evaluations, as the
    /// dense output would, without the crossing search. Then the derivative in the piece below.
    /// False, and nothing changed, if the result is not finite or the tether turns slack in the
    /// gap (the dense output locates that).
    fn land_across_gap(&mut self, altitude_m: f64) -> bool {
        let dz = altitude_m - self.y[2];
        // dy/dz and ds/dz from f = dy/ds.
        let per_altitude = |f: &[f64; 6]| -> ([f64; 6], f64) {
            let per_z = 1.0 / f[2];
            (f.map(|v| v * per_z), per_z)
        };
        let at = |y: &[f64; 6], k: &[f64; 6], fraction: f64| -> [f64; 6] {
            std::array::from_fn(|i| y[i] + fraction * dz * k[i])
        };
        let (y0, s0) = (self.y, self.s);
        let (k1, q1) = per_altitude(&self.dy);
        let (k2, q2) = per_altitude(&self.ode.derivative(s0, &at(&y0, &k1, 0.5)));
        let (k3, q3) = per_altitude(&self.ode.derivative(s0, &at(&y0, &k2, 0.5)));
        let (k4, q4) = per_altitude(&self.ode.derivative(s0, &at(&y0, &k3, 1.0)));
        self.restarts += 3;
        let mut y: [f64; 6] = std::array::from_fn(|i| y0[i] + dz / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
        y[2] = altitude_m;
        let s = s0 + dz / 6.0 * (q1 + 2.0 * (q2 + q3) + q4);
        if !(y.iter().all(|v| v.is_finite()) && y[5] > 0.0 && s >= s0) {
            return false;
        }
        self.land(s, y);
        true
    }

    /// The derivative where the march stands (after a landing, a new piece or a point force).
    fn restart(&mut self) {
        self.dy = self.ode.derivative(self.s, &self.y);
        self.restarts += 1;
    }

    /// How far the drag stays smooth enough for a full step, m of arc length: a fraction of
    /// the distance to the nearest zero of |w_n(z)|, where w_n = w − (w·t)·t is linear in z over
    /// the piece (t held). |w_n| is a square root of a quadratic in z, and its zeros (complex
    /// where a weak wind turns, as between 18 and 20 km) are branch points no step of an
    /// explicit method can reach past; capping the first attempt there saves rejected ones.
    /// Only the step size depends on it, never the error control.
    fn smooth_reach_m(&self) -> f64 {
        // T_z > 0 (else the march has failed): |T| > 0 and t_z > 0.
        if self.y[5] <= 0.0 {
            return f64::INFINITY;
        }
        // In T itself, as the right-hand side: |T|·|w_n| and |T|·|w_n'| from
        // `normal_part_squared`, and t_z = T_z/|T|: one division and one root.
        let tension = self.tension_n();
        let (wind, slope) = self.ode.law.wind_and_slope(self.y[2]);
        let normal_squared = |v: Vector3<f64>| normal_part_squared::<false>(tension.into(), v.x, v.y);
        let radius_m =
            (normal_squared(wind) * tension.norm_squared() / (normal_squared(slope) * tension.z * tension.z)).sqrt();
        if radius_m.is_nan() {
            return f64::INFINITY;
        }
        (REACH_FRACTION * radius_m).max(MIN_REACH_M)
    }

    /// Moves the end point along the local tangent onto `altitude_m` (a correction of the order
    /// of the dense output's error, far below the tolerance).
    fn snap_to_altitude(&mut self, altitude_m: f64) {
        let tangent_z = -self.dy[2];
        if tangent_z > 0.0 {
            let ds = (self.y[2] - altitude_m) / tangent_z;
            self.s += ds;
            self.stretch_m += ds * self.tension_n().norm() * self.ode.compliance_per_n;
            for i in 0..6 {
                self.y[i] += self.dy[i] * ds;
            }
        }
        self.y[2] = altitude_m;
    }

    /// Adds the pull of `balloon`, evaluated where the tether is now (Eq. 12), and returns the
    /// balloon's state for [`finish`](Self::finish).
    pub fn attach(&mut self, balloon: &Balloon) -> MiddleBalloonState {
        let environment = self.ode.environment;
        let altitude_m = self.y[2];
        let load = balloon.load(&environment.air(altitude_m), &environment.wind_m_s(altitude_m));
        self.apply_force(load.force_n);
        MiddleBalloonState { altitude_m, offset_m: Vector2::new(self.y[0], self.y[1]), load }
    }

    /// Adds a point force (ENU, N) to the tension here.
    pub fn apply_force(&mut self, force_n: Vector3<f64>) {
        for i in 0..3 {
            self.y[3 + i] += force_n[i];
        }
        self.restart();
        let magnitude = self.tension_n().norm();
        if magnitude > self.max_tension_n {
            self.max_tension_n = magnitude;
            self.max_tension_at = (self.s, self.y[2]);
        }
        self.record();
    }

    /// The solution, with positions shifted so that the winch is the horizontal origin: call it
    /// when [`run`](Self::run) stopped on the ground altitude.
    pub fn finish(mut self, top_load: BalloonLoad, middle: Option<MiddleBalloonState>) -> Solution {
        let ground = Vector2::new(self.y[0], self.y[1]);
        for node in &mut self.nodes {
            node.position_enu_m.x -= ground.x;
            node.position_enu_m.y -= ground.y;
        }
        // The march starts at the top balloon, recorded nodes or not (not the
        // altitude of the maximum tension, as a profile without nodes once reported).
        let top_altitude_m = self.top_altitude_m;
        Solution {
            nodes: self.nodes,
            tether_length_m: self.s,
            stretched_tether_length_m: self.s + self.stretch_m,
            top_altitude_m,
            top_offset_m: -ground,
            top_load,
            middle: middle.map(|m| MiddleBalloonState { offset_m: m.offset_m - ground, ..m }),
            ground_tension_n: Vector3::new(self.y[3], self.y[4], self.y[5]),
            max_tension_n: self.max_tension_n,
            max_tension_arc_length_m: self.max_tension_at.0,
            max_tension_altitude_m: self.max_tension_at.1,
            breaking_force_n: self.ode.tether.breaking_force_n,
        }
    }
}

/// ∫|T| ds over the first fraction `theta` of the step (Simpson's rule on the dense output), N·m:
/// the elastic stretch is this × 1/EA.
fn tension_integral(dense: &Dense<'_, 6>, theta: f64) -> f64 {
    if theta <= 0.0 {
        return 0.0;
    }
    let norm = |y: [f64; 6]| Vector3::new(y[3], y[4], y[5]).norm();
    let simpson = norm(dense.state(0.0)) + 4.0 * norm(dense.state(0.5 * theta)) + norm(dense.state(theta));
    theta * dense.h() / 6.0 * simpson
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::envelope_csv::{read_envelope_path, EnvelopeFile};
    use crate::scenario::load::Scenario;
    use std::path::Path;

    /// The T1 scenario and the bundled envelope (whose maximum profile the tests fly).
    fn t1_and_envelope() -> (Scenario, EnvelopeFile) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let scenario = Scenario::load(&root.join("scenarios/t1.toml")).unwrap();
        (scenario, read_envelope_path(&root.join("scenarios/wind/siziwangqi-2019-07-envelope.csv")).unwrap())
    }

    #[test]
    fn right_hand_side_is_the_tether_load_of_eqs_6_and_7() {
        let (_, envelope) = t1_and_envelope();
        let environment = Environment::standard(envelope.envelope.max_profile());
        let tether = Tether::from_catalogue(12.0, 1.17).unwrap();
        for (z, tension) in
            [(25_000.0, [3.0e4, 50.0, 2.6e4]), (19_700.0, [-2.0e4, 9.0e3, 1.5e4]), (4_000.0, [0.0, 0.0, 1e4])]
        {
            let piece = environment.piece_at(z);
            let ode = TetherOde::new(&tether, &environment, piece, environment.piece_law(piece, z), false);
            let y = [10.0, -20.0, z, tension[0], tension[1], tension[2]];
            let dy = ode.derivative(0.0, &y);
            let t = Vector3::new(tension[0], tension[1], tension[2]);
            let load =
                tether.load_per_length_n_m(&t.normalize(), &environment.wind_m_s(z), environment.air_density_kg_m3(z));
            let tangent = -t.normalize();
            for i in 0..3 {
                assert!((dy[i] - tangent[i]).abs() < 1e-15, "{z} m, dr/ds[{i}]");
                assert!(
                    (dy[3 + i] - load[i]).abs() <= 1e-13 * load.norm(),
                    "{z} m, dT/ds[{i}]: {} vs {}",
                    dy[3 + i],
                    load[i]
                );
            }
        }
    }

    /// The work of the T1 solve at the envelope maximum (the speed work's solve): a guard against a change
    /// that silently costs steps (before DOP853: 75 steps, about 540 evaluations).
    /// Every kink between the ground and the top is landed on exactly (the short step in
    /// altitude across an aimed step's gap), and the state there agrees with a solve at a
    /// thousandfold tighter tolerance: positions to 1 mm, tensions to 1e-8 of the largest.
    #[test]
    fn landings_on_the_kinks_are_exact_and_accurate() {
        let (scenario, envelope) = t1_and_envelope();
        let flight = scenario.require_flight().unwrap();
        let environment = Environment::standard(envelope.envelope.max_profile());
        let solve = |settings: SolverSettings| {
            let outcome = solve_equilibrium(&flight.system, &environment, 30_000.0, 1440.0, &settings).unwrap();
            outcome.solution().unwrap().clone()
        };
        let (default, tight) = (solve(scenario.solver), solve(scenario.solver.with_tolerance_scaled(1e-3)));
        let at = |solution: &Solution, altitude_m: f64| {
            *solution
                .nodes
                .iter()
                .find(|n| n.position_enu_m.z == altitude_m)
                .unwrap_or_else(|| panic!("no node at {altitude_m} m"))
        };
        let [samples, seams] = environment.breakpoint_sets_m();
        let kinks: Vec<f64> = samples.iter().chain(seams).filter(|&&k| k > 1441.0 && k < 29_999.0).copied().collect();
        assert!(kinks.len() >= 15, "{kinks:?}");
        for kink in kinks {
            let (a, b) = (at(&default, kink - KINK_LANDING_OFFSET_M), at(&tight, kink - KINK_LANDING_OFFSET_M));
            // Positions are relative to the winch: compare them from the top balloon's offset.
            let (pa, pb) = (a.position_enu_m.xy() - default.top_offset_m, b.position_enu_m.xy() - tight.top_offset_m);
            assert!((pa - pb).norm() < 1e-3, "{kink} m: {pa} vs {pb}");
            assert!(
                (a.arc_length_m - b.arc_length_m).abs() < 1e-3,
                "{kink} m: {} vs {}",
                a.arc_length_m,
                b.arc_length_m
            );
            assert!((a.tension_n - b.tension_n).norm() < 1e-8 * default.max_tension_n, "{kink} m");
        }
    }

    /// A gap step across which the tether would turn slack is refused and changes nothing (the
    /// march then aims past the kink and locates T_z = 0 on the dense output).
    #[test]
    fn a_gap_step_that_turns_slack_is_refused() {
        let (scenario, envelope) = t1_and_envelope();
        let flight = scenario.require_flight().unwrap();
        let environment = Environment::standard(envelope.envelope.max_profile());
        // Nearly horizontal at the top: 50 N up against 30 kN east, a tether weight of ~1 N/m.
        let top = Vector3::new(3.0e4, 0.0, 50.0);
        let mut march = TetherMarch::new(&flight.system.tether, &environment, 30_000.0, top, scenario.solver);
        assert!(!march.land_across_gap(29_000.0));
        assert_eq!((march.arc_length_m(), march.tension_n(), march.y[2]), (0.0, top, 30_000.0));
    }

    #[test]
    fn t1_solve_at_the_maximum_wind_takes_few_steps() {
        let (scenario, envelope) = t1_and_envelope();
        let flight = scenario.require_flight().unwrap();
        let environment = Environment::standard(envelope.envelope.max_profile());
        let system = &flight.system;
        let top_load = start_load(&system.top, &environment, 30_000.0).unwrap();
        let mut march = TetherMarch::new(&system.tether, &environment, 30_000.0, top_load.force_n, scenario.solver);
        let middle = system.middle.as_ref().unwrap();
        assert_eq!(march.run(1440.0, middle.tether_length_below_top_m), Ok(SegmentEnd::ArcLength));
        march.attach(&middle.balloon);
        assert_eq!(march.run(1440.0, f64::INFINITY), Ok(SegmentEnd::Altitude));
        let (steps, evaluations) = march.work();
        eprintln!("T1 at the maximum wind: {steps} steps, {evaluations} evaluations");
        assert!(steps <= 40 && evaluations <= 600, "{steps} steps, {evaluations} evaluations");
    }
}
