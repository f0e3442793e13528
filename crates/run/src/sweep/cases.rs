//! The plan's cases: case `i`'s values, computed from `i` alone (a grid's
//! mixed-radix digits, a case's own random stream, a table's row), so that
//! any shard or thread makes the same case `i`.

use toml::Value;

use super::file::Written;
use super::plan::{Distribution, Plan};
use super::rng::Rng;

impl Plan {
    /// Number of cases.
    pub fn count(&self) -> usize {
        match self {
            Plan::Grid(axes) => axes.iter().map(Vec::len).product(),
            Plan::Random { count, .. } => *count,
            Plan::Table(rows) => rows.len(),
        }
    }

    /// Case `index`'s values, one per param, with where each was written.
    pub fn case(&self, index: usize) -> Vec<Written> {
        match self {
            Plan::Grid(axes) => {
                // The last axis varies fastest, as nested loops in file order.
                let mut rest = index;
                let mut values: Vec<Written> = axes
                    .iter()
                    .rev()
                    .map(|axis| {
                        let v = axis[rest % axis.len()].clone();
                        rest /= axis.len();
                        v
                    })
                    .collect();
                values.reverse();
                values
            }
            Plan::Random { seed, draws, .. } => {
                let mut rng = Rng::for_case(*seed, index as u64);
                draws
                    .iter()
                    .map(|(d, at)| Written {
                        value: Value::Float(draw(&mut rng, d)),
                        at: at.clone(),
                    })
                    .collect()
            }
            Plan::Table(rows) => rows[index].clone(),
        }
    }

    /// Values worth checking against the scenario before any case runs:
    /// for each param, the first value of each kind given (a number, an
    /// array of 3, a string, ...), since the kind decides what the
    /// scenario's reader accepts.
    pub fn samples(&self, param: usize) -> Vec<Written> {
        let all: Vec<&Written> = match self {
            Plan::Grid(axes) => axes[param].iter().collect(),
            Plan::Table(rows) => rows.iter().map(|r| &r[param]).collect(),
            Plan::Random { .. } => return vec![self.case(0).swap_remove(param)],
        };
        let mut kinds: Vec<String> = Vec::new();
        let mut out = Vec::new();
        for w in all {
            let kind = kind(&w.value);
            if !kinds.contains(&kind) {
                kinds.push(kind);
                out.push(w.clone());
            }
        }
        out
    }
}

impl Plan {
    /// True where some case gives some field a finite number (the sweep
    /// figure draws its metric against the first such column): a grid's or
    /// a table's values as written; a random draw is always a number.
    pub fn varies_a_number(&self) -> bool {
        match self {
            Plan::Grid(axes) => axes.iter().flatten().any(|w| has_number(&w.value)),
            Plan::Table(rows) => rows.iter().flatten().any(|w| has_number(&w.value)),
            Plan::Random { count, .. } => {
                *count > 0 && self.case(0).iter().any(|w| has_number(&w.value))
            }
        }
    }
}

/// A finite number, or an array holding one.
fn has_number(value: &Value) -> bool {
    match value {
        Value::Float(v) => v.is_finite(),
        Value::Integer(_) => true,
        Value::Array(a) => a.iter().any(has_number),
        _ => false,
    }
}

/// The kind of a TOML value, arrays with their lengths and entry kinds.
fn kind(value: &Value) -> String {
    match value {
        Value::Array(a) => {
            let inner: Vec<String> = a.iter().map(kind).collect();
            format!("[{}]", inner.join(","))
        }
        Value::Float(_) => "number".into(),
        Value::Integer(_) => "integer".into(),
        Value::Table(t) => format!("{{{}}}", t.keys().cloned().collect::<Vec<_>>().join(",")),
        other => other.type_str().into(),
    }
}

/// `u` in [0, 1) mapped onto [low, high]: `low + (high - low) u`, the
/// form every sweep has drawn with, where the span `high - low` is a
/// finite number; else (a span past f64's largest, `-1.7e308..1.7e308`)
/// `low (1 - u) + high u`, which never overflows.
fn uniform(low: f64, high: f64, u: f64) -> f64 {
    let span = high - low;
    match span.is_finite() {
        true => low + span * u,
        false => (low * (1.0 - u) + high * u).clamp(low, high),
    }
}

fn draw(rng: &mut Rng, d: &Distribution) -> f64 {
    match *d {
        Distribution::Uniform { low, high } => uniform(low, high, rng.unit()),
        Distribution::Normal { mean, std } => mean + std * rng.normal(),
        Distribution::LogUniform { low, high } => {
            (low.ln() + (high.ln() - low.ln()) * rng.unit()).exp()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(values: &[f64]) -> Vec<Written> {
        values
            .iter()
            .map(|&v| Written {
                value: Value::Float(v),
                at: 0..1,
            })
            .collect()
    }

    #[test]
    fn a_uniform_draw_over_a_span_past_the_largest_double_is_finite_and_in_range() {
        let (low, high): (f64, f64) = (-1.7e308, 1.7e308);
        assert!((high - low).is_infinite());
        let plan = Plan::Random {
            seed: 5,
            count: 1000,
            draws: vec![(Distribution::Uniform { low, high }, 0..1)],
        };
        let values: Vec<f64> = (0..1000)
            .map(|i| plan.case(i)[0].value.as_float().unwrap())
            .collect();
        for v in &values {
            assert!(v.is_finite() && (low..=high).contains(v), "{v}");
        }
        // Spread over the range: both halves drawn, roughly evenly.
        let above = values.iter().filter(|v| **v > 0.0).count();
        assert!((400..600).contains(&above), "{above}");
        // The ends, exactly.
        assert_eq!(uniform(low, high, 0.0), low);
        assert_eq!(uniform(1.0, 3.0, 0.5), 2.0);
    }

    #[test]
    fn a_grid_is_the_product_with_the_last_axis_fastest() {
        let plan = Plan::Grid(vec![axis(&[1.0, 2.0]), axis(&[10.0, 20.0, 30.0])]);
        assert_eq!(plan.count(), 6);
        let cases: Vec<Vec<f64>> = (0..6)
            .map(|i| {
                plan.case(i)
                    .iter()
                    .map(|w| w.value.as_float().unwrap())
                    .collect()
            })
            .collect();
        assert_eq!(cases[0], [1.0, 10.0]);
        assert_eq!(cases[2], [1.0, 30.0]);
        assert_eq!(cases[3], [2.0, 10.0]);
        assert_eq!(cases[5], [2.0, 30.0]);
    }

    #[test]
    fn log_uniform_draws_stay_in_their_range() {
        let plan = Plan::Random {
            seed: 3,
            count: 500,
            draws: vec![(
                Distribution::LogUniform {
                    low: 0.01,
                    high: 100.0,
                },
                0..1,
            )],
        };
        for i in 0..500 {
            let v = plan.case(i)[0].value.as_float().unwrap();
            assert!((0.01..100.0).contains(&v), "{v}");
        }
    }
}
