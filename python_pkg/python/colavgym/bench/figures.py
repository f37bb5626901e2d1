"""The figures of a batch of episodes: what the bench's table, ``summary.json`` and the
demo's summary report (plain floats and dicts, ``None`` where a figure does not apply).

One :func:`summarize` serves every report; the reductions (Wilson intervals,
percentiles, the two COLREGs violation rates) are those of :mod:`colavgym.stats`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from colavgym import _native
from colavgym import stats as st
from colavgym.bench.runner import PolicyRun


def clearance(stats: Mapping[str, np.ndarray], num_vessels: int) -> np.ndarray:
    """Closest system–obstacle surface distance per episode [m]: the hulls' and, for
    the formation, the sweep span's."""
    c = np.asarray(stats["min_vessel_obstacle"], dtype=float).copy()
    if num_vessels == 2:
        c = np.fmin(c, stats["min_sweep_obstacle"])
    return c


def summarize(
    stats: Mapping[str, np.ndarray],
    config: Mapping[str, Any],
    num_vessels: int,
    *,
    reference_used: bool = True,
) -> dict[str, Any]:
    """The figures of one policy's episodes (``beyond_caa`` only when the reference
    policy ran, ``reference_used``)."""
    n = len(stats["collision"])
    out: dict[str, Any] = {"episodes": n}
    collision = stats["collision"] > 0
    success = stats["success"] > 0
    out["collision"] = st.rate(collision)
    out["collision"]["by_kind"] = {
        kind: int((stats["collision"] == code).sum())
        for code, kind in enumerate(_native.COLLISION_KINDS)
        if code > 0
    }
    out["timeout"] = st.rate(~success & ~collision)
    out["near_miss"] = st.rate(stats["near_miss"] > 0)
    out["clearance"] = st.percentiles(clearance(stats, num_vessels))
    out["min_barycenter_obstacle"] = st.percentiles(stats["min_barycenter_obstacle"])
    out["min_vessel_obstacle"] = st.percentiles(stats["min_vessel_obstacle"])
    out["success"] = st.rate(success)
    ttg = stats["time_to_goal"][success]
    out["time_to_goal"] = (
        {"mean": float(ttg.mean()), "median": float(np.median(ttg))}
        if ttg.size
        else None
    )
    out["cross_track_rms"] = st.mean(stats["cross_track_rms"])
    out["cross_track_max"] = st.percentiles(stats["cross_track_max"])
    out["formation_rms"] = st.mean(stats["formation_rms"]) if num_vessels == 2 else None
    out["return"] = st.mean(stats["return"])
    out["time_in_ca_mode"] = st.mean(stats["time_in_ca_mode"])
    out["agent_steps"] = int(np.nansum(stats["length"]))
    out.update(_sweep_limits(stats, config, num_vessels))
    out.update(_cable(stats, config, num_vessels))
    out["beyond_caa"] = st.rate(stats["beyond_caa"] > 0) if reference_used else None
    out["colregs"] = _colregs(stats, reference_used)
    return out


def _sweep_limits(
    stats: Mapping[str, np.ndarray], config: Mapping[str, Any], num_vessels: int
) -> dict[str, Any]:
    """Shares of episodes beyond the sweep's turn radius and distance band."""
    sweep = config.get("sweep_limits", {})
    turn = (
        st.rate(stats["min_turn_radius"] < sweep["min_turn_radius"])
        if "min_turn_radius" in sweep
        else None
    )
    band = None
    if num_vessels == 2 and {"min_distance", "max_distance"} <= set(sweep):
        band = st.rate(
            (stats["inter_vessel_min"] < sweep["min_distance"])
            | (stats["inter_vessel_max"] > sweep["max_distance"])
        )
    return {"turn_radius_violation": turn, "distance_band_violation": band}


#: Slack time [s] past which an episode's sweep no longer counts as intact.
SLACK_LIMIT = 10.0


def _cable(
    stats: Mapping[str, np.ndarray], config: Mapping[str, Any], num_vessels: int
) -> dict[str, Any]:
    """The towed cable's figures (``None`` without a cable): *sweep intact*, the share
    of episodes never over the working load and never slack for more than
    :data:`SLACK_LIMIT` s, and the percentiles of each episode's largest tension [N]."""
    if num_vessels != 2 or config.get("sweep", "cable") != "cable":
        return {"sweep_intact": None, "tension_max": None}
    intact = (stats["tension_over_limit_time"] <= 0.0) & (
        stats["cable_slack_time"] <= SLACK_LIMIT
    )
    return {
        "sweep_intact": st.rate(intact),
        "tension_max": st.percentiles(stats["tension_max"]),
    }


def class_figures(
    stats: Mapping[str, np.ndarray], sel: np.ndarray, beyond_caa: bool
) -> dict[str, Any]:
    """The figures of the episodes ``sel`` of one class: outcomes over all of them,
    COLREGs score and evaluator violations over those the evaluator scored."""
    scored = sel & st.evaluated(stats)
    k = int(scored.sum())
    collided = stats["collision"][sel] > 0
    return {
        "episodes": int(sel.sum()),
        "evaluated": k,
        "success_rate": float((stats["success"][sel] > 0).mean())
        if sel.any()
        else None,
        "collision": st.rate(collided),
        "collision_rate": float(collided.mean()) if sel.any() else None,
        "min_distance": st.percentiles(stats["min_barycenter_obstacle"][sel]),
        "port_turn_violation": st.rate(st.port_turn_violations(stats)[sel]),
        "score": st.mean(stats["colregs_score"][scored]) if k else None,
        "evaluator_violation": (
            st.rate(stats["colregs_violations"][scored] > 0) if k else None
        ),
        "beyond_caa": int((stats["beyond_caa"][sel] > 0).sum()) if beyond_caa else None,
        **_manoeuvre_figures(stats, sel),
    }


#: Classes of an episode by the compliance of its reactive obstacles (behaviour
#: ``colregs``): none reactive, all compliant, all late, all rogue, or a mix.
TRAFFIC_CLASSES = ("non_reactive", "compliant", "late", "rogue", "mixed")


def traffic_masks(stats: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The episodes of each of :data:`TRAFFIC_CLASSES`."""
    r = stats["reactive_obstacles"]
    late, rogue = stats["late_obstacles"], stats["rogue_obstacles"]
    reactive = r > 0
    return {
        "non_reactive": ~reactive,
        "compliant": reactive & (late == 0) & (rogue == 0),
        "late": reactive & (late == r),
        "rogue": reactive & (rogue == r),
        "mixed": reactive & (late < r) & (rogue < r) & ((late > 0) | (rogue > 0)),
    }


def _manoeuvre_figures(
    stats: Mapping[str, np.ndarray], sel: np.ndarray
) -> dict[str, Any]:
    """Near misses and who manoeuvred, over the episodes ``sel``: the own ship (a
    readily apparent manoeuvre by the evaluator), a reactive target (it gave way or
    acted in extremis), both."""
    if not sel.any():
        return {
            k: None
            for k in (
                "near_miss_rate",
                "own_manoeuvred",
                "target_manoeuvred",
                "both_manoeuvred",
            )
        }
    own = stats["own_manoeuvred"][sel] > 0
    target = stats["targets_manoeuvred"][sel] > 0
    return {
        "near_miss_rate": float((stats["near_miss"][sel] > 0).mean()),
        "own_manoeuvred": float(own.mean()),
        "target_manoeuvred": float(target.mean()),
        "both_manoeuvred": float((own & target).mean()),
    }


#: The groupings of the per-class figures, as keys of ``summary["colregs"]``.
GROUPINGS = ("by_situation", "by_sampled_kind", "by_traffic")


def class_masks(stats: Mapping[str, np.ndarray], key: str) -> dict[str, np.ndarray]:
    """The episodes of each class of grouping ``key`` of :data:`GROUPINGS`: the
    situation of the first encounter (by the evaluator; ``none`` always, the others
    when present), the encounter kind the sampler drew, the traffic class (when
    present)."""
    if key == "by_situation":
        situation = stats["situation"].astype(int)
        return {
            name: situation == code
            for code, name in enumerate(_native.SITUATIONS)
            if code == 0 or (situation == code).any()
        }
    if key == "by_sampled_kind":
        return dict(st.sampled_kind_masks(stats))
    if key == "by_traffic":
        return {name: sel for name, sel in traffic_masks(stats).items() if sel.any()}
    raise ValueError(f"class_masks: grouping {key!r} (expected one of {GROUPINGS})")


def _colregs(stats: Mapping[str, np.ndarray], beyond_caa: bool) -> dict[str, Any]:
    """COLREGs figures overall, per situation of the first encounter (by the
    evaluator), per encounter kind the sampler drew and per traffic class."""
    every = np.ones(len(stats["situation"]), dtype=bool)
    out: dict[str, Any] = {
        "all": class_figures(stats, every, beyond_caa),
        "port_turn_violation": st.rate(st.port_turn_violations(stats)),
    }
    for key in GROUPINGS:
        out[key] = {
            name: class_figures(stats, sel, beyond_caa)
            for name, sel in class_masks(stats, key).items()
        }
    return out


def paired(first: PolicyRun, other: PolicyRun) -> dict[str, Any]:
    """Paired collision comparison of ``other`` against ``first`` (same encounters)."""
    a = first.stats["collision"] > 0
    b = other.stats["collision"] > 0
    only_first, only_other = int((a & ~b).sum()), int((~a & b).sum())
    return {
        "against": first.name,
        "collisions_only_first": only_first,
        "collisions_only_this": only_other,
        "mcnemar_p": st.mcnemar_p(only_first, only_other),
    }


def avoidability_figures(r: PolicyRun) -> dict[str, Any]:
    """Collisions, how many were checked for avoidability and how many were avoidable."""
    collisions = int((r.stats["collision"] > 0).sum())
    k = len(r.avoidability)
    a = sum(bool(v["avoidable"]) for v in r.avoidability.values())
    return {
        "collisions": collisions,
        "checked": k,
        "avoidable": a,
        "share": a / k if k else None,
    }
