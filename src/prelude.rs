//! The common types and entry points in one `use`: `use stratotether::prelude::*;`.
//!
//! Loading a scenario and its wind, solving one equilibrium, designing a system, sweeping a
//! parameter and replaying a series need the names below and nothing else; the modules they come
//! from hold the rest.
//!
//! # Example
//! ```
//! use stratotether::prelude::*;
//!
//! let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
//! let envelope = read_envelope_path("scenarios/wind/siziwangqi-2019-07-envelope.csv".as_ref())?;
//! let flight = scenario.require_flight()?;
//! let environment = Environment::new(envelope.envelope.max_profile(), scenario.density)?;
//! let outcome = solve_equilibrium(
//!     &flight.system,
//!     &environment,
//!     flight.target_altitude_m,
//!     scenario.site.ground_altitude_m,
//!     &scenario.solver,
//! )?;
//! let solution = outcome.solution().expect("T1 holds at the envelope's maximum wind");
//! assert!(solution.safety_factor() > 2.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use crate::design::method::{design_system, max_safety_factor, Design, DesignOutcome, DesignSpec};
pub use crate::design::sweep::{sweep, Stage, SweepBase, SweepParameter, SweepPoint, WindDirection};
pub use crate::design::table4::table4;
pub use crate::io::envelope_csv::{read_envelope_path, EnvelopeFile};
pub use crate::io::wind_file::read_wind_series;
pub use crate::launch::liftoff::{lift_off, LiftoffSettings};
pub use crate::launch::screen::{launch_windows, screen_launches, LaunchClass, Thresholds};
pub use crate::mission::flight::Mission;
pub use crate::mission::replay::{replay, InstantRecord, Replay, ReplayInstant, ReplaySettings, ReplaySummary};
pub use crate::observe::{Observer, ObserverError, ObserverMode, Observers};
pub use crate::physics::balloon::Balloon;
pub use crate::physics::environment::{DensitySource, Environment};
pub use crate::physics::equilibrium::{
    solve_equilibrium, Failure, Solution, SolveOutcome, SolverSettings, TetherSystem,
};
pub use crate::physics::tether::Tether;
pub use crate::physics::wind::WindProfile;
pub use crate::scenario::load::Scenario;
pub use crate::weather::envelope::{EnvelopeLevel, WindEnvelope};
pub use crate::weather::series::WindSeries;
