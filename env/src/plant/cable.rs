//! The towed sweep cable between Odin's and Frigg's tow points: a lumped-mass line in the
//! horizontal plane, and the tow force it puts back into each hull.
//!
//! The thesis gives no sweep model (it bounds the turn rate "in order for the sweeps not
//! to be damaged"); this one is colavgym's own, in the formulation of MoorDyn (Hall &
//! Goupee 2015), restricted to the horizontal plane because the sweep is held near the
//! surface by floats, so weight and buoyancy cancel:
//!
//! - N nodes, node 0 at Odin's tow point and node N−1 at Frigg's; N−1 segments of
//!   unstretched length l = L/(N−1).
//! - Segment tension T = EA·ε + c·ε̇ while taut (ε = ‖r_{i+1} − r_i‖/l − 1 > 0), zero when
//!   slack (a rope takes no compression); c = ζ·l·√(EA·μ) [N·s] from the damping ratio ζ
//!   (MoorDyn's convention for a negative `BA`).
//! - Node mass μ·l (half at the ends) plus the lumped sweep body at the middle node, and
//!   added mass ρ·A·l·(C_an·nnᵀ + C_at·ttᵀ) about the node's tangent t.
//! - Morison drag from the node's velocity through still water, split on the tangent:
//!   f = −½ρ·d·l·(C_dn·|v_n|·v_n + π·C_dt·|v_t|·v_t), and −½ρ·C_dA·|v|·v on the body.
//!
//! **Scheme.** The axial wave speed √(EA/μ) is about a kilometre a second, so an explicit
//! integrator needs steps of milliseconds; the env steps at 0.1 s. The interior nodes are
//! advanced by *linearly implicit (backward) Euler* (Baraff & Witkin 1998): the segment
//! forces, internal damping and drag are linearised about the current state and
//! `(M − h·∂F/∂v − h²·∂F/∂x)·Δv = h·(F + h·∂F/∂x·v)` is solved exactly. The matrix is
//! block-tridiagonal (2×2 blocks, one per node) and symmetric positive definite (mass,
//! plus the positive semi-definite stiffness, damping and drag Jacobians), so a block
//! Thomas sweep solves it in O(N) without pivoting, allocation-free. Backward Euler is
//! unconditionally stable for the linearised chain and dissipative at high frequency (it
//! damps the axial "ringing" no sensor would resolve at 10 Hz); it leaves equilibria —
//! the steady tow, the steady turn — where the force balance puts them, which is what the
//! MoorDyn cross-check compares. The end nodes are kinematic: they are the tow points
//! after the hulls' step. A segment enters the linearisation taut or slack; the step
//! keeps a set of taut segments consistent with its own solve ([`CableState::step`]), so
//! a segment that snaps taut within a step is stepped with its stiffness instead of
//! overshooting into a one-step tension spike (`docs/design/cable.md`).
//!
//! **Coupling.** The hulls step first with the tow force of the previous step (the
//! tension a load cell at the tow point would read), then the cable steps with its ends
//! at the new tow points. The tow force on each hull is the end segment's tension plus
//! the end half-segment's drag.

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, ConfigError, Result};
use crate::geometry::{cross, Vec2};
use crate::limits::MAX_CABLE_NODES;

/// Density of sea water ρ [kg/m³].
pub const WATER_DENSITY: f64 = 1025.0;

/// A 2×2 matrix (the block of one node in the cable's system).
type Mat2 = nalgebra::Matrix2<f64>;

/// The cable's physical properties and limits. Defaults are colavgym's stated
/// assumptions for a synthetic sweep line (not thesis values; `docs/design/cable.md`
/// explains each).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CableParams {
    /// Unstretched length L \[m\]; default 80: twice the formation's 40 m, so the hulls can
    /// spread to the 50 m edge of the distance band with the cable still well sagged.
    pub length: f64,
    /// Number of nodes N, 3..=64 (both tow points included); default 9 (odd, so the
    /// sweep body sits at the middle).
    pub nodes: usize,
    /// Hydrodynamic diameter d \[m\] (line and floats); default 0.012.
    pub diameter: f64,
    /// Mass per unit length μ [kg/m] in air, floats included; default 0.5.
    pub mass_per_length: f64,
    /// Axial stiffness EA \[N\]; default 1.0e6 (a 12 mm synthetic rope).
    pub ea: f64,
    /// Internal damping ratio ζ of a segment's axial mode [-]; default 0.8.
    pub damping_ratio: f64,
    /// Normal drag coefficient C_dn [-]; default 1.2 (a cylinder in cross-flow).
    pub cdn: f64,
    /// Tangential drag coefficient C_dt [-] (on the surface π·d·l); default 0.008.
    pub cdt: f64,
    /// Normal added-mass coefficient C_an [-]; default 1.0.
    pub can: f64,
    /// Tangential added-mass coefficient C_at [-]; default 0.0.
    pub cat: f64,
    /// Mass of the lumped sweep body at the middle node \[kg\]; default 100 (0: none).
    pub body_mass: f64,
    /// Drag area C_d·A of the sweep body \[m²\]; default 0.05 (0: none).
    pub body_drag_area: f64,
    /// Tow point on each hull's centre line, x in the body frame \[m\] (negative: astern of
    /// the CG); default −1.0: a towing hook just aft of the pivot point, as on tugs. Far
    /// astern (−4 m, the transom) the lever arm turns the tow's lateral pull into a yaw
    /// moment the jets' ±27° nozzles cannot hold in a sharp avoidance turn.
    pub tow_point: f64,
    /// Working load limit \[N\]: tension above it counts as over the limit; default 10 000.
    pub working_load: f64,
    /// Tension below which an end counts as slack \[N\]; default 50.
    pub slack_tension: f64,
}

impl Default for CableParams {
    fn default() -> Self {
        Self {
            length: 80.0,
            nodes: 9,
            diameter: 0.012,
            mass_per_length: 0.5,
            ea: 1.0e6,
            damping_ratio: 0.8,
            cdn: 1.2,
            cdt: 0.008,
            can: 1.0,
            cat: 0.0,
            body_mass: 100.0,
            body_drag_area: 0.05,
            tow_point: -1.0,
            working_load: 10_000.0,
            slack_tension: 50.0,
        }
    }
}

/// A tension \[N\] past which the line would have parted many times over: the step is
/// numerically unsound (the episode ends through the `numerical` outcome).
pub const SOUND_TENSION: f64 = 1.0e7;
/// How long \[s\] [`CableState::settled`] tows the cable before an episode starts: long
/// enough for the transient of a cable laid still in the water to die out.
pub const SETTLE_TIME: f64 = 60.0;
/// The step \[s\] [`CableState::settled`] tows with: 60 steps instead of the env's 600.
/// The steady tow is a fixed point of the backward Euler step whatever its length (the
/// nodes move with the ends and the forces balance), so a longer step reaches the same
/// shape, only with less of the transient resolved: at 1 s it lies within 1e-13 m of the
/// 0.1 s settle at 3–5 m/s and within 5e-5 m at 1 m/s, where the 0.1 s settle itself
/// still moves by 2e-5 m between 60 s and 120 s (`the_coarse_settle_reaches_the_fine_one`).
pub const SETTLE_STEP: f64 = 1.0;
/// A node speed [m/s] no towed line reaches: past it the step is unsound.
pub const SOUND_NODE_SPEED: f64 = 100.0;

impl CableParams {
    /// Checks every field: positive length, EA, diameter and mass; 3..=64 nodes;
    /// non-negative, finite coefficients.
    pub fn validate(&self) -> Result<()> {
        check_positive("cable.length", self.length, 10_000.0)?;
        if !(3..=MAX_CABLE_NODES).contains(&self.nodes) {
            return Err(ConfigError::OutOfRange {
                field: "cable.nodes".into(),
                value: self.nodes as f64,
                expected: format!("3..={MAX_CABLE_NODES}"),
            });
        }
        check_positive("cable.diameter", self.diameter, 2.0)?;
        check_positive("cable.mass_per_length", self.mass_per_length, 1_000.0)?;
        check_positive("cable.ea", self.ea, 1.0e11)?;
        check_range("cable.damping_ratio", self.damping_ratio, 0.0, 10.0)?;
        check_range("cable.cdn", self.cdn, 0.0, 10.0)?;
        check_range("cable.cdt", self.cdt, 0.0, 10.0)?;
        check_range("cable.can", self.can, 0.0, 10.0)?;
        check_range("cable.cat", self.cat, 0.0, 10.0)?;
        check_range("cable.body_mass", self.body_mass, 0.0, 1.0e5)?;
        check_range("cable.body_drag_area", self.body_drag_area, 0.0, 100.0)?;
        check_range("cable.tow_point", self.tow_point, -50.0, 50.0)?;
        check_positive("cable.working_load", self.working_load, 1.0e7)?;
        check_range("cable.slack_tension", self.slack_tension, 0.0, 1.0e6)?;
        Ok(())
    }

    /// Unstretched segment length l = L/(N−1) \[m\].
    #[inline]
    pub fn segment_length(&self) -> f64 {
        self.length / (self.nodes - 1) as f64
    }

    /// Internal damping c = ζ·l·√(EA·μ) [N·s] of a segment (tension c·ε̇).
    #[inline]
    pub fn segment_damping(&self) -> f64 {
        self.damping_ratio * self.segment_length() * (self.ea * self.mass_per_length).sqrt()
    }

    /// Index of the node that carries the sweep body (the middle one; the one before the
    /// middle for an even count).
    #[inline]
    pub fn body_node(&self) -> usize {
        (self.nodes - 1) / 2
    }

    /// The tow point of a hull at `position` \[m\] whose heading ψ has sine and cosine
    /// `sin_cos`, and its velocity over ground for the hull's body velocities `u`, `v`
    /// [m/s] and yaw rate `r` [rad/s] (rigid-body kinematics, (3.2)): one sin/cos of the
    /// heading serves the tow point and [`CableParams::hull_load`].
    #[inline]
    pub fn tow_point_motion(
        &self,
        position: &Vec2,
        sin_cos: (f64, f64),
        u: f64,
        v: f64,
        r: f64,
    ) -> (Vec2, Vec2) {
        let (s, c) = sin_cos;
        let arm = Vec2::new(c * self.tow_point, s * self.tow_point);
        let velocity = Vec2::new(u * c - v * s, u * s + v * c);
        // ω × arm with ω = r about the downward z axis: (−r·arm_y, r·arm_x) in NED.
        (position + arm, velocity + Vec2::new(-r * arm.y, r * arm.x))
    }

    /// The generalised force [surge N, sway N, yaw N·m] on a hull whose heading has sine
    /// and cosine `sin_cos` of the NED force `force` \[N\] at its tow point: the force in
    /// the body frame and the yaw moment x_t·F_y of the lever arm (the tow point is on the
    /// centre line).
    #[inline]
    pub fn hull_load(&self, sin_cos: (f64, f64), force: &Vec2) -> [f64; 3] {
        let (s, c) = sin_cos;
        let fu = c * force.x + s * force.y;
        let fv = -s * force.x + c * force.y;
        [fu, fv, self.tow_point * fv]
    }
}

/// Fixed-size arrays of any length through serde (serde derives arrays up to 32 only).
mod fixed_array {
    use serde::de::{Deserializer, Error, SeqAccess, Visitor};
    use serde::ser::{SerializeTuple, Serializer};
    use serde::{Deserialize, Serialize};

    pub fn serialize<S: Serializer, T: Serialize, const N: usize>(
        a: &[T; N],
        s: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(N)?;
        for x in a {
            t.serialize_element(x)?;
        }
        t.end()
    }

    pub fn deserialize<'de, D, T, const N: usize>(d: D) -> std::result::Result<[T; N], D::Error>
    where
        D: Deserializer<'de>,
        T: Deserialize<'de> + Copy + Default,
    {
        struct V<T, const N: usize>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> Visitor<'de> for V<T, N> {
            type Value = [T; N];
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "an array of {N} elements")
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<[T; N], A::Error> {
                let mut out = [T::default(); N];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(out)
            }
        }
        d.deserialize_tuple(N, V::<T, N>(std::marker::PhantomData))
    }
}

/// One end of the cable as the hull's step left it: the tow point and its velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableEnd {
    /// Tow point position \[m\] (NED).
    pub position: Vec2,
    /// Tow point velocity over ground [m/s] (NED).
    pub velocity: Vec2,
}

/// The state of the cable: node positions and velocities, and what the last step
/// measured at the ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CableState {
    /// Node positions \[m\] (NED); the first `nodes` are in use.
    #[serde(with = "fixed_array")]
    pub position: [Vec2; MAX_CABLE_NODES],
    /// Node velocities [m/s] (NED).
    #[serde(with = "fixed_array")]
    pub velocity: [Vec2; MAX_CABLE_NODES],
    /// Force the cable exerts on each hull at its tow point \[N\] (NED): index 0 on Odin
    /// (node 0), 1 on Frigg (node N−1).
    pub end_force: [Vec2; 2],
    /// Tension of each end segment \[N\].
    pub end_tension: [f64; 2],
    /// Largest segment tension of the last step \[N\].
    pub max_tension: f64,
}

impl Default for CableState {
    fn default() -> Self {
        Self {
            position: [Vec2::zeros(); MAX_CABLE_NODES],
            velocity: [Vec2::zeros(); MAX_CABLE_NODES],
            end_force: [Vec2::zeros(); 2],
            end_tension: [0.0; 2],
            max_tension: 0.0,
        }
    }
}

/// The line's coefficients, from its parameters once per step, so that the node loop
/// divides as little as it must (one division and one square root per segment and per
/// node, one division per eliminated block).
#[derive(Clone, Copy)]
struct Line {
    /// Inverse unstretched segment length 1/l \[1/m\].
    inv_l: f64,
    /// EA \[N\] and EA/l [N/m].
    ea: f64,
    ea_l: f64,
    /// Internal damping c [N·s] and c/l [N·s/m].
    c_int: f64,
    c_l: f64,
    /// Normal and tangential drag factors ½ρ·d·l·C_dn and ½ρ·d·l·π·C_dt [kg/m] of a
    /// segment's length of line.
    drag_n: f64,
    drag_t: f64,
    /// Normal and tangential added mass ρ·(π/4)d²·l·C_an, ·C_at \[kg\] of a segment's
    /// length of line.
    added_n: f64,
    added_t: f64,
    /// Line mass μ·l \[kg\] of a node.
    m_line: f64,
    /// The sweep body's node, if there is a body.
    body: Option<usize>,
    /// Body mass \[kg\] and drag factor ½ρ·C_dA [kg/m].
    body_mass: f64,
    body_k: f64,
}

impl Line {
    #[inline]
    fn of(p: &CableParams) -> Self {
        let l = p.segment_length();
        let c_int = p.segment_damping();
        let half = 0.5 * WATER_DENSITY * p.diameter * l;
        let rho_a = WATER_DENSITY * std::f64::consts::FRAC_PI_4 * p.diameter * p.diameter * l;
        let has_body = p.body_mass > 0.0 || p.body_drag_area > 0.0;
        Self {
            inv_l: 1.0 / l,
            ea: p.ea,
            ea_l: p.ea / l,
            c_int,
            c_l: c_int / l,
            drag_n: half * p.cdn,
            drag_t: half * std::f64::consts::PI * p.cdt,
            added_n: rho_a * p.can,
            added_t: rho_a * p.cat,
            m_line: p.mass_per_length * l,
            body: has_body.then(|| p.body_node()),
            body_mass: p.body_mass,
            body_k: 0.5 * WATER_DENSITY * p.body_drag_area,
        }
    }
}

/// The axial state of a taut segment along `d` = r_b − r_a \[m\] with relative velocity
/// `dv` = v_b − v_a [m/s]: unit vector, 1/length \[1/m\], elastic tension EA·ε \[N\] and
/// tension T = EA·ε + c·ε̇ ≥ 0 \[N\]; `None` when slack (or degenerate), where T = 0.
#[inline]
fn taut(line: &Line, d: &Vec2, dv: &Vec2) -> Option<(Vec2, f64, f64, f64)> {
    let d2 = d.norm_squared();
    // A degenerate segment (or a NaN length) carries nothing.
    if d2.is_nan() || d2 <= 1e-18 {
        return None;
    }
    let len = d2.sqrt();
    let inv_len = 1.0 / len;
    let strain = len * line.inv_l - 1.0;
    if strain <= 0.0 {
        return None;
    }
    let u = d * inv_len;
    let strain_rate = u.dot(dv) * line.inv_l;
    let elastic = line.ea * strain;
    // A rope cannot push, even while it contracts faster than its damping allows.
    let tension = (elastic + line.c_int * strain_rate).max(0.0);
    Some((u, inv_len, elastic, tension))
}

/// One segment's tension, its unit vector and its Jacobians, from the state.
#[derive(Clone, Copy)]
struct Segment {
    /// Unit vector from the segment's first node to its second (zero when slack).
    u: Vec2,
    /// Tension [N] (≥ 0).
    tension: f64,
    /// ∂(force on the first node)/∂(second node's position) [N/m].
    k: Mat2,
    /// ∂(force on the first node)/∂(second node's velocity) [N·s/m].
    c: Mat2,
}

impl Segment {
    /// A slack segment: no force, no Jacobians.
    const SLACK: Self = Self {
        u: Vec2::new(0.0, 0.0),
        tension: 0.0,
        k: Mat2::new(0.0, 0.0, 0.0, 0.0),
        c: Mat2::new(0.0, 0.0, 0.0, 0.0),
    };

    /// The linearisation of a segment slack at the step's start that the step leaves
    /// taut: the taut force u·(EA·ε + c·ε̇) of the start state (compressive in its elastic
    /// part, ε < 0) with its axial stiffness EA/l·uuᵀ and damping c/l·uuᵀ, so that the
    /// force at the end of the step is, to first order in the step's motion along u, the
    /// taut one EA·ε₁ + c·ε̇₁. No geometric stiffness: a taut segment's is T/len·(I − uuᵀ)
    /// with its (positive) tension; the start state's elastic force is compressive, and
    /// its T/len < 0 would make the system indefinite (the next step, starting taut, has
    /// it). Slack (no force) when degenerate.
    #[inline]
    fn snapped(line: &Line, ra: &Vec2, rb: &Vec2, va: &Vec2, vb: &Vec2) -> Self {
        let d = rb - ra;
        let d2 = d.norm_squared();
        if d2.is_nan() || d2 <= 1e-18 {
            return Self::SLACK;
        }
        let len = d2.sqrt();
        let u = d / len;
        let strain = len * line.inv_l - 1.0;
        let strain_rate = u.dot(&(vb - va)) * line.inv_l;
        let uu = u * u.transpose();
        Self {
            u,
            tension: line.ea * strain + line.c_int * strain_rate,
            k: uu * line.ea_l,
            c: uu * line.c_l,
        }
    }

    #[inline(always)]
    fn of(line: &Line, ra: &Vec2, rb: &Vec2, va: &Vec2, vb: &Vec2) -> Self {
        let Some((u, inv_len, elastic, tension)) = taut(line, &(rb - ra), &(vb - va)) else {
            return Self {
                u: Vec2::zeros(),
                tension: 0.0,
                k: Mat2::zeros(),
                c: Mat2::zeros(),
            };
        };
        let uu = u * u.transpose();
        // Axial stiffness EA/l along u, geometric stiffness T/len across it.
        let k = uu * line.ea_l + (Mat2::identity() - uu) * (elastic * inv_len);
        let c = uu * line.c_l;
        Self { u, tension, k, c }
    }
}

/// Drag on a length `scale`·l of line moving at `v` [m/s] through still water with its
/// tangent along `d` (any length), its Jacobian ∂f/∂v (exact for a fixed tangent), and the
/// added mass of that length about the tangent \[kg\]. The split needs no normalised axes:
/// with t = d/|d| and n ⊥ t, |v·t|·(v·t)·t = |v·d|·(v·d)·d/|d|³, ttᵀ = ddᵀ/|d|², and
/// I − ttᵀ = nnᵀ/|d|² for n = (−d_y, d_x).
#[inline]
fn line_load(line: &Line, scale: f64, d: &Vec2, v: &Vec2) -> (Vec2, Mat2, Mat2) {
    let d2 = d.norm_squared();
    if d2 == 0.0 {
        // No tangent: no drag, and the added mass taken as normal in every direction.
        return (
            Vec2::zeros(),
            Mat2::zeros(),
            Mat2::identity() * (line.added_n * scale),
        );
    }
    let (an, at) = (line.drag_n * scale, line.drag_t * scale);
    let n = Vec2::new(-d.y, d.x);
    // Components along the unnormalised axes: v·d = |d|·v_t, v·n = |d|·v_n.
    let (vd, vn) = (v.dot(d), v.dot(&n));
    let inv = 1.0 / d2;
    let w = inv * inv.sqrt();
    let (nn, dd) = (n * n.transpose(), d * d.transpose());
    // f = −a_n|v_n|v_n·n̂ − a_t|v_t|v_t·t̂ with v_n = vn/|d|, n̂ = n/|d|.
    let f = -(n * (an * vn.abs() * vn) + d * (at * vd.abs() * vd)) * w;
    let jac = -(nn * (2.0 * an * vn.abs()) + dd * (2.0 * at * vd.abs())) * w;
    let added = nn * (inv * line.added_n * scale) + dd * (inv * line.added_t * scale);
    (f, jac, added)
}

/// Quadratic drag −½ρ·C_dA·|v|·v on the sweep body and its Jacobian.
#[inline]
fn body_drag(line: &Line, v: &Vec2) -> (Vec2, Mat2) {
    let k = line.body_k;
    let s = v.norm();
    if s == 0.0 || k == 0.0 {
        return (Vec2::zeros(), Mat2::zeros());
    }
    (
        -v * (k * s),
        -(Mat2::identity() * s + v * v.transpose() / s) * k,
    )
}

/// Tangent direction at node `i`, not normalised: r_{i+1} − r_{i−1} (the end segment at
/// the ends).
#[inline]
fn tangent(x: &[Vec2], i: usize) -> Vec2 {
    let n = x.len();
    if i == 0 {
        x[1] - x[0]
    } else if i == n - 1 {
        x[n - 1] - x[n - 2]
    } else {
        x[i + 1] - x[i - 1]
    }
}

/// Mass matrix [kg], drag [N] and drag Jacobian [N·s/m] of interior node `i`. A plain
/// node takes its line length l about its tangent r_{i+1} − r_{i−1}; the body node, where
/// the line kinks, takes each half-segment about its own segment (as MoorDyn's point
/// joining two lines does), plus the body's mass and drag.
#[inline(always)]
fn node_load(line: &Line, x: &[Vec2], v: &[Vec2], i: usize) -> (Mat2, Vec2, Mat2) {
    let m_line = Mat2::identity() * line.m_line;
    if line.body != Some(i) {
        let (f, jd, added) = line_load(line, 1.0, &tangent(x, i), &v[i]);
        return (m_line + added, f, jd);
    }
    let (f0, j0, a0) = line_load(line, 0.5, &(x[i] - x[i - 1]), &v[i]);
    let (f1, j1, a1) = line_load(line, 0.5, &(x[i + 1] - x[i]), &v[i]);
    let (fb, jb) = body_drag(line, &v[i]);
    let m = m_line + a0 + a1 + Mat2::identity() * line.body_mass;
    (m, f0 + f1 + fb, j0 + j1 + jb)
}

/// Inverse of a 2×2 matrix (the blocks here are positive definite).
#[inline]
fn inv2(m: &Mat2) -> Mat2 {
    let inv_det = 1.0 / (m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)]);
    Mat2::new(m[(1, 1)], -m[(0, 1)], -m[(1, 0)], m[(0, 0)]) * inv_det
}

/// The tension [N] along u at the end of a step of the linearisation whose axial part is
/// `(u, T)`, when the segment's vector changes by `dd` \[m\] and its relative velocity
/// by `ddv` [m/s] over the step: T + EA/l·u·Δd + c/l·u·Δḋ (the geometric stiffness acts
/// across u).
#[inline]
fn end_tension(line: &Line, (u, t): &(Vec2, f64), dd: &Vec2, ddv: &Vec2) -> f64 {
    t + u.dot(&(dd * line.ea_l + ddv * line.c_l))
}

/// The most re-solves one step makes to bring its set of taut segments to consistency
/// ([`CableState::step`]): a step in which several segments snap taut and slack again can
/// need more than one, and past this count the step keeps its last solve.
pub const MAX_SET_RESOLVES: usize = 4;

/// The segments a solve takes ([`solve`]).
enum Taken<'a> {
    /// Those taut at the step's start, each with its own linearisation, whose axial part
    /// (u, T) the solve records (u = 0: slack).
    AtStart(&'a mut [(Vec2, f64); MAX_CABLE_NODES - 1]),
    /// A set (`in_set`): a member taut at the start (`taut_at_start`) with its own
    /// linearisation, one slack at the start with the snapped one ([`Segment::snapped`]).
    Set {
        in_set: &'a [bool; MAX_CABLE_NODES - 1],
        taut_at_start: &'a [bool; MAX_CABLE_NODES - 1],
    },
}

/// Segment `s` (nodes s, s + 1 of `x`, `v`) as `taken` takes it.
#[inline(always)]
fn take(line: &Line, x: &[Vec2], v: &[Vec2], s: usize, taken: &mut Taken) -> Segment {
    match taken {
        Taken::AtStart(axial) => {
            let sg = Segment::of(line, &x[s], &x[s + 1], &v[s], &v[s + 1]);
            axial[s] = (sg.u, sg.tension);
            sg
        }
        Taken::Set {
            in_set,
            taut_at_start,
        } => {
            if !in_set[s] {
                Segment::SLACK
            } else if taut_at_start[s] {
                Segment::of(line, &x[s], &x[s + 1], &v[s], &v[s + 1])
            } else {
                Segment::snapped(line, &x[s], &x[s + 1], &v[s], &v[s + 1])
            }
        }
    }
}

/// One linearly implicit Euler solve of the interior nodes (module doc) with the segments
/// `taken`: builds the block-tridiagonal rows over the interior nodes and eliminates them
/// in one forward pass (block Thomas), then back-substitutes into `dv` [m/s], each node's
/// change of velocity; `dv[0]` and `dv[n − 1]` are the ends' prescribed changes. Returns
/// the largest tension \[N\] of the segments taken.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn solve(
    line: &Line,
    x: &[Vec2],
    v: &[Vec2],
    a: &CableEnd,
    b: &CableEnd,
    h: f64,
    dv: &mut [Vec2; MAX_CABLE_NODES],
    mut taken: Taken,
) -> f64 {
    let n = x.len();
    let h2 = h * h;
    // Ends: prescribed; their change of velocity enters the interior rows.
    let dv_a = a.velocity - v[0];
    let dv_b = b.velocity - v[n - 1];
    // Row i couples node i to i+1 through −(h·C + h²·K) of segment i; only the
    // eliminated `cp`, `dp` are kept, `dp` in `dv`, where the back-substitution
    // overwrites it.
    let mut cp = [Mat2::zeros(); MAX_CABLE_NODES];
    let dp = dv;
    let mut left = take(line, x, v, 0, &mut taken);
    let mut ah_left = left.c * h + left.k * h2;
    let mut max_tension = left.tension;
    let mut prev_off = Mat2::zeros();
    for i in 1..n - 1 {
        let right = take(line, x, v, i, &mut taken);
        max_tension = max_tension.max(right.tension);
        let (m, mut f, jd) = node_load(line, x, v, i);
        f += right.u * right.tension - left.u * left.tension;
        let kv = left.k * (v[i - 1] - v[i]) + right.k * (v[i + 1] - v[i]);
        let mut r = f * h + kv * h2;
        let ah_right = right.c * h + right.k * h2;
        // An end's true displacement enters its neighbour's row: the tow point is where
        // the hull put it, not where h·v_end would have taken it.
        if i == 1 {
            r += (left.c * dv_a + left.k * (a.position - x[0] - v[0] * h)) * h;
        }
        if i == n - 2 {
            r += (right.c * dv_b + right.k * (b.position - x[n - 1] - v[n - 1] * h)) * h;
        }
        let mut diag = m - jd * h + ah_left + ah_right;
        if i > 1 {
            diag -= prev_off * cp[i - 1];
            r -= prev_off * dp[i - 1];
        }
        let off = -ah_right;
        let inv = inv2(&diag);
        cp[i] = inv * off;
        dp[i] = inv * r;
        prev_off = off;
        left = right;
        ah_left = ah_right;
    }
    for i in (1..n - 2).rev() {
        dp[i] -= cp[i] * dp[i + 1];
    }
    dp[0] = dv_a;
    dp[n - 1] = dv_b;
    max_tension
}

/// Node `i`'s displacement \[m\] over a step of `h` \[s\] from `x`, `v` with the solve
/// `dv` [m/s], for i ≥ 1: the end's prescribed one to `last`'s position for i = n − 1,
/// the interior's h·(v + Δv) of backward Euler otherwise.
#[inline(always)]
fn displacement(
    x: &[Vec2],
    v: &[Vec2],
    last: &CableEnd,
    h: f64,
    dv: &[Vec2; MAX_CABLE_NODES],
    i: usize,
) -> Vec2 {
    if i == x.len() - 1 {
        last.position - x[i]
    } else {
        (v[i] + dv[i]) * h
    }
}

/// Whether segment `s` of the start state `x`, `v` belongs in the step's set after a
/// solve that changed its vector by `dd` \[m\] and its relative velocity by `ddv` [m/s]:
/// one taut at the start (`taut`) while its own linearisation `own` (u, T) does not push
/// at the end of the step ([`end_tension`]); one slack at the start that has joined
/// (`joined`: its snapped linearisation) while that pulls; one slack at the start that
/// has not when its end-of-step length exceeds l and its snapped linearisation
/// ([`Segment::snapped`]) pulls — then with that linearisation, to keep. A segment that
/// joins alone keeps the sign of its linearised tension (it adds only a spring and
/// damper along u to a symmetric positive definite system), so it stays.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn belongs(
    line: &Line,
    x: &[Vec2],
    v: &[Vec2],
    s: usize,
    (dd, ddv): (&Vec2, &Vec2),
    taut: bool,
    own: &(Vec2, f64),
    joined: Option<&(Vec2, f64)>,
) -> (bool, Option<(Vec2, f64)>) {
    if taut {
        return (end_tension(line, own, dd, ddv) >= 0.0, None);
    }
    if let Some(lin) = joined {
        return (end_tension(line, lin, dd, ddv) > 0.0, None);
    }
    let d1 = x[s + 1] - x[s] + dd;
    if d1.norm_squared() * line.inv_l * line.inv_l <= 1.0 {
        return (false, None);
    }
    let sg = Segment::snapped(line, &x[s], &x[s + 1], &v[s], &v[s + 1]);
    let lin = (sg.u, sg.tension);
    (end_tension(line, &lin, dd, ddv) > 0.0, Some(lin))
}

/// The re-solves of a step whose first solve left a segment out of place in the set of
/// those taut at the start ([`CableState::step`]): the set brought up to date with the
/// last solve ([`belongs`]), solved again, and again while it changes, at most
/// [`MAX_SET_RESOLVES`] times; `dv` is left with the last solve. `own` is each segment's
/// axial part (u, T) at the start (u = 0: slack). Out of line: nearly every step needs
/// none.
#[cold]
#[inline(never)]
fn resolve_set(
    line: &Line,
    x: &[Vec2],
    v: &[Vec2],
    ends: (&CableEnd, &CableEnd),
    h: f64,
    own: &[(Vec2, f64); MAX_CABLE_NODES - 1],
    dv: &mut [Vec2; MAX_CABLE_NODES],
) {
    let segments = x.len() - 1;
    let mut taut_at_start = [false; MAX_CABLE_NODES - 1];
    for (t, o) in taut_at_start.iter_mut().zip(&own[..segments]) {
        *t = o.0 != Vec2::zeros();
    }
    let mut in_set = taut_at_start;
    let mut snapped = [(Vec2::zeros(), 0.0); MAX_CABLE_NODES - 1];
    for _ in 0..MAX_SET_RESOLVES {
        let mut changed = false;
        let mut dx_a = ends.0.position - x[0];
        for s in 0..segments {
            let dx_b = displacement(x, v, ends.1, h, dv, s + 1);
            let motion = (&(dx_b - dx_a), &(dv[s + 1] - dv[s]));
            dx_a = dx_b;
            let joined = (in_set[s] && !taut_at_start[s]).then_some(&snapped[s]);
            let taut = taut_at_start[s];
            let (want, lin) = belongs(line, x, v, s, motion, taut, &own[s], joined);
            if let Some(lin) = lin {
                snapped[s] = lin;
            }
            changed |= want != in_set[s];
            in_set[s] = want;
        }
        if !changed {
            break;
        }
        let taken = Taken::Set {
            in_set: &in_set,
            taut_at_start: &taut_at_start,
        };
        solve(line, x, v, ends.0, ends.1, h, dv, taken);
    }
}

impl CableState {
    /// The cable laid between `a` and `b` \[m\] on a circular arc of its unstretched length
    /// bulging towards `astern` (a unit vector), every node moving at `velocity` [m/s];
    /// straight if the ends are at least L apart.
    pub fn laid(p: &CableParams, a: &Vec2, b: &Vec2, astern: &Vec2, velocity: &Vec2) -> Self {
        let mut st = Self::default();
        let n = p.nodes;
        let chord = b - a;
        let c = chord.norm();
        let along = if c > 1e-9 {
            chord / c
        } else {
            Vec2::new(0.0, 1.0)
        };
        // The side of the chord the arc bulges to.
        let mut side = Vec2::new(-along.y, along.x);
        if side.dot(astern) < 0.0 {
            side = -side;
        }
        // Half-angle φ of the arc: sin φ / φ = c / L (Newton from a cubic estimate).
        let ratio = (c / p.length).min(1.0);
        let mut phi = (6.0 * (1.0 - ratio))
            .sqrt()
            .min(std::f64::consts::PI - 1e-6);
        for _ in 0..40 {
            if phi < 1e-6 {
                break;
            }
            let f = crate::math::sin(phi) / phi - ratio;
            let df = (phi * crate::math::cos(phi) - crate::math::sin(phi)) / (phi * phi);
            if df == 0.0 {
                break;
            }
            phi = (phi - f / df).clamp(1e-7, std::f64::consts::PI - 1e-6);
        }
        let mid = a + chord * 0.5;
        for i in 0..n {
            let s = i as f64 / (n - 1) as f64;
            st.position[i] = if ratio >= 1.0 - 1e-12 || phi < 1e-6 {
                a + chord * s
            } else {
                let r = p.length / (2.0 * phi);
                // Centre on the far side of the chord from the bulge.
                let centre = mid - side * (r * crate::math::cos(phi));
                let ang = -phi + 2.0 * phi * s;
                centre + along * (r * crate::math::sin(ang)) + side * (r * crate::math::cos(ang))
            };
            st.velocity[i] = *velocity;
        }
        st.measure_ends(p);
        st
    }

    /// The cable in its steady tow behind ends moving at constant velocity: laid as in
    /// [`CableState::laid`], then stepped (at [`SETTLE_STEP`]) for [`SETTLE_TIME`] with both ends
    /// moving straight on at their velocities, and moved back so that the ends are at `a`
    /// and `b` again (a uniform translation, under which the cable's forces are
    /// invariant). The start of a tow, without the transient of a cable laid still in
    /// the water.
    pub fn settled(p: &CableParams, a: &CableEnd, b: &CableEnd, astern: &Vec2) -> Self {
        Self::settled_with(p, a, b, astern, SETTLE_STEP)
    }

    /// [`CableState::settled`] with steps of `h` \[s\].
    fn settled_with(p: &CableParams, a: &CableEnd, b: &CableEnd, astern: &Vec2, h: f64) -> Self {
        let mut st = Self::laid(p, &a.position, &b.position, astern, &a.velocity);
        let steps = (SETTLE_TIME / h).ceil() as usize;
        for k in 1..=steps {
            let t = k as f64 * h;
            let at = |e: &CableEnd| CableEnd {
                position: e.position + e.velocity * t,
                velocity: e.velocity,
            };
            st.step(p, &at(a), &at(b), h);
        }
        let t = steps as f64 * h;
        let (shift_a, shift_b) = (a.velocity * t, b.velocity * t);
        // The ends moved by their own displacements; interior nodes by their mean.
        let mean = (shift_a + shift_b) * 0.5;
        for i in 0..p.nodes {
            st.position[i] -= mean;
        }
        st.position[0] = a.position;
        st.position[p.nodes - 1] = b.position;
        st.measure_ends(p);
        st
    }

    /// The node positions in use.
    #[inline]
    pub fn nodes<'a>(&'a self, p: &CableParams) -> &'a [Vec2] {
        &self.position[..p.nodes]
    }

    /// One step of `h` \[s\] with the ends moved to `a` (Odin's tow point) and `b`
    /// (Frigg's): linearly implicit Euler on the interior nodes (module doc) over the
    /// step's set of taut segments, then the end forces and tensions of the new state.
    /// Allocation-free; finite in, finite out unless the tensions leave the sound range
    /// ([`CableState::is_sound`]).
    ///
    /// **The taut set.** The first solve takes the segments taut at the step's start.
    /// A segment slack at the start whose end of step is taut (its length past l, and the
    /// linearised tension pulling) joins the set with the taut force linearised about the
    /// start (`Segment::snapped`), so the step sees its stiffness; a segment in the set
    /// whose linearised end-of-step tension would push leaves it (a rope takes no
    /// compression). The system is solved again with the new set, until the set is
    /// consistent with its own solve or after [`MAX_SET_RESOLVES`] re-solves; the step
    /// keeps the last solve. A step on which no segment changes side — nearly all —
    /// solves once.
    pub fn step(&mut self, p: &CableParams, a: &CableEnd, b: &CableEnd, h: f64) {
        let n = p.nodes;
        let line = Line::of(p);
        let x = &self.position[..n];
        let v = &self.velocity[..n];
        // Each segment's axial part (u, T) at the start (u = 0: slack), for the check.
        let mut own = [(Vec2::zeros(), 0.0); MAX_CABLE_NODES - 1];
        let mut dv = [Vec2::zeros(); MAX_CABLE_NODES];
        let max_tension = solve(&line, x, v, a, b, h, &mut dv, Taken::AtStart(&mut own));
        // The set after the first solve: a segment out of place re-solves.
        let mut out_of_place = false;
        let mut dx_a = a.position - x[0];
        for s in 0..n - 1 {
            let dx_b = displacement(x, v, b, h, &dv, s + 1);
            let motion = (&(dx_b - dx_a), &(dv[s + 1] - dv[s]));
            dx_a = dx_b;
            let taut = own[s].0 != Vec2::zeros();
            out_of_place |= belongs(&line, x, v, s, motion, taut, &own[s], None).0 != taut;
        }
        if out_of_place {
            resolve_set(&line, x, v, (a, b), h, &own, &mut dv);
        }
        #[allow(clippy::needless_range_loop)]
        for i in 1..n - 1 {
            self.velocity[i] += dv[i];
            self.position[i] += self.velocity[i] * h;
        }
        self.position[0] = a.position;
        self.velocity[0] = a.velocity;
        self.position[n - 1] = b.position;
        self.velocity[n - 1] = b.velocity;
        self.measure_ends_with(p, &line);
        // The interior segments' largest tension is that of the step's start (a step
        // late, 0.1 s, for the statistics); the end segments' is the new state's.
        self.max_tension = self.max_tension.max(max_tension);
    }

    /// End forces and end tensions of the current state, and the largest tension as the
    /// larger end tension ([`CableState::step`] adds the interior segments').
    fn measure_ends(&mut self, p: &CableParams) {
        self.measure_ends_with(p, &Line::of(p));
    }

    /// [`CableState::measure_ends`] with the line's coefficients already evaluated (the
    /// step's own).
    fn measure_ends_with(&mut self, p: &CableParams, line: &Line) {
        let n = p.nodes;
        let (x, v) = (&self.position[..n], &self.velocity[..n]);
        let end = |a: usize, b: usize| {
            taut(line, &(x[b] - x[a]), &(v[b] - v[a])).map_or((Vec2::zeros(), 0.0), |t| (t.0, t.3))
        };
        let ((u0, t0), (u1, t1)) = (end(0, 1), end(n - 2, n - 1));
        let (fa, _, _) = line_load(line, 0.5, &(x[1] - x[0]), &v[0]);
        let (fb, _, _) = line_load(line, 0.5, &(x[n - 1] - x[n - 2]), &v[n - 1]);
        // Node 0 is pulled towards node 1; node N−1 towards node N−2.
        self.end_force = [u0 * t0 + fa, -u1 * t1 + fb];
        self.end_tension = [t0, t1];
        self.max_tension = t0.max(t1);
    }

    /// Tension of segment `s` (between nodes s and s + 1) in the current state \[N\].
    pub fn segment_tension(&self, p: &CableParams, s: usize) -> f64 {
        let (x, v) = (&self.position, &self.velocity);
        taut(&Line::of(p), &(x[s + 1] - x[s]), &(v[s + 1] - v[s])).map_or(0.0, |t| t.3)
    }

    /// Whether every node and tension is finite and inside the sound range
    /// ([`SOUND_TENSION`], [`SOUND_NODE_SPEED`]).
    pub fn is_sound(&self, p: &CableParams) -> bool {
        let n = p.nodes;
        self.max_tension.is_finite()
            && self.max_tension < SOUND_TENSION
            && self.position[..n]
                .iter()
                .all(|x| x.x.is_finite() && x.y.is_finite())
            && self.velocity[..n].iter().all(|v| {
                v.x.is_finite()
                    && v.y.is_finite()
                    && v.norm_squared() < SOUND_NODE_SPEED * SOUND_NODE_SPEED
            })
    }

    /// Checks a decoded cable (a saved state's) of `p.nodes` nodes (at most
    /// [`MAX_CABLE_NODES`]): sound ([`CableState::is_sound`]) and its end forces and
    /// tensions finite.
    pub fn validate(&self, p: &CableParams) -> std::result::Result<(), String> {
        if !(2..=MAX_CABLE_NODES).contains(&p.nodes) {
            return Err(format!(
                "{} nodes, expected 2 to {MAX_CABLE_NODES}",
                p.nodes
            ));
        }
        let ends = [
            self.end_force[0].x,
            self.end_force[0].y,
            self.end_force[1].x,
            self.end_force[1].y,
            self.end_tension[0],
            self.end_tension[1],
        ];
        if !self.is_sound(p) || ends.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "a node, force or tension of the {} nodes in use is not finite or beyond \
                 the sound range",
                p.nodes
            ));
        }
        Ok(())
    }

    /// Total length of the polyline \[m\].
    pub fn stretched_length(&self, p: &CableParams) -> f64 {
        self.nodes(p).windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }

    /// Elastic energy ½·(EA/l)·Σ(max(len − l, 0))² \[J\] stored in the segments.
    pub fn elastic_energy(&self, p: &CableParams) -> f64 {
        let l = p.segment_length();
        self.nodes(p)
            .windows(2)
            .map(|w| {
                let e = ((w[1] - w[0]).norm() - l).max(0.0);
                0.5 * p.ea / l * e * e
            })
            .sum()
    }

    /// Kinetic energy of the interior nodes \[J\], added mass included.
    pub fn kinetic_energy(&self, p: &CableParams) -> f64 {
        let n = p.nodes;
        let line = Line::of(p);
        let (x, v) = (&self.position[..n], &self.velocity[..n]);
        (1..n - 1)
            .map(|i| {
                let (m, _, _) = node_load(&line, x, v, i);
                0.5 * v[i].dot(&(m * v[i]))
            })
            .sum()
    }

    /// The cable's span across `direction` (a unit vector: the barycenter's course) \[m\]:
    /// the width it sweeps.
    pub fn swept_width(&self, p: &CableParams, direction: &Vec2) -> f64 {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for x in self.nodes(p) {
            let c = cross(direction, x);
            lo = lo.min(c);
            hi = hi.max(c);
        }
        hi - lo
    }

    /// Distance \[m\] from `q` to the nearest cable segment (the polyline).
    pub fn distance_to(&self, p: &CableParams, q: &Vec2) -> f64 {
        self.nodes(p)
            .windows(2)
            .map(|w| crate::geometry::segment_distance(q, &w[0], &w[1]))
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotate;
    use std::f64::consts::PI;

    fn still(p: &Vec2) -> CableEnd {
        CableEnd {
            position: *p,
            velocity: Vec2::zeros(),
        }
    }

    /// `steps` steps of 0.1 s with both ends moving straight on at `v` from `a0`, `b0`;
    /// every state sound.
    fn tow(p: &CableParams, st: &mut CableState, a0: &Vec2, b0: &Vec2, v: &Vec2, steps: usize) {
        for k in 1..=steps {
            let t = k as f64 * 0.1;
            st.step(p, &moving(&(a0 + v * t), v), &moving(&(b0 + v * t), v), 0.1);
            assert!(st.is_sound(p));
        }
    }

    fn moving(p: &Vec2, v: &Vec2) -> CableEnd {
        CableEnd {
            position: *p,
            velocity: *v,
        }
    }

    /// The settle's long step reaches the steady tow of the env's own step: the fixed
    /// point does not depend on the step (formation 30–60 m apart, 1–5 m/s).
    #[test]
    fn the_coarse_settle_reaches_the_fine_one() {
        let p = CableParams::default();
        for (sep, speed, tol) in [
            (40.0, 5.0, 1e-9),
            (30.0, 5.0, 1e-9),
            (50.0, 3.0, 1e-9),
            (60.0, 1.0, 2e-4),
        ] {
            let v = Vec2::new(speed, 0.0);
            let a = moving(&Vec2::new(0.0, -0.5 * sep), &v);
            let b = moving(&Vec2::new(0.0, 0.5 * sep), &v);
            let astern = Vec2::new(-1.0, 0.0);
            let coarse = CableState::settled(&p, &a, &b, &astern);
            let fine = CableState::settled_with(&p, &a, &b, &astern, 0.1);
            for i in 0..p.nodes {
                let (dx, dv) = (
                    (coarse.position[i] - fine.position[i]).norm(),
                    (coarse.velocity[i] - fine.velocity[i]).norm(),
                );
                assert!(
                    dx < tol && dv < tol,
                    "{sep} m, {speed} m/s, node {i}: {dx:e} m, {dv:e} m/s"
                );
            }
            let rel = (coarse.end_tension[0] - fine.end_tension[0]).abs() / fine.end_tension[0];
            assert!(rel < 1e-5, "{sep} m, {speed} m/s: end tension {rel:e}");
        }
    }

    /// A cable laid straight at exactly its length, at rest, stays: no tension, no motion.
    #[test]
    fn a_straight_cable_at_its_rest_length_stays_at_rest() {
        let p = CableParams::default();
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(0.0, p.length));
        let mut st = CableState::laid(&p, &a, &b, &Vec2::new(-1.0, 0.0), &Vec2::zeros());
        let start = st;
        for _ in 0..200 {
            st.step(&p, &still(&a), &still(&b), 0.1);
        }
        assert!(st.max_tension < 1e-6, "{}", st.max_tension);
        for (x, x0) in st.nodes(&p).iter().zip(start.nodes(&p)) {
            assert!((x - x0).norm() < 1e-12, "{x} vs {x0}");
        }
        assert!((st.stretched_length(&p) - p.length).abs() < 1e-9);
    }

    /// The arc the cable is laid on has the cable's unstretched length.
    #[test]
    fn the_laid_arc_has_the_unstretched_length() {
        let p = CableParams {
            nodes: 64,
            ..CableParams::default()
        };
        let st = CableState::laid(
            &p,
            &Vec2::new(0.0, -20.0),
            &Vec2::new(0.0, 20.0),
            &Vec2::new(-1.0, 0.0),
            &Vec2::zeros(),
        );
        // A chord polyline of a 60 m arc is a little shorter than the arc.
        let len = st.stretched_length(&p);
        assert!(len < p.length && len > 0.99 * p.length, "{len}");
        // It bulges astern (negative x).
        assert!(st.nodes(&p)[32].x < -10.0);
    }

    /// The step commutes with a rigid motion: rotating and translating the start state and
    /// the ends' tracks rotates and translates the result (the internal forces and the
    /// drag depend only on relative geometry and velocities through still water).
    #[test]
    fn a_step_is_invariant_under_rotation_and_translation() {
        let p = CableParams::default();
        let v = Vec2::new(5.0, 0.3);
        let (a, b) = (Vec2::new(0.0, -21.0), Vec2::new(1.0, 19.0));
        let mut s1 = CableState::laid(&p, &a, &b, &Vec2::new(-1.0, 0.0), &v);
        let rot = 1.1;
        let shift = Vec2::new(-300.0, 1234.0);
        let map = |x: &Vec2| rotate(rot, x) + shift;
        let mut s2 = s1;
        for i in 0..p.nodes {
            s2.position[i] = map(&s1.position[i]);
            s2.velocity[i] = rotate(rot, &s1.velocity[i]);
        }
        for k in 0..50 {
            let t = k as f64 * 0.1;
            let wob = Vec2::new(0.0, crate::math::sin(0.3 * t));
            let (ea, eb) = (a + v * t, b + v * t + wob);
            s1.step(&p, &moving(&ea, &v), &moving(&eb, &(v + wob)), 0.1);
            s2.step(
                &p,
                &moving(&map(&ea), &rotate(rot, &v)),
                &moving(&map(&eb), &rotate(rot, &(v + wob))),
                0.1,
            );
        }
        for i in 0..p.nodes {
            assert!(
                (map(&s1.position[i]) - s2.position[i]).norm() < 1e-7,
                "node {i}"
            );
            assert!(
                (rotate(rot, &s1.velocity[i]) - s2.velocity[i]).norm() < 1e-8,
                "node {i}"
            );
        }
        assert!((s1.end_tension[0] - s2.end_tension[0]).abs() < 1e-5 * (1.0 + s1.end_tension[0]));
    }

    /// Without drag and with the ends held, the internal forces (elasticity, internal
    /// damping) never create energy: kinetic + elastic energy does not grow, step by step,
    /// from a stretched, moving start.
    #[test]
    fn internal_forces_never_create_energy() {
        let p = CableParams {
            cdn: 0.0,
            cdt: 0.0,
            body_drag_area: 0.0,
            damping_ratio: 0.0,
            ..CableParams::default()
        };
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(0.0, 1.03 * p.length));
        let mut st = CableState::laid(&p, &a, &b, &Vec2::new(-1.0, 0.0), &Vec2::zeros());
        // A transverse kick on the interior nodes.
        for i in 1..p.nodes - 1 {
            st.velocity[i] = Vec2::new(
                3.0 * crate::math::sin(PI * i as f64 / (p.nodes - 1) as f64),
                0.0,
            );
        }
        let energy = |s: &CableState| s.kinetic_energy(&p) + s.elastic_energy(&p);
        let mut e = energy(&st);
        let e0 = e;
        for _ in 0..500 {
            st.step(&p, &still(&a), &still(&b), 0.1);
            let e1 = energy(&st);
            assert!(e1 <= e * (1.0 + 1e-12) + 1e-9, "{e1} > {e}");
            e = e1;
        }
        assert!(e < e0);
    }

    /// In-line tow (the cable along its own track): at steady state the hulls carry the
    /// whole drag, which is tangential only: ½ρ·π·d·C_dt·V²·L on the line (every node's
    /// share of length adds up to L) plus ½ρ·C_dA·V² on the body, exactly.
    #[test]
    fn the_in_line_tow_carries_the_integrated_tangential_drag() {
        let p = CableParams::default();
        let v = Vec2::new(5.0, 0.0);
        let (a0, b0) = (Vec2::new(0.0, 0.0), Vec2::new(-p.length * 1.001, 0.0));
        let mut st = CableState::laid(&p, &a0, &b0, &Vec2::new(0.0, 1.0), &v);
        tow(&p, &mut st, &a0, &b0, &v, 3000);
        let total = st.end_force[0] + st.end_force[1];
        let line = 0.5 * WATER_DENSITY * PI * p.diameter * p.cdt * 25.0 * p.length;
        let body = 0.5 * WATER_DENSITY * p.body_drag_area * 25.0;
        assert!(
            (total.x + line + body).abs() < 1e-6 * (line + body),
            "{} vs {}",
            total.x,
            -(line + body)
        );
        assert!(total.y.abs() < 1e-9);
        // The front end carries the drag of everything behind it.
        assert!(st.end_tension[0] > st.end_tension[1]);
    }

    /// Broadside tow at the thesis' 5 m/s with the formation's 40 m: steady, the force the
    /// cable puts on the two hulls is the drag of its nodes (momentum balance), and it
    /// is stable at the env's 0.1 s step.
    #[test]
    fn the_broadside_tow_settles_and_balances_its_drag() {
        let p = CableParams::default();
        let v = Vec2::new(5.0, 0.0);
        let (a0, b0) = (Vec2::new(0.0, -20.0), Vec2::new(0.0, 20.0));
        let mut st = CableState::laid(&p, &a0, &b0, &Vec2::new(-1.0, 0.0), &v);
        tow(&p, &mut st, &a0, &b0, &v, 3000);
        let x = st.nodes(&p);
        let line = Line::of(&p);
        let mut drag = Vec2::zeros();
        for i in 0..p.nodes {
            if i == 0 || i == p.nodes - 1 {
                drag += line_load(&line, 0.5, &tangent(x, i), &st.velocity[i]).0;
            } else {
                drag += node_load(&line, x, &st.velocity[..p.nodes], i).1;
            }
        }
        let total = st.end_force[0] + st.end_force[1];
        assert!(
            (total - drag).norm() < 1e-3 * drag.norm(),
            "{total} vs {drag}"
        );
        // Symmetric about the centre line, pulling aft and inwards.
        assert!((st.end_force[0].x - st.end_force[1].x).abs() < 1e-6 * drag.norm());
        assert!(st.end_force[0].y > 0.0 && st.end_force[1].y < 0.0);
        // Every node moves with the hulls.
        assert!(st.velocity[..p.nodes].iter().all(|u| (u - v).norm() < 1e-6));
    }

    /// The largest segment tension [N] over a slack cable pulled taut: laid straight along
    /// y with its ends `0.9·L` apart (every segment slack by a tenth), at rest, the ends
    /// pulled apart at `speed` [m/s] each until the chord is L·(1 + `strain`), then held
    /// for 5 s; steps of `h` \[s\]. Every segment's tension at every step's end.
    fn snap_peak(p: &CableParams, speed: f64, strain: f64, h: f64) -> f64 {
        let (d0, d1) = (0.9 * p.length, p.length * (1.0 + strain));
        let pull = (d1 - d0) / (2.0 * speed);
        let steps = ((pull + 5.0) / h).round() as usize;
        let end = |sign: f64, t: f64, moving: bool| CableEnd {
            position: Vec2::new(0.0, sign * (0.5 * d0 + speed * t.min(pull))),
            velocity: Vec2::new(0.0, if moving { sign * speed } else { 0.0 }),
        };
        let mut st = CableState::laid(
            p,
            &end(-1.0, 0.0, false).position,
            &end(1.0, 0.0, false).position,
            &Vec2::new(-1.0, 0.0),
            &Vec2::zeros(),
        );
        for i in 0..p.nodes {
            st.position[i] = Vec2::new(0.0, -0.5 * d0 + d0 * i as f64 / (p.nodes - 1) as f64);
        }
        let mut peak = 0.0f64;
        for k in 1..=steps {
            let t = k as f64 * h;
            // A row's velocity is the one it arrived with: the pull's until it ends.
            let moving = t < pull + 0.5 * h;
            st.step(p, &end(-1.0, t, moving), &end(1.0, t, moving), h);
            assert!(st.is_sound(p), "step {k}");
            for s in 0..p.nodes - 1 {
                peak = peak.max(st.segment_tension(p, s));
            }
        }
        peak
    }

    /// A slack line snapped taut does not read a tension spike of the scheme's making:
    /// pulled at 1 m/s a side to 0.5 % strain, its largest tension is at most the
    /// quasi-static EA·ε reached plus the impact tension v·√(EA·μ) of a line jerked at
    /// the relative speed v = 2 m/s of its ends (the axial wave's), and it is the same at
    /// the env's 0.1 s step as at 0.01 s within 25 %. Without the taut set the step that
    /// snaps a segment did not see its stiffness, and the next read EA·v·h/l.
    #[test]
    fn a_slack_line_snapped_taut_reads_no_spike() {
        let p = CableParams::default();
        let (speed, strain) = (1.0, 0.005);
        let quasi_static = p.ea * strain;
        let impact = 2.0 * speed * (p.ea * p.mass_per_length).sqrt();
        let coarse = snap_peak(&p, speed, strain, 0.1);
        let fine = snap_peak(&p, speed, strain, 0.01);
        for peak in [coarse, fine] {
            assert!(peak <= quasi_static + impact, "{peak} N");
            assert!(peak >= quasi_static * 0.9, "{peak} N");
        }
        assert!(
            coarse / fine < 1.25 && fine / coarse < 1.25,
            "{coarse} vs {fine}"
        );
    }

    /// Node counts outside 3..=64, non-positive length, EA, diameter and mass, and
    /// negative or non-finite coefficients are refused, naming the field.
    #[test]
    fn bad_cable_parameters_name_the_field() {
        let d = CableParams::default();
        let cases: [(CableParams, &str); 9] = [
            (CableParams { nodes: 2, ..d }, "cable.nodes"),
            (CableParams { nodes: 65, ..d }, "cable.nodes"),
            (CableParams { length: 0.0, ..d }, "cable.length"),
            (CableParams { ea: -1.0, ..d }, "cable.ea"),
            (CableParams { diameter: 0.0, ..d }, "cable.diameter"),
            (
                CableParams {
                    mass_per_length: f64::NAN,
                    ..d
                },
                "cable.mass_per_length",
            ),
            (CableParams { cdn: -0.1, ..d }, "cable.cdn"),
            (
                CableParams {
                    cdt: f64::INFINITY,
                    ..d
                },
                "cable.cdt",
            ),
            (
                CableParams {
                    damping_ratio: -1.0,
                    ..d
                },
                "cable.damping_ratio",
            ),
        ];
        for (p, field) in cases {
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e} should name {field}");
        }
        assert!(d.validate().is_ok());
    }

    /// The hull load of a tow-point force: body-frame components and the lever arm's yaw
    /// moment, checked on a closed-form case.
    #[test]
    fn the_tow_force_enters_the_hull_at_its_lever_arm() {
        let p = CableParams::default();
        // Heading east (π/2), force pulling north: in the body frame that is to port
        // (negative sway); the tow point is astern, so the moment is x_t·F_v > 0.
        let [fu, fv, n] = p.hull_load(crate::math::sin_cos(PI / 2.0), &Vec2::new(100.0, 0.0));
        assert!(fu.abs() < 1e-12 && (fv + 100.0).abs() < 1e-12);
        assert!((n - p.tow_point * fv).abs() < 1e-12 && n > 0.0);
        // The tow point of a hull turning at r moves at r × arm on top of the hull.
        let (pos, vel) = p.tow_point_motion(&Vec2::zeros(), (0.0, 1.0), 5.0, 0.0, 0.1);
        assert!((pos - Vec2::new(p.tow_point, 0.0)).norm() < 1e-12);
        assert!((vel - Vec2::new(5.0, 0.1 * p.tow_point)).norm() < 1e-12);
    }
}
