//! The reference policy over a batch: the CAA/NSB policy's action for every env, and the
//! avoidability of the batch's encounters (`colav_baselines::avoidability`) for
//! `colavgym bench`.

use colav_baselines::avoidability::{self, Avoidability, AvoidabilityGrid};
use colav_baselines::mode::CaaParams;
use colav_env::scenario::ScenarioSpec;
use colav_env::EpisodeRng;
use rayon::prelude::*;

use crate::envs::{cut, for_each_chunk, Slot, Split};
use crate::{Result, VecEnv, VecEnvError};

impl VecEnv {
    /// The reference policy's action for every env's current state, `num_envs ×
    /// action_dim` into `out`, computed in parallel. Envs waiting for a next-step reset get
    /// zeros (their action is ignored).
    pub fn reference_actions(&mut self, out: &mut [f32]) -> Result<()> {
        let (n, a) = (self.num_envs(), self.action_dim());
        if out.len() != n * a {
            return Err(VecEnvError::ActionLength {
                got: out.len(),
                expected: n * a,
                num_envs: n,
                dim: a,
            });
        }
        let cfg = &self.envs.shared.cfg;
        let rows = Actions {
            slots: &mut self.envs.slots,
            out,
            dim: a,
        };
        for_each_chunk(&self.envs.pool, rows, |rows| {
            for (slot, o) in rows.slots.iter_mut().zip(rows.out.chunks_mut(a)) {
                if slot.needs_reset || slot.episode.is_done() {
                    o.fill(0.0);
                } else {
                    slot.policy.act(cfg, &slot.episode, o);
                }
            }
        });
        Ok(())
    }

    /// The encounter of the first episode of an env seeded `seed` — what `reset(seed)`
    /// starts env 0 with: its scenario, the generator the episode continues with, and
    /// the reference policy's tuning (a fixed scenario's `[policy]` table, else the
    /// defaults). Does not touch the envs.
    pub fn encounter(&self, seed: u64) -> (ScenarioSpec, EpisodeRng, CaaParams) {
        let shared = &self.envs.shared;
        shared.scenarios.encounter(&shared.cfg, seed)
    }

    /// [`avoidability::check`] of the encounter of each of `seeds` ([`VecEnv::encounter`])
    /// under this env's config, on the env's pool; results in the order of `seeds`, the
    /// same for any thread count. The grid is validated first (an error names
    /// `avoidability.<field>`; nothing runs). Does not touch the envs. Costs about 1 CPU s
    /// per encounter with the default grid.
    pub fn avoidability(
        &self,
        seeds: &[u64],
        grid: &AvoidabilityGrid,
    ) -> Result<Vec<Avoidability>> {
        grid.validate()?;
        let cfg = &self.envs.shared.cfg;
        let one = |&seed: &u64| {
            let (spec, rng, params) = self.encounter(seed);
            avoidability::check(cfg, &spec, rng, params, grid).map_err(VecEnvError::from)
        };
        let pool = &self.envs.pool;
        if seeds.len() < 2 || pool.current_num_threads() == 1 {
            return seeds.iter().map(one).collect();
        }
        pool.install(|| seeds.par_iter().with_max_len(1).map(one).collect())
    }
}

/// Consecutive envs' slots beside their rows of the reference actions.
struct Actions<'a> {
    slots: &'a mut [Slot],
    out: &'a mut [f32],
    /// Action components per env.
    dim: usize,
}

impl Split for Actions<'_> {
    fn len(&self) -> usize {
        self.slots.len()
    }

    fn take_front(&mut self, k: usize) -> Self {
        Actions {
            slots: cut(&mut self.slots, k),
            out: cut(&mut self.out, k * self.dim),
            dim: self.dim,
        }
    }
}
