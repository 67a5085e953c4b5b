"""The benchmark's per-episode metrics, from a per-decision flight log: throttle, the times to
zero throttle, to soaring and to AOSearch's threshold, the stretches of soaring and the new spots,
the cost, and the distance to the soaring equilibria; after a task's fault (docs/faults.md), the
time to recover and the throttle spent. Each is defined in the doc of
:mod:`aosoar_baselines.benchmark` (its ``--help``).
"""

from __future__ import annotations

import functools

import numpy as np

SOARED_PCT = 1.0  # zero-throttle soaring is mean throttle < 1 % (logs without the
# env's own ``soared`` column; the env flags it with its task's ``soared_throttle_pct``, 1 %) ...
SOARED_FOR_S = 10.0  # ... for at least 10 s
RECOVERED_M = 0.1  # recovered from a fault: back within 0.1 m of the setpoint (x-z)


@functools.lru_cache(maxsize=256)
def _equilibria(
    jet_speed: float,
    slope_deg: float,
    region_from_edge,
    config: str | None = None,
    task: str | None = None,
) -> np.ndarray:
    from aosoar_env import physics

    eq = physics.soaring_equilibria(
        jet_speed_mps=jet_speed, slope_deg=slope_deg, config=config, task=task
    )
    keep = eq.stable.astype(bool)
    if region_from_edge is not None:
        (x0, x1), (z0, z1) = region_from_edge
        x_top, z_top = physics.ramp_top_edge(slope_deg, config=config)
        dx, dz = eq.x - x_top, eq.z - z_top
        keep &= (dx >= x0) & (dx <= x1) & (dz >= z0) & (dz <= z1)
    return np.column_stack([eq.x[keep], eq.z[keep]])


@functools.lru_cache(maxsize=16)
def task_region(task: str, config: str | None = None):
    """A task's search region relative to the ramp's top edge, ((x0, x1), (z0, z1)) in m."""
    from aosoar_env import _core

    return _core.task_settings(task, config)[0]


def equilibrium_distance(
    x: float,
    z: float,
    jet_speed: float,
    slope_deg: float,
    region_from_edge=None,
    config: str | None = None,
    task: str | None = None,
) -> float:
    """Distance (m) from (x, z) to the nearest stable zero-throttle equilibrium (inside
    ``region_from_edge``, if given) in ``task``'s wind (None: the wind model), the conditions
    rounded to 0.05 m/s and 0.05 deg (the band moves by about a centimetre in between)."""
    points = _equilibria(
        round(jet_speed * 20) / 20, round(slope_deg * 20) / 20, region_from_edge, config, task
    )
    if len(points) == 0:
        return float("nan")
    return float(np.min(np.hypot(points[:, 0] - x, points[:, 1] - z)))


@functools.cache
def _aosearch(config: str | None = None, variant: str | None = None) -> tuple[float, float]:
    """AOSearch's threshold and its smallest step (m), from ``config``'s ``aosearch.toml`` if
    it has one: those of ``variant``, by default the one the file selects."""
    from .aosearch import AOSearchConfig

    c = AOSearchConfig.for_folder(config, variant)
    return c.threshold, min(c.step_m)


def _variant_of(policy: str | None) -> str | None:
    """The AOSearch variant whose threshold a policy's metrics use (None: the file's)."""
    from .aosearch import AOSEARCH_VARIANTS

    return AOSEARCH_VARIANTS.get(policy)


# A change of conditions, for ``new_spots``: the rounding of the equilibria's cache.
CHANGED_JET_MPS, CHANGED_SLOPE_DEG = 0.05, 0.05


def soaring_stretches(t: np.ndarray, soaring: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) decision of each run of soaring decisions lasting at least 10 s (a lone
    5 s soaring decision is not one)."""
    dt = np.diff(np.concatenate([[0.0], t]))
    out, start, length = [], None, 0.0
    for k in range(len(t) + 1):
        if k < len(t) and soaring[k]:
            if start is None:
                start, length = k, 0.0
            length += dt[k]
            continue
        if start is not None and length >= SOARED_FOR_S - 1e-9:
            out.append((start, k - 1))
        start = None
    return out


def new_spots(log: dict, stretches: list[tuple[int, int]], min_move_m: float) -> int:
    """How many stretches began at a new spot after the conditions changed (the doc of
    :mod:`aosoar_baselines.benchmark`)."""
    count = 0
    for (a0, a1), (b0, _) in zip(stretches[:-1], stretches[1:], strict=True):
        moved = np.hypot(
            log["setpoint_x"][b0] - log["setpoint_x"][a1],
            log["setpoint_z"][b0] - log["setpoint_z"][a1],
        )
        changed = (
            abs(log["jet_speed"][b0] - log["jet_speed"][a0]) > CHANGED_JET_MPS
            or abs(log["slope_deg"][b0] - log["slope_deg"][a0]) > CHANGED_SLOPE_DEG
        )
        count += bool(moved >= min_move_m - 1e-9 and changed)
    return count


def fault_metrics(log: dict, fault: str, fault_time_s: float, termination: str | None) -> dict:
    """The robustness metrics of an episode whose first fault was ``fault`` at ``fault_time_s``
    (``""`` and NaN: none came): whether it crashed after it, the time from it to the end of the
    first decision after it that ended within :data:`RECOVERED_M` of its setpoint (in x and z;
    NaN if none did; the log's resolution is the decision), and the mean commanded throttle from
    the fault to the end (the throttle the fault cost)."""
    m = {
        "fault": fault,
        "fault_time_s": fault_time_s,
        "crashed_after_fault": 0,
        "recovery_s": float("nan"),
        "throttle_after_fault_pct": float("nan"),
    }
    if not fault:
        return m
    m["crashed_after_fault"] = int(termination is not None and "(after " in termination)
    t = np.asarray(log["time"], float)
    after = t > fault_time_s
    if not after.any():
        return m
    dist = np.hypot(
        np.asarray(log["x"]) - np.asarray(log["setpoint_x"]),
        np.asarray(log["z"]) - np.asarray(log["setpoint_z"]),
    )
    # A decision the flight ended in is no recovery.
    flown = np.ones(len(t), bool)
    if termination is not None:
        flown[-1] = False
    back = np.flatnonzero(after & flown & (dist < RECOVERED_M))
    if len(back):
        m["recovery_s"] = float(t[back[0]] - fault_time_s)
    # The decisions' throttle over the time after the fault (the decision it came in, in part).
    start = np.concatenate([[0.0], t[:-1]])
    span = np.clip(t - np.maximum(start, fault_time_s), 0.0, None)
    if span.sum() > 0:
        m["throttle_after_fault_pct"] = float(
            np.sum(span * np.asarray(log["throttle_pct"])) / span.sum()
        )
    return m


def episode_metrics(
    log: dict,
    termination: str | None,
    task: str | None = None,
    config: str | None = None,
    policy: str | None = None,
) -> dict:
    """The benchmark's per-episode metrics from a per-decision log (defined in the doc of
    :mod:`aosoar_baselines.benchmark`).

    Args:
        log: the per-decision log's columns (:class:`aosoar_env.flightlog.FlightLog`'s
            ``columns``).
        termination: why the episode ended before its horizon (None: it did not).
        task: the task flown: the equilibria are those of its wind inside its search region
            (None: of the wind model, anywhere).
        config: the configuration folder the episode was flown in (its equilibria, its
            AOSearch threshold).
        policy: the policy that flew it (``aosearch_ref``: its variant's threshold).

    Returns:
        The metrics by name: a row of ``results.csv`` but its policy, task and seed.
    """
    t = log["time"]
    dt = np.diff(np.concatenate([[0.0], t]))
    throttle = log["throttle_pct"]
    motor = log["motor_throttle_pct"] if "motor_throttle_pct" in log else throttle
    soaring = np.asarray(log["soared"], bool) if "soared" in log else motor < SOARED_PCT
    threshold, min_step_m = _aosearch(config, _variant_of(policy))
    stretches = soaring_stretches(t, soaring)
    start_soar = stretches[0][0] if stretches else None
    region = task_region(task, config) if task is not None else None
    dist = np.array(
        [
            equilibrium_distance(x, z, v, s, region, config, task)
            for x, z, v, s in zip(
                log["x"], log["z"], log["jet_speed"], log["slope_deg"], strict=True
            )
        ]
    )
    duration = float(t[-1]) if len(t) else 0.0
    weights = dt / dt.sum() if dt.sum() > 0 else dt
    m = {
        "duration_s": duration,
        "mean_throttle_pct": float(np.sum(weights * throttle)),
        "soaring_throttle_pct": float("nan"),
        "mean_motor_throttle_pct": float(np.sum(weights * motor)),
        "soaring_motor_throttle_pct": float("nan"),
        "time_to_zero_throttle_s": float("nan"),
        "time_to_soaring_s": float("nan"),
        "time_to_threshold_s": float("nan"),
        "threshold_throttle_pct": float("nan"),
        "soaring_fraction": float(np.sum(weights * soaring)),
        "soaring_onsets": len(stretches),
        "new_spots": new_spots(log, stretches, min_step_m),
        "mean_cost": float(np.sum(weights * log["cost"])),
        "crashed": int(termination is not None),
        "termination": termination or "",
        "mean_equilibrium_distance_m": float(np.nanmean(dist)) if len(dist) else float("nan"),
        "final_equilibrium_distance_m": float(dist[-1]) if len(dist) else float("nan"),
        "final_x_from_edge_m": float("nan"),
        "final_z_above_edge_m": float("nan"),
        "jet_speed_start": float(log["jet_speed"][0]) if len(t) else float("nan"),
        "slope_deg_start": float(log["slope_deg"][0]) if len(t) else float("nan"),
    }
    # A decision the flight ended in does not count: its mean is of a wreck's last seconds.
    flown = np.ones(len(t), bool)
    if termination is not None and len(t):
        flown[-1] = False
    if len(t):
        from aosoar_env import physics

        x_top, z_top = physics.ramp_top_edge(float(log["slope_deg"][-1]), config)
        m["final_x_from_edge_m"] = float(log["x"][-1] - x_top)
        m["final_z_above_edge_m"] = float(log["z"][-1] - z_top)
    zero = np.flatnonzero(soaring & flown)
    if len(zero):
        m["time_to_zero_throttle_s"] = float(t[zero[0]])
    under = np.flatnonzero(np.asarray(log["cost"]) < threshold)
    if len(under):
        m["time_to_threshold_s"] = float(t[under[0]])
        m["threshold_throttle_pct"] = float(throttle[under[0]])
    if start_soar is not None:
        # The stretch begins where the decision before it ended.
        m["time_to_soaring_s"] = float(t[start_soar] - dt[start_soar])
        part = slice(start_soar, None)
        m["soaring_throttle_pct"] = float(np.sum(dt[part] * throttle[part]) / np.sum(dt[part]))
        m["soaring_motor_throttle_pct"] = float(np.sum(dt[part] * motor[part]) / np.sum(dt[part]))
    return m
