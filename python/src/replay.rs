//! `quadframe.replay`, and trajectories given as arrays: a recorded motion
//! read by the crate's replay reader (a CSV with a preset or a mapping, or
//! poses in arrays), made the scenario that draws it (`reader::scenario`),
//! so that `render` draws it and `replay` returns it resampled at the output
//! times, as `--replay` does.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use quadframe_core::replay::{
    self as reader, AngleUnit, Attitudes, Frame, Mapping, Preset, QuaternionOrder, ReplayError,
    Source,
};
use quadframe_core::replay::{Extras, Recording};
use quadframe_core::scenario::{Scenario, ScenarioError, limits};
use quadframe_core::sim::Wrench;

use crate::arrays::{MAX_BYTES, read_f64s};
use crate::{errors, scenario, simulate};

/// How errors name a mapping given as a dict or as TOML text.
const MAPPING_PATH: &str = "<mapping>";

/// How poses given as arrays are to be read.
pub struct Poses {
    /// "ned" or "enu".
    pub frame: String,
    /// "wxyz" or "xyzw", for `quaternion`.
    pub quaternion_order: String,
    /// "rad" or "deg", for `euler`.
    pub angles: String,
}

impl Default for Poses {
    fn default() -> Self {
        Poses {
            frame: "ned".into(),
            quaternion_order: "wxyz".into(),
            angles: "rad".into(),
        }
    }
}

/// One of `names` (of `what`), or an error naming them.
fn choose<T: Copy>(
    flag: &'static str,
    given: &str,
    names: &[(&str, T)],
) -> Result<T, ScenarioError> {
    names
        .iter()
        .find(|(n, _)| *n == given)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let expected: Vec<&str> = names.iter().map(|(n, _)| *n).collect();
            ScenarioError::flag(
                flag,
                format!(
                    "unknown value `{given}`; expected one of: {}",
                    expected.join(", ")
                ),
            )
        })
}

/// True for a trajectory (a dict with a `t` array: what `simulate` and
/// `replay` return), not a scenario (whose fields have no `t`).
pub fn is_trajectory(value: &Bound<'_, PyAny>) -> PyResult<bool> {
    match value.cast::<PyDict>() {
        Ok(dict) => dict.contains("t"),
        Err(_) => Ok(false),
    }
}

/// An array of `dict[key]` with `width` values a row (`(n,)` for 1), n rows.
fn rows(
    py: Python<'_>,
    dict: &Bound<'_, PyDict>,
    key: &str,
    shape: &[usize],
) -> PyResult<Option<Vec<f64>>> {
    let Some(value) = dict.get_item(key)? else {
        return Ok(None);
    };
    let (got, values) = read_f64s(&value)?;
    if got != shape {
        return Err(errors::scenario(
            py,
            ScenarioError::flag(
                "trajectory",
                format!("`{key}` has shape {got:?}; expected {shape:?}"),
            ),
        ));
    }
    Ok(Some(values))
}

fn chunks<const N: usize>(values: &[f64]) -> Vec<[f64; N]> {
    values
        .chunks_exact(N)
        .map(|c| c.try_into().unwrap_or([0.0; N]))
        .collect()
}

/// The output rate of a trajectory sampled at `k / fps` (what `simulate`
/// and `replay` return), else the replay's default.
fn inferred_fps(times: &[f64]) -> u32 {
    let default = reader::DEFAULT_FPS;
    let [first, second, ..] = times else {
        return default;
    };
    let fps = (1.0 / (second - first)).round();
    if !(fps >= 1.0 && fps <= limits::MAX_FPS as f64) {
        return default;
    }
    let regular = times
        .iter()
        .enumerate()
        .all(|(k, t)| (t - first - k as f64 / fps).abs() <= 1e-9);
    if regular { fps as u32 } else { default }
}

/// The scenario that draws a trajectory given as arrays: `t` (n,),
/// `position` (n, 3), and `rotation` (n, 3, 3), `quaternion` (n, 4) or
/// `euler` (n, 3) (none: level); in NED with a rotation matrix, the
/// recorded `velocity`, `body_rate` (n, 3), `rotor_rpm` (n, 4), `thrust`
/// (n,) and `moment` (n, 3) are kept where given.
pub fn from_arrays(
    py: Python<'_>,
    dict: &Bound<'_, PyDict>,
    poses: &Poses,
    fps: Option<u32>,
    name: &str,
) -> PyResult<Scenario> {
    let bad = |e: ScenarioError| errors::scenario(py, e);
    let frame = choose(
        "frame",
        &poses.frame,
        &[("ned", Frame::Ned), ("enu", Frame::Enu)],
    )
    .map_err(bad)?;
    let order = [
        ("wxyz", QuaternionOrder::Wxyz),
        ("xyzw", QuaternionOrder::Xyzw),
    ];
    let order = choose("quaternion_order", &poses.quaternion_order, &order).map_err(bad)?;
    let unit = [("rad", AngleUnit::Rad), ("deg", AngleUnit::Deg)];
    let unit = choose("angles", &poses.angles, &unit).map_err(bad)?;

    let t_value = dict
        .get_item("t")?
        .ok_or_else(|| bad(ScenarioError::flag("trajectory", "has no `t`")))?;
    let (shape, times) = read_f64s(&t_value)?;
    if shape.len() != 1 {
        let message = format!("`t` has shape {shape:?}; expected (n,)");
        return Err(bad(ScenarioError::flag("trajectory", message)));
    }
    let n = times.len();
    let position = rows(py, dict, "position", &[n, 3])?.ok_or_else(|| {
        bad(ScenarioError::flag(
            "trajectory",
            "has no `position`".to_string(),
        ))
    })?;
    let positions = chunks::<3>(&position);
    let rotation = rows(py, dict, "rotation", &[n, 3, 3])?;
    let quaternion = rows(py, dict, "quaternion", &[n, 4])?;
    let euler = rows(py, dict, "euler", &[n, 3])?;
    let (matrices, quaternions, angles);
    let attitudes = match (&rotation, &quaternion, &euler) {
        (Some(r), None, None) => {
            matrices = chunks::<9>(r);
            Attitudes::Matrices(&matrices)
        }
        (None, Some(q), None) => {
            quaternions = chunks::<4>(q);
            Attitudes::Quaternions(&quaternions, order)
        }
        (None, None, Some(e)) => {
            angles = chunks::<3>(e);
            Attitudes::Euler(&angles, unit)
        }
        (None, None, None) => Attitudes::Level,
        _ => {
            let message = "gives more than one of `rotation`, `quaternion`, `euler`".to_string();
            return Err(bad(ScenarioError::flag("trajectory", message)));
        }
    };
    let to_scenario = |e: ReplayError| bad(e.into());
    let mut recording =
        reader::from_poses(&times, &positions, attitudes, frame).map_err(to_scenario)?;
    let velocity = rows(py, dict, "velocity", &[n, 3])?;
    let body_rate = rows(py, dict, "body_rate", &[n, 3])?;
    if let (Frame::Ned, Some(r), Some(v), Some(w)) = (frame, &rotation, &velocity, &body_rate) {
        // The whole recorded state, as `--replay` of quadframe's own CSV.
        let rpm = rows(py, dict, "rotor_rpm", &[n, 4])?.unwrap_or(vec![0.0; 4 * n]);
        let thrust = rows(py, dict, "thrust", &[n])?.unwrap_or(vec![0.0; n]);
        let moment = rows(py, dict, "moment", &[n, 3])?.unwrap_or(vec![0.0; 3 * n]);
        let extras = (0..n)
            .map(|k| Extras {
                velocity: Vector3::from_row_slice(&v[3 * k..3 * k + 3]),
                body_rate: Vector3::from_row_slice(&w[3 * k..3 * k + 3]),
                rotor_rpm: [rpm[4 * k], rpm[4 * k + 1], rpm[4 * k + 2], rpm[4 * k + 3]],
                command: Wrench {
                    thrust_total: thrust[k],
                    torque: Vector3::from_row_slice(&moment[3 * k..3 * k + 3]),
                },
            })
            .collect();
        let shifted = times.iter().map(|t| t - times[0]).collect();
        let positions = positions.iter().map(|p| Vector3::from(*p)).collect();
        let rotations = r.chunks_exact(9).map(Matrix3::from_row_slice).collect();
        recording = Recording::new(shifted, positions, rotations, Some(extras))
            .map_err(|e| bad(ScenarioError::flag("trajectory", e.to_string())))?;
    }
    let fps = fps.unwrap_or_else(|| inferred_fps(&times));
    reader::scenario(name, "a trajectory given as arrays", recording, fps).map_err(to_scenario)
}

/// What `mapping=` says: a dict of the mapping file's fields, a path to a
/// mapping file, or its TOML text.
fn mapping(value: &Bound<'_, PyAny>) -> PyResult<Mapping> {
    let py = value.py();
    let read = if let Ok(dict) = value.cast::<PyDict>() {
        Mapping::from_toml(MAPPING_PATH, &scenario::dict_to_toml(dict)?)
    } else if let Ok(text) = value.cast::<PyString>()
        && text.to_cow()?.contains(['\n', '='])
    {
        Mapping::from_toml(MAPPING_PATH, &text.to_cow()?)
    } else {
        let path: PathBuf = value.extract()?;
        reader::read_mapping(&path)
    };
    read.map_err(|e| errors::scenario(py, e.into()))
}

/// The scenario that draws the CSV at `path`.
fn from_csv(
    py: Python<'_>,
    path: PathBuf,
    preset: Option<&str>,
    mapping_value: Option<&Bound<'_, PyAny>>,
    fps: Option<u32>,
    name: Option<&str>,
) -> PyResult<Scenario> {
    let bad = |e: ScenarioError| errors::scenario(py, e);
    let source = match (preset, mapping_value) {
        (Some(_), Some(_)) => {
            let message = "give a preset or a mapping, not both".to_string();
            return Err(bad(ScenarioError::flag("preset", message)));
        }
        (Some(name), None) => {
            let names: Vec<(&str, Preset)> = Preset::ALL.iter().map(|p| (p.name(), *p)).collect();
            Source::Preset(choose("preset", name, &names).map_err(bad)?)
        }
        (None, Some(m)) => Source::Mapping(mapping(m)?),
        (None, None) => Source::Own,
    };
    let replayed = py
        .detach(|| reader::read_csv(&path, &source))
        .map_err(|e| bad(e.into()))?;
    warn_gaps(py, &path, &replayed)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "replay".to_string());
    let description = format!("replay of {}", path.display());
    let fps = fps.unwrap_or(reader::DEFAULT_FPS);
    reader::scenario(name.unwrap_or(&stem), &description, replayed.recording, fps)
        .map_err(|e| bad(e.into()))
}

/// A Python warning for each gap the reader found.
fn warn_gaps(py: Python<'_>, path: &std::path::Path, replayed: &reader::Replayed) -> PyResult<()> {
    let warn = py.import("warnings")?.getattr("warn")?;
    for gap in &replayed.gaps {
        warn.call1((format!(
            "{}:{}: {} s since line {} (t = {} s), more than {} times the median interval of {} s: \
             the poses are interpolated across it",
            path.display(),
            gap.line,
            gap.to - gap.from,
            gap.previous_line,
            gap.from,
            reader::GAP_FACTOR,
            replayed.median_interval
        ),))?;
    }
    Ok(())
}

/// The scenario of `source` for `render`: a trajectory's recording, or
/// a scenario as `simulate` reads it.
pub fn render_source(
    source: &Bound<'_, PyAny>,
    args: &scenario::Args,
    fps: Option<u32>,
) -> PyResult<Scenario> {
    let dict = match source.cast::<PyDict>() {
        Ok(dict) if is_trajectory(source)? => dict,
        _ => return scenario::load(source, args),
    };
    let simulated = [
        ("duration", args.duration.is_some()),
        ("dt", args.dt.is_some()),
        ("integrator", args.integrator.is_some()),
    ];
    if let Some((flag, _)) = simulated.iter().find(|(_, given)| *given) {
        let message = "applies to a scenario, not to a trajectory (fps= does)".to_string();
        return Err(errors::scenario(
            source.py(),
            ScenarioError::flag(flag, message),
        ));
    }
    from_arrays(source.py(), dict, &Poses::default(), fps, "trajectory")
}

/// Replay a recorded trajectory: its poses at the output times `k / fps`
/// (linear in position, slerp in attitude between recorded poses), as the
/// dict `simulate` returns, in quadframe's frame (NED, body FRD).
///
/// `source`: a CSV file (a path) read as `--replay` reads it: quadframe's
/// own CSV as it is, or another tool's with `preset` ("crazyflie",
/// "rotorpy") or `mapping` (a dict of the mapping file's fields, a path to
/// one, or its TOML text; docs/replay.md). Or arrays, as a dict: `t` (n,)
/// in s, `position` (n, 3) in m, and one of `rotation` (n, 3, 3),
/// `quaternion` (n, 4, in `quaternion_order` "wxyz" or "xyzw") or `euler`
/// (n, 3: roll, pitch, yaw, ZYX, in `angles` "rad" or "deg"), in `frame`
/// "ned" or "enu" (ENU/FLU converted exactly). `fps`: output samples a
/// second (default 60; for arrays sampled at k / fps, that fps). Gaps in
/// the file's time are reported as warnings. `render` draws the result.
#[pyfunction]
#[pyo3(signature = (source, *, preset=None, mapping=None, fps=None, frame="ned".to_string(),
    quaternion_order="wxyz".to_string(), angles="rad".to_string(), name=None, progress=None,
    max_bytes=MAX_BYTES))]
#[allow(clippy::too_many_arguments)]
pub fn replay<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    preset: Option<String>,
    mapping: Option<&Bound<'py, PyAny>>,
    fps: Option<u32>,
    frame: String,
    quaternion_order: String,
    angles: String,
    name: Option<String>,
    progress: Option<&Bound<'py, PyAny>>,
    max_bytes: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = match source.cast::<PyDict>() {
        Ok(dict) => {
            let poses = Poses {
                frame,
                quaternion_order,
                angles,
            };
            from_arrays(
                py,
                dict,
                &poses,
                fps,
                name.as_deref().unwrap_or("trajectory"),
            )?
        }
        Err(_) => {
            let path: PathBuf = source.extract()?;
            from_csv(py, path, preset.as_deref(), mapping, fps, name.as_deref())?
        }
    };
    simulate::trajectory(py, &scenario, progress, max_bytes)
}
