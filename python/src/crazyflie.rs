//! `quadframe.crazyflie`: the Crazyflie firmware's controllers one
//! stabilizer tick at a time, in the firmware's own conventions, for
//! comparing a command with the firmware's (docs/python.md).
//!
//! - `Controller(name, vbat=4.2, **gains)`: one of the five controllers
//!   with its memory; `step(state, setpoint, tick)` its command and the
//!   motors' PWM;
//! - `motors(control, vbat=4.2)`: the power stage alone, for a command;
//! - `NAMES`: the controllers' short names.
//!
//! Every input is checked before it reaches the controller: a bad name,
//! gain, key or value raises `quadframe.InputError` (a `ValueError`) that
//! names it, and a value of the wrong type `TypeError`.

use nalgebra::Quaternion;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString};
use quadframe_core::sim::control::crazyflie::any::{self, MotorPwm};
use quadframe_core::sim::control::crazyflie::{
    Axes, AxisMode, Control, FwState, Modes, Sensors, Setpoint, Vec3,
};

use crate::errors;

/// The default supply voltage for the battery compensation, V: a full
/// 1S LiPo, as the firmware's battery filter starts (`stabilizer.c:212`).
const DEFAULT_VBAT: f32 = 4.2;
/// Highest supply voltage accepted, V (a 1S LiPo charges to 4.35 V; this
/// only stops a value no battery gives).
const MAX_VBAT: f64 = 10.0;
/// The keys of `state`.
const STATE_KEYS: [&str; 7] = ["pos", "vel", "rpy", "quat", "gyro", "acc_sensor", "acc"];
/// The keys of `setpoint`.
const SETPOINT_KEYS: [&str; 12] = [
    "pos",
    "vel",
    "acc",
    "jerk",
    "yaw",
    "omega",
    "roll",
    "pitch",
    "thrust",
    "quat",
    "velocity_body",
    "mode",
];
/// The axes of a setpoint's `mode` dict, in `Modes`' order.
const MODE_AXES: [&str; 7] = ["x", "y", "z", "roll", "pitch", "yaw", "quat"];

/// `quadframe.InputError` with `message`.
fn input_error(py: Python<'_>, message: String) -> PyErr {
    errors::raise(py, "InputError", message)
}

/// `value` as `N` numbers that are finite in float32 (a lone number where
/// `N` is 1), or an `InputError` naming `what`.
fn numbers<const N: usize>(value: &Bound<'_, PyAny>, what: &str) -> PyResult<[f32; N]> {
    let py = value.py();
    let shape = if N == 1 {
        "a number".to_string()
    } else {
        format!("a sequence of {N} numbers")
    };
    let wrong = |got: String| input_error(py, format!("{what} must be {shape}; got {got}"));
    let mut out = [0.0; N];
    let mut put = |i: usize, item: &Bound<'_, PyAny>| -> PyResult<()> {
        let Ok(x) = item.extract::<f64>() else {
            return Err(wrong(item.repr()?.to_string()));
        };
        let single = x as f32;
        if !single.is_finite() {
            return Err(input_error(
                py,
                format!("{what} must be finite (within float32's range); got {x}"),
            ));
        }
        out[i] = single;
        Ok(())
    };
    if N == 1 && value.extract::<f64>().is_ok() {
        put(0, value)?;
        return Ok(out);
    }
    if N == 1 || value.is_instance_of::<PyString>() || value.extract::<f64>().is_ok() {
        return Err(wrong(value.repr()?.to_string()));
    }
    match value.len() {
        Ok(n) if n == N => {}
        Ok(n) => return Err(wrong(format!("{n} values"))),
        Err(_) => return Err(wrong(value.repr()?.to_string())),
    }
    for i in 0..N {
        // A sized thing that cannot be indexed (a dict, a set) is no sequence.
        let item = value.get_item(i).map_err(|_| {
            wrong(
                value
                    .get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default(),
            )
        })?;
        put(i, &item)?;
    }
    Ok(out)
}

/// The entries of `dict`, which must be a dict whose keys are all in
/// `keys`, as a lookup by key.
fn entries<'py>(
    dict: &Bound<'py, PyAny>,
    what: &str,
    keys: &[&str],
) -> PyResult<Bound<'py, PyDict>> {
    let py = dict.py();
    let Ok(dict) = dict.cast::<PyDict>() else {
        let kind = dict.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "{what} must be a dict; got {kind}"
        )));
    };
    for key in dict.keys() {
        let known = key
            .extract::<String>()
            .is_ok_and(|k| keys.contains(&k.as_str()));
        if !known {
            return Err(input_error(
                py,
                format!(
                    "{what} has no key {}; its keys are {}",
                    key.repr()?,
                    keys.join(", ")
                ),
            ));
        }
    }
    Ok(dict.clone())
}

/// The three numbers at `key` of `dict`, or `default` where it is absent.
fn vec3(dict: &Bound<'_, PyDict>, what: &str, key: &str, default: Vec3) -> PyResult<Vec3> {
    match dict.get_item(key)? {
        Some(value) => Ok(Vec3::from(numbers::<3>(
            &value,
            &format!("{what}[{key:?}]"),
        )?)),
        None => Ok(default),
    }
}

/// The number at `key` of `dict`, or `default` where it is absent.
fn scalar(dict: &Bound<'_, PyDict>, what: &str, key: &str, default: f32) -> PyResult<f32> {
    match dict.get_item(key)? {
        Some(value) => Ok(numbers::<1>(&value, &format!("{what}[{key:?}]"))?[0]),
        None => Ok(default),
    }
}

/// The quaternion (w, x, y, z) at `key` of `dict`, else the identity.
fn quaternion(dict: &Bound<'_, PyDict>, what: &str, key: &str) -> PyResult<Quaternion<f32>> {
    match dict.get_item(key)? {
        Some(value) => {
            let [w, x, y, z] = numbers::<4>(&value, &format!("{what}[{key:?}]"))?;
            Ok(Quaternion::new(w, x, y, z))
        }
        None => Ok(Quaternion::identity()),
    }
}

/// The state dict as the firmware's state estimate and sensor readings.
fn read_state(state: &Bound<'_, PyAny>) -> PyResult<(FwState, Sensors)> {
    let d = entries(state, "state", &STATE_KEYS)?;
    let zero = Vec3::zeros();
    let fw_state = FwState {
        position: vec3(&d, "state", "pos", zero)?,
        velocity: vec3(&d, "state", "vel", zero)?,
        attitude: vec3(&d, "state", "rpy", zero)?,
        quaternion: quaternion(&d, "state", "quat")?,
        acc: vec3(&d, "state", "acc", zero)?,
    };
    let sensors = Sensors {
        gyro: vec3(&d, "state", "gyro", zero)?,
        acc: vec3(&d, "state", "acc_sensor", zero)?,
    };
    Ok((fw_state, sensors))
}

/// One axis's mode: `"disable"`, `"absolute"` or `"velocity"`.
fn axis_mode(value: &Bound<'_, PyAny>, what: &str) -> PyResult<AxisMode> {
    match value.extract::<String>().as_deref() {
        Ok("disable") => Ok(AxisMode::Disable),
        Ok("absolute") => Ok(AxisMode::Absolute),
        Ok("velocity") => Ok(AxisMode::Velocity),
        _ => Err(input_error(
            value.py(),
            format!(
                "{what} must be \"disable\", \"absolute\" or \"velocity\"; got {}",
                value.repr()?
            ),
        )),
    }
}

/// A setpoint's `mode`: `"full_state"`, or a dict of axis modes (an axis
/// it leaves out is disabled).
fn modes(value: &Bound<'_, PyAny>) -> PyResult<Modes> {
    if value.extract::<String>().is_ok_and(|s| s == "full_state") {
        return Ok(Modes::FULL_STATE);
    }
    if !value.is_instance_of::<PyDict>() {
        return Err(input_error(
            value.py(),
            format!(
                "setpoint[\"mode\"] must be \"full_state\" or a dict of axis modes; got {}",
                value.repr()?
            ),
        ));
    }
    let d = entries(value, "setpoint[\"mode\"]", &MODE_AXES)?;
    let mut axes = [AxisMode::Disable; 7];
    for (axis, name) in axes.iter_mut().zip(MODE_AXES) {
        if let Some(v) = d.get_item(name)? {
            *axis = axis_mode(&v, &format!("setpoint[\"mode\"][{name:?}]"))?;
        }
    }
    let [x, y, z, roll, pitch, yaw, quat] = axes;
    Ok(Modes {
        x,
        y,
        z,
        roll,
        pitch,
        yaw,
        quat,
    })
}

/// The setpoint dict as the firmware's setpoint.
fn read_setpoint(setpoint: &Bound<'_, PyAny>) -> PyResult<Setpoint> {
    let d = entries(setpoint, "setpoint", &SETPOINT_KEYS)?;
    let zero = Vec3::zeros();
    let what = "setpoint";
    let velocity_body = match d.get_item("velocity_body")? {
        Some(v) if v.is_instance_of::<PyBool>() => v.extract::<bool>()?,
        Some(v) => {
            return Err(input_error(
                v.py(),
                format!(
                    "setpoint[\"velocity_body\"] must be a bool; got {}",
                    v.repr()?
                ),
            ));
        }
        None => false,
    };
    let mode = match d.get_item("mode")? {
        Some(v) => modes(&v)?,
        None => Modes::FULL_STATE,
    };
    Ok(Setpoint {
        attitude: Vec3::new(
            scalar(&d, what, "roll", 0.0)?,
            scalar(&d, what, "pitch", 0.0)?,
            scalar(&d, what, "yaw", 0.0)?,
        ),
        attitude_rate: vec3(&d, what, "omega", zero)?,
        quaternion: quaternion(&d, what, "quat")?,
        thrust: scalar(&d, what, "thrust", 0.0)?,
        position: vec3(&d, what, "pos", zero)?,
        velocity: vec3(&d, what, "vel", zero)?,
        acceleration: vec3(&d, what, "acc", zero)?,
        jerk: vec3(&d, what, "jerk", zero)?,
        velocity_body,
        mode,
    })
}

/// `vbat` checked: finite, from 0 to [`MAX_VBAT`] V.
fn supply_voltage(py: Python<'_>, vbat: f64) -> PyResult<f32> {
    if vbat.is_finite() && (0.0..=MAX_VBAT).contains(&vbat) {
        Ok(vbat as f32)
    } else {
        Err(input_error(
            py,
            format!("vbat must be a voltage from 0 to {MAX_VBAT} V; got {vbat}"),
        ))
    }
}

/// A command and its motors' PWM as the dict `step` returns.
fn command_dict<'py>(
    py: Python<'py>,
    control: &Control,
    motors: &MotorPwm,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    match *control {
        Control::Legacy {
            roll,
            pitch,
            yaw,
            thrust,
        } => {
            out.set_item("controlMode", "legacy")?;
            out.set_item("thrust", f64::from(thrust))?;
            out.set_item("roll", roll)?;
            out.set_item("pitch", pitch)?;
            out.set_item("yaw", yaw)?;
        }
        Control::ForceTorque { thrust_si, torque } => {
            out.set_item("controlMode", "forceTorque")?;
            out.set_item("thrustSi", f64::from(thrust_si))?;
            out.set_item("torqueX", f64::from(torque.x))?;
            out.set_item("torqueY", f64::from(torque.y))?;
            out.set_item("torqueZ", f64::from(torque.z))?;
        }
    }
    motors_into(&out, motors)?;
    Ok(out)
}

/// The motors' PWM into `out`.
fn motors_into(out: &Bound<'_, PyDict>, motors: &MotorPwm) -> PyResult<()> {
    let py = out.py();
    out.set_item("motors_pwm", PyList::new(py, motors.pwm)?)?;
    out.set_item("motors_pwm_batcomp", PyList::new(py, motors.compensated)?)?;
    out.set_item("motors_capped", motors.capped)?;
    out.set_item("motors_capped_batcomp", motors.compensated_capped)?;
    Ok(())
}

/// One of the Crazyflie firmware's controllers, with its memory between
/// calls: `Controller(name, vbat=4.2, **gains)`.
///
/// `name` is `pid`, `mellinger`, `lee`, `brescianini` or `indi` (or the
/// `[controller] type`, `crazyflie-pid`, ...); each keyword sets a gain (a
/// number, or three for a per-axis gain); `vbat` is the supply voltage the
/// battery compensation of `motors_pwm_batcomp` assumes, V. One
/// `step(state, setpoint, tick)` is one tick of the firmware's 1 kHz
/// stabilizer loop. See docs/python.md.
#[pyclass(module = "quadframe.crazyflie", name = "Controller")]
pub struct Controller {
    firmware: any::Controller,
    /// The firmware's `control_t`, kept across ticks: a tick the
    /// controller skips leaves it as it was.
    control: Control,
    vbat: f32,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (name, vbat=f64::from(DEFAULT_VBAT), **gains))]
    fn new(
        py: Python<'_>,
        name: &Bound<'_, PyAny>,
        vbat: f64,
        gains: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let known = || any::Controller::NAMES.join(", ");
        let Ok(name) = name.extract::<String>() else {
            return Err(input_error(
                py,
                format!(
                    "the controller's name must be one of {}; got {}",
                    known(),
                    name.repr()?
                ),
            ));
        };
        let Some(mut firmware) = any::Controller::named(&name) else {
            return Err(input_error(
                py,
                format!(
                    "no Crazyflie controller {name:?}; the controllers are {}",
                    known()
                ),
            ));
        };
        let vbat = supply_voltage(py, vbat)?;
        for (key, value) in gains.into_iter().flat_map(|g| g.iter()) {
            let key: String = key.extract()?;
            let Some(gain) = firmware.gains().iter().find(|g| g.name == key) else {
                let names: Vec<_> = firmware.gains().iter().map(|g| g.name).collect();
                return Err(input_error(
                    py,
                    format!(
                        "{} has no gain {key:?}; its gains are {}",
                        firmware.name(),
                        names.join(", ")
                    ),
                ));
            };
            let what = format!("gain {key}");
            let value = match gain.axes {
                Axes::One => Vec3::repeat(numbers::<1>(&value, &what)?[0]),
                Axes::Three => Vec3::from(numbers::<3>(&value, &what)?),
            };
            if !firmware.set_gain(&key, value) {
                return Err(input_error(
                    py,
                    format!("{} refused gain {key:?}", firmware.name()),
                ));
            }
        }
        Ok(Controller {
            firmware,
            control: Control::default(),
            vbat,
        })
    }

    /// One stabilizer tick: the controller's command after it (the last
    /// one, on a tick its loops skip) and the motors' PWM, as a dict.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        setpoint: &Bound<'py, PyAny>,
        tick: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let bad_tick = || {
            let got = tick.repr().map(|r| r.to_string()).unwrap_or_default();
            input_error(
                py,
                format!("tick must be an int from 0 to {}; got {got}", u32::MAX),
            )
        };
        // An int, or anything with `__index__` (a NumPy integer); not a
        // bool, a float or a string.
        if tick.is_instance_of::<PyBool>() {
            return Err(bad_tick());
        }
        let tick: u32 = tick.extract().map_err(|_| bad_tick())?;
        let (state, sensors) = read_state(state)?;
        let setpoint = read_setpoint(setpoint)?;
        self.firmware
            .step(&mut self.control, &setpoint, &sensors, &state, tick);
        let motors = any::motor_pwm(&self.control, self.vbat);
        command_dict(py, &self.control, &motors)
    }

    /// Every gain's current value: a float, or a tuple of three (x, y, z
    /// or roll, pitch, yaw) for a per-axis gain.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for gain in self.firmware.gains() {
            let Some(v) = self.firmware.gain(gain.name) else {
                continue;
            };
            match gain.axes {
                Axes::One => out.set_item(gain.name, f64::from(v.x))?,
                Axes::Three => {
                    out.set_item(gain.name, (f64::from(v.x), f64::from(v.y), f64::from(v.z)))?
                }
            }
        }
        Ok(out)
    }

    /// The controller's short name (`pid`, ...).
    #[getter]
    fn name(&self) -> &'static str {
        self.firmware.name()
    }

    /// The supply voltage of `motors_pwm_batcomp`, V.
    #[getter]
    fn vbat(&self) -> f64 {
        f64::from(self.vbat)
    }

    fn __repr__(&self) -> String {
        format!("Controller('{}', vbat={})", self.firmware.name(), self.vbat)
    }
}

/// The command dict `control` (as `step` returns it: `controlMode` and
/// its fields) as the firmware's `control_t`.
fn read_control(control: &Bound<'_, PyAny>) -> PyResult<Control> {
    let py = control.py();
    let Ok(d) = control.cast::<PyDict>() else {
        let kind = control.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "control must be a dict; got {kind}"
        )));
    };
    let mode = match d.get_item("controlMode")? {
        Some(m) => m.extract::<String>().ok(),
        None => None,
    };
    let what = "control";
    let need = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?
            .ok_or_else(|| input_error(py, format!("control has no key {key:?}")))
    };
    match mode.as_deref() {
        Some("legacy") => {
            let count = |key: &str| -> PyResult<i16> {
                let v = need(key)?;
                if v.is_instance_of::<PyBool>() {
                    return Err(input_error(py, format!("control[{key:?}] must be an int")));
                }
                v.extract::<i16>().map_err(|_| {
                    input_error(
                        py,
                        format!("control[{key:?}] must be an int from -32768 to 32767"),
                    )
                })
            };
            Ok(Control::Legacy {
                roll: count("roll")?,
                pitch: count("pitch")?,
                yaw: count("yaw")?,
                thrust: numbers::<1>(&need("thrust")?, "control[\"thrust\"]")?[0],
            })
        }
        Some("forceTorque") => {
            let f = |key: &str| -> PyResult<f32> {
                Ok(numbers::<1>(&need(key)?, &format!("{what}[{key:?}]"))?[0])
            };
            Ok(Control::ForceTorque {
                thrust_si: f("thrustSi")?,
                torque: Vec3::new(f("torqueX")?, f("torqueY")?, f("torqueZ")?),
            })
        }
        _ => Err(input_error(
            py,
            "control[\"controlMode\"] must be \"legacy\" or \"forceTorque\"".to_string(),
        )),
    }
}

/// The power stage alone: the motors' PWM for the command `control` (a
/// dict with `controlMode` and its fields, as `Controller.step` returns),
/// without and with the battery compensation at `vbat` V.
#[pyfunction]
#[pyo3(signature = (control, vbat=f64::from(DEFAULT_VBAT)))]
fn motors<'py>(
    py: Python<'py>,
    control: &Bound<'py, PyAny>,
    vbat: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let control = read_control(control)?;
    let vbat = supply_voltage(py, vbat)?;
    let out = PyDict::new(py);
    motors_into(&out, &any::motor_pwm(&control, vbat))?;
    Ok(out)
}

/// Adds the submodule `crazyflie` to `parent`, importable as
/// `quadframe.crazyflie`.
pub fn add(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = parent.py();
    let module = PyModule::new(py, "crazyflie")?;
    module.add(
        "__doc__",
        "The Crazyflie firmware's controllers, one stabilizer tick at a time \
         (Controller), and its power stage (motors). See docs/python.md.",
    )?;
    module.add_class::<Controller>()?;
    module.add_function(wrap_pyfunction!(motors, &module)?)?;
    module.add("NAMES", any::Controller::NAMES.to_vec())?;
    parent.add_submodule(&module)?;
    py.import("sys")?
        .getattr("modules")?
        .set_item("quadframe.crazyflie", &module)?;
    Ok(())
}
