//! The environment's air and rotor tables: `[wind]` (with
//! `[[wind.point]]` and `[wind.turbulence]`) and `[[rotor_failure]]`,
//! read for `environment.rs`; and the checks of a list's entries.

use toml::Spanned;

use super::environment_format::{FileFailure, FileTurbulence, FileWind, FileWindPoint};
use super::error::{LimitError, Num, ScenarioError};
use super::file::Reader;
use super::limits::{self, Field};
use super::values::{List, Number, Spread};
use crate::sim::environment::Ground;
use crate::sim::environment::failure::{EfficiencyPoint, RotorHealth};
use crate::sim::environment::wind::{DrydenParams, MeanWind, WindPoint};
use crate::sim::environment::{Turbulence, Wind};
use crate::sim::run::RunSpec;

impl Reader<'_> {
    /// `[wind]`; turbulence from `w20` at the vehicle's start height above
    /// the ground (above z = 0 without one).
    pub(super) fn wind(
        &self,
        t: &FileWind,
        spec: &RunSpec,
        ground: Option<&Ground>,
    ) -> Result<Wind, ScenarioError> {
        let mean = match (&t.velocity, &t.point) {
            (Some(v), Some(_)) => {
                return Err(self.invalid(
                    Some(v.span()),
                    "give either `wind.velocity` (a constant wind) or `[[wind.point]]` entries (a schedule), not both",
                ));
            }
            (Some(v), None) => MeanWind::Constant(self.vector(v, &limits::WIND)?.into()),
            (None, Some(list)) => self.wind_schedule(list)?,
            (None, None) => MeanWind::Constant(nalgebra::Vector3::zeros()),
        };
        let turbulence = match &t.turbulence {
            Some(tt) => {
                let start_height = ground.map_or(0.0, |g| g.height) - spec.initial.position.z;
                Some(self.turbulence(tt, &mean, start_height)?)
            }
            None => None,
        };
        Ok(Wind { mean, turbulence })
    }

    fn wind_schedule(
        &self,
        list: &Spanned<List<Spanned<FileWindPoint>>>,
    ) -> Result<MeanWind, ScenarioError> {
        let entries = &list.get_ref().0;
        self.count(
            list.span(),
            "wind.point",
            entries.len(),
            limits::MAX_WIND_POINTS,
        )?;
        let mut points = Vec::with_capacity(entries.len());
        for (n, entry) in entries.iter().enumerate() {
            let p = entry.get_ref();
            let previous = points.last().map(|p: &WindPoint| p.t);
            let t = self.time_after(previous, n, &p.t, &limits::WIND_T)?;
            let velocity = self.vector(&p.velocity, &limits::WIND_POINT_VELOCITY)?;
            points.push(WindPoint {
                t,
                velocity: velocity.into(),
            });
        }
        MeanWind::schedule(points).map_err(|e| self.invalid(Some(list.span()), e.to_string()))
    }

    fn turbulence(
        &self,
        table: &Spanned<FileTurbulence>,
        mean: &MeanWind,
        start_height: f64,
    ) -> Result<Turbulence, ScenarioError> {
        let t = table.get_ref();
        let params = match (&t.w20, &t.scale_lengths, &t.intensities) {
            (Some(w), None, None) => {
                let w20 = self.scalar(w, &limits::W20)?;
                DrydenParams::low_altitude(start_height, w20)
            }
            (Some(w), _, _) => {
                return Err(self.invalid(
                    Some(w.span()),
                    "give either `wind.turbulence.w20` (MIL-F-8785C at low altitude) or `scale_lengths` and `intensities`, not both",
                ));
            }
            (None, Some(l), Some(i)) => DrydenParams {
                scale_lengths: self.vector(l, &limits::SCALE_LENGTH)?,
                intensities: self.vector(i, &limits::INTENSITY)?,
            },
            _ => {
                return Err(self.invalid(
                    Some(table.span()),
                    "`wind.turbulence`: give `w20` (the wind speed at 20 ft, m/s: MIL-F-8785C's low-altitude lengths and intensities) or both `scale_lengths` and `intensities` (u, v, w)",
                ));
            }
        };
        let airspeed = match &t.airspeed {
            Some(a) => self.scalar(a, &limits::AIRSPEED)?,
            None => {
                let speed = mean.at(0.0).norm();
                if !limits::AIRSPEED.bound.contains(speed) {
                    return Err(self.invalid(
                        Some(table.span()),
                        format!(
                            "`wind.turbulence.airspeed`: the Dryden filters need an airspeed V (their time constants are L / V); the mean wind at t = 0 is {} m/s, so give `airspeed` (m/s, {} to {})",
                            Num(speed),
                            Num(limits::MIN_AIRSPEED),
                            Num(limits::AIRSPEED.bound.max)
                        ),
                    ));
                }
                speed
            }
        };
        let seed = match &t.seed {
            Some(s) if s.get_ref().0 >= 0 => s.get_ref().0 as u64,
            Some(s) => {
                let negative = LimitError::Negative(s.get_ref().0 as f64);
                return self.at(s.span(), limits::SEED.name, Err(negative));
            }
            None => 0,
        };
        Ok(Turbulence {
            params,
            airspeed,
            seed,
        })
    }

    /// `[[rotor_failure]]` entries: each sets one rotor's efficiency
    /// (`rotor`, `efficiency = e`) or all four (`efficiency = [..]`) from
    /// its time on; the others keep theirs. An entry after the run's end
    /// (`duration`, s) is refused: it would never happen.
    pub(super) fn failures(
        &self,
        list: &Spanned<List<Spanned<FileFailure>>>,
        duration: f64,
    ) -> Result<RotorHealth, ScenarioError> {
        let entries = &list.get_ref().0;
        self.count(
            list.span(),
            "rotor_failure",
            entries.len(),
            limits::MAX_FAILURES,
        )?;
        let mut points: Vec<EfficiencyPoint> = Vec::with_capacity(entries.len());
        let mut now = [1.0; 4];
        for (n, entry) in entries.iter().enumerate() {
            let f = entry.get_ref();
            let t = self.time_after(points.last().map(|p| p.t), n, &f.t, &limits::FAILURE_T)?;
            if t > duration {
                return Err(self.invalid(
                    Some(f.t.span()),
                    format!(
                        "`rotor_failure.t` of entry {} is {} s, after the run ends at {} s (`duration`, or --duration): the failure would never happen; give a time within the run, or a longer duration",
                        n + 1,
                        Num(t),
                        Num(duration)
                    ),
                ));
            }
            let (field, span) = (&limits::EFFICIENCY, f.efficiency.span());
            match (&f.rotor, *f.efficiency.get_ref()) {
                (Some(r), Spread::All(e)) => {
                    let k = r.get_ref().0;
                    if !(1..=4).contains(&k) {
                        return Err(self.invalid(
                            Some(r.span()),
                            format!(
                                "`rotor_failure.rotor` is {k}; expected a rotor number, 1 to 4"
                            ),
                        ));
                    }
                    now[k as usize - 1] =
                        self.at(span, field.name, field.bound.check(e).map(|()| e))?;
                }
                (None, Spread::Each(e)) => {
                    now = self.at(span, field.name, field.check(&e).map(|()| e))?;
                }
                (Some(r), Spread::Each(_)) => {
                    return Err(self.invalid(
                        Some(r.span()),
                        "`rotor_failure.rotor` goes with one efficiency (`efficiency = 0.0`); an array of 4 gives every rotor's, with no `rotor`",
                    ));
                }
                (None, Spread::All(_)) => {
                    return Err(self.invalid(
                        Some(span),
                        "`rotor_failure.efficiency`: a single efficiency needs the `rotor` it belongs to (1 to 4); or give an array of 4, rotors 1..4",
                    ));
                }
            }
            points.push(EfficiencyPoint { t, efficiency: now });
        }
        RotorHealth::new(points).map_err(|e| self.invalid(Some(list.span()), e.to_string()))
    }

    /// Entry `n`'s time, `at`, of `field`: within its bound and after
    /// the previous entry's, if any.
    pub(super) fn time_after(
        &self,
        previous: Option<f64>,
        n: usize,
        at: &Spanned<Number>,
        field: &Field,
    ) -> Result<f64, ScenarioError> {
        let t = self.scalar(at, field)?;
        match previous {
            Some(prev) if t <= prev => Err(self.invalid(
                Some(at.span()),
                format!(
                    "`{}` of entry {} is {} s, not after the previous entry's {} s; entries must be in increasing time (give changes at one time as one entry)",
                    field.name,
                    n + 1,
                    Num(t),
                    Num(prev)
                ),
            )),
            _ => Ok(t),
        }
    }
}
