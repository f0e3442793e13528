//! The names of the renderer's choices (view, camera, background,
//! backend): each is parsed from and written as the same lower-case word,
//! so that the face (clap uses `FromStr` by itself), the manifest and the
//! messages agree without the renderer knowing the command line.

/// Longest part of a refused name quoted back in the message, characters.
const QUOTED_MAX: usize = 40;

/// A name that is none of the accepted ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} {given:?}: expected one of {}", accepted.join(", "))]
pub struct UnknownName {
    /// What was being named ("view", "camera", ...).
    pub what: &'static str,
    /// What was given (its first characters).
    pub given: String,
    /// Every accepted name.
    pub accepted: &'static [&'static str],
}

impl UnknownName {
    /// The error for `given`, which is not one of `accepted`.
    pub fn new(what: &'static str, given: &str, accepted: &'static [&'static str]) -> Self {
        UnknownName {
            what,
            given: given.chars().take(QUOTED_MAX).collect(),
            accepted,
        }
    }
}

/// `named!(Type, "what", { Variant => "name", ... })`: `Type::ALL`,
/// `Type::NAMES`, `Type::name`, and `Display` / `FromStr` with those names.
macro_rules! named {
    ($ty:ident, $what:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value, in the order the help lists them.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];
            /// Every accepted name, in the same order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The lower-case name, as parsed and printed.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = $crate::names::UnknownName;

            fn from_str(text: &str) -> Result<Self, Self::Err> {
                Self::ALL
                    .iter()
                    .copied()
                    .find(|v| v.name() == text)
                    .ok_or_else(|| $crate::names::UnknownName::new($what, text, Self::NAMES))
            }
        }
    };
}
pub(crate) use named;

#[cfg(test)]
mod tests {
    use crate::{Backend, Background, CameraMode, View};

    #[test]
    fn every_name_parses_back_to_its_value_and_others_are_refused() {
        for v in View::ALL {
            assert_eq!(v.to_string().parse::<View>(), Ok(*v));
        }
        for v in CameraMode::ALL {
            assert_eq!(v.to_string().parse::<CameraMode>(), Ok(*v));
        }
        for v in Background::ALL {
            assert_eq!(v.to_string().parse::<Background>(), Ok(*v));
        }
        for v in Backend::ALL {
            assert_eq!(v.to_string().parse::<Backend>(), Ok(*v));
        }
        let e = "bogus".parse::<View>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown view \"bogus\": expected one of iso, front, side, top"
        );
        let long = "x".repeat(10_000).parse::<Backend>().unwrap_err();
        assert!(long.to_string().len() < 200);
    }
}
