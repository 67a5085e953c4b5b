"""Type stubs of the Rust extension (``crates/aosoar-py``). Arrays are float64."""

import numpy as np
import numpy.typing as npt

__version__: str

_F = npt.NDArray[np.float64]

def sink_rate(airspeed: _F, config: str | None = None) -> _F: ...
def wind(
    x: _F,
    y: _F,
    z: _F,
    wind_speed: float,
    slope_deg: float,
    model: str = "builtin",
    csv_jet_speed: float | None = None,
    config: str | None = None,
) -> tuple[_F, _F, _F]: ...
def turbulence_intensity(
    x: _F, y: _F, z: _F, wind_speed: float, slope_deg: float, config: str | None = None
) -> _F: ...
def ramp_top_edge(slope_deg: float, config: str | None = None) -> tuple[float, float]: ...
def excess_updraft(
    x: _F,
    z: _F,
    wind_speed: float,
    slope_deg: float,
    model: str = "builtin",
    csv_jet_speed: float | None = None,
    config: str | None = None,
) -> _F: ...
def soaring_equilibria(
    wind_speed: float,
    slope_deg: float,
    dx: float = 0.02,
    model: str = "builtin",
    csv_jet_speed: float | None = None,
    config: str | None = None,
) -> dict[str, np.ndarray]: ...
def trim(
    airspeed: float, gamma_deg: float | None = None, config: str | None = None
) -> dict[str, float]: ...
def check_config(config: str) -> None: ...
