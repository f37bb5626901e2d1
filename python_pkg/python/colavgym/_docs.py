"""The docstrings of the colavgym environments, with the defaults read from the native
config so that the numbers they quote are the numbers the environments use."""

from __future__ import annotations

import math
import textwrap

from colavgym import _native

_OBSERVATION_INTRO = """\
        ``float32``, ``{header} + {per_obstacle}·K`` entries (K = ``observed_obstacles``,
        default {k}, so {dim} entries), each divided by its scale and clipped to its range.
        The path frame is the frame of the barycenter's path point (angle γ_p).

"""

_OBSERVATION_OUTRO = """
        Vessel blocks i = 0, 1; obstacle blocks k hold the nearest obstacles first (surface
        distance), zero-padded. {single_note}The exact bounds are
        ``observation_space.low``/``high`` and the names ``observation_names``."""


def _observation_table() -> str:
    """The observation fields as a reST table, from the native field table (the one
    declaration of the observation, in ``colav_env::episode::observation``)."""
    rows = [("index", "name", "meaning", "scale", "range")]
    for f in _native.observation_fields():
        placeholder = {"vessel": "i", "obstacle": "k"}.get(f["group"])
        index = str(f["offset"])
        if placeholder:
            index += f" + {f['stride']}{placeholder}"
        scale = f"{f['scale']:g}" + ("" if f["unit"] == "1" else f" {f['unit']}")
        rows.append(
            (index, f["name"], f["meaning"], scale, f"[{f['low']:g}, {f['high']:g}]")
        )
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    rule = "  ".join("=" * w for w in widths)

    def line(r: tuple[str, ...]) -> str:
        return "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()

    body = [rule, line(rows[0]), rule, *map(line, rows[1:]), rule]
    return "\n".join(" " * 8 + x for x in body)


_COMMON = """
    Rewards
        Per agent step, the mean over its physics steps of
        ``+ progress·(v_b·e(γ_p))/U_d − cross_track·min(|y|/cross_track_scale, 1)
        − formation·min(‖σ̃_f‖/formation_scale, 1)
        − proximity·Σ max(0, 1 − d/proximity_range)² − sweep_limit·[sweep limit violated]
        − colregs·[port turn in a give-way or head-on situation]``, plus ``− collision`` on
        a collision and ``+ goal`` on reaching the last waypoint. Default weights
        (``reward=dict(...)`` overrides them by name): {reward}.

    Starting State
        By default every episode is a fresh encounter from the seeded sampler: a straight
        path of {path_length:g} m from the origin at a random angle, desired speed
        U_d = {speed:g} m/s, the barycenter on the first waypoint heading along the path at
        U_d{formation_start}, and one obstacle (or 2–{max_obstacles} for ``traffic``) on a
        collision course with the barycenter: time to CPA in {tcpa} s, miss distance in
        {miss} m, starting at least {min_start:g} m away. ``suite`` chooses the encounter
        kinds ({kinds}); ``scenario`` gives scenario files instead (the episode's RNG picks
        one per episode).

    Episode End
        Terminated on a collision ({collisions}) or on reaching the last waypoint. Truncated when the scenario's
        ``duration`` has elapsed (sampler default: path time × 1.3 = {duration:g} s). At
        the end, ``info["metrics"]`` holds the episode statistics (``STAT_NAMES``: return,
        length, success, collision code, minimum distances, COLREGs situation, cross-track
        and formation errors, …).

    Arguments
        ``gymnasium.make("{env_id}", **kwargs)`` with

        - ``action_level``: ``"guidance"`` (default), ``"vessel"`` or ``"actuator"``.
        - ``scenario``: a scenario file (TOML) or a built-in scenario by name (e.g.
          ``"thesis/05_head_on"``; ``colavgym scenarios`` lists them), or a list of them;
          their ``[config]`` applies.
        - ``suite``: ``"all"`` (default), an encounter kind, a list of kinds, or a dict of
          sampler parameters (``colavgym.default_sampler()``).
        - ``observed_obstacles``: K, the obstacles in the observation (0–{max_k}).
        - ``reward``: a dict of reward weights.
        - any ``EnvConfig`` field by name, nested as dicts, e.g. ``dt=0.05`` or
          ``usv={{"autopilot": {{"k_f": 0.4}}}}`` (``colavgym.default_config()`` lists them).
        - ``render_mode="rgb_array"``, ``render_size=(width, height)`` (default 400×400),
          ``render_span`` (metres across the view, default 800), ``render_overlay``
          (default ``True``: time, mode and closest obstacle distance on the frame).

        An unknown keyword raises ``TypeError`` naming it and the accepted ones; a bad
        value raises ``colavgym.ConfigError``. Precedence is defaults, then the
        scenario's ``[config]``, then the keywords. ``reset(options=...)`` uses no
        options (the vector env: ``reset_mask``); other keys are ignored with one
        warning per key.

    Vectorized environment
        ``gymnasium.make_vec("{env_id}", num_envs=N, num_threads=T)`` builds the native
        ``{vector_class}`` (not a ``SyncVectorEnv``): all N episodes are stepped in Rust on
        T threads with the GIL released, env i seeded with ``seed + i``, bit-identical to
        N single envs. ``autoreset_mode`` is next-step by default (``"same_step"`` and
        ``"disabled"`` too). ``render()`` draws the envs of ``render_indices`` (default
        env 0 only). Both envs have ``reference_action()``: the CAA/NSB baseline's
        action for the current state.

    Version History
        - v0: initial release (thesis plant, NSB guidance, CAA/COLREGs reference policy).
"""


def _defaults(num_vessels: int) -> dict[str, str]:
    cfg = _native.default_config(num_vessels)
    smp = _native.default_sampler()
    a = cfg["action"]
    k = cfg["observed_obstacles"]
    reward = ", ".join(
        f"{name} {value:g}" for name, value in sorted(cfg["reward"].items())
    )
    two = num_vessels == 2
    obstacle = [f for f in _native.observation_fields() if f["group"] == "obstacle"]
    header, per_obstacle = obstacle[0]["offset"], obstacle[0]["stride"]
    return {
        "k": str(k),
        "header": str(header),
        "per_obstacle": str(per_obstacle),
        "dim": str(header + per_obstacle * k),
        "offset": f"{a['max_course_offset']:.4g} rad ({math.degrees(a['max_course_offset']):.0f}°)",
        "speed_min": f"{a['speed_min']:g}",
        "speed_max": f"{a['speed_max']:g}",
        "reward": reward,
        "path_length": smp["path_length"],
        "speed": smp["speed"],
        "max_obstacles": str(smp["max_obstacles"]),
        "tcpa": f"[{smp['tcpa_range'][0]:g}, {smp['tcpa_range'][1]:g}]",
        "miss": f"[{smp['miss_distance_range'][0]:g}, {smp['miss_distance_range'][1]:g}]",
        "min_start": smp["min_start_distance"],
        "kinds": ", ".join(_native.ENCOUNTER_KINDS),
        "duration": smp["path_length"] / smp["speed"] * 1.3,
        "max_k": str(_native.MAX_OBSTACLES),
        "formation_start": " with the vessels in formation across the path"
        if two
        else "",
        "collisions": "a hull within ``vessel_radius`` of an obstacle's circle, an "
        "obstacle's circle touching the sweep span between the vessels, or the two hulls "
        "touching"
        if two
        else "the hull within ``vessel_radius`` of an obstacle's circle",
        "single_note": ""
        if two
        else "With one vessel the formation entries and the vessel-1 entries are 0. ",
    }


def env_doc(num_vessels: int, env_id: str, vector_class: str, description: str) -> str:
    """The docstring of the env with ``num_vessels`` vessels."""
    d = _defaults(num_vessels)
    per_vessel = "2 per vessel, " if num_vessels == 2 else ""
    action = f"""
    Action Space
        ``Box(-1, 1, (A,), float32)``; 0 is nominal and ±1 the ends of each range.

        - ``guidance`` (default, A = 2): ``[course offset, speed factor]``, the barycenter
          velocity reference that replaces LOS in the NSB path task: course = χ_LOS +
          a₀·{d["offset"]} (``action.max_course_offset``), speed {d["speed_min"]} … U_d …
          {d["speed_max"]} m/s. The CAA/NSB reference policy acts at exactly this level.
        - ``vessel`` (A = {2 * num_vessels}, {per_vessel}vessel 1 first): ``[surge, heading
          offset]`` into the autopilots (u_min … U_d … u_max; heading = path angle +
          a₁·``max_course_offset``){"; the NSB is bypassed, so the agent keeps formation" if num_vessels == 2 else ""}.
        - ``actuator`` (A = {2 * num_vessels}): per vessel ``[throttle, nozzle]`` into the water
          jets (RPM from min to max, nozzle ±27°); the autopilot is bypassed.
"""
    obs = (
        "\n    Observation Space\n"
        + _OBSERVATION_INTRO.format(**d)
        + _observation_table()
        + "\n"
        + _OBSERVATION_OUTRO.format(**d)
    )
    common = _COMMON.format(env_id=env_id, vector_class=vector_class, **d)
    return _wrap(description + "\n" + action + obs + "\n" + common)


def _wrap(text: str, width: int = 88) -> str:
    """Re-fills every paragraph and bullet to ``width`` (formatting the defaults in makes
    lines uneven); section titles and the table stay as they are."""
    out: list[str] = []
    block: list[str] = []
    indent = hang = ""

    def flush() -> None:
        if block:
            out.append(
                textwrap.fill(
                    " ".join(block),
                    width,
                    initial_indent=indent,
                    subsequent_indent=hang,
                    break_on_hyphens=False,
                    break_long_words=False,
                )
            )
            block.clear()

    in_table = False
    for line in text.split("\n"):
        stripped = line.strip()
        lead = line[: len(line) - len(line.lstrip())]
        if stripped.startswith("===="):
            flush()
            in_table = True
        if not stripped:
            in_table = False
        if in_table or not stripped or len(lead) <= 4:
            flush()
            out.append(line)
            continue
        if stripped.startswith("- ") or not block or len(lead) < len(hang):
            flush()
            indent, hang = lead, lead + ("  " if stripped.startswith("- ") else "")
        block.append(stripped)
    flush()
    return "\n".join(out)
