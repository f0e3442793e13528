//! Field paths (`vehicle.mass`, `initial.angular_velocity[2]`,
//! `cable[0].length`) and setting a value at one in a scenario's TOML
//! document: keys name table fields, `[i]` (from 0) an entry of an array,
//! an array of tables (`[[cable]]`) or of values alike.

use toml::{Table, Value};

/// Longest field path, characters.
pub const MAX_PATH_CHARS: usize = 200;
/// Most steps (keys and indices) in a path.
const MAX_STEPS: usize = 16;

/// One step of a path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Step {
    /// A table's field.
    Key(String),
    /// An array's entry, from 0.
    Index(usize),
}

/// A parsed field path, with the text it was written as.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldPath {
    /// As written in the sweep file.
    pub text: String,
    /// Its steps; the first is always a key.
    pub steps: Vec<Step>,
}

/// What a field path must look like.
pub const PATH_RULE: &str = "a field path is keys of the scenario format joined by `.`, each \
    optionally followed by `[i]` for an array's entry from 0 (`vehicle.mass`, \
    `initial.angular_velocity[2]`, `cable[0].length`)";

impl FieldPath {
    /// Parse `text`, or say why it is not a path.
    pub fn parse(text: &str) -> Result<FieldPath, String> {
        let chars = text.chars().count();
        if chars > MAX_PATH_CHARS {
            return Err(format!(
                "is {chars} characters long, more than the {MAX_PATH_CHARS} accepted"
            ));
        }
        let bad = |why: &str| Err(format!("{why}; {PATH_RULE}"));
        let mut steps = Vec::new();
        for part in text.split('.') {
            let (key, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            let key_ok = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
            if key.is_empty() || !key.chars().all(key_ok) {
                return bad(&format!("`{part}` is not a key"));
            }
            steps.push(Step::Key(key.to_string()));
            while !rest.is_empty() {
                let Some(close) = rest.find(']') else {
                    return bad(&format!("`{part}` has a `[` without its `]`"));
                };
                let inner = &rest[1..close];
                match inner.parse::<usize>() {
                    Ok(i) if inner.bytes().all(|b| b.is_ascii_digit()) => {
                        steps.push(Step::Index(i))
                    }
                    _ => return bad(&format!("`[{inner}]` in `{part}` is not an index")),
                }
                rest = &rest[close + 1..];
                if !rest.is_empty() && !rest.starts_with('[') {
                    return bad(&format!("`{part}` has text after `]`"));
                }
            }
            if steps.len() > MAX_STEPS {
                return Err(format!("has more than {MAX_STEPS} steps"));
            }
        }
        Ok(FieldPath {
            text: text.to_string(),
            steps,
        })
    }

    /// True where one path is the other or a part of it
    /// (`initial.angular_velocity` and `initial.angular_velocity[0]`).
    pub fn overlaps(&self, other: &FieldPath) -> bool {
        let n = self.steps.len().min(other.steps.len());
        self.steps[..n] == other.steps[..n]
    }

    /// The path with its indices dropped (`cable.length`), the form a
    /// scenario error names its field in.
    pub fn field_name(&self) -> String {
        let keys: Vec<&str> = self
            .steps
            .iter()
            .filter_map(|s| match s {
                Step::Key(k) => Some(k.as_str()),
                Step::Index(_) => None,
            })
            .collect();
        keys.join(".")
    }

    /// Set `value` at this path in `doc`, making the tables on the way
    /// that the document lacks; an index must name an entry that exists.
    pub fn set(&self, doc: &mut Table, value: Value) -> Result<(), String> {
        let mut slot = Slot::Table(doc);
        for (n, step) in self.steps.iter().enumerate() {
            let last = n + 1 == self.steps.len();
            let here = || {
                let done = FieldPath {
                    text: String::new(),
                    steps: self.steps[..n].to_vec(),
                };
                done.render()
            };
            slot = match (slot, step) {
                (Slot::Table(t), Step::Key(k)) => {
                    if last {
                        t.insert(k.clone(), value);
                        return Ok(());
                    }
                    let entry = t
                        .entry(k.clone())
                        .or_insert_with(|| match &self.steps[n + 1] {
                            Step::Key(_) => Value::Table(Table::new()),
                            Step::Index(_) => Value::Array(Vec::new()),
                        });
                    Slot::of(entry)
                }
                (Slot::Array(a), Step::Index(i)) => {
                    let len = a.len();
                    let Some(entry) = a.get_mut(*i) else {
                        return Err(format!(
                            "`{}` has {len} entries in the base scenario, so [{i}] names none (indices count from 0)",
                            here()
                        ));
                    };
                    if last {
                        *entry = value;
                        return Ok(());
                    }
                    Slot::of(entry)
                }
                (Slot::Array(_), Step::Key(k)) => {
                    return Err(format!(
                        "`{}` is an array in the base scenario: give an index before `.{k}`",
                        here()
                    ));
                }
                (Slot::Table(_), Step::Index(i)) => {
                    return Err(format!(
                        "`{}` is a table in the base scenario, not an array: [{i}] names nothing",
                        here()
                    ));
                }
                (Slot::Leaf(kind), _) => {
                    return Err(format!(
                        "`{}` is {kind} in the base scenario: it has no fields or entries",
                        here()
                    ));
                }
            };
        }
        Ok(())
    }

    /// The path as text from its steps.
    fn render(&self) -> String {
        let mut out = String::new();
        for step in &self.steps {
            match step {
                Step::Key(k) if out.is_empty() => out.push_str(k),
                Step::Key(k) => {
                    out.push('.');
                    out.push_str(k);
                }
                Step::Index(i) => out.push_str(&format!("[{i}]")),
            }
        }
        out
    }
}

/// Where a walk down a document has got to.
enum Slot<'a> {
    Table(&'a mut Table),
    Array(&'a mut Vec<Value>),
    Leaf(&'static str),
}

impl<'a> Slot<'a> {
    fn of(value: &'a mut Value) -> Slot<'a> {
        match value {
            Value::Table(t) => Slot::Table(t),
            Value::Array(a) => Slot::Array(a),
            Value::String(_) => Slot::Leaf("a string"),
            Value::Integer(_) | Value::Float(_) => Slot::Leaf("a number"),
            Value::Boolean(_) => Slot::Leaf("a boolean"),
            Value::Datetime(_) => Slot::Leaf("a date"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(text: &str) -> Table {
        text.parse().unwrap()
    }

    #[test]
    fn a_path_sets_a_field_an_entry_or_a_new_table() {
        let mut d = doc(
            "duration = 1.0\n[initial]\nangular_velocity = [1.0, 2.0, 3.0]\n[[cable]]\nlength = 1.0\n",
        );
        FieldPath::parse("initial.angular_velocity[2]")
            .unwrap()
            .set(&mut d, Value::Float(9.5))
            .unwrap();
        FieldPath::parse("cable[0].length")
            .unwrap()
            .set(&mut d, Value::Float(2.0))
            .unwrap();
        FieldPath::parse("vehicle.mass")
            .unwrap()
            .set(&mut d, Value::Float(0.03))
            .unwrap();
        assert_eq!(d["initial"]["angular_velocity"][2].as_float(), Some(9.5));
        assert_eq!(d["initial"]["angular_velocity"][0].as_float(), Some(1.0));
        assert_eq!(d["cable"][0]["length"].as_float(), Some(2.0));
        assert_eq!(d["vehicle"]["mass"].as_float(), Some(0.03));
    }

    #[test]
    fn a_missing_entry_or_a_leaf_is_named() {
        let mut d = doc("duration = 1.0\n[[cable]]\nlength = 1.0\n");
        let e = FieldPath::parse("cable[3].length")
            .unwrap()
            .set(&mut d, Value::Float(2.0));
        assert!(e.unwrap_err().contains("`cable` has 1 entries"));
        let e = FieldPath::parse("duration.x")
            .unwrap()
            .set(&mut d, Value::Float(2.0));
        assert!(e.unwrap_err().contains("`duration` is a number"));
    }

    #[test]
    fn malformed_paths_are_refused() {
        for bad in ["", "a..b", "a[", "a[x]", "a[1]b", ".a", "a b", "a[-1]"] {
            assert!(FieldPath::parse(bad).is_err(), "{bad:?}");
        }
        assert_eq!(
            FieldPath::parse("cable[0].length").unwrap().field_name(),
            "cable.length"
        );
    }
}
