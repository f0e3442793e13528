//! Any one of the firmware's five controllers, chosen by name at run
//! time ([`Controller`]), and the power stage one stabilizer tick puts
//! after it ([`motor_pwm`]): the firmware-level face the Python module's
//! `crazyflie.Controller` stands on, for comparing a command tick by tick
//! with the firmware's own.

use super::brescianini::Brescianini;
use super::indi::Indi;
use super::lee::Lee;
use super::mellinger::Mellinger;
use super::pid::Pid;
use super::power::{self, IDLE_THRUST};
use super::{Control, Firmware, FwState, Gain, Sensors, Setpoint, Vec3};

/// Writes [`Controller`] and its dispatch from one line per controller:
/// `Variant(Type, "short name"),` with a doc comment.
macro_rules! controllers {
    ($($(#[$doc:meta])* $variant:ident($fw:ty, $short:literal),)+) => {
        /// One of the firmware's controllers, with its own memory (the
        /// firmware's statics): a call of [`Controller::step`] is one
        /// stabilizer tick.
        #[derive(Debug, Clone, PartialEq)]
        // One controller held by value, as the laws hold theirs (each is
        // under 2 kB).
        #[allow(clippy::large_enum_variant)]
        pub enum Controller {
            $($(#[$doc])* $variant($fw),)+
        }

        impl Controller {
            /// The short names, in this order: `pid`, `mellinger`, `lee`,
            /// `brescianini`, `indi`.
            pub const NAMES: &'static [&'static str] = &[$($short),+];

            /// The firmware names ([`Firmware::NAME`], the `[controller]
            /// type`s), in the order of [`Controller::NAMES`].
            pub const FIRMWARE_NAMES: &'static [&'static str] =
                &[$(<$fw as Firmware>::NAME),+];

            /// The controller named `name` (a short name, or its
            /// `[controller] type` such as `crazyflie-pid`) as the
            /// firmware initialises it, with its default gains.
            pub fn named(name: &str) -> Option<Controller> {
                $(if name == $short || name == <$fw as Firmware>::NAME {
                    return Some(Controller::$variant(<$fw as Firmware>::new()));
                })+
                None
            }

            /// Its short name (`pid`, ...).
            pub fn name(&self) -> &'static str {
                match self {
                    $(Controller::$variant(_) => $short,)+
                }
            }

            /// Its `[controller] type` (`crazyflie-pid`, ...).
            pub fn firmware_name(&self) -> &'static str {
                match self {
                    $(Controller::$variant(_) => <$fw as Firmware>::NAME,)+
                }
            }

            /// The gains it has, with their shapes ([`Firmware::GAINS`]).
            pub fn gains(&self) -> &'static [Gain] {
                match self {
                    $(Controller::$variant(_) => <$fw as Firmware>::GAINS,)+
                }
            }

            /// Gain `name`; a one-value gain as three equal values.
            pub fn gain(&self, name: &str) -> Option<Vec3> {
                match self {
                    $(Controller::$variant(fw) => fw.gain(name),)+
                }
            }

            /// Sets gain `name` (a one-value gain takes `value.x`); false
            /// where the controller has no such gain.
            pub fn set_gain(&mut self, name: &str, value: Vec3) -> bool {
                match self {
                    $(Controller::$variant(fw) => fw.set_gain(name, value),)+
                }
            }

            /// One stabilizer tick ([`Firmware::step`]): updates `control`
            /// on the ticks the controller's loops run and leaves it as it
            /// was on the others.
            #[inline]
            pub fn step(
                &mut self,
                control: &mut Control,
                setpoint: &Setpoint,
                sensors: &Sensors,
                state: &FwState,
                tick: u32,
            ) {
                match self {
                    $(Controller::$variant(fw) => fw.step(control, setpoint, sensors, state, tick),)+
                }
            }

            /// The attitude it last asked for, roll, pitch, yaw in deg
            /// (pitch in the legacy sign), where it keeps one.
            pub fn desired_attitude(&self) -> Option<Vec3> {
                match self {
                    $(Controller::$variant(fw) => fw.desired_attitude(),)+
                }
            }
        }
    };
}

controllers! {
    /// The default cascaded PID.
    Pid(Pid, "pid"),
    /// Mellinger & Kumar's controller.
    Mellinger(Mellinger, "mellinger"),
    /// Lee's geometric controller (force/torque).
    Lee(Lee, "lee"),
    /// Brescianini & D'Andrea's tilt-prioritised controller (force/torque).
    Brescianini(Brescianini, "brescianini"),
    /// The INDI controller with its position loop.
    Indi(Indi, "indi"),
}

/// The motors' PWM for one command, M1 to M4, as the stabilizer's power
/// stage gives them: without and with the battery compensation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MotorPwm {
    /// The capped PWM without battery compensation, counts.
    pub pwm: [u16; 4],
    /// Whether the cap took an excess over full scale from the motors.
    pub capped: bool,
    /// The capped PWM with the battery compensation, counts.
    pub compensated: [u16; 4],
    /// Whether the cap took an excess over full scale after compensation.
    pub compensated_capped: bool,
}

/// The motors' PWM for `control` ([`power::distribute`], then
/// [`power::cap`] at the cf2's idle thrust of 0), and the same with each
/// motor compensated for a supply of `supply_voltage` V before the cap
/// ([`power::compensate`]), in the stabilizer's order
/// (`stabilizer.c:255-260`). The supply is taken as it is, with no filter.
pub fn motor_pwm(control: &Control, supply_voltage: f32) -> MotorPwm {
    let uncapped = power::distribute(control);
    let (pwm, capped) = power::cap(uncapped, IDLE_THRUST);
    let (compensated, compensated_capped) =
        power::cap(power::compensate(uncapped, supply_voltage), IDLE_THRUST);
    MotorPwm {
        pwm,
        capped,
        compensated,
        compensated_capped,
    }
}

#[cfg(test)]
mod tests {
    use super::super::recorded;
    use super::*;

    const PID: &str = include_str!("../../../tests/data/crazyflie/pid.csv");
    const MELLINGER: &str = include_str!("../../../tests/data/crazyflie/mellinger.csv");
    const LEE: &str = include_str!("../../../tests/data/crazyflie/lee-cases.csv");
    const BRESCIANINI: &str = include_str!("../../../tests/data/crazyflie/brescianini-cases.csv");
    const INDI: &str = include_str!("../../../tests/data/crazyflie/indi.csv");

    /// Runs every case of `text` through a fresh `Controller::named(name)`;
    /// the number of ticks that matched the firmware.
    fn check(name: &str, text: &str) -> usize {
        let mut checked = 0;
        for (n, case) in recorded::cases(text).iter().enumerate() {
            let mut law = Controller::named(name).expect("a controller");
            let mut control = Control::default();
            for t in case {
                law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
                assert!(
                    recorded::close(&control, &t.expected),
                    "{name}: case {n}, tick {}: got {control:?}, the firmware wrote {:?}",
                    t.tick,
                    t.expected
                );
                checked += 1;
            }
        }
        checked
    }

    #[test]
    fn each_name_dispatches_to_its_own_controller_and_matches_the_firmware() {
        for (name, text) in [
            ("pid", PID),
            ("crazyflie-mellinger", MELLINGER),
            ("lee", LEE),
            ("brescianini", BRESCIANINI),
            ("crazyflie-indi", INDI),
        ] {
            assert!(check(name, text) > 1000, "{name}");
        }
    }

    #[test]
    fn names_short_and_long_and_the_gains_reach_the_controller() {
        assert_eq!(
            Controller::NAMES,
            &["pid", "mellinger", "lee", "brescianini", "indi"]
        );
        for (short, long) in Controller::NAMES.iter().zip(Controller::FIRMWARE_NAMES) {
            let a = Controller::named(short).expect("short name");
            let b = Controller::named(long).expect("long name");
            assert_eq!(a, b);
            assert_eq!((a.name(), a.firmware_name()), (*short, *long));
            assert_eq!(long.strip_prefix("crazyflie-"), Some(*short));
        }
        assert!(Controller::named("geometric").is_none());
        assert!(Controller::named("PID").is_none());
        let mut pid = Controller::named("pid").expect("pid");
        assert_eq!(pid.gains(), Pid::GAINS);
        assert_eq!(pid.gain("pos_kp"), Some(Vec3::new(2.0, 2.0, 2.0)));
        assert!(pid.set_gain("pos_kp", Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!(pid.gain("pos_kp"), Some(Vec3::new(1.0, 2.0, 3.0)));
        assert!(!pid.set_gain("kp_xy", Vec3::zeros()));
        assert_eq!(pid.gain("kp_xy"), None);
    }

    #[test]
    fn the_power_stage_caps_with_and_without_the_battery_compensation() {
        let hover = Control::Legacy {
            roll: 0,
            pitch: 0,
            yaw: 0,
            thrust: 36_000.0,
        };
        // `power.csv`'s first rows: 36000 counts, compensated at 4.2 V and 3.7 V.
        let at_full = motor_pwm(&hover, 4.2);
        assert_eq!(at_full.pwm, [36_000; 4]);
        assert_eq!(at_full.compensated, [35_861; 4]);
        assert!(!at_full.capped && !at_full.compensated_capped);
        assert_eq!(motor_pwm(&hover, 3.7).compensated, [40_708; 4]);
        let over = Control::Legacy {
            roll: 2000,
            pitch: 0,
            yaw: 0,
            thrust: 65_000.0,
        };
        let capped = motor_pwm(&over, 4.2);
        assert!(capped.capped);
        // The excess of the left motors over full scale is taken from all four.
        assert_eq!(capped.pwm, [63_535, 63_535, 65_535, 65_535]);
    }
}
