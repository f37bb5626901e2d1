//! Names, codes and parsing of the enums whose variants cross an interface — scenario
//! files, Python, statistics rows — declared once per enum.
//!
//! Such an enum is fieldless and declared through [`named_enum!`](crate::named_enum), which
//! writes its derive list once: strum's `IntoStaticStr`, `EnumString`, `VariantArray`,
//! `EnumCount` and `Display` with snake_case names, the same names serde gives with
//! `rename_all = "snake_case"` where the enum is also read from scenario files (a test
//! checks that the two agree), and the inherent items every caller uses:
//!
//! - `ALL`: every variant in declaration order;
//! - `code()`: the variant's index in `ALL` — the integer written into fixed-layout buffers
//!   and statistics rows, so **variants are only ever appended** (reordering would change
//!   the codes that files written before mean);
//! - `name()`: the snake_case name;
//! - `parse(name)`: the inverse of `name`, whose error lists every valid name, generated
//!   from `ALL`.
//!
//! The Python binding exports the names from `ALL` (`_native.SITUATIONS`, …), so the
//! Python package keeps no table of its own.

use std::str::FromStr;

use strum::VariantArray;

use crate::error::{ConfigError, Result};

/// Every variant of `T` as an array of its `N = T::COUNT` variants (for the `ALL`
/// constant [`named_enum!`](crate::named_enum) declares).
pub const fn variants<T: VariantArray + Copy, const N: usize>() -> [T; N] {
    assert!(T::VARIANTS.len() == N, "N must be the number of variants");
    let mut out = [T::VARIANTS[0]; N];
    let mut i = 1;
    while i < N {
        out[i] = T::VARIANTS[i];
        i += 1;
    }
    out
}

/// `"a", "b", "c"`: every name of `T`, quoted, in code order (for "expected" messages).
pub fn quoted_names<T>() -> String
where
    T: VariantArray + Copy + Into<&'static str>,
{
    T::VARIANTS
        .iter()
        .map(|v| format!("{:?}", (*v).into()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Parses a name of `T`. The error names `field`, says it is an unknown `what` (e.g.
/// "encounter kind") and lists every valid name.
pub fn parse<T>(field: &str, what: &str, name: &str) -> Result<T>
where
    T: VariantArray + Copy + Into<&'static str> + FromStr,
{
    name.parse().map_err(|_| ConfigError::Invalid {
        field: field.to_owned(),
        message: format!("unknown {what} {name:?}"),
        expected: format!("one of {}", quoted_names::<T>()),
    })
}

/// Declares a fieldless enum whose names cross an interface, or adds the items to one that
/// exists, with `ALL`, `code()`, `name()` and `parse()` (module doc of
/// [`vocabulary`](crate::vocabulary)).
///
/// The declaring form takes the parse error's field name, what a name names, and
/// optionally `serde`, then the enum. It derives `Debug, Clone, Copy, PartialEq, Eq, Hash`
/// and strum's `IntoStaticStr`, `EnumString`, `VariantArray`, `EnumCount`, `Display` with
/// snake_case names (with `serde`: also `Serialize`, `Deserialize` with the same names).
/// Further derives (`Default`) and per-variant renames (`#[strum(serialize = "…")]`,
/// `#[serde(rename = "…")]`) go on the enum as usual. The calling crate depends on
/// `strum` (and `serde` with the flag).
///
/// ```
/// colav_env::named_enum! {
///     ("light", "light");
///     /// A traffic light.
///     #[derive(Default)]
///     pub enum Light { #[default] Red, AmberFlashing }
/// }
/// assert_eq!(Light::ALL, [Light::Red, Light::AmberFlashing]);
/// assert_eq!((Light::AmberFlashing.code(), Light::AmberFlashing.name()), (1, "amber_flashing"));
/// assert_eq!(Light::parse("red"), Ok(Light::Red));
/// assert_eq!(Light::AmberFlashing.to_string(), "amber_flashing");
/// let e = Light::parse("blue").unwrap_err().to_string();
/// assert_eq!(e, r#"light: unknown light "blue" (expected one of "red", "amber_flashing")"#);
/// ```
///
/// The other form, `named_enum!(Type, "field", "what")`, only adds the items, to an enum
/// that derives the strum traits itself (strum's `EnumDiscriminants` of
/// [`Collision`](crate::episode::Collision), whose derive list strum writes).
#[macro_export]
macro_rules! named_enum {
    (
        ($field:literal, $what:literal $(, $serde:ident)?);
        $(#[$meta:meta])*
        $vis:vis enum $ty:ident {
            $($(#[$vmeta:meta])* $variant:ident),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(
            Debug, Clone, Copy, PartialEq, Eq, Hash,
            ::strum::IntoStaticStr, ::strum::EnumString, ::strum::VariantArray,
            ::strum::EnumCount, ::strum::Display,
        )]
        $(#[derive($serde::Serialize, $serde::Deserialize)] #[serde(rename_all = "snake_case")])?
        #[strum(serialize_all = "snake_case")]
        $vis enum $ty {
            $($(#[$vmeta])* $variant),+
        }

        $crate::named_enum!($ty, $field, $what);
    };
    ($ty:ident, $field:literal, $what:literal) => {
        impl $ty {
            /// Every variant in declaration order; [`code`](Self::code) is the index.
            pub const ALL: [$ty; <$ty as ::strum::EnumCount>::COUNT] =
                $crate::vocabulary::variants::<$ty, { <$ty as ::strum::EnumCount>::COUNT }>();

            /// The index in [`ALL`](Self::ALL): the integer of fixed-layout buffers and
            /// statistics rows.
            pub const fn code(self) -> u8 {
                self as u8
            }

            /// The snake_case name, as in serde, scenario files and Python.
            pub fn name(self) -> &'static str {
                self.into()
            }

            /// Parses a [`name`](Self::name); the error lists every valid name.
            pub fn parse(name: &str) -> $crate::error::Result<Self> {
                $crate::vocabulary::parse::<Self>($field, $what, name)
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use crate::config::ActionLevel;
    use crate::traffic::obstacle::Behaviour;

    /// serde's name of `v` (a unit variant serialises as a string).
    fn serde_name<T: serde::Serialize>(v: T) -> String {
        toml::Value::try_from(v)
            .unwrap()
            .as_str()
            .unwrap()
            .to_owned()
    }

    #[test]
    fn serde_and_strum_give_the_same_names_and_codes_are_indices() {
        for (code, l) in ActionLevel::ALL.into_iter().enumerate() {
            assert_eq!(
                (l.code() as usize, serde_name(l)),
                (code, l.name().to_owned())
            );
            assert_eq!(ActionLevel::parse(l.name()), Ok(l));
        }
        for (code, b) in Behaviour::ALL.into_iter().enumerate() {
            assert_eq!(
                (b.code() as usize, serde_name(b)),
                (code, b.name().to_owned())
            );
            assert_eq!(b.to_string(), b.name());
        }
        assert_eq!(
            ActionLevel::ALL.map(ActionLevel::name),
            ["guidance", "vessel", "actuator"]
        );
        let e = ActionLevel::parse("rudder").unwrap_err().to_string();
        assert_eq!(
            e,
            "action_level: unknown action level \"rudder\" (expected one of \"guidance\", \
             \"vessel\", \"actuator\")"
        );
    }
}
