"""The side view of the tunnel that ``AOSoarEnv`` renders (``render_mode="rgb_array"``/``"human"``).

The picture is the tunnel seen from the side (from -y), drawn like
:func:`aosoar_env.plots.excess_updraft_map`: x runs leftwards on the page (the axis is inverted)
so the wind blows from left to right, z up, equal scales. It shows

* the excess updraft (updraft minus sink rate, m/s) of the *current* jet speed and slope, as
  filled contours (red: the aircraft climbs at zero throttle, blue: it sinks; blank: no glide is
  possible there, e.g. in solids or the separated region behind the crest), computed on a 3 cm
  grid once per (jet speed to 0.05 m/s, slope to 0.05 deg) and cached;
* the floor, the nozzle block with its opening, and the ramp at its current angle;
* the aircraft as a side-view glyph at true scale and position, turned by its true attitude;
* the setpoint (a cross) and the search region (dashed), the track of the last ``track_s``
  seconds: the position after each decision (dots) and, when the env's core records ticks
  (``env.unwrapped._core.trace_every > 0``, as :class:`aosoar_env.flightlog.FlightLog` with
  ``per="tick"`` sets it), the path between them;
* a line with the time (s), jet speed (m/s), slope (deg) and throttle (%).

Frames are ``HEIGHT x WIDTH = 480 x 720`` RGB ``uint8`` arrays.

The drawing uses matplotlib's object API on an Agg canvas (no pyplot, no global backend change)
for ``rgb_array``. ``human`` opens a pyplot window when matplotlib has an interactive backend;
without one (no display, or the backend forced to Agg) the env warns once, at construction, and
``render()`` then draws nothing, so headless scripts and Gymnasium's ``check_env`` still run.
"""

from __future__ import annotations

import functools
import os
import time
import warnings
from collections import deque
from dataclasses import dataclass

import numpy as np

from . import _core, physics

WIDTH, HEIGHT = 720, 480
"""Size of a rendered frame, pixels."""

DPI = 100
EXTENT = (-4.7, 0.6, -0.65, 3.0)
"""Default view ``(x_min, x_max, z_min, z_max)``, m, tunnel frame: the jet from the nozzle exit
to past the crest of a ramp at any slope of the tasks."""

EXCESS_LEVELS = np.linspace(-2.0, 2.0, 41)
"""Contour levels of the excess updraft, m/s (values beyond are clipped)."""

GRID_M = 0.03
_NON_GUI_BACKENDS = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}

# The aircraft's side-view glyph in body axes (FRD, m, from the centre of gravity): the
# Eclipson model C, 1.1 m span, ~0.8 m long, simplified to outlines.
_FUSELAGE = np.array(
    [
        [0.30, 0.0, 0.00],
        [0.24, 0.0, -0.045],
        [0.05, 0.0, -0.055],
        [-0.48, 0.0, -0.01],
        [-0.50, 0.0, 0.005],
        [-0.10, 0.0, 0.035],
        [0.22, 0.0, 0.04],
    ]
)
_FIN = np.array([[-0.36, 0.0, -0.01], [-0.48, 0.0, -0.17], [-0.53, 0.0, -0.17], [-0.50, 0.0, 0.0]])
_WING = np.array(
    [[0.09, -0.55, -0.055], [0.09, 0.55, -0.055], [-0.08, 0.55, -0.055], [-0.08, -0.55, -0.055]]
)
_TAILPLANE = np.array(
    [[-0.40, -0.2, -0.005], [-0.40, 0.2, -0.005], [-0.49, 0.2, -0.005], [-0.49, -0.2, -0.005]]
)


@dataclass(frozen=True)
class Tunnel:
    """What the side view draws of the tunnel's geometry (tunnel frame, m)."""

    floor_z: float
    nozzle_height_m: float
    ramp_hinge_x_m: float = 0.0


def tunnel(config: str | os.PathLike | None = None) -> Tunnel:
    """The floor height, nozzle height and ramp hinge the simulation uses: those of ``config``'s
    ``tunnel.toml``, else the built-in configuration's."""
    floor_z, nozzle_height_m, hinge_x = _core.tunnel_floor_and_nozzle(
        None if config is None else os.fspath(config)
    )
    return Tunnel(floor_z=floor_z, nozzle_height_m=nozzle_height_m, ramp_hinge_x_m=hinge_x)


def excess_grid(
    jet_speed_mps: float,
    slope_deg: float,
    extent: tuple[float, float, float, float] = EXTENT,
    resolution_m: float = GRID_M,
    config: str | os.PathLike | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, z, excess)``: the excess updraft (m/s) on a grid over ``extent`` (m), for the jet
    speed rounded to 0.05 m/s and the slope to 0.05 deg, cached (64 conditions)."""
    return _excess_grid(
        round(float(jet_speed_mps) / 0.05) * 0.05,
        round(float(slope_deg) / 0.05) * 0.05,
        tuple(float(v) for v in extent),
        float(resolution_m),
        None if config is None else os.fspath(config),
    )


@functools.lru_cache(maxsize=64)
def _excess_grid(jet_speed_mps, slope_deg, extent, resolution_m, config):
    x0, x1, z0, z1 = extent
    xg, zg = np.meshgrid(
        np.arange(x0, x1 + 1e-9, resolution_m), np.arange(z0, z1 + 1e-9, resolution_m)
    )
    excess = physics.excess_updraft(
        xg, zg, jet_speed_mps=jet_speed_mps, slope_deg=slope_deg, config=config
    )
    for a in (xg, zg, excess):
        a.flags.writeable = False  # shared by every caller of the cache
    return xg, zg, excess


def ramp_outline(top_edge: tuple[float, float], floor_z: float, hinge_x: float = 0.0) -> np.ndarray:
    """The ramp's side view as a closed polygon, (4, 2) of (x, z), m: the plate from the hinge
    (at ``hinge_x`` on the lower lip's height) to the top edge, and the closed space under it
    down to the floor."""
    x_top, z_top = top_edge
    return np.array([[hinge_x, 0.0], [x_top, z_top], [x_top, floor_z], [hinge_x, floor_z]])


def aircraft_outlines(
    x: float, z: float, roll_deg: float, pitch_deg: float, yaw_deg: float
) -> list[np.ndarray]:
    """The glyph's parts (wing, tailplane, fuselage, fin) projected on the side view, each an
    (n, 2) array of tunnel-frame (x, z), m, for the aircraft at (x, z) with its Euler angles
    (deg, relative to the local NED frame, whose x is the tunnel's x)."""
    phi, theta, psi = np.radians([roll_deg, pitch_deg, yaw_deg])
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    # Rows of the body-to-NED rotation for north (= tunnel x) and down (= -tunnel z).
    north = np.array([ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp])
    down = np.array([-st, sf * ct, cf * ct])
    return [
        np.column_stack([x + part @ north, z - part @ down])
        for part in (_WING, _TAILPLANE, _FUSELAGE, _FIN)
    ]


class Track:
    """The recent track: the position after each decision and the recorded ticks (tunnel frame,
    m; times in s), over the last ``window_s`` seconds of the episode."""

    def __init__(self, window_s: float = 300.0):
        self.window_s = float(window_s)
        self._decisions: deque[tuple[float, float, float]] = deque()
        self._ticks: deque[tuple[np.ndarray, np.ndarray, np.ndarray]] = deque()

    def clear(self) -> None:
        self._decisions.clear()
        self._ticks.clear()

    def add_decision(self, time_s: float, x: float, z: float) -> None:
        self._decisions.append((float(time_s), float(x), float(z)))
        self._trim(float(time_s))

    def add_ticks(self, time_s, x, z) -> None:
        t = np.asarray(time_s, dtype=np.float64)
        if t.size:
            self._ticks.append((t, np.asarray(x, np.float64), np.asarray(z, np.float64)))
            self._trim(float(t[-1]))

    def _trim(self, now: float) -> None:
        start = now - self.window_s
        while self._decisions and self._decisions[0][0] < start:
            self._decisions.popleft()
        while self._ticks and self._ticks[0][0][-1] < start:
            self._ticks.popleft()

    def decisions(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, z) after each decision, oldest first."""
        a = np.array(self._decisions, dtype=np.float64).reshape(-1, 3)
        return a[:, 1], a[:, 2]

    def ticks(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, z) of the recorded ticks in the window, oldest first (empty if none)."""
        if not self._ticks:
            return np.empty(0), np.empty(0)
        t, x, z = (np.concatenate(c) for c in zip(*self._ticks, strict=True))
        keep = t >= t[-1] - self.window_s
        return x[keep], z[keep]


def interactive_backend() -> bool:
    """Whether matplotlib's backend (resolving it if need be) opens windows."""
    import matplotlib

    backend = matplotlib.get_backend().lower()
    return backend not in _NON_GUI_BACKENDS and not backend.startswith("module://")


def window_available(stacklevel: int = 3) -> bool:
    """:func:`interactive_backend`, with a warning when there is none (for ``human`` mode)."""
    if interactive_backend():
        return True
    import matplotlib

    warnings.warn(
        f"render_mode='human': matplotlib's backend {matplotlib.get_backend()!r} cannot open a"
        " window (no display?), so render() draws nothing. Use render_mode='rgb_array' for"
        " the frames, or set MPLBACKEND to an interactive backend such as TkAgg.",
        UserWarning,
        stacklevel=stacklevel,
    )
    return False


class SideView:
    """A figure of the tunnel's side view, updated in place for each frame.

    ``interactive=True`` draws in a pyplot window (``human`` mode; see
    :func:`window_available`), paced to ``fps`` frames per second of wall time; otherwise on
    an Agg canvas of its own. ``extent`` is the view ``(x_min, x_max, z_min, z_max)`` in m.
    """

    def __init__(
        self,
        *,
        extent: tuple[float, float, float, float] = EXTENT,
        interactive: bool = False,
        fps: float = 4.0,
        config: str | os.PathLike | None = None,
    ):
        self.extent = tuple(float(v) for v in extent)
        self.config = config
        self.fps = float(fps)
        self.tunnel = tunnel(config)
        self.interactive = bool(interactive)
        self._last_frame_time = 0.0
        self._conditions = None
        self._contours = None
        self._background = None  # (key, saved pixels) of everything but the moving parts
        self._build()

    def _build(self) -> None:
        import matplotlib.cm
        import matplotlib.colors
        from matplotlib.patches import Polygon, Rectangle

        size = (WIDTH / DPI, HEIGHT / DPI)
        if self.interactive:
            import matplotlib.pyplot as plt

            self.fig = plt.figure(figsize=size, dpi=DPI)
            self.fig.canvas.manager.set_window_title("AOSoar")
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self.fig = Figure(figsize=size, dpi=DPI)
            FigureCanvasAgg(self.fig)
        fig = self.fig
        ax = self.ax = fig.add_axes((0.075, 0.09, 0.80, 0.83))
        cax = fig.add_axes((0.89, 0.09, 0.018, 0.83))
        x0, x1, z0, z1 = self.extent
        floor, nozzle_top = self.tunnel.floor_z, self.tunnel.nozzle_height_m

        self._norm = matplotlib.colors.Normalize(EXCESS_LEVELS[0], EXCESS_LEVELS[-1])
        mappable = matplotlib.cm.ScalarMappable(self._norm, "RdBu_r")
        fig.colorbar(mappable, cax=cax, extend="both")
        cax.set_ylabel("excess updraft (m/s)", fontsize=8)
        cax.tick_params(labelsize=7)

        solid = dict(facecolor="0.55", edgecolor="0.3", linewidth=0.8, zorder=3)
        ax.add_patch(Rectangle((x0 - 1, z0 - 1), x1 - x0 + 2, floor - z0 + 1, **solid))
        ax.add_patch(Rectangle((0.0, floor), x1 + 1, -floor, **solid))
        ax.add_patch(Rectangle((0.0, nozzle_top), x1 + 1, z1 + 1, **solid))
        ax.plot([0.0, 0.0], [0.0, nozzle_top], color="0.3", ls="--", lw=0.8, zorder=3)
        ax.annotate(
            "",
            xy=(-0.05, nozzle_top - 0.15),
            xytext=(x1 - 0.05, nozzle_top - 0.15) if x1 > 0.3 else (0.35, nozzle_top - 0.15),
            arrowprops=dict(arrowstyle="->", color="0.2", lw=1.2),
            zorder=4,
        )
        ax.text(
            0.02,
            nozzle_top - 0.28,
            "wind",
            ha="right",
            va="top",
            fontsize=7,
            color="0.2",
            zorder=4,
        )
        self._ramp = Polygon(
            ramp_outline((-2.0, 1.0), floor),
            closed=True,
            facecolor="saddlebrown",
            edgecolor="0.15",
            linewidth=0.8,
            zorder=3,
        )
        ax.add_patch(self._ramp)
        (self._region,) = ax.plot([], [], color="k", ls="--", lw=0.7, alpha=0.6, zorder=4)
        (self._ticks,) = ax.plot([], [], color="0.15", lw=0.7, alpha=0.7, zorder=5)
        (self._decisions,) = ax.plot([], [], ".", color="k", ms=3, zorder=5)
        (self._setpoint,) = ax.plot(
            [], [], "X", color="gold", mec="k", mew=0.8, ms=9, zorder=7, label="setpoint"
        )
        colours = ("0.85", "0.85", "0.95", "0.95")
        self._glyph = [
            Polygon(np.zeros((3, 2)), closed=True, fc=c, ec="k", lw=0.9, zorder=6) for c in colours
        ]
        for part in self._glyph:
            ax.add_patch(part)
        self._text = fig.text(0.075, 0.945, "", fontsize=9, family="monospace")
        self._note = ax.text(
            0.99, 0.98, "", transform=ax.transAxes, ha="right", va="top", fontsize=9,
            color="firebrick", weight="bold", zorder=8,
        )  # fmt: skip
        # What moves from frame to frame. Off-screen these are drawn over a saved background
        # (the rest changes only with the conditions), ~10x faster than redrawing everything.
        self._moving = [self._ticks, self._decisions, *self._glyph, self._setpoint, self._note]
        for artist in (*self._moving, self._text):
            artist.set_animated(not self.interactive)

        ax.set_xlim(x0, x1)
        ax.set_ylim(z0, z1)
        ax.invert_xaxis()  # the wind blows from left (nozzle side, +x) to right on the page
        ax.set_aspect("equal", anchor="W")
        ax.set_xlabel("x (m, upstream; nozzle exit at 0)", fontsize=8)
        ax.set_ylabel("z (m, above the lower lip)", fontsize=8)
        ax.tick_params(labelsize=7)
        if self.interactive:
            import matplotlib.pyplot as plt

            plt.show(block=False)

    def _draw_conditions(self, jet_speed: float, slope_deg: float) -> None:
        key = (round(jet_speed / 0.05), round(slope_deg / 0.05))
        if key == self._conditions:
            return
        xg, zg, excess = excess_grid(jet_speed, slope_deg, self.extent, GRID_M, self.config)
        if self._contours is not None:
            self._contours.remove()
        self._contours = self.ax.contourf(
            xg,
            zg,
            np.clip(excess, EXCESS_LEVELS[0], EXCESS_LEVELS[-1]),
            levels=EXCESS_LEVELS,
            cmap="RdBu_r",
            norm=self._norm,
            zorder=1,
        )
        self._conditions = key

    def draw(
        self,
        sample: dict,
        *,
        top_edge: tuple[float, float],
        region: tuple[tuple[float, float], tuple[float, float]] | None = None,
        track: Track | None = None,
        note: str | None = None,
    ) -> np.ndarray | None:
        """Draw one frame of the state ``sample`` (``EnvCore.sample()``: 1-element columns of
        time, x, z, roll/pitch/yaw_deg, setpoint_x/z, throttle_pct, jet_speed, slope_deg), with
        the ramp's ``top_edge`` (x, z), the search ``region`` ((x0, x1), (z0, z1)) and the
        ``track``. Returns the (480, 720, 3) uint8 frame, or None in a window."""
        s = {k: float(np.asarray(v).reshape(-1)[-1]) for k, v in sample.items()}
        self._draw_conditions(s["jet_speed"], s["slope_deg"])
        self._ramp.set_xy(ramp_outline(top_edge, self.tunnel.floor_z, self.tunnel.ramp_hinge_x_m))
        if region is not None:
            (rx0, rx1), (rz0, rz1) = region
            self._region.set_data([rx0, rx1, rx1, rx0, rx0], [rz0, rz0, rz1, rz1, rz0])
        if track is not None:
            self._decisions.set_data(*track.decisions())
            self._ticks.set_data(*track.ticks())
        self._setpoint.set_data([s["setpoint_x"]], [s["setpoint_z"]])
        parts = aircraft_outlines(s["x"], s["z"], s["roll_deg"], s["pitch_deg"], s["yaw_deg"])
        for patch, xy in zip(self._glyph, parts, strict=True):
            patch.set_xy(xy)
        text = (
            f"t {s['time']:7.1f} s   jet {s['jet_speed']:5.2f} m/s   "
            f"slope {s['slope_deg']:5.2f} deg   throttle {s['throttle_pct']:5.1f} %"
        )
        self._text.set_text(text)
        self._note.set_text(note or "")
        if self.interactive:
            return self._show()
        canvas = self.fig.canvas
        key = (self._conditions, tuple(top_edge), None if region is None else tuple(region))
        if self._background is None or self._background[0] != key:
            canvas.draw()
            self._background = (key, canvas.copy_from_bbox(self.fig.bbox))
        canvas.restore_region(self._background[1])
        for artist in self._moving:
            self.ax.draw_artist(artist)
        self.fig.draw_artist(self._text)
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()

    def _show(self) -> None:
        import matplotlib.pyplot as plt

        self.fig.canvas.draw_idle()
        wait = self._last_frame_time + 1.0 / self.fps - time.perf_counter()
        plt.pause(max(wait, 1e-3))
        self._last_frame_time = time.perf_counter()

    def close(self) -> None:
        if self.interactive:
            import matplotlib.pyplot as plt

            plt.close(self.fig)
        self.fig = None
