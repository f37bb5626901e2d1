//! Null-space-based (NSB) behavioural control of the two-vessel formation (thesis 6.1–6.2).
//!
//! Three tasks in descending priority — inter-vessel collision avoidance (6.12)–(6.15),
//! formation (6.16)–(6.22), barycenter path following (6.49) — are composed by (6.9) into
//! one stacked velocity reference `v_d = [v₁; v₂] ∈ R⁴` (NED, [m/s]), which (6.10)–(6.11)
//! turn into a surge and heading reference per vessel for the autopilots.
//!
//! The configuration is `p = [x₁, y₁, x₂, y₂]` \[m\] (NED, vessel 1 = Odin, vessel 2 =
//! Frigg). The desired barycenter velocity `v_b,d` is an *input*: the caller computes it
//! from LOS (6.32)–(6.33) or takes it from the RL action (design spec §7.1, `guidance` level).
//!
//! # Closed-form pseudo-inverses
//! Every Jacobian has full row rank with `J Jᵀ` a multiple of the identity, so the
//! Moore–Penrose pseudo-inverse `J† = Jᵀ(J Jᵀ)⁻¹` needs no numerical inversion:
//! - `J_f = ½[I −I]` (6.21): `J_f J_fᵀ = ½I` (6.22), so `J_f† = 2J_fᵀ = [I; −I]`.
//! - `J_b = ½[I I]` (6.49): `J_b J_bᵀ = ½I`, so `J_b† = 2J_bᵀ = [I; I]`. (6.50) prints
//!   `(J_bᵀJ_b)⁻¹J_bᵀ`, but `J_bᵀJ_b` is a rank-2 4×4 matrix; the right inverse is meant.
//! - `J_o = [eᵀ −eᵀ]` with the unit vector `e = (p₁−p₂)/‖p₁−p₂‖` (6.15): `‖J_o‖² = 2`,
//!   so `J_o† = J_oᵀ/2`.
//!
//! The formation null-space projector `I − J_f†J_f = ½[I I; I I] = J_b†J_b` is exactly the
//! space of common (barycentric) motion, which is why the formation task never disturbs the
//! barycenter (6.50), and the inter-vessel projector removes only the relative motion along
//! `e`, so it never disturbs the barycenter either.
//!
//! # Contract
//! Everything here is allocation-free (nalgebra fixed-size types) and infallible. For
//! parameters that pass [`NsbParams::validate`], positions \[m\] and velocities [m/s] of
//! magnitude up to 1e150 and any finite angles \[rad\], every output is finite — also at
//! the singular configuration `p₁ = p₂`, where the separation direction falls back to the
//! desired formation offset (see [`separation`]).

use crate::math;
use nalgebra::{Matrix2, Matrix2x4, Matrix4, Matrix4x2, RowVector4, SMatrix, Vector4};

use crate::error::{check_positive, check_range, ConfigError, Result};
use crate::geometry::{angle_between, rotate, rotate_into, rotate_into_at, unit, Vec2};

/// Below this inter-vessel distance \[m\] the vessels count as coincident: the direction
/// `(p₁−p₂)/‖p₁−p₂‖` of (6.15) is then dominated by rounding (or underflows to 0/0), so
/// the fallback direction of [`separation`] is used instead.
pub const COINCIDENT_DISTANCE: f64 = 1e-9;

/// Below this NSB speed [m/s] the course `atan2(v_e, v_n)` of (6.10b) is undefined, and
/// [`surge_heading`] keeps the vessel's current course instead.
pub const STANDSTILL_SPEED: f64 = 1e-9;

/// Tuning of the NSB tasks. Immutable; validate once with [`NsbParams::validate`].
/// Defaults are the thesis values (design spec §8).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NsbParams {
    /// Inter-vessel activation distance and desired minimum distance `d_o` \[m\] (6.13):
    /// the collision task is active only while `‖p₁−p₂‖ < d_o` (see `activation`).
    /// Thesis: 20 m.
    pub d_o: f64,
    /// Inter-vessel CLIK gain `Λ_o` [1/s] (6.14), typically 0.05–1. Thesis: 0.1.
    pub lambda_o: f64,
    /// Desired offset `σ_f,d^p` of vessel 1 from the barycenter in the path frame
    /// `[along, cross]` \[m\] (6.17); cross-track is positive to starboard of the path.
    /// Vessel 2 sits at the mirrored offset. Thesis: `[0, 20]` (Odin 20 m to starboard,
    /// Frigg 20 m to port, 40 m apart).
    pub sigma_fd_p: Vec2,
    /// Formation gains `Λ_f^p = diag(along, cross)` [1/s] in the path frame (6.18),
    /// typically 0.005–1. Thesis: `[0.01, 0.1]`.
    pub lambda_f_p: [f64; 2],
    /// Lower bound [m/s] on the surge used in the crab-angle term `atan2(v, u_d)` of
    /// (6.11b), typically 0–1. Not in the thesis (0 reproduces it exactly): when (6.11a)
    /// drives `u_d` to 0 before a reversal, the crab angle would jump to ±90° and flip
    /// sign with the slightest sway, so the heading reference would chatter by 180°.
    /// Default 0.5 m/s, which only matters for turns sharper than about 145° at 5 m/s.
    pub crab_surge_floor: f64,
    /// When the inter-vessel task switches on. Default: the thesis rule.
    pub activation: InterVesselActivation,
}

/// Activation rule of the inter-vessel collision task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InterVesselActivation {
    /// Thesis (6.13): active while `‖p₁−p₂‖ < d_o`. Under perfect tracking the distance
    /// then approaches `d_o` from below only asymptotically (`ḋ = Λ_o(d_o − d)`), and the
    /// projector removes every radial demand of the formation task meanwhile, so a pair
    /// that once came closer than `d_o` stays just inside it, short of its formation
    /// spacing (see the test `thesis_activation_traps_the_pair_inside_d_o`).
    #[default]
    Distance,
    /// Set-based: active while `‖p₁−p₂‖ < d_o` *and* the two lower-priority tasks alone
    /// would separate the vessels slower than `Λ_o(d_o − d)`. Inside the circle the
    /// distance rate is then `max(Λ_o(d_o − d), ḋ_lower)`, at least the thesis rate, the
    /// formation can pull the pair out, and the switch is continuous (at equality both
    /// branches give the same velocity).
    SetBased,
}

impl Default for NsbParams {
    fn default() -> Self {
        Self {
            d_o: 20.0,
            lambda_o: 0.1,
            sigma_fd_p: Vec2::new(0.0, 20.0),
            lambda_f_p: [0.01, 0.1],
            crab_surge_floor: 0.5,
            activation: InterVesselActivation::Distance,
        }
    }
}

impl NsbParams {
    /// Checks every field's range, and that the formation spacing `2‖σ_f,d^p‖` is at least
    /// `d_o`: otherwise the desired formation lies inside the inter-vessel activation
    /// circle, and the higher-priority collision task would forever override it.
    pub fn validate(&self) -> Result<()> {
        check_positive("nsb.d_o", self.d_o, 1e4)?;
        check_positive("nsb.lambda_o", self.lambda_o, 10.0)?;
        check_range("nsb.sigma_fd_p[0]", self.sigma_fd_p.x, -1e4, 1e4)?;
        check_range("nsb.sigma_fd_p[1]", self.sigma_fd_p.y, -1e4, 1e4)?;
        check_positive("nsb.lambda_f_p[0]", self.lambda_f_p[0], 10.0)?;
        check_positive("nsb.lambda_f_p[1]", self.lambda_f_p[1], 10.0)?;
        check_range("nsb.crab_surge_floor", self.crab_surge_floor, 0.0, 10.0)?;
        let spacing = 2.0 * self.sigma_fd_p.norm();
        if spacing < self.d_o {
            return Err(ConfigError::Inconsistent {
                fields: "nsb.sigma_fd_p, nsb.d_o".to_owned(),
                reason: format!(
                    "formation spacing 2‖sigma_fd_p‖ = {spacing} m must be at least d_o = {} m, \
                     else the inter-vessel task permanently overrides the formation",
                    self.d_o
                ),
            });
        }
        Ok(())
    }
}

/// Stacks two planar velocities into the configuration space R⁴: `[a; b]`.
#[inline]
pub fn stack(a: &Vec2, b: &Vec2) -> Vector4<f64> {
    Vector4::new(a.x, a.y, b.x, b.y)
}

/// Splits a configuration-space vector into its vessel-1 and vessel-2 halves.
#[inline]
pub fn split(v: &Vector4<f64>) -> (Vec2, Vec2) {
    (Vec2::new(v[0], v[1]), Vec2::new(v[2], v[3]))
}

/// Barycenter `p_b = ½(p₁ + p₂)` \[m\] (6.24).
#[inline]
pub fn barycenter(p1: &Vec2, p2: &Vec2) -> Vec2 {
    // Halving first keeps the sum finite for inputs near f64::MAX.
    p1 * 0.5 + p2 * 0.5
}

// ---------------------------------------------------------------------------------------
// Inter-vessel collision avoidance (6.12)–(6.15)
// ---------------------------------------------------------------------------------------

/// Inter-vessel distance and the direction its Jacobian uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// Task variable `σ_o = ‖p₁ − p₂‖` \[m\] (6.12).
    pub distance: f64,
    /// Unit vector from vessel 2 to vessel 1, `(p₁−p₂)/‖p₁−p₂‖`; at coincidence the
    /// fallback of [`separation`].
    pub direction: Vec2,
    /// Whether `direction` is the coincidence fallback rather than (6.15).
    pub coincident: bool,
}

/// Task variable (6.12) and the direction `e` of the Jacobian (6.15), `gamma_p` \[rad\]
/// being the path-tangential angle.
///
/// At `‖p₁−p₂‖ < COINCIDENT_DISTANCE` the direction is undefined; it then falls back to
/// where vessel 1 should be relative to vessel 2, `R(γ_p)·σ_f,d^p/‖σ_f,d^p‖` (6.17), so
/// that the collision task separates the pair straight into formation (vessel 1 to its own
/// side) instead of into an arbitrary or NaN direction. If the offset is zero (only
/// possible with unvalidated parameters) the path's starboard normal is used.
pub fn separation(params: &NsbParams, p1: &Vec2, p2: &Vec2, gamma_p: f64) -> Separation {
    let delta = p1 - p2;
    let distance = delta.norm();
    if distance >= COINCIDENT_DISTANCE {
        return Separation {
            distance,
            direction: delta / distance,
            coincident: false,
        };
    }
    let offset = params.sigma_fd_p.norm();
    let direction = if offset > 0.0 {
        rotate(gamma_p, &(params.sigma_fd_p / offset))
    } else {
        unit(gamma_p + std::f64::consts::FRAC_PI_2)
    };
    Separation {
        distance,
        direction,
        coincident: true,
    }
}

/// Inter-vessel Jacobian `J_o = (p₁−p₂)ᵀ/‖p₁−p₂‖ · [I −I]` (1×4), eq. (6.15); `None` at
/// coincidence, where it is undefined (see [`jacobian_o_along`] for the fallback).
pub fn jacobian_o(p1: &Vec2, p2: &Vec2) -> Option<RowVector4<f64>> {
    let delta = p1 - p2;
    let distance = delta.norm();
    (distance >= COINCIDENT_DISTANCE).then(|| jacobian_o_along(&(delta / distance)))
}

/// Inter-vessel Jacobian `J_o = [eᵀ −eᵀ]` (6.15) for a given unit separation direction
/// `e` (from [`separation`], which includes the coincidence fallback).
#[inline]
pub fn jacobian_o_along(e: &Vec2) -> RowVector4<f64> {
    RowVector4::new(e.x, e.y, -e.x, -e.y)
}

/// Pseudo-inverse of a 1×4 Jacobian, `J_o† = J_oᵀ/‖J_o‖²` (= `J_oᵀ/2` for (6.15)).
/// A zero row (never produced here) maps to zero rather than NaN.
#[inline]
pub fn jacobian_o_pinv(j_o: &RowVector4<f64>) -> Vector4<f64> {
    let n2 = j_o.norm_squared();
    if n2 > 0.0 {
        j_o.transpose() / n2
    } else {
        Vector4::zeros()
    }
}

/// Inter-vessel task velocity `v_o = J_o† Λ_o (d_o − σ_o)` [m/s] (6.14) with
/// `σ_o,d = d_o` (6.13); zero when the task is inactive (`σ_o ≥ d_o`).
pub fn inter_vessel_velocity(params: &NsbParams, sep: &Separation) -> Vector4<f64> {
    if sep.distance < params.d_o {
        let j_o = jacobian_o_along(&sep.direction);
        jacobian_o_pinv(&j_o) * (params.lambda_o * (params.d_o - sep.distance))
    } else {
        Vector4::zeros()
    }
}

/// Null-space projector of the inter-vessel task, `I − J_o†J_o` (6.9) while active, the
/// identity while inactive (an inactive task constrains nothing).
pub fn inter_vessel_projector(params: &NsbParams, sep: &Separation) -> Matrix4<f64> {
    if sep.distance < params.d_o {
        let j_o = jacobian_o_along(&sep.direction);
        null_space_projector(&j_o, &jacobian_o_pinv(&j_o))
    } else {
        Matrix4::identity()
    }
}

// ---------------------------------------------------------------------------------------
// Formation (6.16)–(6.22)
// ---------------------------------------------------------------------------------------

/// Formation task variable `σ_f = p₁ − p_b = ½(p₁ − p₂)` \[m\] in NED (6.16).
#[inline]
pub fn formation_task(p1: &Vec2, p2: &Vec2) -> Vec2 {
    p1 * 0.5 - p2 * 0.5
}

/// Formation error in the path frame `σ̃_f^p = σ_f,d^p − R(γ_p)ᵀσ_f` \[m\],
/// `[along, cross]`, eqs. (6.17), (6.20); `gamma_p` \[rad\] is the path-tangential angle.
/// This is the metric and observation "formation error (along/cross)".
#[inline]
pub fn formation_error_p(params: &NsbParams, p1: &Vec2, p2: &Vec2, gamma_p: f64) -> Vec2 {
    params.sigma_fd_p - rotate_into(gamma_p, &formation_task(p1, p2))
}

/// Formation Jacobian `J_f = ½[I −I]` (2×4), eq. (6.21).
pub fn jacobian_f() -> Matrix2x4<f64> {
    Matrix2x4::new(0.5, 0.0, -0.5, 0.0, 0.0, 0.5, 0.0, -0.5)
}

/// Formation pseudo-inverse `J_f† = 2J_fᵀ = [I; −I]` (4×2), from (6.22).
pub fn jacobian_f_pinv() -> Matrix4x2<f64> {
    Matrix4x2::new(1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0)
}

/// Rotated formation gain `Λ_f = R(γ_p)Λ_f^p` [1/s] (6.18): maps a path-frame error to a
/// NED velocity, so along- and cross-track errors are penalised by their own gains.
pub fn formation_gain(params: &NsbParams, gamma_p: f64) -> Matrix2<f64> {
    formation_gain_at(params, math::sin_cos(gamma_p))
}

/// [`formation_gain`] with the sine and cosine of γ_p already evaluated.
#[inline]
fn formation_gain_at(params: &NsbParams, sin_cos: (f64, f64)) -> Matrix2<f64> {
    let (s, c) = sin_cos;
    let [la, lc] = params.lambda_f_p;
    Matrix2::new(c * la, -s * lc, s * la, c * lc)
}

/// Formation task velocity `v_f = J_f† R(γ_p)Λ_f^p σ̃_f^p` [m/s] (6.19), with
/// `σ̇_f,d = 0` since the desired offset is constant in the path frame.
pub fn formation_velocity(params: &NsbParams, p1: &Vec2, p2: &Vec2, gamma_p: f64) -> Vector4<f64> {
    // One sin_cos of γ_p for the error (6.17) and the gain (6.18).
    let sc = math::sin_cos(gamma_p);
    let err = params.sigma_fd_p - rotate_into_at(sc, &formation_task(p1, p2));
    jacobian_f_pinv() * (formation_gain_at(params, sc) * err)
}

// ---------------------------------------------------------------------------------------
// Barycenter path following (6.49)
// ---------------------------------------------------------------------------------------

/// Barycenter Jacobian `J_b = ½[I I]` (2×4), eq. (6.49).
pub fn jacobian_b() -> Matrix2x4<f64> {
    Matrix2x4::new(0.5, 0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 0.5)
}

/// Barycenter pseudo-inverse `J_b† = 2J_bᵀ = [I; I]` (4×2); see the module doc for why
/// this, and not the `(J_bᵀJ_b)⁻¹J_bᵀ` printed in (6.50).
pub fn jacobian_b_pinv() -> Matrix4x2<f64> {
    Matrix4x2::new(1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0)
}

/// Barycenter task velocity `v_b = J_b† v_b,d` [m/s], eq. (6.3) applied to (6.49). No
/// CLIK term: `v_b,d` [m/s, NED] already closes the path errors (LOS (6.32)–(6.33), or
/// the RL action).
#[inline]
pub fn barycenter_velocity(v_bd: &Vec2) -> Vector4<f64> {
    stack(v_bd, v_bd)
}

// ---------------------------------------------------------------------------------------
// Composition (6.9)
// ---------------------------------------------------------------------------------------

/// Null-space projector `I − J†J` of an M×4 task Jacobian (6.9).
#[inline]
pub fn null_space_projector<const M: usize>(
    j: &SMatrix<f64, M, 4>,
    j_pinv: &SMatrix<f64, 4, M>,
) -> Matrix4<f64> {
    Matrix4::identity() - j_pinv * j
}

/// Three-task composition `v_d = v₁ + N₁[v₂ + N₂v₃]` (6.9), `N_i = I − J_i†J_i`.
#[inline]
pub fn compose(
    v1: &Vector4<f64>,
    n1: &Matrix4<f64>,
    v2: &Vector4<f64>,
    n2: &Matrix4<f64>,
    v3: &Vector4<f64>,
) -> Vector4<f64> {
    v1 + n1 * (v2 + n2 * v3)
}

/// Velocity references of the two vessels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NsbOutput {
    /// NSB velocity reference of vessel 1 (Odin) [m/s], NED.
    pub v1: Vec2,
    /// NSB velocity reference of vessel 2 (Frigg) [m/s], NED.
    pub v2: Vec2,
    /// Whether the inter-vessel collision task was active (see [`inter_vessel_active`]).
    pub collision_task_active: bool,
}

/// NSB velocity references of the formation, eq. (6.9) with the tasks in the thesis'
/// priority order: inter-vessel (6.14), formation (6.19), barycenter (6.49).
///
/// `p1`, `p2`: vessel positions \[m\], NED; `gamma_p`: path-tangential angle \[rad\] at the
/// current path parameter; `v_bd`: desired barycenter velocity [m/s], NED.
///
/// While the collision task is inactive its velocity is zero and its projector the
/// identity, so the result is the two-task formation/barycenter composition.
pub fn nsb_velocities(
    params: &NsbParams,
    p1: &Vec2,
    p2: &Vec2,
    gamma_p: f64,
    v_bd: &Vec2,
) -> NsbOutput {
    let sep = separation(params, p1, p2, gamma_p);
    let v_f = formation_velocity(params, p1, p2, gamma_p);
    let n_f = null_space_projector(&jacobian_f(), &jacobian_f_pinv());
    let v_b = barycenter_velocity(v_bd);
    let lower = v_f + n_f * v_b;
    let active = inter_vessel_active(params, &sep, &lower);
    let v = if active {
        let v_o = inter_vessel_velocity(params, &sep);
        let n_o = inter_vessel_projector(params, &sep);
        compose(&v_o, &n_o, &v_f, &n_f, &v_b)
    } else {
        lower
    };
    let (v1, v2) = split(&v);
    NsbOutput {
        v1,
        v2,
        collision_task_active: active,
    }
}

/// Whether the inter-vessel task takes part in (6.9), by [`NsbParams::activation`];
/// `lower` is the stacked velocity [m/s] of the formation and barycenter tasks alone.
pub fn inter_vessel_active(params: &NsbParams, sep: &Separation, lower: &Vector4<f64>) -> bool {
    if sep.distance >= params.d_o {
        return false;
    }
    match params.activation {
        InterVesselActivation::Distance => true,
        InterVesselActivation::SetBased => {
            let lower_rate = (jacobian_o_along(&sep.direction) * lower)[0];
            lower_rate < params.lambda_o * (params.d_o - sep.distance)
        }
    }
}

/// NSB velocity reference of a single vessel [m/s], NED: with one vessel the barycenter
/// is the vessel (`J_b = I`), there is no formation or inter-vessel task, and (6.9)
/// reduces to `v_d = v_b,d`.
#[inline]
pub fn nsb_velocity_single(v_bd: &Vec2) -> Vec2 {
    *v_bd
}

// ---------------------------------------------------------------------------------------
// Surge and heading references (6.10)–(6.11)
// ---------------------------------------------------------------------------------------

/// Autopilot references of one vessel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurgeHeading {
    /// Desired surge `u_d` [m/s], in `[0, U_NSB]`.
    pub surge: f64,
    /// Desired heading `ψ_d` \[rad\], wrapped to (−π, π].
    pub heading: f64,
}

/// Surge and heading references from an NSB velocity, eqs. (6.10)–(6.11).
///
/// `v_nsb`: NSB velocity of the vessel [m/s], NED; `velocity`: its current velocity over ground [m/s], whose direction is its course χ_i
/// (if the vessel itself stands still, cos(χ_NSB − χ_i) is taken as 1); `sway`: its
/// current sway velocity `v_i` [m/s].
///
/// - (6.10): `U = ‖v_nsb‖`, `χ_NSB = atan2(v_e, v_n)` (erratum E2); at standstill
///   (`U < STANDSTILL_SPEED`) the course is undefined and the current course is kept, so
///   a stop demand does not swing the heading reference to north.
/// - (6.11a): `u_d = U(1 + cos(χ_NSB − χ_i))/2`, the cosine taken from the two velocity
///   vectors (a normalised dot product, no angle to wrap): full speed straight ahead,
///   zero before a reversal, so the vessel slows down ahead of large turns.
/// - (6.11b): `ψ_d = χ_NSB − atan2(v_i, max(u_d, crab_surge_floor))`: the crab angle that
///   makes the velocity `R(ψ_d)[u_d, v_i]` point along `χ_NSB`, computed as the angle from
///   `[u_d, v_i]` to the NSB velocity (one `atan2`). `atan2` keeps it finite at
///   `u_d = 0`; the floor keeps it from flipping by 180° there (see
///   [`NsbParams::crab_surge_floor`]).
pub fn surge_heading(params: &NsbParams, v_nsb: &Vec2, velocity: &Vec2, sway: f64) -> SurgeHeading {
    let speed = v_nsb.norm();
    let own = velocity.norm();
    // The direction of χ_NSB (north if the vessel is at rest too, as atan2(0, 0) = 0).
    let course = if speed >= STANDSTILL_SPEED {
        *v_nsb
    } else if own > 0.0 {
        *velocity
    } else {
        Vec2::new(1.0, 0.0)
    };
    // cos(χ_NSB − χ_i) from the two velocity vectors: no angle needed, and no wrap (erratum E7).
    let cos_diff = if speed >= STANDSTILL_SPEED && own >= STANDSTILL_SPEED {
        (v_nsb.dot(velocity) / (speed * own)).clamp(-1.0, 1.0)
    } else {
        1.0
    };
    let surge = speed * 0.5 * (1.0 + cos_diff);
    // ψ_d = χ_NSB − atan2(v_i, u) is the angle from the body velocity [u, v_i] to the
    // course direction: one atan2, already wrapped (erratum E7).
    let body = Vec2::new(surge.max(params.crab_surge_floor), sway);
    SurgeHeading {
        surge,
        heading: angle_between(&body, &course),
    }
}

// ---------------------------------------------------------------------------------------
// The command chain: barycenter velocity → autopilot references
// ---------------------------------------------------------------------------------------

/// What the command chain reads of one vessel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesselMotion {
    /// Position \[m\], NED.
    pub position: Vec2,
    /// Velocity over ground [m/s], NED.
    pub velocity: Vec2,
    /// Sway velocity v [m/s] (body frame).
    pub sway: f64,
}

/// The one chain from a desired barycenter velocity to the autopilot references of the
/// formation, shared by the episode (guidance-level actions) and the reference policy
/// (which encodes the result as vessel- or actuator-level actions): the NSB (6.9) with
/// the formation held in the frame of angle `gamma_f` \[rad\] for two vessels
/// ([`nsb_velocities`]), `v = v_b,d` for one ([`nsb_velocity_single`]), then (6.10)–(6.11)
/// per vessel ([`surge_heading`]).
///
/// `vessels`: one or two vessels (more are ignored); `v_bd`: desired barycenter velocity
/// [m/s], NED. Entry `i` of the result belongs to vessel `i`; an entry without a vessel is
/// zero. Allocates nothing.
#[inline]
pub fn formation_commands(
    params: &NsbParams,
    vessels: &[VesselMotion],
    gamma_f: f64,
    v_bd: &Vec2,
) -> [SurgeHeading; 2] {
    let mut v = [nsb_velocity_single(v_bd); 2];
    if let [a, b, ..] = vessels {
        let out = nsb_velocities(params, &a.position, &b.position, gamma_f, v_bd);
        v = [out.v1, out.v2];
    }
    let mut refs = [SurgeHeading {
        surge: 0.0,
        heading: 0.0,
    }; 2];
    for ((r, vessel), v_nsb) in refs.iter_mut().zip(vessels).zip(&v) {
        *r = surge_heading(params, v_nsb, &vessel.velocity, vessel.sway);
    }
    refs
}

#[cfg(test)]
mod tests {
    //! Contracts: every task Jacobian has a right inverse and orthogonal projectors; the
    //! composition (6.9) gives the closed-form error dynamics (6.7) under perfect tracking
    //! (exponential formation decay with the path-frame gains, inter-vessel distance rate
    //! `Λ_o(d_o − d)`, barycenter exactly at `v_b,d`); no finite input yields NaN or inf.

    use super::*;
    use crate::geometry::{angle_of, wrap_angle};
    use crate::EpisodeRng;
    use rand::Rng;
    use std::f64::consts::PI;

    /// A vector with both components uniform in [−r, r).
    fn random_vec(rng: &mut EpisodeRng, r: f64) -> Vec2 {
        Vec2::new(rng.random_range(-r..r), rng.random_range(-r..r))
    }

    /// A value of random sign and log-uniform magnitude in [1e-300, 1e150], or 0.
    fn wild(rng: &mut EpisodeRng) -> f64 {
        if rng.random_bool(0.05) {
            return 0.0;
        }
        let sign = if rng.random_bool(0.5) { -1.0 } else { 1.0 };
        sign * math::powf(10f64, rng.random_range(-300.0..150.0))
    }

    fn assert_mat_eq<const R: usize, const C: usize>(
        a: &SMatrix<f64, R, C>,
        b: &SMatrix<f64, R, C>,
        tol: f64,
        what: &str,
    ) {
        let err = (a - b).abs().max();
        assert!(err <= tol, "{what}: max error {err} > {tol}\n{a}\n{b}");
    }

    /// Random configuration with the vessels between 1 m and 80 m apart.
    fn random_config(rng: &mut EpisodeRng) -> (Vec2, Vec2, f64, Vec2) {
        let p1 = random_vec(rng, 1000.0);
        let dir = unit(rng.random_range(-PI..PI));
        let p2 = p1 - dir * rng.random_range(1.0..80.0);
        (p1, p2, rng.random_range(-PI..PI), random_vec(rng, 6.0))
    }

    #[test]
    fn formation_and_barycenter_tasks_are_orthogonal() {
        // (6.50), exactly: the entries are dyadic, so no rounding is involved.
        assert_eq!(jacobian_f() * jacobian_b_pinv(), Matrix2::zeros());
        assert_eq!(jacobian_b() * jacobian_f_pinv(), Matrix2::zeros());
        // The formation null space is precisely the barycentric motion.
        let n_f = null_space_projector(&jacobian_f(), &jacobian_f_pinv());
        assert_eq!(n_f, jacobian_b_pinv() * jacobian_b());
    }

    #[test]
    fn closed_form_pseudo_inverses_are_right_inverses_and_moore_penrose() {
        assert_eq!(jacobian_f() * jacobian_f_pinv(), Matrix2::identity());
        assert_eq!(jacobian_b() * jacobian_b_pinv(), Matrix2::identity());
        // J† = Jᵀ(JJᵀ)⁻¹ computed numerically agrees with the closed forms.
        let jf = jacobian_f();
        let num = jf.transpose() * (jf * jf.transpose()).try_inverse().unwrap();
        assert_mat_eq(&num, &jacobian_f_pinv(), 1e-15, "J_f†");
        let jb = jacobian_b();
        let num = jb.transpose() * (jb * jb.transpose()).try_inverse().unwrap();
        assert_mat_eq(&num, &jacobian_b_pinv(), 1e-15, "J_b†");

        let mut rng = crate::episode_rng(1, 0, 0);
        for _ in 0..1000 {
            let (p1, p2, _, _) = random_config(&mut rng);
            let j_o = jacobian_o(&p1, &p2).unwrap();
            assert!((j_o.norm_squared() - 2.0).abs() < 1e-14);
            let j_pinv = jacobian_o_pinv(&j_o);
            assert!(((j_o * j_pinv)[0] - 1.0).abs() < 1e-14);
            assert_mat_eq(&j_pinv, &(j_o.transpose() / 2.0), 1e-15, "J_o† = J_oᵀ/2");
        }
    }

    #[test]
    fn null_space_projectors_are_idempotent_symmetric_and_annihilate_their_task() {
        let check = |n: &Matrix4<f64>, what: &str| {
            assert_mat_eq(&(n * n), n, 1e-14, what);
            assert_mat_eq(&n.transpose(), n, 1e-15, what);
        };
        let n_f = null_space_projector(&jacobian_f(), &jacobian_f_pinv());
        let n_b = null_space_projector(&jacobian_b(), &jacobian_b_pinv());
        check(&n_f, "N_f");
        check(&n_b, "N_b");
        assert_eq!(jacobian_f() * n_f, Matrix2x4::zeros());
        assert_eq!(jacobian_b() * n_b, Matrix2x4::zeros());

        let params = NsbParams::default();
        let mut rng = crate::episode_rng(2, 0, 0);
        for _ in 0..1000 {
            let (p1, p2, gamma, _) = random_config(&mut rng);
            let j_o = jacobian_o(&p1, &p2).unwrap();
            let n_o = null_space_projector(&j_o, &jacobian_o_pinv(&j_o));
            check(&n_o, "N_o");
            assert!((j_o * n_o).abs().max() < 1e-15, "J_o(I − J_o†J_o) = 0");
            // The operational projector agrees with the definition while active.
            let sep = separation(&params, &p1, &p2, gamma);
            if sep.distance < params.d_o {
                assert_mat_eq(&inter_vessel_projector(&params, &sep), &n_o, 1e-15, "N_o");
            } else {
                assert_eq!(inter_vessel_projector(&params, &sep), Matrix4::identity());
            }
        }
    }

    #[test]
    fn composition_matches_hand_derived_closed_form() {
        // Expanding (6.9) with the closed-form projectors:
        // v₁ = v_b,d + w_⊥ + ½Λ_o(d_o − d)e, v₂ = v_b,d − w_⊥ − ½Λ_o(d_o − d)e, where
        // w = R(γ)Λ_f^p σ̃_f^p and w_⊥ drops its component along e while active.
        let params = NsbParams::default();
        let mut rng = crate::episode_rng(3, 0, 0);
        let mut active = 0;
        for _ in 0..2000 {
            let (p1, p2, gamma, v_bd) = random_config(&mut rng);
            let out = nsb_velocities(&params, &p1, &p2, gamma, &v_bd);
            let d = (p1 - p2).norm();
            let e = (p1 - p2) / d;
            let err_p = formation_error_p(&params, &p1, &p2, gamma);
            let w_p = Vec2::new(
                params.lambda_f_p[0] * err_p.x,
                params.lambda_f_p[1] * err_p.y,
            );
            let w = rotate(gamma, &w_p);
            let (w, push) = if d < params.d_o {
                active += 1;
                (
                    w - e * e.dot(&w),
                    e * (0.5 * params.lambda_o * (params.d_o - d)),
                )
            } else {
                (w, Vec2::zeros())
            };
            assert_eq!(out.collision_task_active, d < params.d_o);
            assert!((out.v1 - (v_bd + w + push)).norm() < 1e-12, "v1");
            assert!((out.v2 - (v_bd - w - push)).norm() < 1e-12, "v2");
        }
        assert!(
            active > 200 && active < 1800,
            "both regimes sampled: {active}"
        );
    }

    /// Euler integration of `p_i' = v_i,d` (perfect tracking) from vessel 1 at the
    /// path-frame offset `sigma0_p` of the barycenter origin; returns the formation errors
    /// every step and the final barycenter.
    fn simulate(
        params: &NsbParams,
        gamma: f64,
        v_bd: &Vec2,
        sigma0_p: &Vec2,
        dt: f64,
        steps: usize,
        mut each: impl FnMut(usize, &Vec2, &Vec2, &NsbOutput),
    ) {
        let s0 = rotate(gamma, sigma0_p);
        let (mut p1, mut p2) = (s0, -s0);
        for n in 0..steps {
            let out = nsb_velocities(params, &p1, &p2, gamma, v_bd);
            each(n, &p1, &p2, &out);
            p1 += out.v1 * dt;
            p2 += out.v2 * dt;
        }
    }

    #[test]
    fn formation_error_decays_exponentially_with_path_frame_gains() {
        let params = NsbParams::default();
        let [la, lc] = params.lambda_f_p;
        let gamma = 0.7; // off-axis, so the rotations (6.18)–(6.20) matter
        let v_bd = unit(gamma) * 5.0;
        let (dt, steps) = (0.01, 30_000); // 300 s
                                          // Vessel 1 10 m ahead and 8 m inside its slot: 31 m apart, above d_o throughout.
        let sigma0_p = Vec2::new(10.0, 12.0);
        let e0 = params.sigma_fd_p - sigma0_p;
        let mut checked = 0;
        simulate(
            &params,
            gamma,
            &v_bd,
            &sigma0_p,
            dt,
            steps,
            |n, p1, p2, out| {
                assert!(!out.collision_task_active);
                let t = n as f64 * dt;
                let e = formation_error_p(&params, p1, p2, gamma);
                // Exactly the Euler solution of (6.7) per path-frame axis ...
                let discrete = Vec2::new(
                    e0.x * (1.0 - la * dt).powi(n as i32),
                    e0.y * (1.0 - lc * dt).powi(n as i32),
                );
                assert!(
                    (e - discrete).norm() < 1e-9 * (1.0 + e0.norm()),
                    "t={t}: {e} vs {discrete}"
                );
                // ... hence the continuous exp(−λt) within a few per cent, while the error is
                // still far above rounding.
                if n % 1000 == 0 && n > 0 {
                    let along = e0.x * math::exp(-la * t);
                    assert!(
                        (e.x / along - 1.0).abs() < 0.02,
                        "along at t={t}: {} vs {along}",
                        e.x
                    );
                    if t <= 100.0 {
                        let cross = e0.y * math::exp(-lc * t);
                        assert!(
                            (e.y / cross - 1.0).abs() < 0.02,
                            "cross at t={t}: {} vs {cross}",
                            e.y
                        );
                    }
                    checked += 1;
                }
                // The formation task does not disturb the barycenter (6.50).
                let vb = (out.v1 + out.v2) * 0.5;
                assert!((vb - v_bd).norm() < 1e-14, "barycenter velocity {vb}");
                let pb = barycenter(p1, p2);
                assert!((pb - v_bd * t).norm() < 1e-9, "barycenter {pb} at t={t}");
            },
        );
        assert_eq!(checked, 29);
    }

    #[test]
    fn inter_vessel_distance_rate_is_lambda_o_times_error_while_active() {
        // (6.14) with (6.7): d' = J_o v_d = Λ_o(d_o − d) whatever the lower tasks ask.
        let params = NsbParams::default();
        let mut rng = crate::episode_rng(4, 0, 0);
        for _ in 0..2000 {
            let p1 = random_vec(&mut rng, 1000.0);
            let d = rng.random_range(1e-6..params.d_o * 0.999_999);
            let p2 = p1 - unit(rng.random_range(-PI..PI)) * d;
            let (gamma, v_bd) = (rng.random_range(-PI..PI), random_vec(&mut rng, 6.0));
            let out = nsb_velocities(&params, &p1, &p2, gamma, &v_bd);
            assert!(out.collision_task_active);
            let sep = separation(&params, &p1, &p2, gamma);
            let rate = sep.direction.dot(&(out.v1 - out.v2));
            let want = params.lambda_o * (params.d_o - sep.distance);
            assert!((rate - want).abs() < 1e-9, "d={d}: rate {rate} vs {want}");
            // The collision task does not disturb the barycenter either.
            assert!(((out.v1 + out.v2) * 0.5 - v_bd).norm() < 1e-12);
        }
    }

    #[test]
    fn inter_vessel_task_is_inactive_from_d_o_on() {
        // Inactive means: output identical to the two-task composition v_f + N_f v_b.
        let params = NsbParams::default();
        let two_task = |p1: &Vec2, p2: &Vec2, gamma: f64, v_bd: &Vec2| {
            let n_f = null_space_projector(&jacobian_f(), &jacobian_f_pinv());
            let v = formation_velocity(&params, p1, p2, gamma) + n_f * barycenter_velocity(v_bd);
            split(&v)
        };
        // Exactly at d = d_o (axis-aligned, so the distance is exact).
        let (p1, p2) = (Vec2::new(params.d_o, 0.0), Vec2::zeros());
        let v_bd = Vec2::new(5.0, -1.0);
        let out = nsb_velocities(&params, &p1, &p2, 0.3, &v_bd);
        assert!(!out.collision_task_active);
        assert_eq!((out.v1, out.v2), two_task(&p1, &p2, 0.3, &v_bd));
        let mut rng = crate::episode_rng(5, 0, 0);
        for _ in 0..2000 {
            let p1 = random_vec(&mut rng, 1000.0);
            let p2 = p1
                - unit(rng.random_range(-PI..PI)) * rng.random_range(params.d_o * 1.000_001..500.0);
            let (gamma, v_bd) = (rng.random_range(-PI..PI), random_vec(&mut rng, 6.0));
            let out = nsb_velocities(&params, &p1, &p2, gamma, &v_bd);
            assert!(!out.collision_task_active);
            let (v1, v2) = two_task(&p1, &p2, gamma, &v_bd);
            assert!((out.v1 - v1).norm() < 1e-13 && (out.v2 - v2).norm() < 1e-13);
        }
        // Just inside, the task switches on.
        let p1 = Vec2::new(params.d_o * (1.0 - 1e-12), 0.0);
        assert!(nsb_velocities(&params, &p1, &p2, 0.3, &v_bd).collision_task_active);
    }

    #[test]
    fn coincident_vessels_separate_along_the_desired_formation_offset() {
        let params = NsbParams::default();
        let gamma = 1.1;
        let v_bd = unit(gamma) * 5.0;
        for gap in [0.0, 1e-300, 1e-12] {
            let p1 = Vec2::new(100.0, -40.0);
            let p2 = p1 - Vec2::new(gap, 0.0);
            let out = nsb_velocities(&params, &p1, &p2, gamma, &v_bd);
            assert!(out.collision_task_active);
            assert!(out.v1.iter().chain(out.v2.iter()).all(|x| x.is_finite()));
            // Vessel 1 heads for its own (starboard) slot, at the full rate Λ_o d_o.
            let rel = out.v1 - out.v2;
            let slot = rotate(gamma, &params.sigma_fd_p).normalize();
            assert!(
                (rel - slot * (params.lambda_o * params.d_o)).norm() < 1e-9,
                "{rel}"
            );
            assert!(((out.v1 + out.v2) * 0.5 - v_bd).norm() < 1e-12);
            assert!(separation(&params, &p1, &p2, gamma).coincident);
        }
        assert!(jacobian_o(&Vec2::zeros(), &Vec2::zeros()).is_none());
        // Without an offset (unvalidated params) the path's starboard normal is used.
        let zero = NsbParams {
            sigma_fd_p: Vec2::zeros(),
            ..params
        };
        let sep = separation(&zero, &Vec2::zeros(), &Vec2::zeros(), 0.0);
        assert!((sep.direction - Vec2::new(0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn random_finite_inputs_never_give_nan_or_inf() {
        let params = NsbParams::default();
        let mut rng = crate::episode_rng(6, 0, 0);
        let finite = |v: &Vec2| v.x.is_finite() && v.y.is_finite();
        for case in 0..10_000 {
            let p1 = Vec2::new(wild(&mut rng), wild(&mut rng));
            let p2 = match case % 4 {
                0 => p1,
                1 => p1 + Vec2::new(wild(&mut rng), wild(&mut rng)) * 1e-200,
                _ => Vec2::new(wild(&mut rng), wild(&mut rng)),
            };
            let gamma = wild(&mut rng);
            let v_bd = Vec2::new(wild(&mut rng), wild(&mut rng));
            let out = nsb_velocities(&params, &p1, &p2, gamma, &v_bd);
            assert!(
                finite(&out.v1) && finite(&out.v2),
                "case {case}: {p1} {p2} {gamma} {v_bd}"
            );
            assert!(finite(&formation_error_p(&params, &p1, &p2, gamma)));
            for v in [out.v1, out.v2, nsb_velocity_single(&v_bd)] {
                let course = wild(&mut rng);
                let sh = surge_heading(&params, &v, &unit(course), wild(&mut rng));
                assert!(
                    sh.surge.is_finite() && sh.heading.is_finite(),
                    "case {case}: {sh:?}"
                );
                assert!(sh.surge >= 0.0);
                // wrap_angle is exact only while the angle itself is resolved to well
                // below π, which is all a physical course needs.
                if course.abs() < 1e6 {
                    assert!(sh.heading.abs() <= PI, "case {case}: {sh:?}");
                }
            }
        }
    }

    #[test]
    fn surge_heading_straight_ahead_turn_and_reversal() {
        let params = NsbParams::default();
        for chi in [-3.0, -1.0, 0.0, 0.4, 2.5, PI] {
            let v = unit(chi) * 5.0;
            // (6.11) straight ahead without sway: full speed along the NSB course.
            let sh = surge_heading(&params, &v, &unit(chi), 0.0);
            assert!((sh.surge - 5.0).abs() < 1e-12);
            assert!(wrap_angle(sh.heading - chi).abs() < 1e-12);
            // A 90° turn: half speed.
            let sh = surge_heading(&params, &v, &unit(chi + PI / 2.0), 0.0);
            assert!((sh.surge - 2.5).abs() < 1e-12);
            // A 180° reversal: stop, with a finite heading (floored crab angle).
            let sh = surge_heading(&params, &v, &unit(chi + PI), 0.3);
            assert!(sh.surge.abs() < 1e-12, "{sh:?}");
            let crab = math::atan2(0.3f64, params.crab_surge_floor);
            assert!(wrap_angle(sh.heading - (chi - crab)).abs() < 1e-12);
            // The thesis' unguarded form (floor 0) is finite too: ±90° crab.
            let thesis = NsbParams {
                crab_surge_floor: 0.0,
                ..params
            };
            let sh = surge_heading(&thesis, &v, &unit(chi + PI), 0.3);
            assert!(sh.heading.is_finite() && sh.surge.abs() < 1e-12);
        }
        // Standstill keeps the current course instead of swinging to north.
        let sh = surge_heading(&params, &Vec2::zeros(), &unit(1.2), 0.0);
        assert_eq!(
            sh,
            SurgeHeading {
                surge: 0.0,
                heading: 1.2
            }
        );
    }

    #[test]
    fn crab_angle_points_the_velocity_along_the_nsb_course() {
        // (6.11b): with u = u_d and the current sway, R(ψ_d)[u_d, v] has course χ_NSB.
        let params = NsbParams::default();
        let mut rng = crate::episode_rng(7, 0, 0);
        for _ in 0..1000 {
            let v = unit(rng.random_range(-PI..PI)) * rng.random_range(1.0..6.0);
            let course = angle_of(&v) + rng.random_range(-1.5..1.5);
            let sway = rng.random_range(-0.8..0.8);
            let sh = surge_heading(&params, &v, &unit(course), sway);
            assert!(sh.surge >= params.crab_surge_floor);
            let vel = rotate(sh.heading, &Vec2::new(sh.surge, sway));
            assert!(wrap_angle(angle_of(&vel) - angle_of(&v)).abs() < 1e-12);
        }
    }

    #[test]
    fn single_vessel_follows_the_barycenter_reference() {
        let v_bd = Vec2::new(3.0, -4.0);
        assert_eq!(nsb_velocity_single(&v_bd), v_bd);
    }

    #[test]
    fn validate_accepts_thesis_defaults_and_rejects_bad_values() {
        assert_eq!(NsbParams::default().validate(), Ok(()));
        let p = NsbParams::default();
        let bad = [
            NsbParams { d_o: 0.0, ..p },
            NsbParams {
                lambda_o: f64::NAN,
                ..p
            },
            NsbParams {
                lambda_f_p: [0.01, -0.1],
                ..p
            },
            NsbParams {
                sigma_fd_p: Vec2::new(0.0, f64::INFINITY),
                ..p
            },
            NsbParams {
                crab_surge_floor: -0.1,
                ..p
            },
        ];
        for b in bad {
            assert!(b.validate().is_err(), "{b:?}");
        }
        // A formation inside the activation circle would be overridden forever.
        let inside = NsbParams {
            sigma_fd_p: Vec2::new(0.0, 9.0),
            ..p
        };
        assert!(matches!(
            inside.validate(),
            Err(ConfigError::Inconsistent { .. })
        ));
        assert_eq!(
            NsbParams {
                sigma_fd_p: Vec2::new(0.0, 10.0),
                ..p
            }
            .validate(),
            Ok(())
        );
    }

    /// Distance and formation error after `secs` of perfect tracking from vessel 1 at
    /// 2.5 m ahead of the barycenter (5 m apart, inside d_o), straight path north.
    fn escape_run(params: &NsbParams, secs: f64) -> (f64, Vec2, bool) {
        let (dt, v_bd) = (0.1, Vec2::new(5.0, 0.0));
        let mut last = (0.0, Vec2::zeros(), true);
        let steps = (secs / dt) as usize;
        simulate(
            params,
            0.0,
            &v_bd,
            &Vec2::new(2.5, 0.0),
            dt,
            steps,
            |_, p1, p2, out| {
                let d = (p1 - p2).norm();
                if out.collision_task_active {
                    // While active, the pair never closes in.
                    assert!(d >= last.0 - 1e-12 || last.0 == 0.0, "{d} < {}", last.0);
                }
                last = (
                    d,
                    formation_error_p(params, p1, p2, 0.0),
                    out.collision_task_active,
                );
            },
        );
        last
    }

    #[test]
    fn thesis_activation_traps_the_pair_inside_d_o() {
        // Documents the limitation of the thesis rule (6.13): d → d_o⁻ and the formation,
        // 10 m short on each side, never recovers under perfect tracking.
        let params = NsbParams::default();
        let (d, err, active) = escape_run(&params, 600.0);
        assert!(active && d < params.d_o && d > params.d_o - 1e-6, "d = {d}");
        assert!((err.y - 10.0).abs() < 1e-6, "{err}");
    }

    #[test]
    fn set_based_activation_releases_the_pair_into_formation() {
        let params = NsbParams {
            activation: InterVesselActivation::SetBased,
            ..NsbParams::default()
        };
        let (d, err, active) = escape_run(&params, 600.0);
        assert!(!active && d > 39.9, "d = {d}");
        assert!(err.norm() < 0.05, "{err}");
    }

    #[test]
    fn set_based_activation_never_separates_slower_than_the_thesis_rule() {
        let thesis = NsbParams::default();
        let set = NsbParams {
            activation: InterVesselActivation::SetBased,
            ..thesis
        };
        let mut rng = crate::episode_rng(8, 0, 0);
        let (mut released, mut held) = (0, 0);
        for _ in 0..2000 {
            let p1 = random_vec(&mut rng, 1000.0);
            let p2 =
                p1 - unit(rng.random_range(-PI..PI)) * rng.random_range(1e-3..thesis.d_o * 0.999);
            let (gamma, v_bd) = (rng.random_range(-PI..PI), random_vec(&mut rng, 6.0));
            let a = nsb_velocities(&thesis, &p1, &p2, gamma, &v_bd);
            let b = nsb_velocities(&set, &p1, &p2, gamma, &v_bd);
            let sep = separation(&thesis, &p1, &p2, gamma);
            let rate = |o: &NsbOutput| sep.direction.dot(&(o.v1 - o.v2));
            assert!(rate(&b) >= rate(&a) - 1e-12);
            if b.collision_task_active {
                held += 1;
                assert_eq!((a.v1, a.v2), (b.v1, b.v2));
            } else {
                released += 1;
            }
            assert!(((b.v1 + b.v2) * 0.5 - v_bd).norm() < 1e-12);
        }
        assert!(
            released > 100 && held > 100,
            "{released} released, {held} held"
        );
        // Continuity at the switch: the lower tasks separating at exactly Λ_o(d_o − d).
        // Pair on the cross-track axis 2r apart with a zero along error: the formation's
        // relative velocity is purely radial, 2λ_c(σ_d − r).
        let r = 7.5;
        let lc = thesis.lambda_f_p[1];
        let tuned = NsbParams {
            lambda_o: 2.0 * lc * (thesis.sigma_fd_p.y - r) / (thesis.d_o - 2.0 * r),
            ..set
        };
        let (p1, p2) = (Vec2::new(0.0, r), Vec2::new(0.0, -r));
        let on = NsbParams {
            activation: InterVesselActivation::Distance,
            ..tuned
        };
        let a = nsb_velocities(&on, &p1, &p2, 0.0, &Vec2::new(5.0, 0.0));
        let b = nsb_velocities(&tuned, &p1, &p2, 0.0, &Vec2::new(5.0, 0.0));
        assert!((a.v1 - b.v1).norm() < 1e-12 && (a.v2 - b.v2).norm() < 1e-12);
    }
}
