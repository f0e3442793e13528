//! The value types of the scenario file: a number, an array of exactly N
//! entries, a whole number of frames per second, a list. Their messages
//! speak the file's terms ("expected an array of 3 numbers, found 4
//! entries"), never a Rust type's, and quote at most a short piece of
//! what was found.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserialize, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use super::error::Num;

/// Longest piece of a found string quoted in a message, characters.
const QUOTE_CHARS: usize = 32;

/// `text` quoted, cut to [`QUOTE_CHARS`] characters.
pub(super) fn quote(text: &str) -> String {
    let mut chars = text.chars();
    let head: String = chars.by_ref().take(QUOTE_CHARS).collect();
    let more = chars.count();
    if more == 0 {
        format!("{head:?}")
    } else {
        format!("{head:?}... ({more} more characters)")
    }
}

fn found<E: de::Error>(what: impl fmt::Display, expected: &dyn de::Expected) -> E {
    E::custom(format!("expected {expected}, found {what}"))
}

/// Visitor methods refusing the kinds of TOML value named, each saying
/// what was found in the file's words.
macro_rules! refuse {
    ($($kind:ident)*) => { $(refuse!(@ $kind);)* };
    (@ bool) => {
        fn visit_bool<E: de::Error>(self, v: bool) -> Result<Self::Value, E> {
            Err(found(format!("the boolean {v}"), &self))
        }
    };
    (@ int) => {
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
            Err(found(format!("the whole number {v}"), &self))
        }
    };
    (@ float) => {
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
            Err(found(format!("the number {}", Num(v)), &self))
        }
    };
    (@ str) => {
        fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
            Err(found(format!("the string {}", quote(v)), &self))
        }
    };
    (@ seq) => {
        fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Self::Value, A::Error> {
            Err(found("an array", &self))
        }
    };
    (@ map) => {
        fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Self::Value, A::Error> {
            Err(found("a table (or a date)", &self))
        }
    };
}

/// A number: a TOML float or integer.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Number(pub f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            refuse!(bool str seq map);
        }
        d.deserialize_any(V)
    }
}

/// What an entry of an [`Array`] is called in messages, plural.
pub(super) trait Entries: Copy + Default {
    /// "numbers", "rows of 3 numbers".
    const PLURAL: &'static str;
}

impl Entries for Number {
    const PLURAL: &'static str = "numbers";
}

impl Entries for Array<Number, 3> {
    const PLURAL: &'static str = "rows of 3 numbers";
}

/// An array of exactly `N` entries: fewer or more is an error naming `N`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Array<T, const N: usize>(pub [T; N]);

impl<T: Default + Copy, const N: usize> Default for Array<T, N> {
    fn default() -> Self {
        Array([T::default(); N])
    }
}

impl<const N: usize> Array<Number, N> {
    /// The numbers.
    pub fn values(&self) -> [f64; N] {
        self.0.map(|n| n.0)
    }
}

impl<'de, T: Entries + Deserialize<'de>, const N: usize> Deserialize<'de> for Array<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T, const N: usize>(PhantomData<T>);
        impl<'de, T: Entries + Deserialize<'de>, const N: usize> Visitor<'de> for V<T, N> {
            type Value = Array<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of {N} {}", T::PLURAL)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = [T::default(); N];
                for (i, slot) in out.iter_mut().enumerate() {
                    match seq.next_element::<T>()? {
                        Some(v) => *slot = v,
                        None => return Err(found(format!("{i} entries"), &self)),
                    }
                }
                let mut extra = 0usize;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    extra += 1;
                }
                if extra > 0 {
                    return Err(found(format!("{} entries", N + extra), &self));
                }
                Ok(Array(out))
            }
            refuse!(bool int float str map);
        }
        d.deserialize_any(V::<T, N>(PhantomData))
    }
}

/// A whole number of frames per second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct WholeFps(pub i64);

impl<'de> Deserialize<'de> for WholeFps {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = WholeFps;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a whole number of frames per second (no decimal point)")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<WholeFps, E> {
                Ok(WholeFps(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<WholeFps, E> {
                Ok(WholeFps(i64::try_from(v).unwrap_or(i64::MAX)))
            }
            refuse!(bool float str seq map);
        }
        d.deserialize_any(V)
    }
}

/// An array of tables, such as `[[rotors.schedule]]` entries.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct List<T>(pub Vec<T>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for List<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = List<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an array of tables")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element::<T>()? {
                    out.push(v);
                }
                Ok(List(out))
            }
            refuse!(bool int float str map);
        }
        d.deserialize_any(V::<T>(PhantomData))
    }
}

/// One number for every entry, or an array of `N`, one each: a gain (the
/// same on every axis, or one per axis) or a rotor failure's efficiency
/// (of its `rotor`, or of rotors 1..4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Spread<const N: usize> {
    /// One number, for every entry.
    All(f64),
    /// One number per entry.
    Each([f64; N]),
}

impl<const N: usize> Spread<N> {
    /// The number of each entry.
    pub fn values(&self) -> [f64; N] {
        match *self {
            Spread::All(v) => [v; N],
            Spread::Each(v) => v,
        }
    }
}

impl<'de, const N: usize> Deserialize<'de> for Spread<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for V<N> {
            type Value = Spread<N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a number or an array of {N} numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Spread<N>, E> {
                Ok(Spread::All(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Spread<N>, E> {
                Ok(Spread::All(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Spread<N>, E> {
                Ok(Spread::All(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Spread<N>, A::Error> {
                let array =
                    Array::<Number, N>::deserialize(de::value::SeqAccessDeserializer::new(seq))?;
                Ok(Spread::Each(array.values()))
            }
            refuse!(bool str map);
        }
        d.deserialize_any(V::<N>)
    }
}

/// A controller rate as written: a whole number of updates per second, or
/// a word (`"continuous"`), checked where it is read.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum RateValue {
    /// Updates per second, as given.
    Whole(i64),
    /// A string, as given.
    Word(String),
}

impl<'de> Deserialize<'de> for RateValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RateValue;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(
                    "a whole number of updates per second (no decimal point) or \"continuous\"",
                )
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RateValue, E> {
                Ok(RateValue::Whole(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RateValue, E> {
                Ok(RateValue::Whole(i64::try_from(v).unwrap_or(i64::MAX)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RateValue, E> {
                Ok(RateValue::Word(v.to_string()))
            }
            refuse!(bool float seq map);
        }
        d.deserialize_any(V)
    }
}

/// An array of rows of `N` numbers, such as `samples = [[t, n, e, d, yaw_deg], ...]`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Rows<const N: usize>(pub Vec<toml::Spanned<Array<Number, N>>>);

impl<'de, const N: usize> Deserialize<'de> for Rows<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for V<N> {
            type Value = Rows<N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of rows of {N} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some(row) = seq.next_element::<toml::Spanned<Array<Number, N>>>()? {
                    out.push(row);
                }
                Ok(Rows(out))
            }
            refuse!(bool int float str map);
        }
        d.deserialize_any(V::<N>)
    }
}
