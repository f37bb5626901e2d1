//! The scenario files built into the library: the thesis reproduction set
//! (`thesis/`, the files of `src/scenario/thesis`) and a few example scenarios
//! (`examples/`, `src/scenario/examples`), so that an installed wheel runs them without
//! the source tree.
//!
//! Each is named `<set>/<file stem>`, e.g. `thesis/05_head_on`. [`load`] takes such a
//! name or a path to a scenario file; a test checks that the table holds every `*.toml`
//! of both folders, byte for byte.

use std::borrow::Cow;
use std::path::Path;

use crate::error::{ConfigError, Result};
use crate::scenario::spec::{read_scenario_text, ScenarioSpec};

/// One built-in scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Embedded {
    /// `<set>/<file stem>`, e.g. `thesis/05_head_on`.
    pub name: &'static str,
    /// The file's TOML text.
    pub text: &'static str,
}

/// `(set, [stems])` → one [`Embedded`] per stem, its text included at compile time.
macro_rules! embed {
    ($($set:literal: [$($stem:literal),* $(,)?]),* $(,)?) => {
        &[$($(Embedded {
            name: concat!($set, "/", $stem),
            text: include_str!(concat!($set, "/", $stem, ".toml")),
        }),*),*]
    };
}

/// Every built-in scenario, by set, in file-name order within a set.
pub const EMBEDDED: &[Embedded] = embed! {
    "thesis": [
        "01_ideal_static",
        "02_ros_static",
        "03_give_way",
        "04_overtaking",
        "05_head_on",
        "06_stand_on_critical",
        "07_give_way_delta_150",
        "08_experiment_crossing",
        "09_experiment_head_on",
        "10_experiment_overtaking",
    ],
    "examples": [
        "formation_reactive_traffic",
        "formation_static_field",
        "single_usv_crossing",
    ],
};

/// The set of the thesis reproduction scenarios.
pub const THESIS_SET: &str = "thesis";

/// The names of every built-in scenario, in [`EMBEDDED`] order.
pub fn names() -> impl Iterator<Item = &'static str> {
    EMBEDDED.iter().map(|e| e.name)
}

/// The built-in scenario `name`, if there is one.
pub fn get(name: &str) -> Option<&'static Embedded> {
    EMBEDDED.iter().find(|e| e.name == name)
}

/// The built-in scenarios of `set` (e.g. [`THESIS_SET`]), in file-name order.
pub fn set(set: &str) -> impl Iterator<Item = &'static Embedded> + '_ {
    EMBEDDED
        .iter()
        .filter(move |e| e.name.split_once('/').is_some_and(|(s, _)| s == set))
}

impl Embedded {
    /// The scenario, parsed and validated (errors are prefixed by its name).
    pub fn spec(&self) -> Result<ScenarioSpec> {
        ScenarioSpec::from_toml_str(self.text, self.name)
    }
}

/// The scenario `source`: a built-in scenario by name (see [`EMBEDDED`]) or a scenario
/// file path; returns its origin (the name, or the path as text, which prefixes its
/// errors) and the scenario, read by the environment's reader (which refuses a
/// `[policy]` table: the reference policy's reader, `colav_baselines`' `ScenarioFile`,
/// reads such files through [`load_text`]).
pub fn load(source: &Path) -> Result<(String, ScenarioSpec)> {
    let (origin, text) = load_text(source)?;
    let spec = ScenarioSpec::from_toml_str(&text, &origin)?;
    Ok((origin, spec))
}

/// The text of the scenario `source` (as [`load`] finds it) and its origin.
///
/// A built-in name wins over a file of the same relative path. Anything else that does
/// not end in `.toml` and is not a file is an error listing the built-in names; a
/// `.toml` path is read as a file ([`read_scenario_text`]; its errors name the path).
pub fn load_text(source: &Path) -> Result<(String, Cow<'static, str>)> {
    if let Some(e) = source.to_str().and_then(get) {
        return Ok((e.name.to_owned(), Cow::Borrowed(e.text)));
    }
    let origin = source.display().to_string();
    if source.extension().is_none_or(|x| x != "toml") && !source.is_file() {
        return Err(unknown(&origin));
    }
    let text = read_scenario_text(source)?;
    Ok((origin, Cow::Owned(text)))
}

/// The error of a scenario source that is neither built in nor a file.
fn unknown(origin: &str) -> ConfigError {
    ConfigError::Invalid {
        field: "scenario".into(),
        message: format!("{origin:?} is neither a built-in scenario nor a scenario file"),
        expected: format!(
            "a path to a .toml scenario file or a built-in name: {}",
            names().collect::<Vec<_>>().join(", ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The folders of the sets, in the source tree.
    fn folder(set: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("src/scenario")
            .join(set)
    }

    #[test]
    fn table_holds_every_file_of_both_folders_byte_for_byte() {
        let mut expected = Vec::new();
        for set in [THESIS_SET, "examples"] {
            let mut files: Vec<_> = std::fs::read_dir(folder(set))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            files.sort();
            for f in files {
                let stem = f.file_stem().unwrap().to_str().unwrap().to_owned();
                expected.push((
                    format!("{set}/{stem}"),
                    std::fs::read_to_string(&f).unwrap(),
                ));
            }
        }
        let table: Vec<_> = EMBEDDED
            .iter()
            .map(|e| (e.name.to_owned(), e.text.to_owned()))
            .collect();
        assert_eq!(table, expected);
    }

    #[test]
    fn every_builtin_without_a_policy_table_parses_with_the_environments_reader() {
        // Those with a `[policy]` table are the reference policy's to read (its
        // `ScenarioFile` tests parse every built-in); the environment's reader names it.
        for e in EMBEDDED {
            match e.spec() {
                Ok(spec) => {
                    // The thesis files' `name` is the stem without its number.
                    let stem = e.name.split_once('/').unwrap().1;
                    assert!(stem.ends_with(&spec.name), "{} is {:?}", e.name, spec.name);
                }
                Err(err) => assert!(
                    e.text.contains("\n[policy]") && err.to_string().contains("[policy]"),
                    "{}: {err}",
                    e.name
                ),
            }
        }
    }

    #[test]
    fn load_takes_a_name_or_a_file_and_the_two_agree() {
        let (origin, by_name) = load(Path::new("thesis/05_head_on")).unwrap();
        assert_eq!(origin, "thesis/05_head_on");
        let file = folder(THESIS_SET).join("05_head_on.toml");
        let (file_origin, by_file) = load(&file).unwrap();
        assert_eq!(file_origin, file.display().to_string());
        assert_eq!(by_name, by_file);
        assert_eq!(set(THESIS_SET).count(), 10);
        assert!(set("thesis/").next().is_none());
    }

    #[test]
    fn an_unknown_name_lists_the_builtin_ones() {
        let err = load(Path::new("thesis/99_nowhere"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("\"thesis/99_nowhere\""), "{err}");
        for name in names() {
            assert!(err.contains(name), "{err} lacks {name}");
        }
        // A missing .toml path is a file error naming the path, not a name error.
        let err = load(Path::new("/nonexistent/x.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("/nonexistent/x.toml") && !err.contains("built-in"),
            "{err}"
        );
    }
}
