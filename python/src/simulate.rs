//! `quadframe.simulate`: the trajectory as NumPy arrays, the values that
//! `--csv` prints (the CSV prints each f64 in its shortest round-trip form,
//! so the two are equal bit for bit), simulated with the GIL released.

use std::ops::ControlFlow;
use std::sync::atomic::Ordering;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use quadframe_core::pipeline::{Sink, drive};
use quadframe_core::scenario::Scenario;
use quadframe_core::sim::WorldSample;

use crate::arrays::{self, MAX_BYTES};
use crate::scenario::{self, Args};
use crate::{errors, watch};

/// One vehicle's columns, row-major.
#[derive(Default)]
struct Vehicle {
    t: Vec<f64>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    body_rate: Vec<f64>,
    rotation: Vec<f64>,
    rotor_rpm: Vec<f64>,
    thrust: Vec<f64>,
    moment: Vec<f64>,
    /// Where a controller flies it.
    reference: Option<Vec<f64>>,
    /// Where its environment is on: wind, efficiency, ground_effect,
    /// contact_force, height (NaN where there is no ground).
    environment: Option<[Vec<f64>; 5]>,
}

/// Bytes of one sample of a vehicle, all its columns.
const VEHICLE_BYTES: u64 = 8 * (1 + 3 + 3 + 3 + 9 + 4 + 1 + 3 + 3 + 3 + 4 + 4 + 3 + 1);

/// The whole run's columns.
struct Columns {
    vehicles: Vec<Vehicle>,
    /// Each load's position and velocity.
    loads: Vec<(Vec<f64>, Vec<f64>)>,
    /// Each cable's tension and tautness.
    cables: Vec<(Vec<f64>, Vec<bool>)>,
}

impl Columns {
    fn new(scenario: &Scenario) -> Self {
        let world = &scenario.world;
        let vehicles = (0..world.vehicles.len())
            .map(|i| Vehicle {
                reference: world.vehicles[i].controller.is_some().then(Vec::new),
                environment: (!world.run(i).environment.is_off()).then(Default::default),
                ..Vehicle::default()
            })
            .collect();
        Columns {
            vehicles,
            loads: vec![Default::default(); world.loads.len()],
            cables: vec![Default::default(); world.cables.len()],
        }
    }
}

impl Sink for Columns {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        for (columns, s) in self.vehicles.iter_mut().zip(&sample.vehicles) {
            let state = &s.state;
            columns.t.push(s.t);
            columns.position.extend(state.position.iter());
            columns.velocity.extend(state.velocity.iter());
            columns.body_rate.extend(state.body_rate.iter());
            // Row by row, as the CSV's r11, r12, ... r33.
            columns.rotation.extend(state.rotation.transpose().iter());
            columns.rotor_rpm.extend(s.rotor_rpm);
            columns.thrust.push(s.command.thrust_total);
            columns.moment.extend(s.command.torque.iter());
            if let Some(reference) = columns.reference.as_mut() {
                let at: [f64; 3] = s.control.map_or([0.0; 3], |c| c.reference.into());
                reference.extend(at);
            }
            if let Some([wind, efficiency, ground, contact, height]) = columns.environment.as_mut()
            {
                let e = s
                    .environment
                    .unwrap_or(quadframe_core::sim::environment::EnvironmentSample::CALM);
                wind.extend(e.wind.iter());
                efficiency.extend(e.efficiency);
                ground.extend(e.ground_effect);
                contact.extend(e.contact_force.iter());
                height.push(e.height.unwrap_or(f64::NAN));
            }
        }
        for ((position, velocity), load) in self.loads.iter_mut().zip(&sample.loads) {
            position.extend(load.position.iter());
            velocity.extend(load.velocity.iter());
        }
        for ((tension, taut), cable) in self.cables.iter_mut().zip(&sample.cables) {
            tension.push(cable.tension);
            taut.push(cable.taut);
        }
        ControlFlow::Continue(())
    }
}

/// A vehicle's arrays as a dict.
fn vehicle_dict<'py>(py: Python<'py>, v: &Vehicle) -> PyResult<Bound<'py, PyDict>> {
    let n = v.t.len();
    let dict = PyDict::new(py);
    let put = |key: &str, values: &[f64], shape: &[usize]| -> PyResult<()> {
        dict.set_item(key, arrays::f64s(py, values, shape)?)
    };
    put("t", &v.t, &[n])?;
    put("position", &v.position, &[n, 3])?;
    put("velocity", &v.velocity, &[n, 3])?;
    put("body_rate", &v.body_rate, &[n, 3])?;
    put("rotation", &v.rotation, &[n, 3, 3])?;
    put("rotor_rpm", &v.rotor_rpm, &[n, 4])?;
    put("thrust", &v.thrust, &[n])?;
    put("moment", &v.moment, &[n, 3])?;
    if let Some(reference) = &v.reference {
        put("reference", reference, &[n, 3])?;
    }
    if let Some([wind, efficiency, ground, contact, height]) = &v.environment {
        put("wind", wind, &[n, 3])?;
        put("efficiency", efficiency, &[n, 4])?;
        put("ground_effect", ground, &[n, 4])?;
        put("contact_force", contact, &[n, 3])?;
        put("height", height, &[n])?;
    }
    Ok(dict)
}

/// The arrays as the dict `simulate` returns: one vehicle's dict for a
/// single drone; for a world, `t` and a dict per body kind, by name.
fn to_dict<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    columns: &Columns,
) -> PyResult<Bound<'py, PyDict>> {
    let world = &scenario.world;
    if world.is_single() {
        return vehicle_dict(py, &columns.vehicles[0]);
    }
    let out = PyDict::new(py);
    let t = &columns.vehicles[0].t;
    let n = t.len();
    out.set_item("t", arrays::f64s(py, t, &[n])?)?;
    let vehicles = PyDict::new(py);
    for (spec, v) in world.vehicles.iter().zip(&columns.vehicles) {
        vehicles.set_item(&spec.name, vehicle_dict(py, v)?)?;
    }
    let loads = PyDict::new(py);
    for (spec, (position, velocity)) in world.loads.iter().zip(&columns.loads) {
        let load = PyDict::new(py);
        load.set_item("t", arrays::f64s(py, t, &[n])?)?;
        load.set_item("position", arrays::f64s(py, position, &[n, 3])?)?;
        load.set_item("velocity", arrays::f64s(py, velocity, &[n, 3])?)?;
        loads.set_item(&spec.name, load)?;
    }
    let cables = PyDict::new(py);
    for (spec, (tension, taut)) in world.cables.iter().zip(&columns.cables) {
        let cable = PyDict::new(py);
        cable.set_item("t", arrays::f64s(py, t, &[n])?)?;
        cable.set_item("tension", arrays::f64s(py, tension, &[n])?)?;
        cable.set_item("taut", arrays::bools(py, taut, &[n])?)?;
        cables.set_item(&spec.name, cable)?;
    }
    out.set_item("vehicles", vehicles)?;
    out.set_item("loads", loads)?;
    out.set_item("cables", cables)?;
    Ok(out)
}

/// Refuse a run whose arrays would take more than `max_bytes`.
fn check_size(py: Python<'_>, scenario: &Scenario, max_bytes: u64) -> PyResult<()> {
    let world = &scenario.world;
    let per_sample = 8
        + VEHICLE_BYTES * world.vehicles.len() as u64
        + 48 * world.loads.len() as u64
        + 9 * world.cables.len() as u64;
    let samples = scenario.spec().sample_count();
    let bytes = samples.saturating_mul(per_sample);
    if bytes > max_bytes {
        return Err(errors::raise(
            py,
            "InputError",
            format!(
                "the trajectory of `{}` ({samples} samples) takes {bytes} bytes in memory, more \
                 than max_bytes={max_bytes}: shorten it (duration=), lower fps=, or raise max_bytes",
                scenario.name
            ),
        ));
    }
    Ok(())
}

/// Simulate `scenario` and return its trajectory as NumPy arrays.
///
/// `scenario`: a built-in name (see `list_scenarios()`), a path to a
/// scenario file, TOML text, or a dict of the file's fields. The keyword
/// arguments override the scenario's own values as the command line's
/// flags do: `duration` (s), `dt` (s), `fps` (samples per second),
/// `integrator` ("rkmk4", "lie-euler", "lgvi"), `allow_long_run`.
///
/// A single drone gives a dict of arrays, n samples: `t` (n,), `position`,
/// `velocity`, `body_rate` (n, 3), `rotation` (n, 3, 3), `rotor_rpm`
/// (n, 4), `thrust` (n,), `moment` (n, 3); `reference` (n, 3) where a
/// controller flies; `wind`, `efficiency`, `ground_effect`,
/// `contact_force`, `height` where the environment is on. A world gives
/// `{"t", "vehicles": {name: dict}, "loads": {name: dict}, "cables":
/// {name: dict}}`. The values equal `--csv`'s bit for bit.
///
/// `progress(done, total)` is called, with the GIL, about 20 times a
/// second and at the end (samples). Arrays larger than `max_bytes` in all
/// are refused (`InputError`). Raises `ScenarioError` for a bad scenario,
/// `SimulationError` (with `.trajectory`, the samples before) when the
/// state becomes non-finite, `KeyboardInterrupt` on Ctrl-C.
#[pyfunction]
#[pyo3(signature = (scenario, *, duration=None, dt=None, fps=None, integrator=None,
    allow_long_run=false, progress=None, max_bytes=MAX_BYTES))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    duration: Option<f64>,
    dt: Option<f64>,
    fps: Option<i64>,
    integrator: Option<String>,
    allow_long_run: bool,
    progress: Option<&Bound<'py, PyAny>>,
    max_bytes: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let args = Args {
        duration,
        dt,
        fps,
        integrator,
        allow_long_run,
    };
    let scenario = scenario::load(scenario, &args)?;
    trajectory(py, &scenario, progress, max_bytes)
}

/// The run of `scenario` (simulated, or its recording replayed) as the
/// dict of arrays [`simulate`] returns.
pub fn trajectory<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    progress: Option<&Bound<'py, PyAny>>,
    max_bytes: u64,
) -> PyResult<Bound<'py, PyDict>> {
    check_size(py, scenario, max_bytes)?;
    let total = scenario.spec().sample_count();
    let (columns, end) = watch::run(py, progress, total, |watch| {
        let mut columns = Columns::new(scenario);
        let mut count = |_: &WorldSample| {
            watch.done.fetch_add(1, Ordering::Relaxed);
            ControlFlow::Continue(())
        };
        let end = drive(
            scenario.simulation(),
            &mut [&mut columns, &mut count],
            watch.stop,
        );
        (columns, end)
    })?;
    let dict = to_dict(py, scenario, &columns)?;
    if let Some(failure) = end.failure {
        let e = errors::to_py(py, failure.into());
        e.value(py).setattr("trajectory", dict)?;
        return Err(e);
    }
    Ok(dict)
}
