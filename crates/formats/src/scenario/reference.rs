//! The `[reference]` table: what a closed loop follows, read and checked
//! field by field. Which fields a reference takes depends on its `type`;
//! a field another type takes is refused by name, as is a missing one.

use std::ops::Range;

use nalgebra::Vector3;
use toml::Spanned;

use super::error::{LimitError, ScenarioError};
use super::file::Reader;
use super::format::{FileReference, FileWaypoint};
use super::limits::{self, Field};
use super::values::{List, Number, Rows, quote};
use crate::sim::control::{Knot, Reference, Spline, SplineError, YawLaw};

/// The reference types, and the fields each takes besides `type`.
const REFERENCES: [(&str, &[&str]); 5] = [
    ("setpoint", &["position", "yaw_deg"]),
    (
        "circle",
        &["centre", "radius", "period", "altitude", "yaw_deg", "yaw"],
    ),
    (
        "figure-eight",
        &[
            "centre",
            "half_length",
            "half_width",
            "period",
            "altitude",
            "yaw_deg",
            "yaw",
        ],
    ),
    ("waypoints", &["waypoint"]),
    ("samples", &["samples"]),
];

impl Reader<'_> {
    /// The `[reference]` table.
    pub(super) fn reference(&self, r: &FileReference) -> Result<Reference, ScenarioError> {
        let kind = r.kind.get_ref().as_str();
        let Some((_, takes)) = REFERENCES.iter().find(|(name, _)| *name == kind) else {
            let names: Vec<&str> = REFERENCES.iter().map(|(n, _)| *n).collect();
            return Err(self.invalid(
                Some(r.kind.span()),
                format!(
                    "`reference.type`: unknown reference type {}; expected one of: {}",
                    quote(kind),
                    names.join(", ")
                ),
            ));
        };
        for (name, span) in given_fields(r) {
            if !takes.contains(&name) {
                return Err(self.invalid(
                    Some(span),
                    format!(
                        "`reference.{name}` is not a field of a {kind} reference; it takes: {}",
                        takes.join(", ")
                    ),
                ));
            }
        }
        let fixed_yaw = match &r.yaw_deg {
            Some(y) => self.scalar(y, &limits::YAW_DEG)?.to_radians(),
            None => 0.0,
        };
        match kind {
            "setpoint" => {
                let field = &limits::REFERENCE_POSITION;
                let position = self.required(&r.position, field.name, kind, &r.kind)?;
                Ok(Reference::Setpoint {
                    position: Vector3::from(self.vector(position, field)?),
                    yaw: fixed_yaw,
                })
            }
            "circle" => Ok(Reference::Circle {
                centre: self.centre(r)?,
                radius: self.needed(r, &r.radius, &limits::RADIUS)?,
                period: self.needed(r, &r.period, &limits::PERIOD)?,
                z: -self.needed(r, &r.altitude, &limits::ALTITUDE)?,
                yaw: self.yaw_law(r, fixed_yaw)?,
            }),
            "waypoints" => {
                let list = self.required(&r.waypoint, "reference.waypoint", kind, &r.kind)?;
                self.spline(list.span(), "reference.waypoint", &self.waypoints(list)?)
            }
            "samples" => {
                let rows = self.required(&r.samples, "reference.samples", kind, &r.kind)?;
                self.spline(rows.span(), "reference.samples", &self.samples(rows)?)
            }
            _ => Ok(Reference::FigureEight {
                centre: self.centre(r)?,
                half_length: self.needed(r, &r.half_length, &limits::HALF_LENGTH)?,
                half_width: self.needed(r, &r.half_width, &limits::HALF_WIDTH)?,
                period: self.needed(r, &r.period, &limits::PERIOD)?,
                z: -self.needed(r, &r.altitude, &limits::ALTITUDE)?,
                yaw: self.yaw_law(r, fixed_yaw)?,
            }),
        }
    }

    fn knot_count(
        &self,
        span: Range<usize>,
        field: &str,
        count: usize,
    ) -> Result<(), ScenarioError> {
        if count < limits::MIN_KNOTS {
            return Err(self.invalid(
                Some(span),
                format!(
                    "`{field}` has {count} entries; a path needs at least {} (the start and the end)",
                    limits::MIN_KNOTS
                ),
            ));
        }
        if count > limits::MAX_KNOTS {
            return self.at(
                span,
                field,
                Err(LimitError::TooMany {
                    count,
                    max: limits::MAX_KNOTS,
                }),
            );
        }
        Ok(())
    }

    /// `t` of entry `n` (from 0) after the previous knot's, or an error at `span`.
    fn increasing(
        &self,
        knots: &[Knot],
        t: f64,
        n: usize,
        span: Range<usize>,
        field: &str,
    ) -> Result<(), ScenarioError> {
        match knots.last() {
            Some(prev) if t <= prev.t => Err(self.invalid(
                Some(span),
                format!(
                    "`{field}` entry {}: t = {} s is not after the previous entry's {} s; entries must be in increasing time",
                    n + 1,
                    limits::Num(t),
                    limits::Num(prev.t)
                ),
            )),
            _ => Ok(()),
        }
    }

    fn waypoints(&self, list: &Spanned<List<FileWaypoint>>) -> Result<Vec<Knot>, ScenarioError> {
        let entries = &list.get_ref().0;
        self.knot_count(list.span(), "reference.waypoint", entries.len())?;
        let mut knots = Vec::with_capacity(entries.len());
        for (n, w) in entries.iter().enumerate() {
            let t = self.scalar(&w.t, &limits::KNOT_T)?;
            self.increasing(&knots, t, n, w.t.span(), "reference.waypoint")?;
            let position = self.vector(&w.position, &limits::WAYPOINT_POSITION)?;
            let yaw = self.or_default(w.yaw_deg.as_ref(), &limits::WAYPOINT_YAW_DEG, 0.0)?;
            knots.push(Knot {
                t,
                position: Vector3::from(position),
                yaw: yaw.to_radians(),
            });
        }
        Ok(knots)
    }

    fn samples(&self, rows: &Spanned<Rows<5>>) -> Result<Vec<Knot>, ScenarioError> {
        let entries = &rows.get_ref().0;
        let field = "reference.samples";
        self.knot_count(rows.span(), field, entries.len())?;
        let mut knots = Vec::with_capacity(entries.len());
        for (n, row) in entries.iter().enumerate() {
            let [t, north, east, down, yaw] = row.get_ref().values();
            let position = &limits::WAYPOINT_POSITION.bound;
            let (t_bound, yaw_bound) = (&limits::KNOT_T.bound, &limits::WAYPOINT_YAW_DEG.bound);
            let bounds = [t_bound, position, position, position, yaw_bound];
            for (column, (v, bound)) in [t, north, east, down, yaw].iter().zip(bounds).enumerate() {
                let checked = bound.check(*v).map_err(|problem| LimitError::Entry {
                    label: "row ",
                    entry: n + 1,
                    problem: Box::new(LimitError::Entry {
                        label: "column ",
                        entry: column + 1,
                        problem: Box::new(problem),
                    }),
                });
                self.at(row.span(), field, checked)?;
            }
            self.increasing(&knots, t, n, row.span(), field)?;
            knots.push(Knot {
                t,
                position: Vector3::new(north, east, down),
                yaw: yaw.to_radians(),
            });
        }
        Ok(knots)
    }

    /// The spline through `knots` (counted, bounded and increasing).
    fn spline(
        &self,
        span: Range<usize>,
        field: &str,
        knots: &[Knot],
    ) -> Result<Reference, ScenarioError> {
        Spline::through(knots).map(Reference::Spline).map_err(|e| {
            let message = match e {
                SplineError::Overflow { index } => format!(
                    "`{field}`: the leg from entry {} to entry {} is too short for its change in position or yaw (its derivatives overflow)",
                    index + 1,
                    index + 2
                ),
                other => format!("`{field}`: {other}"),
            };
            self.invalid(Some(span), message)
        })
    }

    /// `value` of `field`, or an error at the reference's `type` saying
    /// it is needed.
    fn required<'v, T>(
        &self,
        value: &'v Option<T>,
        field: &str,
        kind: &str,
        at: &Spanned<String>,
    ) -> Result<&'v T, ScenarioError> {
        value.as_ref().ok_or_else(|| {
            self.invalid(
                Some(at.span()),
                format!("`{field}` is missing: a {kind} reference needs it"),
            )
        })
    }

    /// The number `value` of `field`, which a reference of this type needs.
    fn needed(
        &self,
        r: &FileReference,
        value: &Option<Spanned<Number>>,
        field: &Field,
    ) -> Result<f64, ScenarioError> {
        let value = self.required(value, field.name, r.kind.get_ref(), &r.kind)?;
        self.scalar(value, field)
    }

    fn centre(&self, r: &FileReference) -> Result<[f64; 2], ScenarioError> {
        match &r.centre {
            Some(c) => self.vector(c, &limits::CENTRE),
            None => Ok([0.0; 2]),
        }
    }

    fn yaw_law(&self, r: &FileReference, fixed: f64) -> Result<YawLaw, ScenarioError> {
        match (&r.yaw, &r.yaw_deg) {
            (Some(y), Some(_)) => Err(self.invalid(
                Some(y.span()),
                "give either `reference.yaw` (\"tangent\") or `reference.yaw_deg` (a fixed heading), not both",
            )),
            (Some(y), None) if y.get_ref() == "tangent" => Ok(YawLaw::Tangent),
            (Some(y), None) => Err(self.invalid(
                Some(y.span()),
                format!(
                    "`reference.yaw`: expected \"tangent\" (the nose along the path; or give `yaw_deg` for a fixed heading), found the string {}",
                    quote(y.get_ref())
                ),
            )),
            (None, _) => Ok(YawLaw::Fixed(fixed)),
        }
    }
}

/// The optional fields `r` gives, each with its span.
fn given_fields(r: &FileReference) -> Vec<(&'static str, Range<usize>)> {
    let spans = [
        ("position", r.position.as_ref().map(Spanned::span)),
        ("yaw_deg", r.yaw_deg.as_ref().map(Spanned::span)),
        ("yaw", r.yaw.as_ref().map(Spanned::span)),
        ("centre", r.centre.as_ref().map(Spanned::span)),
        ("radius", r.radius.as_ref().map(Spanned::span)),
        ("half_length", r.half_length.as_ref().map(Spanned::span)),
        ("half_width", r.half_width.as_ref().map(Spanned::span)),
        ("period", r.period.as_ref().map(Spanned::span)),
        ("altitude", r.altitude.as_ref().map(Spanned::span)),
        ("waypoint", r.waypoint.as_ref().map(Spanned::span)),
        ("samples", r.samples.as_ref().map(Spanned::span)),
    ];
    spans
        .into_iter()
        .filter_map(|(name, span)| span.map(|s| (name, s)))
        .collect()
}
