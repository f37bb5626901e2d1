//! Where each episode's scenario comes from: [`ScenarioSource`], checked once against a
//! batch's config ([`Scenarios`]), and the seeded draw of every episode's scenario.

use std::sync::Arc;

use colav_baselines::mode::CaaParams;
use colav_baselines::scenario_file::ScenarioFile;
use colav_env::config::EnvConfig;
use colav_env::geometry::Vec2;
use colav_env::guidance::path::Waypoints;
use colav_env::scenario::sampler::{EncounterKind, SamplerParams};
use colav_env::scenario::{Scenario, ScenarioSpec};
use colav_env::{episode_rng, EpisodeRng};

use crate::error::{Result, VecEnvError};

/// Where each episode's scenario comes from.
// Built once per batch and never moved in the step loop: its size does not matter, and
// boxing the sampler would only complicate the callers.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum ScenarioSource {
    /// A fresh encounter from the seeded sampler every episode.
    Sampler(SamplerParams),
    /// One of these scenarios, chosen uniformly by the episode's RNG. Each scenario's
    /// `[policy]` table tunes the reference policy of its episodes; its `[config]`
    /// overrides are *not* applied (a batch has one config: build it with
    /// [`ScenarioSpec::config`]). The batch validates each once under its config into a
    /// [`Scenario`], held once for all envs (a long route's waypoints are shared, not
    /// copied per env).
    Fixed(Vec<ScenarioFile>),
}

/// What [`Scenarios::draw`] drew besides the scenario itself.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Drawn {
    /// A sampled encounter of this kind.
    Sampled(EncounterKind),
    /// The fixed scenario of this index.
    Fixed(usize),
}

impl Drawn {
    /// The sampled kind (`None` for a fixed scenario).
    pub(crate) fn kind(self) -> Option<EncounterKind> {
        match self {
            Drawn::Sampled(k) => Some(k),
            Drawn::Fixed(_) => None,
        }
    }

    fn fixed(self) -> Option<usize> {
        match self {
            Drawn::Sampled(_) => None,
            Drawn::Fixed(k) => Some(k),
        }
    }
}

/// A [`ScenarioSource`] checked against a batch's config: each fixed scenario validated
/// under it once for the whole batch, with its reference-policy tuning.
pub(crate) struct Scenarios {
    source: ScenarioSource,
    /// Each fixed scenario validated under the config (empty for the sampler).
    fixed: Arc<[Scenario]>,
    /// Reference-policy tuning of each fixed scenario (empty for the sampler).
    policy_params: Vec<CaaParams>,
}

impl Scenarios {
    /// Checks `source` against `cfg`: the sampler's parameters
    /// ([`SamplerParams::validate_for`], which makes every sample start clear), or a
    /// non-empty list of scenarios of `cfg.num_vessels` vessels, each valid under `cfg`
    /// with a valid `[policy]` table.
    pub(crate) fn new(cfg: &EnvConfig, source: ScenarioSource) -> Result<Self> {
        let mut policy_params = Vec::new();
        let mut fixed = Vec::new();
        match &source {
            ScenarioSource::Sampler(p) => p.validate_for(cfg)?,
            ScenarioSource::Fixed(list) => {
                if list.is_empty() {
                    return Err(VecEnvError::Argument {
                        what: "scenarios",
                        value: 0,
                        expected: "at least one scenario",
                    });
                }
                for f in list {
                    let s = &f.spec;
                    if s.num_vessels != cfg.num_vessels {
                        return Err(colav_env::ConfigError::Inconsistent {
                            fields: format!("scenario {:?}: num_vessels", s.name),
                            reason: format!(
                                "{} vessels, but the config has {}",
                                s.num_vessels, cfg.num_vessels
                            ),
                        }
                        .into());
                    }
                    fixed.push(Scenario::new(s, cfg)?);
                    f.policy.validate()?;
                    policy_params.push(f.policy);
                }
            }
        }
        Ok(Self {
            source,
            fixed: fixed.into(),
            policy_params,
        })
    }

    /// Draws the scenario of episode `episode` of the env seeded `seed` and returns the
    /// RNG the episode continues with, and what was drawn: a sampled kind (the scenario
    /// written into `out`), or which fixed scenario it is (`out` untouched).
    pub(crate) fn draw(
        &self,
        cfg: &EnvConfig,
        seed: u64,
        episode: u64,
        out: &mut Scenario,
    ) -> (EpisodeRng, Drawn) {
        let mut rng = episode_rng(seed, 0, episode);
        match &self.source {
            ScenarioSource::Sampler(p) => {
                // `Scenarios::new` checked the parameters against the config
                // (`SamplerParams::validate_for`), which makes every sample start clear.
                let kind = p.sample_into(cfg, &mut rng, out);
                debug_assert!(kind.is_ok(), "{kind:?}");
                let kind = kind.unwrap_or(EncounterKind::Single(
                    colav_env::evaluation::Situation::Static,
                ));
                (rng, Drawn::Sampled(kind))
            }
            ScenarioSource::Fixed(list) => {
                let k = pick_fixed(list.len(), &mut rng);
                (rng, Drawn::Fixed(k))
            }
        }
    }

    /// The scenario an episode of `drawn` starts from: the fixed one, or `sampled` (the
    /// buffer [`Scenarios::draw`] wrote into).
    pub(crate) fn start<'a>(&'a self, drawn: Drawn, sampled: &'a Scenario) -> &'a Scenario {
        drawn.fixed().map_or(sampled, |k| &self.fixed[k])
    }

    /// The reference-policy tuning of a fixed scenario's `[policy]` table (`None` for a
    /// sampled encounter).
    pub(crate) fn policy_params(&self, drawn: Drawn) -> Option<CaaParams> {
        drawn.fixed().map(|k| self.policy_params[k])
    }

    /// The encounter of the first episode of an env seeded `seed`: its scenario, the
    /// generator the episode continues with, and the reference policy's tuning (a fixed
    /// scenario's `[policy]` table, else the defaults).
    pub(crate) fn encounter(
        &self,
        cfg: &EnvConfig,
        seed: u64,
    ) -> (ScenarioSpec, EpisodeRng, CaaParams) {
        let mut rng = episode_rng(seed, 0, 0);
        match &self.source {
            ScenarioSource::Sampler(p) => {
                // The draws of `sample_into`, as a spec.
                let (_, mut spec) = p.sample(&mut rng);
                spec.num_vessels = cfg.num_vessels;
                (spec, rng, CaaParams::default())
            }
            ScenarioSource::Fixed(list) => {
                let k = pick_fixed(list.len(), &mut rng);
                (list[k].spec.clone(), rng, self.policy_params[k])
            }
        }
    }

    /// Whether the scenarios are sampled (each episode's drawn into its slot's buffer).
    pub(crate) fn is_sampler(&self) -> bool {
        matches!(self.source, ScenarioSource::Sampler(_))
    }

    /// The source in postcard, for the fingerprint of a saved state.
    pub(crate) fn source_bytes(&self) -> Vec<u8> {
        match &self.source {
            ScenarioSource::Sampler(p) => postcard::to_stdvec(&(0u8, p)),
            ScenarioSource::Fixed(list) => postcard::to_stdvec(&(1u8, list)),
        }
        .expect("the scenario source serialises without failing")
    }

    /// The shared waypoint list of each fixed scenario (empty for the sampler): what the
    /// episodes and policies of a fixed source share, which a saved state writes once.
    pub(crate) fn shared_routes(&self) -> Vec<Arc<[Vec2]>> {
        self.fixed
            .iter()
            .filter_map(|s| match s.waypoints() {
                Waypoints::Shared(a) => Some(Arc::clone(a)),
                Waypoints::Owned(_) => None,
            })
            .collect()
    }

    /// Bytes held once for the whole batch: the fixed scenarios, with their heap parts
    /// and shared waypoint lists (0 for the sampler).
    pub(crate) fn shared_bytes(&self) -> usize {
        self.fixed
            .iter()
            .map(|s| std::mem::size_of::<Scenario>() + s.heap_bytes() + s.shared_bytes())
            .sum()
    }
}

/// Which of `n` fixed scenarios an episode runs: uniform by its RNG (no draw for one).
fn pick_fixed(n: usize, rng: &mut EpisodeRng) -> usize {
    use rand::Rng;
    if n == 1 {
        0
    } else {
        rng.random_range(0..n)
    }
}
