//! Arcs of NED angles: the [`Cone`] every vision, compensated and merged cone is made of,
//! its membership and exit tests (5.14)–(5.15), and the thesis' edge index j ([`Side`]).

use std::f64::consts::{PI, TAU};

use colav_env::geometry::wrap_angle;

/// Clockwise offset \[rad\] from angle `from` to angle `to`, in [0, 2π).
#[inline]
pub fn clockwise_offset(from: f64, to: f64) -> f64 {
    let d = wrap_angle(to - from);
    if d < 0.0 {
        d + TAU
    } else {
        d
    }
}

/// One side of a cone, i.e. the thesis' edge index j (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Side {
    /// j = 1: the port edge χ⁽¹⁾, reached by a counter-clockwise (port) turn; the obstacle
    /// is passed on the own starboard side.
    Port,
    /// j = 2: the starboard edge χ⁽²⁾, reached by a clockwise (starboard) turn; the
    /// obstacle is passed on the own port side.
    Starboard,
}

impl Side {
    /// The thesis' edge index j: 1 for port, 2 for starboard.
    pub fn j(self) -> u8 {
        match self {
            Side::Port => 1,
            Side::Starboard => 2,
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Port => Side::Starboard,
            Side::Starboard => Side::Port,
        }
    }
}

/// An arc of NED angles \[rad\] running clockwise from its port edge to its starboard edge;
/// used for vision cones (directions of relative velocity) and for compensated and merged
/// cones (own courses). Width 0 is a single ray (containing nothing), width 2π the full
/// circle (containing everything, no way out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cone {
    /// Port edge [rad], wrapped to (−π, π].
    port: f64,
    /// Clockwise width [rad], in [0, 2π].
    width: f64,
}

impl Cone {
    /// The empty arc at north (width 0), for constant initialisers.
    pub(super) const EMPTY: Self = Self {
        port: 0.0,
        width: 0.0,
    };

    /// The arc clockwise from `port` to `starboard` \[rad\]; equal edges give width 0.
    pub fn from_edges(port: f64, starboard: f64) -> Self {
        Self {
            port: wrap_angle(port),
            width: clockwise_offset(port, starboard),
        }
    }

    /// The arc of `width` \[rad\] (clamped to [0, 2π]) starting at `port` \[rad\].
    pub fn from_port(port: f64, width: f64) -> Self {
        Self {
            port: wrap_angle(port),
            width: width.clamp(0.0, TAU),
        }
    }

    /// The arc `centre ± half_width` \[rad\], half-width clamped to [0, π].
    pub fn from_centre(centre: f64, half_width: f64) -> Self {
        let h = half_width.clamp(0.0, PI);
        Self::from_port(centre - h, 2.0 * h)
    }

    /// Port edge χ⁽¹⁾ \[rad\] in (−π, π].
    pub fn port(&self) -> f64 {
        self.port
    }

    /// Starboard edge χ⁽²⁾ \[rad\] in (−π, π].
    pub fn starboard(&self) -> f64 {
        wrap_angle(self.port + self.width)
    }

    /// The edge of `side` \[rad\].
    pub fn edge(&self, side: Side) -> f64 {
        match side {
            Side::Port => self.port(),
            Side::Starboard => self.starboard(),
        }
    }

    /// Clockwise width \[rad\] in [0, 2π].
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Middle direction of the arc \[rad\].
    pub fn centre(&self) -> f64 {
        wrap_angle(self.port + 0.5 * self.width)
    }

    /// Whether the arc is the whole circle (no course leads out).
    pub fn is_full(&self) -> bool {
        self.width >= TAU
    }

    /// Whether `angle` \[rad\] lies strictly inside the arc (the edges are outside).
    #[inline]
    pub fn contains(&self, angle: f64) -> bool {
        if self.is_full() {
            return true;
        }
        let off = clockwise_offset(self.port, angle);
        off > 0.0 && off < self.width
    }

    /// Exit test of (5.14)–(5.15) with the side condition of erratum E13: whether `angle` \[rad\]
    /// (the nominal course χ_d) lies outside the arc beyond the edge of `side`:
    /// wrap(χ_d − χ⁽¹⁾) ≤ 0 for port, wrap(χ_d − χ⁽²⁾) ≥ 0 for starboard. The hysteresis
    /// part of erratum E13 is the mode machine's.
    pub fn cleared(&self, side: Side, angle: f64) -> bool {
        if self.is_full() {
            return false;
        }
        match side {
            Side::Port => wrap_angle(angle - self.port()) <= 0.0,
            Side::Starboard => wrap_angle(angle - self.starboard()) >= 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_arcs_contain_wrap_and_clear() {
        let c = Cone::from_edges(3.0, -3.0); // across ±π, width 2π − 6
        assert!((c.width() - (TAU - 6.0)).abs() < 1e-12);
        assert!(c.contains(PI) && c.contains(-3.1) && !c.contains(0.0));
        assert!(!c.contains(3.0) && !c.contains(-3.0), "edges are outside");
        assert!(c.cleared(Side::Port, 2.9) && !c.cleared(Side::Port, -3.1));
        assert!(c.cleared(Side::Starboard, -2.9) && !c.cleared(Side::Starboard, 3.1));
        let full = Cone::from_port(0.0, 7.0);
        assert!(full.is_full() && full.contains(1.234) && !full.cleared(Side::Port, 1.0));
        assert_eq!(Side::Port.j(), 1);
        assert_eq!(Side::Starboard.j(), 2);
        assert_eq!(Side::Port.other(), Side::Starboard);
    }
}
