//! The firmware's controllers (`crazyflie-*` laws) flown in closed loop:
//! the PID's altitude loop against its linearised discrete-time closed
//! form, the hover offsets and integrator values that the firmware's
//! assumed mass and thrust base leave on this plant, the gyro filter
//! against the rate loops' derivative terms, and each law holding a hover,
//! settling a step, tracking a circle and turning out a yaw error.

use nalgebra::Vector3;
use quadframe::scenario::Scenario;
use quadframe::sim::control::crazyflie::mellinger::Mellinger;
use quadframe::sim::control::crazyflie::pid::Pid;
use quadframe::sim::control::crazyflie::stabilizer::Crazyflie;
use quadframe::sim::control::crazyflie::{Control, Firmware};
use quadframe::sim::control::{Actuation, ControlLaw, Flat};
use quadframe::sim::dynamics::Model;
use quadframe::sim::{Integrator, RotorLayout, RotorSpin, Sample, State, VehicleParams, Wrench};

use super::samples;

/// Every firmware law.
const LAWS: [&str; 5] = [
    "crazyflie-pid",
    "crazyflie-mellinger",
    "crazyflie-lee",
    "crazyflie-brescianini",
    "crazyflie-indi",
];

/// The samples of a closed-loop run of the default vehicle with the
/// Crazyflie's rotor spin under `law` with `keys` (lines of its
/// `[controller]` table), from `initial` (lines of `[initial]`),
/// following `reference` (lines of `[reference]`), for `duration` s in
/// 1 ms steps, sampled at 100 Hz.
fn flown(law: &str, keys: &str, initial: &str, reference: &str, duration: f64) -> Vec<Sample> {
    let text = format!(
        "duration = {duration}\ndt = 0.001\nfps = 100\n[vehicle]\nspin = \"crazyflie\"\n\
         [initial]\n{initial}\n[controller]\ntype = \"{law}\"\n{keys}\n\
         [reference]\n{reference}\n"
    );
    let scenario = Scenario::parse("test.toml", &text, "test").expect("the scenario parses");
    samples(&scenario.spec())
}

/// Holding 1 m up over the origin.
const HOLD: &str = "type = \"setpoint\"\nposition = [0, 0, -1]";
/// Holding 1 m up and 1 m north of the origin.
const STEP: &str = "type = \"setpoint\"\nposition = [1, 0, -1]";
/// At rest, level, 1 m up over the origin.
const AT_HOLD: &str = "position = [0, 0, -1]";

/// The largest position error `|x - xd|` from time `t0` on, m.
fn error_after(run: &[Sample], t0: f64) -> f64 {
    run.iter()
        .filter(|s| s.t >= t0 - 1e-9)
        .map(|s| s.control.expect("closed loop").position_error.norm())
        .fold(0.0, f64::max)
}

/// The yaw angle, rad (ZYX, NED).
fn yaw(s: &Sample) -> f64 {
    let r = s.state.rotation;
    r[(1, 0)].atan2(r[(0, 0)])
}

/// The root mean square of the body rate's magnitude over `[t0, t1)`,
/// rad/s.
fn rate_rms(run: &[Sample], t0: f64, t1: f64) -> f64 {
    let window: Vec<f64> = run
        .iter()
        .filter(|s| s.t >= t0 - 1e-9 && s.t < t1 - 1e-9)
        .map(|s| s.state.body_rate.norm_squared())
        .collect();
    (window.iter().sum::<f64>() / window.len() as f64).sqrt()
}

/// The gym-pybullet-drones PWM map the laws fly by default, rpm =
/// slope pwm + offset (`PwmMap::GYM`).
const PWM_SLOPE: f64 = 0.2685;
const PWM_OFFSET: f64 = 4070.3;

/// The PWM, as a real number, at which the plant's four rotors hold its
/// weight: `Omega_h = sqrt(m g / (4 c_T))`, `p_h = (Omega_h - offset) /
/// slope`; 38,771.9 at the default 0.027 kg.
fn hover_pwm(p: &VehicleParams) -> f64 {
    let omega = (p.mass * p.gravity / (4.0 * p.thrust_coefficient)).sqrt();
    (omega - PWM_OFFSET) / PWM_SLOPE
}

/// A firmware law flying the default vehicle (Crazyflie spin) by hand, one
/// 1 ms RKMK4 step per stabilizer tick, so that a test can change the
/// reference between ticks and read the loop's last tick.
struct Rig<F: Firmware> {
    params: VehicleParams,
    model: Model,
    layout: RotorLayout,
    law: Crazyflie<F>,
    state: State,
}

impl<F: Firmware> Rig<F> {
    fn new(law: Crazyflie<F>, position: Vector3<f64>) -> Self {
        let params = VehicleParams {
            spin: RotorSpin::Crazyflie,
            ..VehicleParams::default()
        };
        let mut state = State::at_rest();
        state.position = position;
        Rig {
            model: Model::new(params),
            layout: RotorLayout::of(&params),
            params,
            law,
            state,
        }
    }

    /// One tick and one step towards `reference`.
    fn step(&mut self, reference: &Flat) {
        let Actuation::Rotors(mixed) = self.law.command(&self.params, &self.state, reference)
        else {
            panic!("a firmware law chooses its rotor speeds");
        };
        let wrench = Wrench::from_rotors(&self.params, &self.layout, &mixed.rpm);
        self.state = Integrator::Rkmk4.step(&self.model, &self.state, &wrench, 1e-3);
    }

    /// `n` ticks towards `reference`.
    fn run(&mut self, reference: &Flat, n: usize) {
        for _ in 0..n {
            self.step(reference);
        }
    }

    /// The legacy thrust command of the last tick, PWM counts.
    fn thrust(&self) -> f64 {
        match self.law.last_tick().control {
            Control::Legacy { thrust, .. } => f64::from(thrust),
            Control::ForceTorque { .. } => panic!("a legacy-mode law"),
        }
    }
}

/// The PID with `keys` set, as `[controller]` would set them.
fn pid_with(keys: &[(&str, f64)]) -> Crazyflie<Pid> {
    let mut law = Crazyflie::new(Pid::new());
    for &(name, value) in keys {
        assert!(law.set_gain(name, Vector3::repeat(value)), "{name}");
    }
    law
}

/// The response of the linearised z chain of the firmware PID to a step
/// of `step` m (up) in its altitude setpoint, at each 100 Hz position tick
/// from the tick where the new setpoint is first read: the deviations
/// `(z, vz)` (m, m/s, z up) from hover before that tick's command acts.
///
/// The chain, at the position ticks `k` (every 10th 1 kHz tick, step
/// `h = 0.01` s), in deviations from hover with `r` the setpoint step
/// (`pid.rs`; the x, y and attitude loops see nothing on a level,
/// vertical flight with four equal rotors, and the z loops' derivative
/// gains are 0, so their 20 Hz derivative filters, on by default, change
/// nothing):
///
/// ```text
/// e_p   = r - z_k                       position error, m
/// I_p'  = I_p + h e_p                   its integral (updated first)
/// v_sp  = kp_z e_p + ki_z I_p'          kp_z = 2, ki_z = 0.5
/// e_v   = v_sp - v_k
/// I_v'  = I_v + h e_v
/// u     = kpv_z e_v + kiv_z I_v'        kpv_z = 25, kiv_z = 15
/// p     = 1000 u + thrust_base          PWM (the same to all four motors)
/// ```
///
/// The plant: `Omega = s p + c` (the PWM map, `s` = 0.2685 rpm/count),
/// `a = 4 c_T Omega^2 / m - g` (z up), linearised at hover:
/// `a = K u` with `K = 1000 * 8 c_T Omega_h s / m` (0.3638 m/s^2 per unit
/// of `u` at 0.027 kg). The thrust is held for the 10 ms between position
/// ticks (the 1 kHz loop resends it; the attitude ticks between change
/// nothing here), so the plant's exact zero-order-hold discretisation is
///
/// ```text
/// z_{k+1} = z_k + h v_k + h^2/2 a_k      v_{k+1} = v_k + h a_k
/// ```
///
/// Together: `x_{k+1} = A x_k + B r` in `x = (z, v, I_p, I_v)`, the
/// closed form this recurrence steps exactly.
fn linear_z_response(p: &VehicleParams, step: f64, ticks: usize) -> Vec<(f64, f64)> {
    let h = 0.01;
    let omega = (p.mass * p.gravity / (4.0 * p.thrust_coefficient)).sqrt();
    let k = 1000.0 * 8.0 * p.thrust_coefficient * omega * PWM_SLOPE / p.mass;
    let (mut z, mut v, mut ip, mut iv) = (0.0, 0.0, 0.0, 0.0);
    let mut out = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        out.push((z, v));
        let ep = step - z;
        ip += h * ep;
        let ev = 2.0 * ep + 0.5 * ip - v;
        iv += h * ev;
        let a = k * (25.0 * ev + 15.0 * iv);
        z += h * v + h * h / 2.0 * a;
        v += h * a;
    }
    out
}

/// The largest difference, over 10 s after a step of `step` m up in the
/// altitude setpoint of a PID settled in hover 1 m up, between the
/// simulated altitude's deviation and the linear model's, m; and the
/// largest deviation. The deviation is taken from an identical run
/// without the step, so that what is left of the settling cancels.
fn pid_altitude_step_difference(step: f64) -> (f64, f64) {
    let start = Vector3::new(0.0, 0.0, -1.0);
    let hold = Flat::hold(start, 0.0);
    let mut settled = Rig::new(pid_with(&[]), start);
    // 60 s: the slowest mode (the position integral, about ki/kp = 0.25
    // 1/s) has decayed by e^-15. The last tick is 60,000; the next
    // position tick reads the new setpoint.
    settled.run(&hold, 60_000 - 1);
    assert_eq!((settled.law.last_tick().tick + 1) % 10, 0);
    let mut stepped = Rig::new(settled.law.clone(), start);
    stepped.state = settled.state;
    let moved = Flat::hold(start - Vector3::new(0.0, 0.0, step), 0.0);
    let model = linear_z_response(&settled.params, step, 1000);
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for &(z, _) in &model {
        let deviation = -(stepped.state.position.z - settled.state.position.z);
        worst = worst.max((deviation - z).abs());
        largest = largest.max(deviation.abs());
        stepped.run(&moved, 10);
        settled.run(&hold, 10);
    }
    (worst, largest)
}

#[test]
fn the_pids_altitude_loop_follows_its_linearised_closed_form_to_second_order() {
    // A 1 cm step: the PWM moves by up to 500 counts, the rotor speed by
    // up to 0.9 %, for the first few ticks only, so the thrust's
    // curvature (Omega^2) leaves an error of second order in the
    // amplitude; the motors' integer PWM (truncated, 1 count =
    // 3.6e-4 m/s^2 for at most 10 ms) adds about 1e-7 m. Measured:
    // 3.5e-6 m of a 10.8 mm peak at 1 cm, 1.41e-5 m at 2 cm (4.05 times:
    // second order). The bound, 1e-5 m, is 1e-3 of the step, 3 times the
    // measured difference; doubling the step must quadruple it.
    let (d1, peak1) = pid_altitude_step_difference(0.01);
    let (d2, peak2) = pid_altitude_step_difference(0.02);
    eprintln!("1 cm: diff {d1:.3e} of {peak1:.4e}; 2 cm: diff {d2:.3e} of {peak2:.4e}");
    assert!(peak1 > 0.01 && peak1 < 0.02, "peak {peak1}");
    assert!(d1 < 1e-5, "1 cm step: {d1:e} m from the linear model");
    let ratio = d2 / d1;
    assert!(
        (3.0..5.0).contains(&ratio),
        "2 cm / 1 cm difference {ratio}"
    );
}

#[test]
fn the_pids_velocity_integral_carries_the_thrust_base_short_of_hover() {
    // The firmware's thrust base, 36000 PWM, holds its own Crazyflie;
    // this plant (0.027 kg, c_T 3.1582e-10, the gym PWM map) needs
    // p_h = 38,771.9. In steady hover the velocity error is 0, so the
    // velocity integral I_v must give the rest: 15 * 1000 * I_v =
    // p_h - 36000, I_v = 0.1848 m; the position integral carries nothing
    // (a velocity setpoint of 0 at rest).
    let params = VehicleParams::default();
    let p_h = hover_pwm(&params);
    let start = Vector3::new(0.0, 0.0, -1.0);
    let hold = Flat::hold(start, 0.0);
    let mut rig = Rig::new(pid_with(&[]), start);
    rig.run(&hold, 60_000);
    let thrust = rig.thrust();
    let integral = (thrust - 36000.0) / (15.0 * 1000.0);
    let expected = (p_h - 36000.0) / 15_000.0;
    eprintln!("p_h {p_h:.2}, thrust {thrust:.2}, I_v {integral:.5} vs {expected:.5}");
    // The motors take the thrust truncated to an integer: it dithers by
    // a count about p_h (a count is 6.7e-5 of I_v).
    assert!((thrust - p_h).abs() < 2.0, "thrust {thrust} vs {p_h}");
    assert!((integral - expected).abs() < 1.5e-4);
    assert!((rig.state.position - start).norm() < 1e-5);

    // Without the integrals the velocity loop alone makes up the
    // shortfall: e_v = (p_h - 36000) / 25000 = 0.1109 m/s, which the
    // position loop asks for with e_p = e_v / 2: the vehicle hangs
    // 55.4 mm below its setpoint.
    let mut rig = Rig::new(pid_with(&[("pos_ki", 0.0), ("vel_ki", 0.0)]), start);
    rig.run(&hold, 20_000);
    let sag = rig.state.position.z - start.z;
    let expected_sag = (p_h - 36000.0) / 25_000.0 / 2.0;
    eprintln!("sag {sag:.6} vs {expected_sag:.6}");
    // A PWM count is 1/50000 m of sag.
    assert!(
        (sag - expected_sag).abs() < 5e-5,
        "sag {sag} vs {expected_sag}"
    );
}

#[test]
fn mellingers_assumed_mass_leaves_a_sag_that_its_integral_takes_up() {
    // Mellinger flies by its own mass, 0.029 kg, and 132000 PWM per
    // newton: its hover force m_fw g = 0.2845 N gives 37,553 PWM, short of
    // this plant's p_h = 38,771.9 (0.2937 N). With the integral off, the
    // z position gain makes up the rest: a sag of
    // (p_h / 132000 - m_fw g) / kp_z = 7.4 mm. With it on, the integral
    // ends at (p_h / 132000 - m_fw g) / ki_z = 0.185 m s (within its
    // bound of 0.4) and the sag at 0: its time constant is kp_z / ki_z =
    // 25 s, so the check comes after 200 s.
    let params = VehicleParams::default();
    let force = hover_pwm(&params) / 132_000.0;
    let shortfall = force - 0.029 * 9.81;
    let start = Vector3::new(0.0, 0.0, -1.0);
    let hold = Flat::hold(start, 0.0);
    let mut law = Crazyflie::new(Mellinger::new());
    assert!(law.set_gain("ki_z", Vector3::repeat(0.0)));
    let mut rig = Rig::new(law, start);
    rig.run(&hold, 20_000);
    let sag = rig.state.position.z - start.z;
    eprintln!("Mellinger sag {sag:.6} vs {:.6}", shortfall / 1.25);
    // A PWM count is 1/(132000 * 1.25) m = 6e-6 m of sag.
    assert!((sag - shortfall / 1.25).abs() < 2e-5, "sag {sag}");

    let mut rig = Rig::new(Crazyflie::new(Mellinger::new()), start);
    rig.run(&hold, 200_000);
    let sag = rig.state.position.z - start.z;
    let thrust = rig.thrust();
    let integral = (thrust / 132_000.0 - 0.029 * 9.81) / 0.05;
    eprintln!("Mellinger after 200 s: sag {sag:.3e}, integral {integral:.4}");
    assert!(sag.abs() < 1e-4, "sag {sag}");
    assert!(
        (integral - shortfall / 0.05).abs() < 2e-3,
        "integral {integral}"
    );
}

#[test]
fn without_the_gyro_filter_the_pid_and_mellinger_rate_loops_are_unstable() {
    // Level hover 1 m up from a 2 deg roll. On a perfect gyro
    // (gyro_cutoff = 0) the rate loops' derivative terms, against the
    // 500 Hz loop, make the attitude loop unstable: the body rate grows
    // from the perturbation (PID: rms 0.13 rad/s in the first second, 1.7
    // from the fourth; Mellinger: 0.05 to 2.6) to a limit cycle that only
    // the rotors' saturation bounds. With the 80 Hz filter the PID's
    // decays (0.09 rad/s to 1.3e-4 by the fourth second, the floor of the
    // motors' integer PWM). Mellinger's, with the filter, is not
    // unstable but does not come to rest either: it keeps a limit cycle
    // of 0.36 rad/s rms (0.54 rad/s peak, in roll) from the first second
    // on, without growing, while the position holds within 2 mm.
    let tilted = "position = [0, 0, -1]\neuler_deg = [2, 0, 0]";
    let by_second = |run: &[Sample]| -> Vec<f64> {
        (0..10)
            .map(|s| rate_rms(run, s as f64, s as f64 + 1.0))
            .collect()
    };
    for law in ["crazyflie-pid", "crazyflie-mellinger"] {
        let raw = by_second(&flown(law, "gyro_cutoff = 0", tilted, HOLD, 10.0));
        let filtered_run = flown(law, "", tilted, HOLD, 10.0);
        let filtered = by_second(&filtered_run);
        eprintln!("{law}: rate rms by second, raw {raw:.3?}, filtered {filtered:.5?}");
        assert!(raw[4] > 10.0 * raw[0].min(raw[1]), "{law} raw {raw:?}");
        assert!(raw[9] > 1.0, "{law} raw {raw:?}");
        assert!(raw[9] > 5.0 * filtered[9], "{law}");
        if law == "crazyflie-pid" {
            assert!(
                filtered[4] < 1e-2 * filtered[0],
                "{law} filtered {filtered:?}"
            );
            assert!(filtered[9] < 1e-3, "{law} filtered {filtered:?}");
        } else {
            assert!(
                filtered[9] < 0.4 && filtered[9] < 1.1 * filtered[1],
                "{filtered:?}"
            );
            assert!(error_after(&filtered_run, 5.0) < 0.005);
        }
    }
}

#[test]
fn with_the_gyro_filter_a_1_m_step_north_settles_and_without_it_does_not() {
    // The PID settles within 1 cm 4 s after the step (3 cm for Mellinger,
    // whose z integral is slow, 8 s after); on a perfect gyro both are
    // still more than 10 cm off at some time after that.
    for (law, t, bound) in [
        ("crazyflie-pid", 4.0, 0.01),
        ("crazyflie-mellinger", 8.0, 0.03),
    ] {
        let filtered = flown(law, "", AT_HOLD, STEP, 10.0);
        let raw = flown(law, "gyro_cutoff = 0", AT_HOLD, STEP, 10.0);
        let (e_filtered, e_raw) = (error_after(&filtered, t), error_after(&raw, t));
        eprintln!("{law}: error after {t} s filtered {e_filtered:.4}, raw {e_raw:.4}");
        assert!(e_filtered < bound, "{law} {e_filtered}");
        assert!(e_raw > 0.1, "{law} {e_raw}");
    }
}

#[test]
fn every_firmware_law_holds_a_hover_and_settles_a_step() {
    // Bounds measured at 10 s (and a margin): the laws' own assumed
    // masses and thrust bases differ from the plant, so the PID's and
    // Mellinger's slow integrals are still taking up a few mm, Lee (no
    // position integral by default) keeps 2.6 mm, Brescianini keeps a
    // larger offset (below).
    for (law, hover_bound, step_bound) in [
        ("crazyflie-pid", 0.01, 0.012),
        ("crazyflie-mellinger", 0.008, 0.045),
        ("crazyflie-lee", 0.004, 0.004),
        ("crazyflie-brescianini", 0.075, 0.3),
        ("crazyflie-indi", 0.001, 0.005),
    ] {
        let hover = flown(law, "", AT_HOLD, HOLD, 10.0);
        let step = flown(law, "", AT_HOLD, STEP, 10.0);
        let (h, s) = (error_after(&hover, 5.0), error_after(&step, 5.0));
        eprintln!(
            "{law}: hover error after 5 s {h:.5}, step {s:.5}; whole hover {:.4}",
            error_after(&hover, 0.0)
        );
        assert!(h < hover_bound, "{law} hover {h}");
        assert!(s < step_bound, "{law} step {s}");
        assert!(error_after(&hover, 0.0) < 0.1, "{law} hover whole run");
    }
}

#[test]
fn mellinger_and_lee_track_a_circle() {
    // The 1 m, 4 s circle at 1 m, heading north, joined from rest on it.
    let circle = "type = \"circle\"\ncentre = [0, 0]\nradius = 1.0\nperiod = 4.0\n\
                  altitude = 1.0\nyaw_deg = 0";
    for (law, bound) in [("crazyflie-mellinger", 0.03), ("crazyflie-lee", 0.07)] {
        let run = flown(law, "", "position = [1, 0, -1]", circle, 12.0);
        let e = error_after(&run, 4.0);
        eprintln!("{law} circle: error after 4 s {e:.4}");
        assert!(e < bound, "{law} {e}");
    }
}

#[test]
fn every_firmware_law_turns_out_a_30_degree_yaw_error_the_right_way() {
    // Level 1 m up, nose 30 deg east of the setpoint's north: with the
    // Crazyflie's spin senses each law turns back to north (a wrong sense
    // would turn it away, and on). Within 1 deg after 2 s, and never past
    // 30 deg.
    for law in LAWS {
        let run = flown(
            law,
            "",
            "position = [0, 0, -1]\neuler_deg = [0, 0, 30]",
            HOLD,
            4.0,
        );
        let late = run
            .iter()
            .filter(|s| s.t >= 2.0)
            .map(|s| yaw(s).abs())
            .fold(0.0, f64::max);
        let most = run.iter().map(|s| yaw(s).abs()).fold(0.0, f64::max);
        eprintln!(
            "{law}: yaw after 2 s {:.3} deg, largest {:.3} deg",
            late.to_degrees(),
            most.to_degrees()
        );
        assert!(late < 1f64.to_radians(), "{law}: {}", late.to_degrees());
        assert!(most <= 30f64.to_radians() + 1e-9, "{law}");
    }
}
