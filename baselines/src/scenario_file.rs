//! [`ScenarioFile`]: a scenario file as the reference policy reads it — the environment's
//! [`ScenarioSpec`] and the policy's own `[policy]` table, parsed into [`CaaParams`].
//!
//! The environment's reader ([`ScenarioSpec::from_toml_str`]) refuses a `[policy]` table:
//! the tuning of one policy is no part of the environment. This reader takes the table
//! out, parses and validates it (errors name `policy.<key>`), and reads the rest with the
//! environment's reader. It reads files through the same bounded reader
//! ([`read_scenario_text`]: a regular file of at most
//! [`MAX_SCENARIO_BYTES`](colav_env::scenario::spec::MAX_SCENARIO_BYTES)).

use std::path::{Path, PathBuf};

use colav_env::config::EnvConfig;
use colav_env::scenario::embedded;
use colav_env::scenario::spec::{read_scenario_text, scenario_files};
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::{ConfigError, Result};

use crate::mode::CaaParams;

/// A scenario and the reference policy's tuning for it (module doc).
/// Serialised only for the fingerprint of a saved env state (`colav_vec_env::state`);
/// files are read with [`ScenarioFile::from_toml_str`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScenarioFile {
    /// The scenario (everything but `[policy]`).
    pub spec: ScenarioSpec,
    /// The `[policy]` table over the defaults (the defaults without one).
    pub policy: CaaParams,
}

impl From<ScenarioSpec> for ScenarioFile {
    /// A scenario with the reference policy's default tuning.
    fn from(spec: ScenarioSpec) -> Self {
        Self {
            spec,
            policy: CaaParams::default(),
        }
    }
}

impl ScenarioFile {
    /// Parses and validates TOML text: the `[policy]` table (if any) into [`CaaParams`],
    /// the rest into a [`ScenarioSpec`]; `origin` (a file name) prefixes every error.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let mut table: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| ConfigError::Invalid {
                    field: origin.to_owned(),
                    message: e.to_string().trim_end().replace('\n', " | "),
                    expected: "a TOML scenario file".into(),
                })?;
        let had_policy = table.contains_key("policy");
        let policy = match table.remove("policy") {
            None => CaaParams::default(),
            Some(toml::Value::Table(t)) => {
                CaaParams::from_table(&t).map_err(|e| ConfigError::Invalid {
                    field: origin.to_owned(),
                    message: e.to_string(),
                    expected: "a [policy] table of CaaParams fields".into(),
                })?
            }
            Some(other) => {
                return Err(ConfigError::Invalid {
                    field: format!("{origin}: policy"),
                    message: format!("is a {}, not a table", other.type_str()),
                    expected: "a [policy] table of CaaParams fields".into(),
                })
            }
        };
        let spec = if had_policy {
            ScenarioSpec::from_toml_table(table, origin)?
        } else {
            // No [policy]: the environment's reader on the text keeps line numbers in
            // its errors.
            ScenarioSpec::from_toml_str(text, origin)?
        };
        Ok(Self { spec, policy })
    }

    /// Reads, parses and validates a scenario file (bounded: [`read_scenario_text`]).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = read_scenario_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The scenario `source`, a built-in name (`thesis/05_head_on`) or a file path
    /// ([`embedded::load_text`]); returns its origin (which prefixes errors) and the file.
    pub fn load(source: &Path) -> Result<(String, Self)> {
        let (origin, text) = embedded::load_text(source)?;
        let file = Self::from_toml_str(&text, &origin)?;
        Ok((origin, file))
    }

    /// The built-in scenarios of `set` (e.g. [`embedded::THESIS_SET`]), each with its
    /// name, in file-name order.
    pub fn builtin_set(set: &str) -> Result<Vec<(String, Self)>> {
        embedded::set(set)
            .map(|e| Ok((e.name.to_owned(), Self::from_toml_str(e.text, e.name)?)))
            .collect()
    }

    /// Every scenario file (`*.toml`) of the folder `dir`, parsed and validated, in
    /// file-name order.
    pub fn load_dir(dir: impl AsRef<Path>) -> Result<Vec<(PathBuf, ScenarioFile)>> {
        scenario_files(dir.as_ref())?
            .into_iter()
            .map(|p| Self::from_file(&p).map(|s| (p, s)))
            .collect()
    }

    /// The config of this scenario: `base` with its `[config]` overrides and vessel count
    /// ([`ScenarioSpec::config`]).
    pub fn config(&self, base: &EnvConfig) -> Result<EnvConfig> {
        self.spec.config(base)
    }

    /// The validated scenario under `cfg` ([`Scenario::new`]).
    pub fn scenario(&self, cfg: &EnvConfig) -> Result<Scenario> {
        Scenario::new(&self.spec, cfg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
name = "tuned"
duration = 60.0
num_vessels = 2
[path]
waypoints = [[0.0, 0.0], [1500.0, 0.0]]
speed = 5.0
"#;

    #[test]
    fn the_policy_table_goes_to_the_policy_and_the_rest_to_the_env_reader() {
        let plain = ScenarioFile::from_toml_str(BASE, "plain.toml").unwrap();
        assert_eq!(plain.policy, CaaParams::default());
        let tuned =
            ScenarioFile::from_toml_str(&format!("{BASE}[policy]\nd_ca = 250.0\n"), "t.toml")
                .unwrap();
        assert_eq!(tuned.policy.d_ca, 250.0);
        assert_ne!(tuned.policy, CaaParams::default());
        assert_eq!(tuned.spec, plain.spec);
    }

    #[test]
    fn a_bad_policy_key_is_named_with_the_file() {
        let e = ScenarioFile::from_toml_str(&format!("{BASE}[policy]\nd_caa = 1.0\n"), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.toml") && e.contains("policy.d_caa"), "{e}");
        let e = ScenarioFile::from_toml_str(&format!("policy = 3\n{BASE}"), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.toml: policy") && e.contains("not a table"),
            "{e}"
        );
    }

    #[test]
    fn every_builtin_scenario_reads_by_name_and_its_name_matches_its_stem() {
        let mut all = Vec::new();
        for set in ["thesis", "examples"] {
            all.extend(ScenarioFile::builtin_set(set).unwrap());
        }
        assert_eq!(all.len(), embedded::EMBEDDED.len());
        assert!(all.iter().any(|(_, f)| f.policy != CaaParams::default()));
        for (name, f) in &all {
            // The thesis files' `name` is the stem without its number: 05_head_on → head_on.
            let stem = name.split_once('/').unwrap().1;
            assert!(stem.ends_with(&f.spec.name), "{name} is {:?}", f.spec.name);
            let cfg = f.config(&EnvConfig::default()).unwrap();
            f.scenario(&cfg).unwrap_or_else(|e| panic!("{name}: {e}"));
            // By name and from its file, the same.
            let (origin, by_name) = ScenarioFile::load(Path::new(name)).unwrap();
            assert_eq!((origin.as_str(), &by_name), (name.as_str(), f));
        }
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../env/src/scenario/thesis");
        let files = ScenarioFile::load_dir(dir).unwrap();
        let thesis: Vec<_> = all
            .iter()
            .filter(|(n, _)| n.starts_with("thesis/"))
            .collect();
        assert_eq!(files.len(), thesis.len());
        for ((_, from_file), (_, built_in)) in files.iter().zip(thesis) {
            assert_eq!(from_file, built_in);
        }
    }
}
