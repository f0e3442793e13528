//! One vehicle's own tables: its parameters (`[vehicle]`, or the fields of
//! a `[[vehicle]]`), its start (`[initial]`) and its open-loop rotors
//! (`[rotors]`).

use nalgebra::Vector3;
use toml::Spanned;

use super::error::ScenarioError;
use super::file::Reader;
use super::format::{FileInitial, FileRotors, FileSchedulePoint, FileVehicle};
use super::limits;
use super::values::{List, quote};
use crate::sim::rotors::SchedulePoint;
use crate::sim::{RotorCommand, RotorSpin, State, VehicleParams, so3};

impl Reader<'_> {
    pub(super) fn vehicle(
        &self,
        file: Option<&FileVehicle>,
    ) -> Result<VehicleParams, ScenarioError> {
        let mut p = VehicleParams::default();
        let Some(v) = file else { return Ok(p) };
        let scalars = [
            (&v.mass, &mut p.mass, &limits::MASS),
            (&v.arm_length, &mut p.arm_length, &limits::ARM_LENGTH),
            (
                &v.thrust_coefficient,
                &mut p.thrust_coefficient,
                &limits::THRUST_COEFFICIENT,
            ),
            (
                &v.moment_coefficient,
                &mut p.moment_coefficient,
                &limits::MOMENT_COEFFICIENT,
            ),
            (&v.gravity, &mut p.gravity, &limits::GRAVITY),
        ];
        for (value, slot, field) in scalars {
            if let Some(value) = value {
                *slot = self.scalar(value, field)?;
            }
        }
        if let Some(j) = &v.inertia {
            let values = j.get_ref().values();
            let checked = limits::inertia(values).map(|()| values);
            p.inertia = self.at(j.span(), limits::INERTIA.name, checked)?;
        }
        if let Some(spin) = &v.spin {
            p.spin = match spin.get_ref().as_str() {
                "report" => RotorSpin::Report,
                "crazyflie" => RotorSpin::Crazyflie,
                other => {
                    return Err(self.invalid(
                        Some(spin.span()),
                        format!(
                            "`vehicle.spin`: unknown rotor spin {}; expected \"report\" (rotors 1 and 3 clockwise seen from above) or \"crazyflie\" (its M1 and M3, front-right and rear-left, counter-clockwise)",
                            quote(other)
                        ),
                    ));
                }
            };
        }
        Ok(p)
    }

    pub(super) fn initial(&self, file: Option<&FileInitial>) -> Result<State, ScenarioError> {
        let mut s = State::at_rest();
        let Some(i) = file else { return Ok(s) };
        let vectors = [
            (&i.position, &mut s.position, &limits::POSITION),
            (&i.velocity, &mut s.velocity, &limits::VELOCITY),
            (
                &i.angular_velocity,
                &mut s.body_rate,
                &limits::ANGULAR_VELOCITY,
            ),
        ];
        for (value, slot, field) in vectors {
            if let Some(value) = value {
                *slot = Vector3::from(self.vector(value, field)?);
            }
        }
        match (&i.rotation, &i.euler_deg) {
            (Some(r), Some(_)) => {
                return Err(self.invalid(
                    Some(r.span()),
                    "give either `initial.rotation` or `initial.euler_deg`, not both",
                ));
            }
            (Some(r), None) => {
                let rows = r.get_ref().0.map(|row| row.values());
                let field = limits::ROTATION_ENTRY.name;
                s.rotation = self.at(r.span(), field, limits::proper_rotation(&rows))?;
            }
            (None, Some(e)) => {
                let [roll, pitch, yaw] = self.vector(e, &limits::EULER_DEG)?;
                s.rotation =
                    so3::from_euler_zyx(roll.to_radians(), pitch.to_radians(), yaw.to_radians());
            }
            (None, None) => {}
        }
        Ok(s)
    }

    pub(super) fn rotors(&self, file: Option<&FileRotors>) -> Result<RotorCommand, ScenarioError> {
        let Some(r) = file else {
            return Ok(RotorCommand::Constant([0.0; 4]));
        };
        match (&r.rpm, &r.schedule) {
            (Some(rpm), Some(_)) => Err(self.invalid(
                Some(rpm.span()),
                "give either `rotors.rpm` or `[[rotors.schedule]]` entries, not both",
            )),
            (Some(rpm), None) => Ok(RotorCommand::Constant(self.vector(rpm, &limits::RPM)?)),
            (None, Some(schedule)) => self.schedule(schedule),
            (None, None) => Ok(RotorCommand::Constant([0.0; 4])),
        }
    }

    fn schedule(
        &self,
        schedule: &Spanned<List<FileSchedulePoint>>,
    ) -> Result<RotorCommand, ScenarioError> {
        let entries = &schedule.get_ref().0;
        let max = limits::MAX_SCHEDULE_POINTS;
        self.count(schedule.span(), "rotors.schedule", entries.len(), max)?;
        let mut points = Vec::with_capacity(entries.len());
        for (n, entry) in entries.iter().enumerate() {
            let previous = points.last().map(|p: &SchedulePoint| p.t);
            let t = self.time_after(previous, n, &entry.t, &limits::SCHEDULE_T)?;
            let rpm = self.vector(&entry.rpm, &limits::SCHEDULE_RPM)?;
            points.push(SchedulePoint { t, rpm });
        }
        Ok(RotorCommand::Schedule(points))
    }
}
