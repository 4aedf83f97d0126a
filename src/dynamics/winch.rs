//! The ground winch: pays out or hauls in the tether toward a target length under a rate and an
//! acceleration limit.
//!
//! The winch drives the paid-out (unstretched) length L toward its target with the time-optimal
//! bang-bang law in continuous time: it accelerates at a_max toward the target until it reaches
//! v_max or the braking curve v = √(2·a_max·e) (e the remaining length), cruises at v_max, and
//! brakes at a_max along the curve to stop on the target. [`WinchState::advance`] integrates this
//! law exactly over a step, phase by phase (each phase has constant acceleration), so the paid-out
//! length at any time does not depend on the integrator's step: a lift-off whose steps are seconds
//! long pays out the same cable at the same instants as one whose steps are milliseconds. A rate
//! above a lowered limit (a payout schedule's next band) is braked to it at a_max. It never exceeds
//! either limit and arrives without overshoot.

/// The winch's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Winch {
    /// Largest payout or haul-in speed, m/s (default 2 m/s).
    pub max_rate_m_s: f64,
    /// Largest change of that speed, m/s² (default 0.1 m/s²).
    pub max_acceleration_m_s2: f64,
}

impl Default for Winch {
    fn default() -> Self {
        Self { max_rate_m_s: 2.0, max_acceleration_m_s2: 0.1 }
    }
}

/// The winch at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinchState {
    /// Unstretched tether length paid out, m.
    pub length_m: f64,
    /// Payout speed, m/s (negative: hauling in).
    pub rate_m_s: f64,
    /// Length the winch drives toward, m.
    pub target_length_m: f64,
}

impl WinchState {
    /// A winch at rest holding `length_m`.
    pub fn holding(length_m: f64) -> Self {
        Self { length_m, rate_m_s: 0.0, target_length_m: length_m }
    }

    /// Advances by `dt_s` under the limits of `winch`, exactly (see the module notes).
    pub fn advance(&mut self, winch: &Winch, dt_s: f64) {
        let (max_rate, a) = (winch.max_rate_m_s, winch.max_acceleration_m_s2);
        let mut left = dt_s;
        // Each pass runs one phase of constant acceleration to its end or to the end of the step;
        // a step holds at most accelerate, cruise, brake (and a reversal after an overshoot).
        for _ in 0..MAX_PHASES {
            if left <= 0.0 {
                break;
            }
            let error = self.target_length_m - self.length_m;
            if error.abs() <= ARRIVED_M && self.rate_m_s.abs() <= ARRIVED_M_S {
                self.length_m = self.target_length_m;
                self.rate_m_s = 0.0;
                return;
            }
            // The frame toward the target: e ≥ 0 left to go, v the rate toward it.
            let toward = if error != 0.0 { error.signum() } else { -self.rate_m_s.signum() };
            let (e, v) = (error * toward, self.rate_m_s * toward);
            let (acceleration, duration) = phase(e, v, max_rate, a);
            let tau = duration.min(left);
            self.length_m += toward * (v * tau + 0.5 * acceleration * tau * tau);
            self.rate_m_s = toward * (v + acceleration * tau);
            left -= tau;
        }
    }
}

impl WinchState {
    /// Time until the winch's acceleration next changes (it reaches its rate limit, the braking
    /// curve, or its target), s (infinite while it holds): where an implicit step lands, so that
    /// the payout's kinks fall on step boundaries.
    pub fn phase_left_s(&self, winch: &Winch) -> f64 {
        let error = self.target_length_m - self.length_m;
        if error.abs() <= ARRIVED_M && self.rate_m_s.abs() <= ARRIVED_M_S {
            return f64::INFINITY;
        }
        let toward = if error != 0.0 { error.signum() } else { -self.rate_m_s.signum() };
        phase(error * toward, self.rate_m_s * toward, winch.max_rate_m_s, winch.max_acceleration_m_s2).1
    }
}

/// Most phases integrated in one step.
const MAX_PHASES: usize = 8;
/// Within this much of its target, and this slow, the winch holds it, m and m/s.
const ARRIVED_M: f64 = 1e-9;
const ARRIVED_M_S: f64 = 1e-9;

/// The acceleration toward the target (m/s²) and how long it lasts (s) for a winch `e` ≥ 0 from
/// its target at rate `v` toward it, with limits `max_rate` and `a`.
fn phase(e: f64, v: f64, max_rate: f64, a: f64) -> (f64, f64) {
    // On or above the braking curve v² = 2·a·e (rounding allowed): brake until it stops.
    if v > 0.0 && v * v >= 2.0 * a * e * (1.0 - 1e-12) {
        return (-a, v / a);
    }
    // Faster than the limit (lowered): brake to it. Below the curve braking at a keeps below it.
    if v > max_rate {
        return (-a, (v - max_rate) / a);
    }
    // Below the limit: accelerate until the limit or the braking curve, whichever comes first.
    if v < max_rate {
        let to_limit = (max_rate - v) / a;
        let to_curve = (-v + (0.5 * (v * v + 2.0 * a * e)).sqrt()) / a;
        return (a, to_limit.min(to_curve).max(0.0));
    }
    // At the limit: cruise to the braking curve.
    (0.0, ((e - max_rate * max_rate / (2.0 * a)) / max_rate).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn pays_out_within_its_limits_and_stops_on_the_target() {
        let winch = Winch { max_rate_m_s: 2.0, max_acceleration_m_s2: 0.1 };
        let mut state = WinchState { target_length_m: 1_100.0, ..WinchState::holding(1_000.0) };
        let dt = 0.01;
        let mut previous = state;
        let mut peak_rate: f64 = 0.0;
        let mut time = 0.0;
        while time < 200.0 {
            state.advance(&winch, dt);
            assert!(state.rate_m_s.abs() <= 2.0 + 1e-12);
            assert!((state.rate_m_s - previous.rate_m_s).abs() <= 0.1 * dt + 1e-12);
            assert!(state.length_m <= 1_100.0 + 1e-9, "overshoot to {}", state.length_m);
            peak_rate = peak_rate.max(state.rate_m_s);
            previous = state;
            time += dt;
        }
        assert_relative_eq!(state.length_m, 1_100.0, epsilon = 1e-9);
        assert_eq!(state.rate_m_s, 0.0);
        assert_relative_eq!(peak_rate, 2.0, epsilon = 1e-9);
        // Minimum time: 20 s to reach 2 m/s, 20 s to stop (40 m), 60 m at 2 m/s: 70 s in all.
        let mut s = WinchState { target_length_m: 1_100.0, ..WinchState::holding(1_000.0) };
        let mut t = 0.0;
        while s.length_m < 1_100.0 - 1e-9 {
            s.advance(&winch, dt);
            t += dt;
        }
        assert_relative_eq!(t, 70.0, max_relative = 0.01);
    }

    #[test]
    fn the_payout_does_not_depend_on_the_step() {
        // Accelerating, cruising, braking onto the target: the same length at the same instants
        // whatever the step (to rounding), and the closed form at each phase's end.
        let winch = Winch { max_rate_m_s: 5.0, max_acceleration_m_s2: 0.1 };
        let start = WinchState { target_length_m: 1_000.0, ..WinchState::holding(0.0) };
        let at = |dt: f64, time: f64| {
            let mut s = start;
            for _ in 0..(time / dt).round() as usize {
                s.advance(&winch, dt);
            }
            s
        };
        // 50 s at 0.1 m/s² (125 m), cruise 750 m (150 s), 50 s of braking (125 m): 250 s.
        for (time, length) in [(30.0, 45.0), (50.0, 125.0), (120.0, 475.0), (230.0, 980.0), (250.0, 1_000.0)] {
            for dt in [0.01, 0.5, 2.0, 10.0] {
                let s = at(dt, time);
                assert!((s.length_m - length).abs() < 1e-6, "dt {dt}, t {time}: {s:?}");
            }
        }
        assert_eq!(at(2.0, 260.0), WinchState { length_m: 1_000.0, rate_m_s: 0.0, target_length_m: 1_000.0 });
        // A lowered limit is braked to at the acceleration limit.
        let mut s = at(1.0, 120.0);
        s.advance(&Winch { max_rate_m_s: 3.0, ..winch }, 10.0);
        assert_relative_eq!(s.rate_m_s, 4.0, epsilon = 1e-9);
        s.advance(&Winch { max_rate_m_s: 3.0, ..winch }, 20.0);
        assert_relative_eq!(s.rate_m_s, 3.0, epsilon = 1e-9);
    }
}
