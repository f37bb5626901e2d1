//! The bounds of thesis chapter 7 (one USV, one obstacle, CAA with the heading controller
//! (4.6)–(4.7)): d_min (7.4), F_kd (7.13), d_safe (7.14), t_ε (7.36)/(7.39), d_turn
//! (7.37), d_δ (7.38), d_switch (7.35), the lower bound on α₀ (7.41) and the lookahead
//! bound (7.42). Each one is a pure function, and [`BoundInputs::evaluate`] chains them.
//!
//! These implement the formulas *as printed*. Where the derivation does not support a
//! formula, the function's doc says so. In short:
//! - (7.13)/(7.31) bound terms of (7.27) that have U_b and √(U_b² − u_o² sin²γ) in the
//!   denominator by U_b,sup³. An upper bound there needs a *lower* bound on those, so
//!   U_b,sup is non-conservative. (7.32)→(7.33) also drops the division by
//!   F_den,inf < 1 of (7.29), which is non-conservative too. F_kd and d_safe are the thesis'
//!   numbers, not proven bounds.
//! - (7.36) restricts ε to (0, ψ_fp], and ψ_fp is defined nowhere. We read it as
//!   r_fp/k_f, the heading error at which the saturation (4.7) starts: the proof
//!   measures the exponential phase from |χ̃| = r_fp/k_f, and the logarithm is ≤ 0 exactly
//!   for ε ≤ r_fp/k_f.
//! - Lemma 7.1 measures d_ob from the obstacle *surface* ((7.6): R_o + d_ob is the centre
//!   distance), and so do d_min and d_safe. With the tuning of chapter 8 d_safe comes out
//!   above d_ca, and (7.41) asks for α₀ within a degree of π/2. The analysis is very
//!   conservative, and the thesis never checked its own tuning against it (see the tests).
//!
//! [`Premises::check`] tells which premises of Lemmas 7.1–7.4 and Theorem 1 a tuning of
//! the baseline ([`Tuning`]) meets, from these functions; `docs/design/chapter7.md` lists them
//! for the thesis tuning and the tuning of `tests/chapter7.rs`. The one premise no number
//! here checks is that the vessel steers the course χ_dca (the baseline follows a path).
//!
//! Units: metres, seconds, radians, kilograms. Inputs outside a formula's domain give
//! `f64::INFINITY` (no finite bound exists), never NaN.

use colav_env::math;
use std::f64::consts::PI;

/// Minimum distance to a static obstacle under CAA, eq. (7.4) (Lemma 7.1):
/// d_min = R_o/cos α₀ − R_o \[m\], measured from the obstacle surface. It bounds from below
/// the distance a USV that starts outside the circle of radius R_o/cos α₀ keeps to a
/// static obstacle while following χ_dca (it converges to that circle).
///
/// `r_o` obstacle radius R_o \[m\] (the inflated radius for the barycenter); `alpha0`
/// α₀ \[rad\], domain (0, π/2); α₀ ≥ π/2 gives ∞.
pub fn d_min(r_o: f64, alpha0: f64) -> f64 {
    let c = math::cos(alpha0);
    if c <= 0.0 {
        f64::INFINITY
    } else {
        r_o / c - r_o
    }
}

/// Yaw-rate limit of Lemma 7.2, eq. (7.8): |r_d| < |Y_v|·v_sup/(m·u_d) [rad/s] keeps the
/// sway speed below v_sup. `y_v` Y_v [kg/s] (its magnitude is used); `m` mass \[kg\];
/// `u_d` desired surge [m/s] (> 0, else ∞); `v_sup` sway bound [m/s].
pub fn sway_yaw_rate_limit(y_v: f64, m: f64, u_d: f64, v_sup: f64) -> f64 {
    if m * u_d <= 0.0 {
        return f64::INFINITY;
    }
    y_v.abs() * v_sup / (m * u_d)
}

/// F_kd [rad/s], eq. (7.13) (Lemma 7.3): the yaw-rate budget that (7.33) splits between
/// the heading saturation r_fp ≤ σ·F_kd (7.12) and the cone rotation rate at d_safe. It
/// bounds the desired yaw rate that keeps |v| < v_sup when the obstacle moves at u_o:
///
/// F_kd = |Y_v| v_sup/(m u_d) − u_o/(U_b,sup³ m)·(|Y_v| v_sup² + |Y_|v|v|| |v_sup| v_sup²).
///
/// `y_v` Y_v [kg/s] and `y_vv` Y_|v|v [kg/m] (magnitudes used); `m` \[kg\]; `u_d` [m/s];
/// `u_b_sup` U_b,sup [m/s]; `v_sup` [m/s]; `u_o` obstacle speed [m/s]. As printed. The
/// U_b,sup³ stands where a lower bound belongs (module doc). Zero `m·u_d` or `U_b,sup`
/// gives −∞, i.e. no budget.
pub fn f_kd(y_v: f64, y_vv: f64, m: f64, u_d: f64, u_b_sup: f64, v_sup: f64, u_o: f64) -> f64 {
    let denom = u_b_sup.powi(3) * m;
    if m * u_d <= 0.0 || denom <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let v2 = v_sup * v_sup;
    sway_yaw_rate_limit(y_v, m, u_d, v_sup)
        - u_o / denom * (y_v.abs() * v2 + y_vv.abs() * v_sup.abs() * v2)
}

/// Whether the heading saturation satisfies (7.12), r_fp ≤ σ·F_kd. `r_fp` [rad/s],
/// `sigma` σ ∈ (0, 1), `f_kd` [rad/s] from [`f_kd`].
pub fn r_fp_admissible(r_fp: f64, sigma: f64, f_kd: f64) -> bool {
    r_fp <= sigma * f_kd
}

/// Smallest admissible safety distance d_safe \[m\], eq. (7.14) (Lemma 7.3):
/// d_safe ≥ (U_b,sup + u_o)²/U_b,sup · 1/((1 − σ) F_kd). At distances (from the obstacle
/// surface) above it, the cone turns slowly enough for the heading controller to follow
/// without breaking the sway bound.
///
/// `u_b_sup` [m/s] (> 0), `u_o` obstacle speed [m/s], `sigma` σ ∈ (0, 1), `f_kd` [rad/s]
/// from [`f_kd`]. No admissible distance exists (∞) if F_kd ≤ 0, σ ∉ (0, 1) or
/// U_b,sup ≤ 0.
pub fn d_safe(u_b_sup: f64, u_o: f64, sigma: f64, f_kd: f64) -> f64 {
    let budget = (1.0 - sigma) * f_kd;
    if u_b_sup <= 0.0 || !(sigma > 0.0 && sigma < 1.0) || budget <= 0.0 {
        return f64::INFINITY;
    }
    (u_b_sup + u_o).powi(2) / u_b_sup / budget
}

/// Common form of (7.36) and (7.39) with `turns` = 2 or 1.
fn t_eps_with(turns: f64, t_delta: f64, r_fp: f64, k_f: f64, epsilon: f64) -> f64 {
    if r_fp <= 0.0 || k_f <= 0.0 || epsilon <= 0.0 {
        return f64::INFINITY;
    }
    // ε ∈ (0, ψ_fp] with ψ_fp read as r_fp/k_f (module doc); a larger ε is clamped to it,
    // which only lengthens the bound.
    let eps = epsilon.min(r_fp / k_f);
    t_delta + PI / r_fp - 1.0 / k_f - turns * math::ln(k_f * eps / r_fp) / k_f
}

/// Convergence time t_ε \[s\], eq. (7.36) (Lemma 7.4): the longest time the heading
/// controller needs to bring the course within ε of χ_dca after mode entry, in the worst
/// case of turning first towards the obstacle and then away (hence the factor 2):
/// t_ε = t_δ + π/r_fp − 1/k_f − 2 ln(k_f ε/r_fp)/k_f.
///
/// `t_delta` t_δ \[s\], the time the heading reference model takes to smooth the step;
/// `r_fp` [rad/s] and `k_f` [1/s] of (4.6)–(4.7), with r_fp ≤ k_f π (4.8) so that the
/// saturated phase π/r_fp − 1/k_f is non-negative; `epsilon` ε \[rad\] in (0, r_fp/k_f]
/// (ψ_fp of the thesis, see the module doc; larger ε is clamped). ε ≤ 0 gives ∞.
pub fn t_eps(t_delta: f64, r_fp: f64, k_f: f64, epsilon: f64) -> f64 {
    t_eps_with(2.0, t_delta, r_fp, k_f, epsilon)
}

/// Convergence time t_ε \[s\] of the critical mode, eq. (7.39): as (7.36) but the turn goes
/// the shortest way out (5.27), so the factor 2 is dropped:
/// t_ε = t_δ + π/r_fp − 1/k_f − ln(k_f ε/r_fp)/k_f. Arguments as in [`t_eps`].
pub fn t_eps_critical(t_delta: f64, r_fp: f64, k_f: f64, epsilon: f64) -> f64 {
    t_eps_with(1.0, t_delta, r_fp, k_f, epsilon)
}

/// Turning distance d_turn \[m\], eq. (7.37): U_b,sup/min(r_fp, k_f π). It bounds the
/// advance in the initial heading direction ψ(t₁) during a π turn at the saturated rate
/// (the advance of a half circle is its radius U/r). `u_b_sup` [m/s]; `r_fp` [rad/s];
/// `k_f` [1/s]. Under (4.8) min(r_fp, k_f π) = r_fp. A non-positive rate gives ∞.
pub fn d_turn(u_b_sup: f64, r_fp: f64, k_f: f64) -> f64 {
    let rate = r_fp.min(k_f * PI);
    if rate <= 0.0 {
        f64::INFINITY
    } else {
        u_b_sup / rate
    }
}

/// Reference-filter distance d_δ = U_b,sup·t_δ \[m\], eq. (7.38): it bounds the distance the
/// USV covers towards the obstacle while the heading reference model smooths the step.
/// `u_b_sup` [m/s]; `t_delta` \[s\].
pub fn d_delta(u_b_sup: f64, t_delta: f64) -> f64 {
    u_b_sup * t_delta
}

/// Switching distance d_switch \[m\], eq. (7.35) (Lemma 7.4):
/// d_switch = u_o,max·t_ε + d_safe + d_turn + d_δ. If the mode is entered at a distance of
/// at least this (d_ca ≥ d_switch, or d_critical ≥ d_switch with (7.39)), the distance
/// stays above d_safe until the course is within ε of χ_dca.
///
/// `u_o_max` [m/s]; `t_eps` \[s\] from [`t_eps`] or [`t_eps_critical`]; `d_safe`, `d_turn`,
/// `d_delta` \[m\] from [`d_safe`], [`d_turn`], [`d_delta`]. The terms overlap (t_ε includes
/// t_δ), so the sum is conservative.
pub fn d_switch(u_o_max: f64, t_eps: f64, d_safe: f64, d_turn: f64, d_delta: f64) -> f64 {
    u_o_max * t_eps + d_safe + d_turn + d_delta
}

/// Smallest safety angle α₀ \[rad\] of Theorem 1, eq. (7.41): arccos(R_o/(R_o + d_safe)) + ε.
/// Any α₀ in [this, π/2) makes d_min of (7.4) at least d_safe. `r_o` \[m\], `d_safe` \[m\]
/// (∞ gives π/2 + ε), `epsilon` ε \[rad\] of (7.36).
pub fn alpha0_min(r_o: f64, d_safe: f64, epsilon: f64) -> f64 {
    let ratio = if d_safe.is_finite() {
        (r_o / (r_o + d_safe)).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    math::acos(ratio) + epsilon
}

/// Strict lower bound on the LOS lookahead distance Δ \[m\], eq. (7.42)/(7.47) (Theorem 1):
/// Δ > m u_d U_b,sup/(|Y_v| v_sup − m u_d r_fp). With it, the LOS turn rate U_b,sup/Δ
/// (7.45) plus r_fp stays below the sway limit (7.8). `m` \[kg\]; `u_d` [m/s];
/// `u_b_sup` [m/s]; `y_v` Y_v [kg/s] (magnitude used); `v_sup` [m/s]; `r_fp` [rad/s].
/// ∞ when r_fp alone already reaches the sway limit (no lookahead is long enough).
pub fn lookahead_min(m: f64, u_d: f64, u_b_sup: f64, y_v: f64, v_sup: f64, r_fp: f64) -> f64 {
    let denom = y_v.abs() * v_sup - m * u_d * r_fp;
    if denom <= 0.0 {
        f64::INFINITY
    } else {
        m * u_d * u_b_sup / denom
    }
}

/// Everything chapter 7 needs, to evaluate all bounds at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundInputs {
    /// Mass m \[kg\] (Appendix A: 4900.14).
    pub m: f64,
    /// Linear sway damping Y_v [kg/s] (Appendix A: −2000).
    pub y_v: f64,
    /// Quadratic sway damping Y_|v|v [kg/m] (Appendix A: −4000).
    pub y_vv: f64,
    /// Desired surge u_d [m/s] (thesis: 5).
    pub u_d: f64,
    /// Upper bound on the speed U_b,sup [m/s], ≥ √(u_d² + v_sup²).
    pub u_b_sup: f64,
    /// Sway speed bound v_sup [m/s].
    pub v_sup: f64,
    /// Maximum obstacle speed u_o,max [m/s] (thesis: 3).
    pub u_o_max: f64,
    /// Split σ ∈ (0, 1) of (7.12)/(7.34).
    pub sigma: f64,
    /// Heading saturation r_fp [rad/s] (4.7).
    pub r_fp: f64,
    /// Heading gain k_f [1/s] (4.6).
    pub k_f: f64,
    /// Smoothing time of the heading reference model t_δ \[s\].
    pub t_delta: f64,
    /// Course tolerance ε \[rad\] of (7.36), in (0, r_fp/k_f].
    pub epsilon: f64,
    /// Obstacle radius R_o \[m\] (inflated, for the barycenter).
    pub r_o: f64,
}

/// The chapter-7 bounds for one [`BoundInputs`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// F_kd [rad/s] (7.13).
    pub f_kd: f64,
    /// Whether r_fp ≤ σ·F_kd (7.12) holds.
    pub r_fp_admissible: bool,
    /// Smallest d_safe \[m\] (7.14).
    pub d_safe: f64,
    /// t_ε \[s\] (7.36).
    pub t_eps: f64,
    /// t_ε \[s\] of the critical mode (7.39).
    pub t_eps_critical: f64,
    /// d_turn \[m\] (7.37).
    pub d_turn: f64,
    /// d_δ \[m\] (7.38).
    pub d_delta: f64,
    /// d_switch \[m\] (7.35) with (7.36): the smallest d_ca.
    pub d_switch: f64,
    /// d_switch \[m\] (7.35) with (7.39): the smallest d_critical.
    pub d_switch_critical: f64,
    /// Smallest α₀ \[rad\] (7.41).
    pub alpha0_min: f64,
    /// Strict lower bound on the lookahead Δ \[m\] (7.42).
    pub lookahead_min: f64,
}

impl BoundInputs {
    /// Chapter-8 numbers where the thesis gives them (Appendix A model, u_d = 5 m/s,
    /// u_o = 3 m/s, R_o = 5 m). The rest is this project's choice, consistent with
    /// (4.8) and (7.12): v_sup = 1 m/s, U_b,sup = 5.5 m/s, σ = 0.5, k_f = 0.3 1/s,
    /// r_fp = 0.025 rad/s (≤ σ·F_kd ≈ 0.0298), t_δ = 10 s, ε = 0.01 rad.
    pub fn thesis_ch8() -> Self {
        Self {
            m: 4900.14,
            y_v: -2000.0,
            y_vv: -4000.0,
            u_d: 5.0,
            u_b_sup: 5.5,
            v_sup: 1.0,
            u_o_max: 3.0,
            sigma: 0.5,
            r_fp: 0.025,
            k_f: 0.3,
            t_delta: 10.0,
            epsilon: 0.01,
            r_o: 5.0,
        }
    }

    /// Evaluates every bound of chapter 7 for these inputs.
    pub fn evaluate(&self) -> Bounds {
        let f = f_kd(
            self.y_v,
            self.y_vv,
            self.m,
            self.u_d,
            self.u_b_sup,
            self.v_sup,
            self.u_o_max,
        );
        let ds = d_safe(self.u_b_sup, self.u_o_max, self.sigma, f);
        let te = t_eps(self.t_delta, self.r_fp, self.k_f, self.epsilon);
        let tc = t_eps_critical(self.t_delta, self.r_fp, self.k_f, self.epsilon);
        let dt = d_turn(self.u_b_sup, self.r_fp, self.k_f);
        let dd = d_delta(self.u_b_sup, self.t_delta);
        Bounds {
            f_kd: f,
            r_fp_admissible: r_fp_admissible(self.r_fp, self.sigma, f),
            d_safe: ds,
            t_eps: te,
            t_eps_critical: tc,
            d_turn: dt,
            d_delta: dd,
            d_switch: d_switch(self.u_o_max, te, ds, dt, dd),
            d_switch_critical: d_switch(self.u_o_max, tc, ds, dt, dd),
            alpha0_min: alpha0_min(self.r_o, ds, self.epsilon),
            lookahead_min: lookahead_min(
                self.m,
                self.u_d,
                self.u_b_sup,
                self.y_v,
                self.v_sup,
                self.r_fp,
            ),
        }
    }
}

/// The numbers of the baseline and of the encounters that the premises of Lemmas 7.1–7.4
/// and Theorem 1 are checked against, beside [`BoundInputs`] (which holds the plant, r_fp,
/// k_f, t_δ, ε and the obstacle bound u_o,max).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// Collision-avoidance distance d_ca \[m\], counted like `CaaParams::d_ca`: an obstacle
    /// counts when ‖p_o − p_b‖ ≤ d_ca + R_sys. The lemmas' d_ob is measured from the
    /// inflated circle R_obs + R_sys, so at the range boundary d_ob = d_ca − R_obs.
    pub d_ca: f64,
    /// Critical distance d_critical \[m\], counted like d_ca.
    pub d_critical: f64,
    /// Safety angle α₀ \[rad\] of the collision-avoidance mode.
    pub alpha0: f64,
    /// Safety angle \[rad\] of the critical mode.
    pub critical_alpha0: f64,
    /// Rate limit of the heading reference ψ̇_d [rad/s] (`AutopilotParams::heading_rate_max`).
    pub heading_rate_max: f64,
    /// Radius \[m\] of the inscribed circle the avoidance path turns through (R_c of (6.58));
    /// 0 when the path has corners.
    pub turn_radius: f64,
    /// Smallest LOS lookahead Δ \[m\]: √μ of (6.34).
    pub lookahead: f64,
    /// Largest obstacle radius R_obs \[m\] met (not inflated).
    pub obstacle_radius_max: f64,
    /// Largest obstacle speed [m/s] met.
    pub obstacle_speed_max: f64,
}

/// Which premises of chapter 7 a ([`BoundInputs`], [`Tuning`]) pair meets; each field is
/// computed by [`Premises::check`] from the functions of this module.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Premises {
    /// (7.12): r_fp ≤ σ·F_kd.
    pub r_fp_admissible: bool,
    /// (7.8) of Lemma 7.2 for this autopilot: the desired yaw rate r_d = ψ̇_d −
    /// sat(k_f ψ̃) is at most heading_rate_max + r_fp, which must stay below the sway
    /// limit |Y_v| v_sup/(m u_d).
    pub yaw_rate_within_sway_limit: bool,
    /// (7.36)/(7.37) assume the π turn runs at least at min(r_fp, k_f π); the baseline
    /// turns at min(ψ̇_d limit, u_d/R_c) [rad/s], which must not be slower.
    pub turn_rate_at_least_assumed: bool,
    /// Lemma 7.4 and (3.20): every obstacle is at most u_o,max fast, and u_o,max < u_d
    /// (Assumption 3.5, so Assumption 5.1 holds).
    pub obstacle_speed_bounded: bool,
    /// U_b,sup ≥ √(u_d² + v_sup²), so |v| < v_sup keeps U_b < U_b,sup.
    pub speed_bound_consistent: bool,
    /// ε ∈ (0, r_fp/k_f] of (7.36) and σ ∈ (0, 1) of (7.12).
    pub epsilon_sigma_in_domain: bool,
    /// (7.35): d_ob at entry ≥ d_switch, i.e. d_ca − R_obs ≥ d_switch.
    pub d_ca_reaches_d_switch: bool,
    /// (7.35) with (7.39) for the critical mode: d_critical − R_obs ≥ d_switch_critical.
    pub d_critical_reaches_d_switch: bool,
    /// (7.41): α₀ ∈ [arccos(R_o/(R_o + d_safe)) + ε, π/2).
    pub alpha0_admissible: bool,
    /// (7.41) for the critical safety angle.
    pub critical_alpha0_admissible: bool,
    /// (7.42): Δ > m u_d U_b,sup/(|Y_v| v_sup − m u_d r_fp).
    pub lookahead_admissible: bool,
}

impl Premises {
    /// Names of the fields, in declaration order, as [`Premises::violated`] reports them.
    pub const NAMES: [&'static str; 11] = [
        "(7.12) r_fp <= sigma F_kd",
        "(7.8) heading_rate_max + r_fp < sway limit",
        "(7.36)/(7.37) turn rate >= min(r_fp, k_f pi)",
        "u_o <= u_o,max < u_d",
        "U_b,sup >= sqrt(u_d^2 + v_sup^2)",
        "eps in (0, r_fp/k_f], sigma in (0, 1)",
        "(7.35) d_ca - R_obs >= d_switch",
        "(7.35)/(7.39) d_critical - R_obs >= d_switch_critical",
        "(7.41) alpha0 >= arccos(R_o/(R_o + d_safe)) + eps",
        "(7.41) critical alpha0",
        "(7.42) lookahead",
    ];

    /// Checks every premise of `t` against the bounds of `b` (units as in the fields of
    /// [`BoundInputs`] and [`Tuning`]).
    pub fn check(b: &BoundInputs, t: &Tuning) -> Self {
        let e = b.evaluate();
        let sway = sway_yaw_rate_limit(b.y_v, b.m, b.u_d, b.v_sup);
        let path_rate = if t.turn_radius > 0.0 {
            b.u_d / t.turn_radius
        } else {
            f64::INFINITY
        };
        let turn_rate = t.heading_rate_max.min(path_rate);
        let alpha_ok = |a: f64| a >= e.alpha0_min && a < PI / 2.0;
        Self {
            r_fp_admissible: e.r_fp_admissible,
            yaw_rate_within_sway_limit: t.heading_rate_max + b.r_fp < sway,
            turn_rate_at_least_assumed: turn_rate >= b.r_fp.min(b.k_f * PI),
            obstacle_speed_bounded: t.obstacle_speed_max <= b.u_o_max && b.u_o_max < b.u_d,
            speed_bound_consistent: b.u_b_sup * b.u_b_sup >= b.u_d * b.u_d + b.v_sup * b.v_sup,
            epsilon_sigma_in_domain: b.epsilon > 0.0
                && b.epsilon <= b.r_fp / b.k_f
                && b.sigma > 0.0
                && b.sigma < 1.0,
            d_ca_reaches_d_switch: t.d_ca - t.obstacle_radius_max >= e.d_switch,
            d_critical_reaches_d_switch: t.d_critical - t.obstacle_radius_max
                >= e.d_switch_critical,
            alpha0_admissible: alpha_ok(t.alpha0),
            critical_alpha0_admissible: alpha_ok(t.critical_alpha0),
            lookahead_admissible: t.lookahead > e.lookahead_min,
        }
    }

    /// The premises as an array in the order of [`Premises::NAMES`].
    pub fn as_array(&self) -> [bool; 11] {
        [
            self.r_fp_admissible,
            self.yaw_rate_within_sway_limit,
            self.turn_rate_at_least_assumed,
            self.obstacle_speed_bounded,
            self.speed_bound_consistent,
            self.epsilon_sigma_in_domain,
            self.d_ca_reaches_d_switch,
            self.d_critical_reaches_d_switch,
            self.alpha0_admissible,
            self.critical_alpha0_admissible,
            self.lookahead_admissible,
        ]
    }

    /// True when every premise holds (Theorem 1 then gives d_ob ≥ d_safe (7.43)).
    pub fn all(&self) -> bool {
        self.as_array().iter().all(|&ok| ok)
    }

    /// Names of the premises that fail.
    pub fn violated(&self) -> Vec<&'static str> {
        Self::NAMES
            .iter()
            .zip(self.as_array())
            .filter(|(_, ok)| !ok)
            .map(|(n, _)| *n)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-12)
    }

    #[test]
    fn d_min_by_hand() {
        // R_o = 5, α₀ = π/8: cos(π/8) = 0.9238795, 5/0.9238795 = 5.4119610 → 0.4119610 m.
        assert!(close(d_min(5.0, PI / 8.0), 0.411_961_0, 1e-6));
        // Barycenter: R = 5 + R_sys (20 + 5) = 30 → 30/0.9238795 − 30 = 2.4717660 m.
        assert!(close(d_min(30.0, PI / 8.0), 2.471_766_0, 1e-6));
        // Critical α₀ = 7π/24: cos = 0.6087614, 30/0.6087614 − 30 = 19.280 m.
        assert!(close(d_min(30.0, 7.0 * PI / 24.0), 19.280_0, 1e-4));
        assert_eq!(d_min(30.0, PI / 2.0 + 0.1), f64::INFINITY);
        // Lemma 7.1: grows with α₀ (7.7).
        let mut last = 0.0;
        for k in 1..100 {
            let d = d_min(30.0, k as f64 * 0.0157);
            assert!(d > last);
            last = d;
        }
    }

    #[test]
    fn f_kd_and_d_safe_by_hand() {
        let b = BoundInputs::thesis_ch8();
        // First term: 2000·1/(4900.14·5) = 2000/24500.7 = 0.0816303 rad/s.
        // Second: 3/(5.5³·4900.14)·(2000·1 + 4000·1·1) = 3·6000/815260.79 = 0.0220788.
        // F_kd = 0.0816303 − 0.0220788 = 0.0595515 rad/s.
        let f = f_kd(b.y_v, b.y_vv, b.m, b.u_d, b.u_b_sup, b.v_sup, b.u_o_max);
        assert!(close(f, 0.059_551_5, 1e-5), "{f}");
        assert!(close(
            sway_yaw_rate_limit(b.y_v, b.m, b.u_d, b.v_sup),
            0.081_630_3,
            1e-5
        ));
        // σF_kd = 0.0297757: r_fp = 0.025 passes (7.12), the env default 0.1 does not.
        assert!(r_fp_admissible(0.025, 0.5, f) && !r_fp_admissible(0.1, 0.5, f));
        // d_safe = (5.5 + 3)²/5.5/(0.5·0.0595515) = 13.136364/0.0297757 = 441.18 m.
        let d = d_safe(b.u_b_sup, b.u_o_max, b.sigma, f);
        assert!(close(d, 441.177, 1e-5), "{d}");
        // Static obstacle (u_o = 0): F_kd = 0.0816303, d_safe = 5.5/(0.5·0.0816303)
        // = 134.75 m.
        let f0 = f_kd(b.y_v, b.y_vv, b.m, b.u_d, b.u_b_sup, b.v_sup, 0.0);
        assert!(close(d_safe(b.u_b_sup, 0.0, b.sigma, f0), 134.754, 1e-5));
        // No budget, no distance.
        assert_eq!(d_safe(5.5, 3.0, 0.5, -0.01), f64::INFINITY);
        assert_eq!(d_safe(5.5, 3.0, 1.0, 0.05), f64::INFINITY);
    }

    #[test]
    fn f_kd_and_d_safe_are_monotone_in_obstacle_speed_and_sigma() {
        let b = BoundInputs::thesis_ch8();
        let (mut last_f, mut last_d) = (f64::INFINITY, 0.0);
        for k in 0..40 {
            let u_o = 0.1 * k as f64;
            let f = f_kd(b.y_v, b.y_vv, b.m, b.u_d, b.u_b_sup, b.v_sup, u_o);
            let d = d_safe(b.u_b_sup, u_o, b.sigma, f);
            assert!(f < last_f && d > last_d, "u_o {u_o}");
            (last_f, last_d) = (f, d);
        }
        let f = b.evaluate().f_kd;
        let mut last = 0.0;
        for k in 1..20 {
            let d = d_safe(b.u_b_sup, b.u_o_max, 0.05 * k as f64, f);
            assert!(d > last);
            last = d;
        }
    }

    #[test]
    fn t_eps_by_hand() {
        // t_δ = 10, r_fp = 0.025, k_f = 0.3, ε = 0.01: π/0.025 = 125.66371, 1/k_f = 3.33333,
        // ln(0.3·0.01/0.025) = ln(0.12) = −2.1202635.
        // (7.36): 10 + 125.66371 − 3.33333 + 2·2.1202635/0.3 (= 14.135090) = 146.46546 s.
        // (7.39): 10 + 125.66371 − 3.33333 + 7.067545 = 139.39792 s.
        assert!(close(t_eps(10.0, 0.025, 0.3, 0.01), 146.465_46, 1e-7));
        assert!(close(
            t_eps_critical(10.0, 0.025, 0.3, 0.01),
            139.397_92,
            1e-7
        ));
        // At ε = r_fp/k_f the logarithm vanishes: t_δ + π/r_fp − 1/k_f.
        let at_sat = 10.0 + PI / 0.025 - 1.0 / 0.3;
        assert!(close(t_eps(10.0, 0.025, 0.3, 0.025 / 0.3), at_sat, 1e-12));
        assert!(
            close(t_eps(10.0, 0.025, 0.3, 1.0), at_sat, 1e-12),
            "ε clamped"
        );
        assert_eq!(t_eps(10.0, 0.025, 0.3, 0.0), f64::INFINITY);
        // Shrinks with ε; the critical bound is never longer.
        let mut last = f64::INFINITY;
        for k in 1..80 {
            let eps = k as f64 * 0.001;
            let (t, tc) = (
                t_eps(10.0, 0.025, 0.3, eps),
                t_eps_critical(10.0, 0.025, 0.3, eps),
            );
            assert!(t <= last && tc <= t);
            last = t;
        }
    }

    #[test]
    fn distances_by_hand() {
        // d_turn = 5.5/min(0.025, 0.3π) = 220 m; d_δ = 5.5·10 = 55 m.
        assert!(close(d_turn(5.5, 0.025, 0.3), 220.0, 1e-12));
        // With r_fp above k_f π (violating 4.8) the k_f π term limits: 5.5/(0.1π).
        assert!(close(d_turn(5.5, 1.0, 0.1), 5.5 / (0.1 * PI), 1e-12));
        assert_eq!(d_delta(5.5, 10.0), 55.0);
        // d_switch = 3·146.46546 + 441.17661 + 220 + 55 = 1155.573 m;
        // critical: 3·139.39792 + 716.17661 = 1134.370 m.
        let b = BoundInputs::thesis_ch8().evaluate();
        assert!(close(b.d_switch, 1155.573, 1e-6), "{}", b.d_switch);
        assert!(close(b.d_switch_critical, 1134.370, 1e-6));
        assert!(b.r_fp_admissible);
        // The thesis' tuning is far from these: d_ca = 300 m < d_switch, and (7.41) wants
        // α₀ ≥ arccos(5/446.18) + 0.01 = 1.56959 rad, i.e. α₀ ≈ 90°, not π/8.
        assert!(close(b.alpha0_min, 1.569_59, 1e-5), "{}", b.alpha0_min);
        assert!(b.d_switch > 300.0);
        // Monotone in u_o,max (through t_ε and d_safe).
        let mut last = 0.0;
        for k in 0..30 {
            let inputs = BoundInputs {
                u_o_max: 0.1 * k as f64,
                ..BoundInputs::thesis_ch8()
            };
            let d = inputs.evaluate().d_switch;
            assert!(d > last);
            last = d;
        }
        // Faster turning shortens d_turn.
        assert!(d_turn(5.5, 0.05, 0.3) < d_turn(5.5, 0.025, 0.3));
    }

    #[test]
    fn lookahead_bound_by_hand() {
        // 4900.14·5·5.5/(2000·1 − 4900.14·5·0.025) = 134753.85/1387.4825 = 97.121 m:
        // the thesis' lookahead floor of 100 m (μ = 10000 in (6.34)) just clears it.
        let l = lookahead_min(4900.14, 5.0, 5.5, -2000.0, 1.0, 0.025);
        assert!(close(l, 97.121_12, 1e-6), "{l}");
        assert!(l < 100.0);
        // r_fp at the sway limit: no lookahead suffices.
        assert_eq!(
            lookahead_min(4900.14, 5.0, 5.5, -2000.0, 1.0, 0.0817),
            f64::INFINITY
        );
        // Grows with r_fp and with U_b,sup.
        assert!(lookahead_min(4900.14, 5.0, 5.5, -2000.0, 1.0, 0.04) > l);
        assert!(lookahead_min(4900.14, 5.0, 6.0, -2000.0, 1.0, 0.025) > l);
    }

    #[test]
    fn alpha0_min_makes_d_min_reach_d_safe() {
        // (7.41) is the inverse of (7.4): at α₀ = alpha0_min − ε, d_min = d_safe.
        for d_safe in [1.0, 10.0, 100.0, 441.0] {
            let a = alpha0_min(30.0, d_safe, 0.0);
            assert!(close(d_min(30.0, a), d_safe, 1e-9), "{d_safe}");
        }
        assert!(close(
            alpha0_min(30.0, f64::INFINITY, 0.01),
            PI / 2.0 + 0.01,
            1e-15
        ));
    }

    /// The lemma tuning of `tests/chapter7.rs` (one USV: R_o = 5 + 5 m), at the edges.
    fn lemma_tuning() -> (BoundInputs, Tuning) {
        let b = BoundInputs {
            r_o: 10.0,
            ..BoundInputs::thesis_ch8()
        };
        let t = Tuning {
            d_ca: 1160.6,
            d_critical: 1160.6,
            alpha0: 1.5587,
            critical_alpha0: 1.5587,
            heading_rate_max: 0.038,
            turn_radius: 125.0,
            lookahead: 100.0,
            obstacle_radius_max: 5.0,
            obstacle_speed_max: 3.0,
        };
        (b, t)
    }

    #[test]
    fn premises_by_hand() {
        let (b, t) = lemma_tuning();
        let p = Premises::check(&b, &t);
        assert!(p.all(), "{:?}", p.violated());
        assert!(p.violated().is_empty());
        // (7.41) with R_o = 10: arccos(10/451.177) + 0.01 = 1.5707963 − 0.0221661 + 0.01
        // = 1.5586302 rad (89.30°).
        assert!(close(b.evaluate().alpha0_min, 1.558_630_2, 1e-7));
        let check = |t: Tuning| Premises::check(&b, &t).violated();
        let bi = |b: BoundInputs| Premises::check(&b, &t).violated();
        // (7.35): d_switch 1155.573 + R_obs 5 = 1160.573 m; critical 1134.370 + 5 m.
        assert_eq!(
            check(Tuning { d_ca: 1160.5, ..t }),
            ["(7.35) d_ca - R_obs >= d_switch"]
        );
        assert!(check(Tuning {
            d_critical: 1139.4,
            ..t
        })
        .is_empty());
        assert_eq!(
            check(Tuning {
                d_critical: 1139.3,
                ..t
            }),
            ["(7.35)/(7.39) d_critical - R_obs >= d_switch_critical"]
        );
        assert_eq!(
            check(Tuning {
                obstacle_radius_max: 5.1,
                ..t
            }),
            ["(7.35) d_ca - R_obs >= d_switch"]
        );
        // (7.41): below 1.5586302 rad or at π/2 fails.
        assert_eq!(
            check(Tuning {
                alpha0: 1.5586,
                ..t
            }),
            ["(7.41) alpha0 >= arccos(R_o/(R_o + d_safe)) + eps"]
        );
        assert_eq!(
            check(Tuning {
                critical_alpha0: PI / 2.0,
                ..t
            }),
            ["(7.41) critical alpha0"]
        );
        // Turn rate: min(0.038, 5/125 = 0.04) = 0.038 ≥ r_fp = 0.025; R_c = 200 m gives
        // exactly 0.025 (holds), 250 m gives 0.02 (fails).
        assert!(check(Tuning {
            turn_radius: 200.0,
            ..t
        })
        .is_empty());
        assert_eq!(
            check(Tuning {
                turn_radius: 250.0,
                ..t
            }),
            ["(7.36)/(7.37) turn rate >= min(r_fp, k_f pi)"]
        );
        // (7.42): 97.121 m (lookahead_bound_by_hand).
        assert_eq!(
            check(Tuning {
                lookahead: 97.0,
                ..t
            }),
            ["(7.42) lookahead"]
        );
        // Obstacles: 3 m/s is u_o,max; faster fails, and u_o,max ≥ u_d fails.
        assert_eq!(
            check(Tuning {
                obstacle_speed_max: 3.01,
                ..t
            }),
            ["u_o <= u_o,max < u_d"]
        );
        // r_fp = 0.035: (7.12) fails (σF_kd = 0.0297757) and so does (7.42)
        // (24500.7·5.5/(2000 − 24500.7·0.035) = 134753.85/1142.48 = 117.95 m > 100 m);
        // the turn rate 0.038 still covers it and (7.8) 0.073 < 0.0816303 holds.
        // (7.8) holds up to r_fp = 0.0816303 − 0.038 = 0.0436303: at 0.044 it fails, and
        // so does the turn rate (0.038 < 0.044); (7.42) is 134753.85/921.97 = 146.16 m.
        assert_eq!(
            bi(BoundInputs { r_fp: 0.035, ..b }),
            ["(7.12) r_fp <= sigma F_kd", "(7.42) lookahead"]
        );
        assert_eq!(
            bi(BoundInputs { r_fp: 0.044, ..b }),
            [
                "(7.12) r_fp <= sigma F_kd",
                "(7.8) heading_rate_max + r_fp < sway limit",
                "(7.36)/(7.37) turn rate >= min(r_fp, k_f pi)",
                "(7.42) lookahead"
            ]
        );
        // U_b,sup² = 5.09² = 25.908 < 5² + 1² = 26.
        assert!(
            bi(BoundInputs { u_b_sup: 5.09, ..b }).contains(&"U_b,sup >= sqrt(u_d^2 + v_sup^2)")
        );
        // ε above r_fp/k_f = 0.0833 rad; it also lifts (7.41) to 1.5486302 + 0.09
        // = 1.6386 rad > π/2, so no α₀ is admissible.
        assert_eq!(
            bi(BoundInputs { epsilon: 0.09, ..b }),
            [
                "eps in (0, r_fp/k_f], sigma in (0, 1)",
                "(7.41) alpha0 >= arccos(R_o/(R_o + d_safe)) + eps",
                "(7.41) critical alpha0"
            ]
        );
    }
}
