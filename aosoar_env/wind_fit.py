"""Fit the built-in wind model's physical parameters to a gridded field (``aosoar fit-wind``).

The fit changes only what the model is made of (``configs/wind.toml``): the hall pressure the
ramp's blockage raises in front of the nozzle and its decay downstream, the nozzle's boundary
layer, the mixing layers' growth and the reverse flow of the separated region; never a
correction map. It minimises, over the field's nodes in the soaring box (1 m behind to 1.5 m
ahead of the ramp's top edge, 0.3-1.5 m above it, where the field's speed is at least 0.8 of the
jet's: the validation box of ``docs/wind.md``),

    J = flow-angle MAE (deg) + speed MAE (% of the field's speed)

with SciPy's bounded Nelder-Mead on the parameters scaled to their ranges, plus two terms that
keep it physical:

* a prior: ``prior_weight * sum(((p - p_config) / range_p)^2)``, the configured values being
  the sourced ones (``configs/wind.toml``); a parameter the box hardly sees (the mixing layers,
  the separated region: the box is the jet's core) then stays where its source put it instead of
  running to a bound for a hundredth of a degree;
* a guard (with ``check`` fields, unless ``guard=False``): the parameters are the tunnel's, so
  the other fields bound the fit. A point where a check field's flow-angle MAE worsens by more
  than the fitted field's improves, or its speed MAE does, is penalised by the excess (times
  10); the fit stops where the other fields' evidence starts to disagree.

Every evaluation is a fresh solve of the model (about 0.3-1 s per field: the fitted one and,
with the guard, each check). The report gives every field's errors before and after.

    from aosoar_env.wind_fit import fit_wind
    result = fit_wind("2d_ojf_213_8.5.csv", slope_deg=21.3, jet_speed_mps=8.5,
                      check=[("2d_ojf_252_8.0.csv", 25.2, 8.0)])
    result.write_toml("my_configs/wind.toml")
    result.plot("my_configs/wind_fit.png")
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._args import config_folder

#: The parameters a fit may change (``section.key`` of ``configs/wind.toml``).
PARAMETERS = tuple(p[0] for p in _core.WindComparison.parameter_keys())


@dataclass(frozen=True)
class FieldReport:
    """One field's errors, before (the configuration's parameters) and after the fit.

    Attributes:
        name: the field's file.
        slope_deg: the slope it was made at, deg.
        jet_speed_mps: the jet speed it was made at (and is compared at), m/s.
        fitted: whether the fit minimised this field's error (else it is a check).
        before, after: (flow-angle MAE deg, speed MAE %).
        points: the nodes compared.
    """

    name: str
    slope_deg: float
    jet_speed_mps: float
    fitted: bool
    before: tuple[float, float]
    after: tuple[float, float]
    points: int


@dataclass
class FitResult:
    """What :func:`fit_wind` found.

    Attributes:
        before, values: the parameters (``section.key`` -> value) of the configuration and
            after the fit.
        fields: the fitted field's report first, then the checks'.
        evaluations: model solves the fit took.
        config: the configuration folder it started from (None: the built-in ``configs/``).
    """

    before: dict[str, float]
    values: dict[str, float]
    fields: list[FieldReport]
    evaluations: int
    config: str | None = None
    _comparisons: list = field(default_factory=list, repr=False)

    def table(self) -> str:
        """A markdown table of the parameters and of each field's errors before and after."""
        lines = ["| parameter | before | after | range |", "| --- | --- | --- | --- |"]
        bounds = {k: (lo, hi) for k, lo, hi in _core.WindComparison.parameter_keys()}
        for k, v in self.values.items():
            lo, hi = bounds[k]
            lines.append(f"| `{k}` | {self.before[k]:.4g} | {v:.4g} | {lo:g}-{hi:g} |")
        lines += [
            "",
            "| field | role | points | flow-angle MAE before / after | speed MAE before / after |",
            "| --- | --- | --- | --- | --- |",
        ]
        for f in self.fields:
            role = "fitted" if f.fitted else "check"
            lines.append(
                f"| {os.path.basename(f.name)} ({f.slope_deg:g} deg, {f.jet_speed_mps:g} m/s)"
                f" | {role} | {f.points} | {f.before[0]:.2f} / {f.after[0]:.2f} deg"
                f" | {f.before[1]:.1f} / {f.after[1]:.1f} % |"
            )
        return "\n".join(lines)

    def write_toml(self, path: str | os.PathLike) -> str:
        """Write a copy of the configuration's ``wind.toml`` with the fitted values (each line's
        comment says so and keeps the old value); returns the path."""
        text = _core.WindComparison.wind_toml(self.config)
        fitted = os.path.basename(self.fields[0].name)
        for key, value in self.values.items():
            section, name = key.split(".")
            text = _replace_value(
                text,
                section,
                name,
                f"{value:.6g}",
                f"fitted by aosoar fit-wind to {fitted} (was {self.before[key]:g})",
            )
        path = os.fspath(path)
        os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
        return path

    def plot(self, path: str | os.PathLike) -> str:
        """The fields and the model after the fit, and their differences before and after: one
        row per field; returns the path."""
        from .plots import wind_fit_figure

        return wind_fit_figure(self, os.fspath(path))


def _replace_value(text: str, section: str, name: str, value: str, comment: str) -> str:
    """``name = ...`` inside ``[section]`` of a TOML text set to ``value`` with ``comment``."""
    out, current, done = [], None, False
    for line in text.splitlines(keepends=True):
        m = re.match(r"\s*\[([^\]]+)\]", line)
        if m:
            current = m.group(1).strip()
        elif current == section and re.match(rf"\s*{re.escape(name)}\s*=", line):
            line = f"{name} = {value}  # {comment}\n"
            done = True
        out.append(line)
    if not done:
        raise ValueError(f"wind.toml: no key {section}.{name} to set")
    return "".join(out)


def _comparison(spec, config, box: dict):
    path, slope, jet = spec
    return _core.WindComparison(os.fspath(path), float(slope), float(jet), config=config, **box)


def fit_wind(
    field: str | os.PathLike,
    *,
    slope_deg: float,
    jet_speed_mps: float,
    parameters: tuple[str, ...] | list[str] | None = None,
    check: list[tuple[str | os.PathLike, float, float]] = (),
    max_evaluations: int = 150,
    config: str | os.PathLike | None = None,
    progress: bool = True,
    x_from_edge_m: tuple[float, float] | None = None,
    z_above_edge_m: tuple[float, float] | None = None,
    guard: bool = True,
    prior_weight: float = 2.0,
) -> FitResult:
    """Fit the wind model's physical parameters to a gridded field.

    Args:
        field: a CSV in the format of ``../shared/data/ojf-cfd/`` (columns x, z, v_x, v_z), its
            ramp found in its solid cells and put on the tunnel's top edge.
        slope_deg: the slope the field was made at, deg.
        jet_speed_mps: the jet speed it was made at, m/s (the model is compared at it).
        parameters: which of :data:`PARAMETERS` to fit (``section.key`` or ``key``); default all.
        check: other fields ``(path, slope_deg, jet_speed_mps)`` whose errors are reported
            before and after, not fitted.
        max_evaluations: the most model solves the fit may take.
        config: the configuration folder whose ``wind.toml`` and tunnel the fit starts from.
        progress: show a progress bar of the solves.
        x_from_edge_m, z_above_edge_m: the comparison box relative to the top edge, m.
        guard: keep each check field from worsening more than the fitted one improves, in angle
            and in speed (each evaluation then solves at the check fields' slopes too).
        prior_weight: the prior's weight, in J's units (deg + %) per parameter's full range
            squared; 0 fits freely.

    Returns:
        A :class:`FitResult`.

    Raises:
        ValueError: a field that cannot be read or placed, a box with no node of it inside, an
            unknown parameter.
    """
    try:
        from scipy.optimize import minimize
    except ImportError as e:
        raise ImportError(
            "fit_wind needs SciPy: pip install 'aosoar-env[fit]' (or pip install scipy)"
        ) from e
    from tqdm import tqdm

    if not (math.isfinite(prior_weight) and prior_weight >= 0):
        raise ValueError(f"prior_weight: {prior_weight} must be a number >= 0")
    if int(max_evaluations) < 1:
        raise ValueError(f"max_evaluations: {max_evaluations} must be at least 1")
    config = config_folder(config)
    box = {}
    if x_from_edge_m is not None:
        box["x_from_edge_m"] = [float(v) for v in x_from_edge_m]
    if z_above_edge_m is not None:
        box["z_above_edge_m"] = [float(v) for v in z_above_edge_m]
    fitted = _comparison((field, slope_deg, jet_speed_mps), config, box)
    checks = [_comparison(c, config, box) for c in check]
    known = {k: (lo, hi, v) for k, lo, hi, v in fitted.parameters()}
    names = []
    for p in parameters or known:
        full = p if p in known else next((k for k in known if k.split(".")[1] == p), None)
        if full is None:
            raise ValueError(f"parameters: {p!r} is not one of {', '.join(known)}")
        names.append(full)
    lo = np.array([known[k][0] for k in names])
    hi = np.array([known[k][1] for k in names])
    before = {k: known[k][2] for k in names}
    x0 = (np.array([before[k] for k in names]) - lo) / (hi - lo)

    def values_of(x):
        return {k: float(v) for k, v in zip(names, lo + np.clip(x, 0, 1) * (hi - lo), strict=True)}

    def score(errors):
        return errors[0] + 100.0 * errors[1]

    bar = tqdm(total=max_evaluations, desc="model solves", unit="solve", disable=not progress)
    count = 0

    start = fitted.errors({})
    check_start = [c.errors({}) for c in checks] if guard else []

    def objective(x):
        nonlocal count
        count += 1
        bar.update()
        values = values_of(x)
        e = fitted.errors(values)
        j = score(e) + prior_weight * float(np.sum((np.clip(x, 0, 1) - x0) ** 2))
        gain = (max(start[0] - e[0], 0.0), max(start[1] - e[1], 0.0))
        for c, c0 in zip(checks if guard else [], check_start, strict=True):
            ce = c.errors(values)
            j += 10.0 * max(0.0, ce[0] - c0[0] - gain[0])
            j += 10.0 * 100.0 * max(0.0, ce[1] - c0[1] - gain[1])
        return j

    simplex = [x0] + [np.clip(x0 + 0.15 * np.eye(len(names))[i], 0, 1) for i in range(len(names))]
    for i in range(1, len(simplex)):  # a start at the upper bound steps down instead
        if np.allclose(simplex[i], x0):
            simplex[i] = np.clip(x0 - 0.15 * np.eye(len(names))[i - 1], 0, 1)
    res = minimize(
        objective,
        x0,
        method="Nelder-Mead",
        bounds=[(0.0, 1.0)] * len(names),
        options={
            "maxfev": max_evaluations,
            "initial_simplex": np.array(simplex),
            "xatol": 0.01,
            "fatol": 0.01,
        },
    )
    bar.close()
    values = values_of(res.x)
    reports = []
    for c, is_fitted in [(fitted, True)] + [(c, False) for c in checks]:
        b, a = c.errors({}), c.errors(values)
        reports.append(
            FieldReport(
                name=c.name,
                slope_deg=c.slope_deg,
                jet_speed_mps=c.jet_speed_mps,
                fitted=is_fitted,
                before=(b[0], 100.0 * b[1]),
                after=(a[0], 100.0 * a[1]),
                points=a[2],
            )
        )
    if not all(math.isfinite(v) for r in reports for v in (*r.before, *r.after)):
        raise ValueError("fit-wind: a non-finite error; the field or the box is not usable")
    return FitResult(
        before=before,
        values=values,
        fields=reports,
        evaluations=count,
        config=config,
        _comparisons=[fitted, *checks],
    )
