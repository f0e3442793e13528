//! Motor dynamics: each rotor's speed follows its command with a first-order
//! lag, `d Omega/dt = (Omega_cmd - Omega) / tau`.
//!
//! With the command held over a step of length `h` the lag has the exact
//! solution `Omega(t + h) = Omega_cmd + (Omega(t) - Omega_cmd) exp(-h/tau)`,
//! used here as it stands: there is no integration error, only roundoff,
//! and advancing by `h1` then `h2` equals advancing by `h1 + h2` to
//! roundoff, so a step split at a controller update changes nothing. The
//! same formula gives the speed at any time `s` inside a step.

/// The lag of the rotor speeds behind their commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorLag {
    /// Time constant tau, s; `None` means the rotors follow their commands
    /// at once. Published Crazyflie-class values are 0.03 to 0.07 s.
    time_constant: Option<f64>,
}

/// A time constant that is not a positive finite number of seconds.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("motor time constant {0} s: expected a positive finite number of seconds")]
pub struct BadTimeConstant(pub f64);

impl MotorLag {
    /// Rotors that follow their commands at once.
    pub const INSTANT: MotorLag = MotorLag {
        time_constant: None,
    };

    /// A lag of time constant `tau`, s (`None`: instant).
    pub fn new(time_constant: Option<f64>) -> Result<Self, BadTimeConstant> {
        match time_constant {
            Some(tau) if !(tau.is_finite() && tau > 0.0) => Err(BadTimeConstant(tau)),
            _ => Ok(MotorLag { time_constant }),
        }
    }

    /// The time constant, s, if any.
    pub fn time_constant(&self) -> Option<f64> {
        self.time_constant
    }

    /// Rotor speeds, rpm, a time `h >= 0` s after they were `rpm` with
    /// `command` held throughout. Instant: `command` itself, bit for bit.
    /// Each result lies between its start and its command (the exact
    /// solution does; the bound also absorbs roundoff), so speeds within
    /// the rotor limits stay within them.
    pub fn advance(&self, rpm: &[f64; 4], command: &[f64; 4], h: f64) -> [f64; 4] {
        let Some(tau) = self.time_constant else {
            return *command;
        };
        let decay = (-h / tau).exp();
        let mut next = [0.0; 4];
        for i in 0..4 {
            let (start, target) = (rpm[i], command[i]);
            let exact = target + (start - target) * decay;
            next[i] = exact.clamp(start.min(target), start.max(target));
        }
        next
    }
}

impl Default for MotorLag {
    fn default() -> Self {
        Self::INSTANT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TAU: f64 = 0.05;

    #[test]
    fn an_instant_motor_is_its_command_bit_for_bit() {
        let command = [14_480.123_456_789, 0.0, 21_702.0, 1e-300];
        let start = [3.0, 20_000.0, -0.0, 7.5];
        for h in [0.0, 1e-12, 1e-3, 1.0] {
            assert_eq!(MotorLag::INSTANT.advance(&start, &command, h), command);
        }
        assert_eq!(MotorLag::new(None), Ok(MotorLag::INSTANT));
        assert_eq!(MotorLag::default(), MotorLag::INSTANT);
    }

    #[test]
    fn a_step_in_command_follows_one_minus_exp_exactly_over_many_steps() {
        // Each step adds a few ulp of the command; the lag contracts old
        // errors by exp(-h/tau) a step, so they sum to at most about
        // tau/h steps' worth; exp(-h/tau)^n against exp(-n h/tau) adds
        // n ulp relative on a term that is at most ~tau/h ulp absolute.
        // Bound: 8 (tau/h) ulp of the command.
        let lag = MotorLag::new(Some(TAU)).unwrap();
        let h = 1e-4;
        let command = [21_702.0, 14_480.0, 1.0, 0.0];
        let mut rpm = [0.0; 4];
        let bound = 8.0 * (TAU / h) * f64::EPSILON;
        let mut worst = 0.0_f64;
        for n in 1..=20_000 {
            rpm = lag.advance(&rpm, &command, h);
            let t = n as f64 * h;
            for i in 0..4 {
                let expected = command[i] * -(-t / TAU).exp_m1();
                let err = (rpm[i] - expected).abs();
                assert!(err <= bound * command[i], "n {n} rotor {i}: {err}");
                if command[i] > 0.0 {
                    worst = worst.max(err / command[i]);
                }
            }
        }
        eprintln!("motor lag step: worst relative error {worst:e} (bound {bound:e})");
        assert_eq!(rpm[3], 0.0);
    }

    #[test]
    fn a_lag_step_split_in_two_is_the_whole_step_to_roundoff() {
        let lag = MotorLag::new(Some(TAU)).unwrap();
        let start = [0.0, 21_702.0, 14_480.0, 10_000.0];
        let command = [21_702.0, 0.0, 14_480.0, 12_345.0];
        for (h1, h2) in [(1e-3, 1e-3), (3.7e-4, 1.63e-3), (0.01, 0.2)] {
            let whole = lag.advance(&start, &command, h1 + h2);
            let split = lag.advance(&lag.advance(&start, &command, h1), &command, h2);
            for i in 0..4 {
                let err = (whole[i] - split[i]).abs();
                assert!(
                    err <= 8.0 * f64::EPSILON * 21_702.0,
                    "{h1} {h2} rotor {i}: {err}"
                );
            }
        }
    }

    #[test]
    fn a_lagged_speed_never_passes_its_command_or_leaves_the_limits() {
        let lag = MotorLag::new(Some(0.03)).unwrap();
        let limits = [0.0, 21_702.0];
        for &start in &limits {
            for &target in &limits {
                let mut rpm = [start; 4];
                for k in 0..2_000 {
                    let h = 1e-5 * (1 + k % 7) as f64;
                    rpm = lag.advance(&rpm, &[target; 4], h);
                    for r in rpm {
                        assert!((0.0..=21_702.0).contains(&r), "{r}");
                        assert!(r >= start.min(target) && r <= start.max(target));
                    }
                }
            }
        }
        // h = 0: no change at all.
        let rpm = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(lag.advance(&rpm, &[9.0; 4], 0.0), rpm);
    }

    #[test]
    fn a_time_constant_that_is_not_positive_and_finite_is_refused() {
        for tau in [0.0, -0.05, f64::NAN, f64::INFINITY, -0.0] {
            assert!(MotorLag::new(Some(tau)).is_err(), "{tau}");
        }
        assert_eq!(
            MotorLag::new(Some(0.05)).unwrap().time_constant(),
            Some(0.05)
        );
    }
}
