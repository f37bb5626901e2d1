//! The waypoints of a route (6.51), owned or shared: [`Waypoints`].
//!
//! A sampled scenario has two waypoints, rewritten every episode in a buffer that is
//! reused ([`Waypoints::Owned`]); a fixed scenario may have many thousand, read by every
//! environment of a batch and by each one's reference policy, and holds them once
//! ([`Waypoints::Shared`]): copying a shared route is a reference-count increment, not
//! a copy of the points.

use std::sync::Arc;

use crate::geometry::Vec2;

/// Waypoints \[m\], NED, in route order.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum Waypoints {
    /// A buffer of its own, reused when the route is rewritten (sampled scenarios).
    Owned(Vec<Vec2>),
    /// One immutable list shared by every route made from the same scenario.
    Shared(Arc<[Vec2]>),
}

impl Default for Waypoints {
    /// An empty owned buffer (no heap).
    fn default() -> Self {
        Waypoints::Owned(Vec::new())
    }
}

impl PartialEq for Waypoints {
    /// The same points in the same order, whoever holds them.
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl Waypoints {
    /// The points.
    #[inline]
    pub fn as_slice(&self) -> &[Vec2] {
        match self {
            Waypoints::Owned(v) => v,
            Waypoints::Shared(a) => a,
        }
    }

    /// Number of waypoints.
    #[inline]
    pub fn len(&self) -> usize {
        self.as_slice().len()
    }

    /// Whether there are none.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.as_slice().is_empty()
    }

    /// Makes these the points of `other`: a shared list is shared (no copy, no
    /// allocation), an owned one copied into this buffer, reusing its allocation when it
    /// is already owned and large enough.
    pub fn assign(&mut self, other: &Waypoints) {
        match other {
            Waypoints::Shared(a) => {
                if !matches!(self, Waypoints::Shared(b) if Arc::ptr_eq(a, b)) {
                    *self = Waypoints::Shared(Arc::clone(a));
                }
            }
            Waypoints::Owned(v) => self.assign_from(v.len(), |i| v[i]),
        }
    }

    /// Makes this an owned buffer of the `n` points `point(i)`, reusing the allocation of
    /// an owned buffer (no allocation when it has room).
    pub fn assign_from(&mut self, n: usize, point: impl Fn(usize) -> Vec2) {
        if let Waypoints::Shared(_) = self {
            *self = Waypoints::Owned(Vec::with_capacity(n));
        }
        if let Waypoints::Owned(v) = self {
            v.clear();
            v.extend((0..n).map(point));
        }
    }

    /// Heap bytes this holder owns alone: an owned buffer's capacity; 0 for a shared list,
    /// whose bytes belong to whoever built it ([`Waypoints::shared_bytes`]).
    pub fn heap_bytes(&self) -> usize {
        match self {
            Waypoints::Owned(v) => v.capacity() * std::mem::size_of::<Vec2>(),
            Waypoints::Shared(_) => 0,
        }
    }

    /// Bytes of a shared list (0 when owned): counted once by its builder.
    pub fn shared_bytes(&self) -> usize {
        match self {
            Waypoints::Owned(_) => 0,
            Waypoints::Shared(a) => std::mem::size_of_val::<[Vec2]>(a),
        }
    }
}

impl From<Vec<Vec2>> for Waypoints {
    fn from(v: Vec<Vec2>) -> Self {
        Waypoints::Owned(v)
    }
}

impl From<Arc<[Vec2]>> for Waypoints {
    fn from(a: Arc<[Vec2]>) -> Self {
        Waypoints::Shared(a)
    }
}
