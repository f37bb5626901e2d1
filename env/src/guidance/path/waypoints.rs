//! The waypoints of a route (6.51), owned or shared: [`Waypoints`].
//!
//! A sampled scenario has two waypoints, rewritten every episode in a buffer that is
//! reused ([`Waypoints::Owned`]); a fixed scenario may have many thousand, read by every
//! environment of a batch and by each one's reference policy, and holds them once
//! ([`Waypoints::Shared`]): copying a shared route is a reference-count increment, not
//! a copy of the points.
//!
//! Serialised, a list is its points, except within [`Waypoints::with_listed`]: there a
//! shared list of the given table is written as its index in it, and read back as that
//! list, shared again (a batch's saved state writes each fixed scenario's route once, not
//! once per episode and policy holding it).

use std::cell::RefCell;
use std::sync::Arc;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::geometry::Vec2;

/// Waypoints \[m\], NED, in route order.
#[derive(Debug, Clone)]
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

thread_local! {
    /// The table of the innermost [`Waypoints::with_listed`] running on this thread.
    static LISTED: RefCell<Option<Vec<Arc<[Vec2]>>>> = const { RefCell::new(None) };
}

/// Puts back the table that was in force before a [`Waypoints::with_listed`], also when
/// its closure panics.
struct Restore(Option<Vec<Arc<[Vec2]>>>);

impl Drop for Restore {
    fn drop(&mut self) {
        LISTED.with(|l| *l.borrow_mut() = self.0.take());
    }
}

impl Waypoints {
    /// Runs `f` with `lists` as this thread's table of shared lists for serialising and
    /// deserialising waypoints. While `f` runs, a [`Waypoints::Shared`] list that is one
    /// of `lists` (the same allocation, [`Arc::ptr_eq`]) is written as its index in
    /// `lists` instead of its points, and an index read back becomes that entry of
    /// `lists` (shared, not copied). Every other list is written and read as usual.
    ///
    /// Reading an index needs the table it was written with: outside `with_listed`, or
    /// past the end of `lists`, it is a deserialisation error.
    ///
    /// ```
    /// use std::sync::Arc;
    /// use colav_env::geometry::Vec2;
    /// use colav_env::guidance::path::Waypoints;
    ///
    /// let list: Arc<[Vec2]> = vec![Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0)].into();
    /// let w = Waypoints::Shared(Arc::clone(&list));
    /// let table = [Arc::clone(&list)];
    /// let text = Waypoints::with_listed(&table, || toml::to_string(&w)).unwrap();
    /// assert_eq!(text, "Listed = 0\n"); // the index, not the points
    /// let back: Waypoints = Waypoints::with_listed(&table, || toml::from_str(&text)).unwrap();
    /// assert!(matches!(&back, Waypoints::Shared(a) if Arc::ptr_eq(a, &list)));
    /// assert!(toml::from_str::<Waypoints>(&text).is_err()); // no table to read it with
    /// ```
    pub fn with_listed<R>(lists: &[Arc<[Vec2]>], f: impl FnOnce() -> R) -> R {
        let before = LISTED.with(|l| l.borrow_mut().replace(lists.to_vec()));
        let _restore = Restore(before);
        f()
    }
}

/// The serialised form of [`Waypoints`], borrowed: `Owned` and `Shared` carry the points,
/// `Listed` the index of a shared list in the table of [`Waypoints::with_listed`].
#[derive(Serialize)]
#[serde(rename = "Waypoints")]
enum WireRef<'a> {
    Owned(&'a [Vec2]),
    Shared(&'a [Vec2]),
    Listed(usize),
}

/// The serialised form of [`Waypoints`], read ([`WireRef`]).
#[derive(Deserialize)]
#[serde(rename = "Waypoints")]
enum Wire {
    Owned(Vec<Vec2>),
    Shared(Vec<Vec2>),
    Listed(usize),
}

impl Serialize for Waypoints {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let wire = match self {
            Waypoints::Owned(v) => WireRef::Owned(v),
            Waypoints::Shared(a) => {
                let listed = LISTED.with(|l| {
                    l.borrow()
                        .as_ref()
                        .and_then(|t| t.iter().position(|b| Arc::ptr_eq(a, b)))
                });
                listed.map_or(WireRef::Shared(a), WireRef::Listed)
            }
        };
        wire.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Waypoints {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match Wire::deserialize(d)? {
            Wire::Owned(v) => Waypoints::Owned(v),
            Wire::Shared(v) => Waypoints::Shared(v.into()),
            Wire::Listed(k) => {
                let list = LISTED.with(|l| l.borrow().as_ref().and_then(|t| t.get(k).cloned()));
                Waypoints::Shared(list.ok_or_else(|| {
                    serde::de::Error::custom(format!(
                        "shared waypoint list {k} is not in the table of lists read with"
                    ))
                })?)
            }
        })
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
