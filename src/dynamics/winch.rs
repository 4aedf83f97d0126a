//! The ground winch: pays out or hauls in the tether toward a target length under a rate and an
//! acceleration limit.
//!
//! The winch drives the paid-out (unstretched) length L toward its target with the time-optimal
//! bang-bang law: the rate it asks for is sign(e)·min(v_max, √(2·a_max·|e|)) with e the remaining
//! length, and the rate changes toward it by at most a_max·Δt per step. It arrives without
//! overshoot (to within a_max·Δt² per step) and never exceeds either limit.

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

    /// Advances by `dt_s` under the limits of `winch`.
    pub fn advance(&mut self, winch: &Winch, dt_s: f64) {
        let error = self.target_length_m - self.length_m;
        let a = winch.max_acceleration_m_s2;
        // Land on the target rather than creep toward it: slow, and within one step of it.
        if error != 0.0 && self.rate_m_s.abs() <= a * dt_s && error.abs() <= (self.rate_m_s.abs() + a * dt_s) * dt_s {
            self.length_m = self.target_length_m;
            self.rate_m_s = 0.0;
            return;
        }
        // The speed from which the winch can still stop on the target, less one step of braking.
        let stopping = ((2.0 * a * error.abs()).sqrt() - a * dt_s).max(0.0);
        let wanted = error.signum() * winch.max_rate_m_s.min(stopping);
        let change = (wanted - self.rate_m_s).clamp(-a * dt_s, a * dt_s);
        self.rate_m_s += change;
        self.length_m += self.rate_m_s * dt_s;
    }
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
}
