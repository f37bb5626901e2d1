//! What the sampler sets up in one episode, [`EncounterKind`]: one obstacle in one of the
//! COLREGs [`Situation`]s, or traffic. Not a second list of situations: a single-obstacle
//! kind *is* a situation, so the sampler, the baseline and the referee share one
//! vocabulary, and the kinds' names and codes follow from the situations'.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{ConfigError, Result};
use crate::evaluation::Situation;

/// A COLREGs encounter type (thesis 5.4, design spec §7.5), seen from own ship (the barycenter of
/// the formation). Its code — the `sampled_kind` statistic — is its index in
/// [`EncounterKind::ALL`]: the situations in their code order, then traffic. Named like the
/// situation (`head_on`, …), or `traffic`, in serde, scenario names and Python.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EncounterKind {
    /// One obstacle placed so that own ship meets it in this situation (never
    /// [`Situation::None`], which [`SamplerParams::validate`](super::SamplerParams::validate)
    /// rejects):
    /// - `Static`: a static obstacle (buoy, islet) on the path ahead;
    /// - `HeadOn`: a vessel on a reciprocal course, ahead (Rule 14: both turn to starboard);
    /// - `CrossingGiveWay`: a vessel crossing from own starboard side to port (Rule 15: own
    ///   ship gives way);
    /// - `CrossingStandOn`: a vessel crossing from own port side to starboard (Rule 17: own
    ///   ship stands on);
    /// - `Overtaking`: a slower vessel ahead on about the same course (Rule 13: own ship
    ///   overtakes and keeps out of the way);
    /// - `BeingOvertaken`: a faster vessel from astern on about the same course; it
    ///   overtakes own ship. Breaks Assumption 3.5 (u_o < U) of the thesis.
    Single(Situation),
    /// 2..=`max_obstacles` obstacles, each of one of the single kinds.
    Traffic,
}

impl EncounterKind {
    /// The one-obstacle kinds, one per [`Situation::ENCOUNTERS`] entry, which traffic
    /// mixes.
    pub const SINGLE: [EncounterKind; 6] = {
        let mut out = [EncounterKind::Traffic; 6];
        let mut i = 0;
        while i < out.len() {
            out[i] = EncounterKind::Single(Situation::ENCOUNTERS[i]);
            i += 1;
        }
        out
    };

    /// Every kind in code order: [`SINGLE`](Self::SINGLE), then `Traffic`.
    pub const ALL: [EncounterKind; 7] = {
        let mut out = [EncounterKind::Traffic; 7];
        let mut i = 0;
        while i < Self::SINGLE.len() {
            out[i] = Self::SINGLE[i];
            i += 1;
        }
        out
    };

    /// The situation a single kind sets up; `None` for traffic.
    pub const fn situation(self) -> Option<Situation> {
        match self {
            EncounterKind::Single(s) => Some(s),
            EncounterKind::Traffic => None,
        }
    }

    /// The snake_case name: the situation's (`static`, `head_on`, `crossing_give_way`,
    /// `crossing_stand_on`, `overtaking`, `being_overtaken`), or `traffic`.
    pub fn name(self) -> &'static str {
        match self {
            EncounterKind::Single(s) => s.name(),
            EncounterKind::Traffic => "traffic",
        }
    }

    /// Parses a [`name`](Self::name); the error lists every kind.
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| ConfigError::Invalid {
                field: "kind".into(),
                message: format!("unknown encounter kind {name:?}"),
                expected: format!("one of {}", Self::quoted_names()),
            })
    }

    /// `"static", "head_on", …, "traffic"` (for error messages).
    fn quoted_names() -> String {
        Self::ALL.map(|k| format!("{:?}", k.name())).join(", ")
    }
}

impl From<Situation> for EncounterKind {
    fn from(s: Situation) -> Self {
        EncounterKind::Single(s)
    }
}

impl FromStr for EncounterKind {
    type Err = ConfigError;

    fn from_str(name: &str) -> Result<Self> {
        Self::parse(name)
    }
}

impl fmt::Display for EncounterKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for EncounterKind {
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for EncounterKind {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                serde::de::Error::custom(format!(
                    "unknown encounter kind {name:?}, expected one of {}",
                    Self::quoted_names()
                ))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_are_the_situations_then_traffic_and_keep_their_codes() {
        // The codes of the `sampled_kind` statistic: never renumbered.
        let names = [
            "static",
            "head_on",
            "crossing_give_way",
            "crossing_stand_on",
            "overtaking",
            "being_overtaken",
            "traffic",
        ];
        assert_eq!(EncounterKind::ALL.map(|k| k.name()), names);
        for (k, s) in EncounterKind::SINGLE.into_iter().zip(Situation::ENCOUNTERS) {
            assert_eq!((k, k.situation()), (EncounterKind::from(s), Some(s)));
            assert_eq!(k.name(), s.name());
        }
        assert_eq!(EncounterKind::Traffic.situation(), None);
        for k in EncounterKind::ALL {
            assert_eq!(EncounterKind::parse(k.name()).unwrap(), k);
            assert_eq!(k.name().parse::<EncounterKind>(), Ok(k));
            assert_eq!(k.to_string(), k.name());
            let value = toml::Value::try_from(k).unwrap();
            assert_eq!(value.as_str(), Some(k.name()));
            assert_eq!(value.try_into::<EncounterKind>().unwrap(), k);
        }
        for bad in ["collision", "none"] {
            let e = EncounterKind::parse(bad).unwrap_err().to_string();
            assert!(
                e.contains(bad) && e.contains("\"static\", \"head_on\""),
                "{e}"
            );
            assert!(e.ends_with("\"traffic\")"), "{e}");
        }
    }
}
