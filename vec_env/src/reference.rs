//! The encounters of a batch as the reference policy meets them: the first encounter of a
//! seed, and the avoidability of the batch's encounters (`colav_baselines::avoidability`)
//! for `colavgym bench`. (The reference policy's actions for every env are
//! [`Batch::reference_actions`].)

use colav_baselines::avoidability::{self, Avoidability, AvoidabilityGrid};
use colav_baselines::mode::CaaParams;
use colav_env::scenario::ScenarioSpec;
use colav_env::EpisodeRng;
use rayon::prelude::*;

use crate::batch::{Batch, View};
use crate::error::{Result, VecEnvError};

impl<V: View> Batch<V> {
    /// The encounter of the first episode of an env seeded `seed` — what `reset(seed)`
    /// starts env 0 with: its scenario, the generator the episode continues with, and
    /// the reference policy's tuning (a fixed scenario's `[policy]` table, else the
    /// defaults). Does not touch the envs.
    pub fn encounter(&self, seed: u64) -> (ScenarioSpec, EpisodeRng, CaaParams) {
        let shared = &self.envs.shared;
        shared.scenarios.encounter(&shared.cfg, seed)
    }

    /// [`avoidability::check`] of the encounter of each of `seeds` ([`Batch::encounter`])
    /// under this env's config, on the env's pool; results in the order of `seeds`, the
    /// same for any thread count. The grid is validated first (an error names
    /// `avoidability.<field>`; nothing runs). Does not touch the envs. Costs about 1 CPU s
    /// per encounter with the default grid.
    pub fn avoidability(
        &self,
        seeds: &[u64],
        grid: &AvoidabilityGrid,
    ) -> Result<Vec<Avoidability>> {
        let all = self.avoidability_while(seeds, grid, &|| true)?;
        Ok(all.expect("checks that are never stopped end"))
    }

    /// [`Batch::avoidability`], each check asking `go_on` before each of its manoeuvres
    /// whether to continue ([`avoidability::check_while`]; `go_on` is called from the
    /// pool's threads): `None` when it said no (the binding's answer to Ctrl-C), the
    /// results of [`Batch::avoidability`] otherwise.
    pub fn avoidability_while(
        &self,
        seeds: &[u64],
        grid: &AvoidabilityGrid,
        go_on: &(dyn Fn() -> bool + Sync),
    ) -> Result<Option<Vec<Avoidability>>> {
        grid.validate()?;
        let cfg = &self.envs.shared.cfg;
        let one = |&seed: &u64| {
            let (spec, rng, params) = self.encounter(seed);
            avoidability::check_while(cfg, &spec, rng, params, grid, go_on)
                .map_err(VecEnvError::from)
        };
        let pool = &self.envs.pool;
        if seeds.len() < 2 || pool.current_num_threads() == 1 {
            return seeds.iter().map(one).collect();
        }
        pool.install(|| seeds.par_iter().with_max_len(1).map(one).collect())
    }
}
