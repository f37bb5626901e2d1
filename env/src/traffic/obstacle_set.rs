//! [`ObstacleSet`]: the obstacles of a scenario or an episode — at most
//! [`MAX_OBSTACLES`], each with the helm of a reactive target — as one fixed-capacity
//! value, instead of parallel arrays and counts kept in step by hand.

use super::obstacle::{Behaviour, ObstacleState};
use super::TargetHelm;
use crate::error::{ConfigError, Result};
use crate::geometry::Vec2;
use crate::limits::MAX_OBSTACLES;

// Obstacle indices are stored as `u8`: in `Collision` and in the evaluator slot table of
// the episode, where `u8::MAX` marks "not evaluated". Every index must fit below it.
const _: () = assert!(
    MAX_OBSTACLES < u8::MAX as usize,
    "MAX_OBSTACLES must fit the u8 obstacle indices (u8::MAX is the evaluator sentinel)"
);
// The observation holds at most `observed_obstacles <= MAX_OBSTACLES` nearest obstacles,
// ordered in a `[usize; MAX_OBSTACLES]` on the stack; a set of size 0 is no set.
const _: () = assert!(MAX_OBSTACLES > 0, "MAX_OBSTACLES must be at least 1");

/// At most [`MAX_OBSTACLES`] obstacles in scenario order, with the helm (ship handling and
/// COLREGs logic) of each reactive one (behaviour `colregs`). A fixed-size value
/// (no heap): copying it is a reset.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct ObstacleSet {
    states: [ObstacleState; MAX_OBSTACLES],
    /// The helm of obstacle `i` when it is reactive; a blank helm otherwise.
    helms: [TargetHelm; MAX_OBSTACLES],
    len: u8,
    reactive: u8,
}

impl Default for ObstacleSet {
    /// No obstacles.
    fn default() -> Self {
        let blank = ObstacleState::new(Vec2::zeros(), 0.0, 0.0, 1.0, Behaviour::default());
        Self {
            states: [blank; MAX_OBSTACLES],
            helms: [TargetHelm::blank(); MAX_OBSTACLES],
            len: 0,
            reactive: 0,
        }
    }
}

impl PartialEq for ObstacleSet {
    /// The same obstacles, and the same helms where they are reactive (the unused slots
    /// are not compared).
    fn eq(&self, other: &Self) -> bool {
        self.states() == other.states() && (0..self.len()).all(|i| self.helm(i) == other.helm(i))
    }
}

impl ObstacleSet {
    /// Removes every obstacle (the slots are overwritten by the next pushes).
    pub fn clear(&mut self) {
        self.len = 0;
        self.reactive = 0;
    }

    /// Appends an obstacle; `helm` is its helm when it is reactive (behaviour `colregs`,
    /// which must then have one, and no other behaviour may). Errors (allocating only
    /// then) when the set is full or the helm does not match the behaviour.
    pub fn push(&mut self, state: ObstacleState, helm: Option<TargetHelm>) -> Result<()> {
        let i = self.len as usize;
        if i == MAX_OBSTACLES {
            return Err(ConfigError::OutOfRange {
                field: "obstacles".into(),
                value: (i + 1) as f64,
                expected: format!("at most {MAX_OBSTACLES} obstacles"),
            });
        }
        let reactive = state.behaviour == Behaviour::Colregs;
        if reactive != helm.is_some() {
            return Err(ConfigError::Inconsistent {
                fields: format!("obstacles[{i}].behaviour"),
                reason: format!(
                    "a reactive obstacle (behaviour \"colregs\") needs a helm and no other \
                     has one; obstacle {i} is \"{}\" {} a helm",
                    state.behaviour.name(),
                    if reactive { "without" } else { "with" }
                ),
            });
        }
        self.states[i] = state;
        if let Some(h) = helm {
            self.helms[i] = h;
            self.reactive += 1;
        }
        self.len += 1;
        Ok(())
    }

    /// Number of obstacles.
    #[inline]
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether there are none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of reactive obstacles (behaviour `colregs`).
    #[inline]
    pub fn num_reactive(&self) -> usize {
        self.reactive as usize
    }

    /// The obstacles.
    #[inline]
    pub fn states(&self) -> &[ObstacleState] {
        &self.states[..self.len as usize]
    }

    /// The obstacles, to move them.
    #[inline]
    pub fn states_mut(&mut self) -> &mut [ObstacleState] {
        &mut self.states[..self.len as usize]
    }

    /// The helm of obstacle `i` if it is reactive.
    #[inline]
    pub fn helm(&self, i: usize) -> Option<&TargetHelm> {
        (i < self.len() && self.states[i].behaviour == Behaviour::Colregs).then(|| &self.helms[i])
    }

    /// Checks a decoded set (a saved state's): at most [`MAX_OBSTACLES`] obstacles, the
    /// reactive count that of the obstacles of behaviour `colregs`, and every obstacle in
    /// use with a finite state and a positive radius. The error names the obstacle.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let n = self.len as usize;
        if n > MAX_OBSTACLES {
            return Err(format!("{n} obstacles, expected at most {MAX_OBSTACLES}"));
        }
        let reactive = self
            .states()
            .iter()
            .filter(|o| o.behaviour == Behaviour::Colregs)
            .count();
        if reactive != self.reactive as usize {
            return Err(format!(
                "{} reactive obstacles counted, {reactive} of behaviour \"colregs\"",
                self.reactive
            ));
        }
        for (i, o) in self.states().iter().enumerate() {
            let values = [o.x, o.y, o.psi, o.u, o.r, o.a, o.radius, o.next_maneuver];
            if values.iter().any(|v| !v.is_finite()) || o.radius <= 0.0 {
                return Err(format!(
                    "obstacle {i} has a state that is not finite or a radius {} m (expected \
                     finite values and a positive radius)",
                    o.radius
                ));
            }
        }
        Ok(())
    }

    /// The obstacles and their helms side by side (a helm is meaningful only where the
    /// obstacle is reactive), to step them together.
    #[inline]
    pub fn split_mut(&mut self) -> (&mut [ObstacleState], &mut [TargetHelm]) {
        let n = self.len as usize;
        (&mut self.states[..n], &mut self.helms[..n])
    }
}
