//! COLREGs evaluation of the metrics, independent of any policy (design spec §7.4, erratum E16):
//! the referee. This doc specifies the scoring once; each submodule holds one concern:
//!
//! - [`situation`]: the COLREGs vocabulary ([`Situation`]) and the referee's classifier
//!   by bearing and aspect ([`classify`]);
//! - [`params`]: the thresholds and weights ([`EvaluatorParams`]), their defaults and
//!   validation;
//! - [`tracker`]: the per-step bookkeeping of one encounter ([`EncounterEvaluator`]);
//! - [`verdict`]: scores, penalties and violations ([`Verdict`], [`safety_score`]).
//!
//! # Verdict of one encounter
//! An [`EncounterEvaluator`] is started when the obstacle first comes within
//! `colregs.range` (the situation is frozen then, with own course χ₀ and speed U₀ and the
//! other's), updated every physics step, and asked for a [`Verdict`] at any time (final
//! once the CPA has passed). It follows the scoring of
//!
//! - **\[W\]** K. Woerner, M. R. Benjamin, M. Novitzky, J. J. Leonard, "Quantifying
//!   protocol evaluation for autonomous collision avoidance", *Autonomous Robots* 43,
//!   2019 — a safety score on the CPA range and per-rule penalties (delay, non-apparent
//!   manoeuvre, passing ahead, non-starboard manoeuvre, starboard-to-starboard passing,
//!   stand-on course and speed changes), and
//! - **\[M\]** P. K. E. Minne, master's thesis, NTNU, 2017 — the stricter quadratic
//!   non-apparent-manoeuvre penalty, the range-based delay penalty, the encounter stages
//!   of Rule 17 and the stand-on port-turn penalty, and the penalty weights, as carried by
//!   the evaluation code NTNU's colav-simulator uses,
//!
//! and, for when the stand-on vessel may act,
//!
//! - **\[CL\]** A. N. Cockcroft, J. N. F. Lameijer, *A Guide to the Collision Avoidance
//!   Rules*, 7th ed., 2011 — the reading of Rule 17 as successive stages: the give-way
//!   vessel is to act early; once it should have acted and has not, the stand-on vessel
//!   *may* act (17(a)(ii)); once collision can no longer be avoided by the give-way vessel
//!   alone it *must* (17(b)); a stand-on vessel that acts should not turn to port for a
//!   vessel on its own port side (17(c));
//! - **\[K\]** Y. Kuwata, M. T. Wolf, D. Zarzhitsky, T. L. Huntsberger, "Safe maritime
//!   autonomous navigation with COLREGS, using velocity obstacles", *IEEE J. Oceanic
//!   Engineering* 39(1), 2014 — a rule applies when the CPA is close *and* near in time
//!   (d_CPA and t_CPA thresholds), the range-or-time form used below,
//!
//! scaled from ships (Woerner's r_min/r_nm/r_col = 1000/800/200 m, Minne's stage ranges
//! 3000/400 m) to 5 m/s USVs in a 40 m formation (thesis d_ca = 300 m, d_critical =
//! 150 m). Angles are NED: a course change Δχ = wrap(χ − χ₀) > 0 is to starboard, a bearing
//! β > 0 is on the starboard side. Units: every range and distance in metres, every time
//! in seconds, every angle in radians (defaults quoted in degrees), every speed in m/s.
//!
//! # One geometry: ranges from the system circle
//! Own ship is a circle: the point the caller passes (the formation barycenter in the
//! episode) with the *system radius* R_sys the caller passes at the start (the episode's
//! [`Episode::system_radius`](crate::episode::Episode::system_radius): half the
//! inter-vessel distance plus the hull radius, ≈ 25 m for the 40 m formation; the hull
//! radius for one vessel). Every range r the evaluator compares with a threshold — the
//! range at a sample, r_min, the predicted DCPA of the risk test, the ranges of the
//! manoeuvre onset, of the bow crossing and of the stand-on window, and `colregs.range` —
//! is counted from that circle to the other's *centre*: r = ‖p_o − p‖ − R_sys (negative
//! once the centre is inside the circle). This is the thesis' convention (its d_ca and
//! d_critical are "in addition to" the formation half-width and hull radius, and the
//! reference policy counts them so), so a policy acting on time at d_ca is judged at d_ca,
//! not 25 m earlier as a barycenter range would have it, and a single vessel and a
//! formation are held to the same clearances. The obstacle radius is *not* subtracted
//! (as in the thesis): a collision is r < R_o, so the caller passes R_o as the collision
//! range. R_sys is frozen at the start like the situation, so the yardstick does not move
//! while the formation breathes between its sweep limits.
//!
//! **Safety** (\[W\], safety with respect to range; the pose term is left out): with
//! r = r_min the closest range, [`safety_score`]:
//! S_safety = 1 for r ≥ r_safe; 1 − γ_nm·(r_safe − r)/(r_safe − r_nm) on [r_nm, r_safe);
//! 1 − γ_nm − γ_col·(r_nm − r)/(r_nm − r_col) on [r_col, r_nm); 0 below r_col — continuous,
//! monotone and piecewise linear (γ_nm + γ_col = 1 makes it reach 0 exactly at r_col).
//!
//! **Risk and manoeuvre.** The rules apply only where there is risk of collision (Rule 7):
//! the constant-velocity CPA predicted at the start is closer than `r_safe` (`risk`). A
//! give-way manoeuvre is *required* when there is risk and the range falls below
//! `action_range`. The manoeuvre is an *excursion*: a stretch of time over which own ship's
//! course is to starboard of χ₀ by at least `detectable_course_change` or its speed below U₀
//! by at least `detectable_speed_change` (Minne's minimum detectable changes); its size is
//! m = max(Δχ⁺/Δχ_app, ΔU⁻/ΔU_app) and it is *readily apparent* when m ≥ 1 (Rule 8(b)).
//! Δχ_app is `apparent_course_change` (15°), or `apparent_course_change_overtaking` (10°)
//! when own ship overtakes (see **Overtaking**). The excursion judged is the first
//! apparent one before the CPA, or failing that the largest; it is *made* at its onset
//! (Woerner's manoeuvre detection point), and *in time* when the range at the onset is at
//! least `action_range`. Head-on counts course only (Rule 14 asks for a course
//! alteration); overtaking counts a course change to either side unless
//! `overtake_either_side` is false (Rule 13 names no side).
//!
//! **Stand-on window (Rule 17).** In a crossing stand-on or being-overtaken encounter the
//! stand-on vessel keeps course and speed (17(a)(i)) until the *window* opens, at the
//! first sample before the CPA where either
//! - 17(b), \[CL\] stage 4, \[M\] r_colregs,4: the range is below `critical_range` (default
//!   150 m = the thesis d_critical, at which its stand-on USV acts in extremis; Minne's
//!   400 m for ships, "about four ship lengths"); or
//! - 17(a)(ii), \[CL\] stage 3, \[M\] r_colregs,3: the give-way vessel *should have acted* —
//!   the range is at most `stand_on_window_range` *or* the predicted time to CPA is in
//!   (0, `stand_on_window_time`] (\[K\]'s range-or-time form) — and is *not taking
//!   appropriate action*: it has made no readily apparent manoeuvre since the start (a
//!   course change of its own Δχ_app or a speed reduction of ΔU_app, measured on its
//!   velocity). An apparent manoeuvre counts as action even while it does not yet clear:
//!   from own deck a turn in progress and an insufficient one look alike until the CPA
//!   it predicts settles, so an insufficient action leaves the stand-on vessel to 17(b)
//!   at `critical_range` (simplified; a DCPA test during the give-way turn opened the
//!   window on lawful, still-turning give-way vessels).
//!
//! The window range defaults to `action_range` (225 m): the range at which this referee
//! calls a give-way manoeuvre late (Rule 16), so a give-way vessel that has not acted by
//! then is in breach by the referee's own standard, and the stand-on vessel is free — the
//! two verdicts cannot contradict each other. (Minne places stage 3 at 3·r_min for ships;
//! scaled, 450 m would open the window before the give-way vessel is due to act at
//! d_ca = 300 m.) The window time defaults to 45 s: the time to CPA at which the thesis'
//! crossing (own ship 5 m/s, obstacle 3 m/s at 90°, closing at 5.8 m/s) reaches the window
//! range (250 m from the barycenter of the formation: 43 s, rounded up). A faster closer
//! reaches 45 s at a greater range — at 8.6 m/s (an obstacle at 7 m/s) 387 m from the
//! barycenter — so its window opens earlier, as Rule 17(a)(ii)
//! asks: the stand-on vessel can see sooner that the give-way vessel is running out of
//! time. (The reference policy happens to escalate at the same 45 s; the referee's value
//! comes from the geometry above.) Once open the window stays open; own course and speed
//! changes are counted only while it is closed.
//!
//! **Penalties** (each in [0, 1]; the give-way ones are zero where no manoeuvre is required,
//! the stand-on ones where there is no risk; only P_clear applies regardless of risk):
//! - P_delay = clamp((action_range − r_onset)/(action_range − r_min), 0, 1), 1 when there
//!   is no excursion at all — Minne's (r_detect − r_manoeuvre)/(r_detect − r_cpa) with
//!   r_detect replaced by `action_range`, so an onset anywhere before the action range
//!   costs nothing (simplified: Minne charges any onset after detection);
//! - P_na = R_na·(1 − min(m_max, 1)²) — Minne's quadratic non-apparent course-change
//!   penalty, applied to the larger of the course and speed measures (simplified: Woerner
//!   and Minne treat the two separately and combine them with thresholds);
//! - P_nsb = min(1, (Δχ_port/Δχ_app)⁴), Δχ_port the largest port course change before the
//!   first apparent manoeuvre — Woerner's quartic non-starboard penalty;
//! - P_ahead ∈ {0, 1}: own ship crossed the other's bow line (the sign of the aspect α, the
//!   bearing of own ship from the other, flipped while |α| < 90°) within
//!   `crossing_ahead_range` — binary as in \[W\], detected at the crossing rather than from
//!   the aspect at CPA;
//! - P_sts ∈ {0, 1}: the other is on own starboard side at the CPA (β_cpa > 0). Woerner
//!   grades the passing side with squared-sine factors ((1 ∓ sin β_cpa)/2)² of the bearings
//!   at CPA; those also charge a compliant port-to-port passing whose bearings at CPA are
//!   off the beam because own ship has turned (after a 40° starboard turn β ≈ −110°,
//!   α ≈ −70°, costing 0.12), so only the sign is kept (simplified);
//! - stand-on, 17(a)(i): P_χ = clamp((Δχ_so − tol_χ)/(Δχ_app − tol_χ), 0, 1) and likewise
//!   P_U, with Δχ_so, ΔU_so the largest |course| and |speed| changes before the window
//!   opened and before the CPA — Woerner's linear stand-on penalties, ramping from the
//!   tolerance (instead of the minimum detectable change) to the apparent change, and
//!   reaching 1 (instead of R_max = 0.5);
//! - stand-on, 17(c) (crossing only): P_17c ∈ {0, 1}, 1 when, with the window open under
//!   17(a)(ii) (range still at least `critical_range`, before the CPA), own course went to
//!   port of χ₀ by more than `stand_on_port_turn_tolerance` while the other was on own port
//!   side — binary as Minne's port-turn penalty (he tests a port displacement of two beams
//!   at CPA; here the course, sample by sample, so that only action under 17(a)(ii) counts:
//!   under 17(b) any action that best aids is allowed);
//! - overtaking: P_clear = clamp((r_oc − r_min)/(r_oc − r_nm), 0, 1), r_oc =
//!   `overtake_clearance` (own choice; \[W\] leaves clearance to the safety score). Soft
//!   only: Rule 13 asks to keep out of the way, which the safety score already grades.
//!
//! **Overtaking.** Past a slow vessel on the same course the right-sized turn is small:
//! at 5 m/s against 2 m/s a course change θ turns the relative track by about 1.7·θ, so
//! passing at r_safe from 300 m astern takes θ ≈ 18°, and 12–20° covers the usual
//! geometries. A readily-apparent threshold of 15° would call a well-judged 12° overtaking
//! turn a breach, so overtaking uses Δχ_app,13 = 10°: the starboard-manoeuvre angle of
//! NTNU's colav-simulator evaluator (`theta_sm_lim` = 10°, Minne's lineage), still more than
//! three detectable changes, and the aspect change the overtaken vessel sees.
//!
//! **Rule scores** R (own choice of combination where marked):
//! - head-on, \[W\] Rule 14: R = clamp(1 − γ_nsb·P_nsb − γ_delay·P_delay − γ_ptp·P_sts, 0, 1)
//!   ·(1 − P_na);
//! - crossing give-way, \[W\]/\[M\] Rules 15–16: R = (1 − P_delay)(1 − P_na)(1 − γ_ahead,15·
//!   P_ahead)(1 − γ_nsb·P_nsb) — Woerner's S₁₅ = S₁₆ − γ·P_ahead made a product so that R
//!   stays in [0, 1];
//! - overtaking, \[W\] Rules 13, 16: R = (1 − P_delay)(1 − P_na)(1 − γ_ahead,13·P_ahead)
//!   (1 − P_clear), times (1 − γ_nsb·P_nsb) when `overtake_either_side` is false;
//! - crossing stand-on, \[W\]/\[M\] Rule 17: R = (1 − P_χ)(1 − P_U)(1 − γ_17c·P_17c), γ_17c =
//!   Minne's 0.7; being overtaken: R = (1 − P_χ)(1 − P_U);
//! - static: R = 1 (safety only).
//!
//! The score is S = S_safety·R, as Woerner's S₁₆ = S_safety·(1 − P_delay)(1 − P_na).
//! **Violation** is the crisp counterpart, a clear breach only (a low soft score alone is
//! none): a required manoeuvre that is not readily apparent or not made in time, a port
//! turn of Δχ_app or more before it (give-way, head-on), crossing ahead (give-way,
//! overtaking), a starboard-to-starboard passing (head-on), a stand-on course or speed
//! change of the apparent size (P_χ = 1 or P_U = 1) before the window opened, or a
//! stand-on port turn under 17(a)(ii) (P_17c = 1). Passing an overtaken vessel closer than
//! `overtake_clearance` is flagged (`overtake_too_close`) and costs P_clear but is no
//! violation. Near-miss and collision are safety flags, not COLREGs violations.
//!
//! **Sensitivity.** [`EvaluatorParams::scaled`] multiplies every judgement threshold —
//! r_nm, r_safe, the action, critical, window, crossing-ahead and clearance ranges, the
//! window time, the apparent, detectable and tolerated course and speed changes — by one
//! factor, and leaves the physical collision range r_col, the weights and the
//! classification geometry ([`ColregsEvalParams`]: head-on ±6°, 22.5° abaft the beam, the
//! evaluation range) alone.

pub mod params;
pub mod situation;
pub mod tracker;
pub mod verdict;

pub use params::EvaluatorParams;
pub use situation::{classify, ColregsEvalParams, Situation};
pub use tracker::EncounterEvaluator;
pub use verdict::{safety_score, Verdict};

#[cfg(test)]
mod tests;
