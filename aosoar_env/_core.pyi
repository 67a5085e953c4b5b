"""Type stubs of the Rust extension (``crates/aosoar-py``). Arrays are float64."""

from typing import final

import numpy as np
import numpy.typing as npt

__all__ = [
    "AOSoarError",
    "CONFIG_FILES",
    "ConfigError",
    "EnvCore",
    "FAULT_KINDS",
    "FieldError",
    "INFO_FIELDS",
    "OBSERVATION_FIELDS",
    "OBSERVATION_LEN",
    "SetpointError",
    "StateError",
    "VecEnvCore",
    "WindComparison",
    "__version__",
    "check_config",
    "excess_updraft",
    "fly",
    "ramp_top_edge",
    "sink_rate",
    "soaring_equilibria",
    "task_names",
    "task_settings",
    "trim",
    "tunnel_floor_and_nozzle",
    "turbulence_intensity",
    "wind",
    "wls_alloc",
]
__version__: str
# The files of a configuration folder the crates read.
CONFIG_FILES: list[str]
# The fault kinds' names, in the order of `info["fault_kind"]`.
FAULT_KINDS: list[str]
# The numbers of an env's `info`, in order: (name, entries).
INFO_FIELDS: list[tuple[str, int]]
# The entries of an observation, in order: (name, unit).
OBSERVATION_FIELDS: list[tuple[str, str]]
OBSERVATION_LEN: int

_F = npt.NDArray[np.float64]
# A condition of a reset's options: a number, or (time s, value) knots.
_Condition = float | list[tuple[float, float]]

class AOSoarError(ValueError): ...

class ConfigError(AOSoarError):
    file: str | None
    key: str
    allowed: tuple[float, float] | list[str] | None

class FieldError(ConfigError): ...
class SetpointError(AOSoarError): ...
class StateError(AOSoarError): ...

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
    task: str | None = None,
    wind: str | dict[str, object] | None = None,
) -> tuple[_F, _F, _F]: ...
def turbulence_intensity(
    x: _F, y: _F, z: _F, wind_speed: float, slope_deg: float, config: str | None = None
) -> _F: ...
def ramp_top_edge(slope_deg: float, config: str | None = None) -> tuple[float, float]: ...
def tunnel_floor_and_nozzle(config: str | None = None) -> tuple[float, float, float]: ...
def excess_updraft(
    x: _F,
    z: _F,
    wind_speed: float,
    slope_deg: float,
    model: str = "builtin",
    csv_jet_speed: float | None = None,
    config: str | None = None,
    task: str | None = None,
    wind: str | dict[str, object] | None = None,
) -> _F: ...
def soaring_equilibria(
    wind_speed: float,
    slope_deg: float,
    dx: float = 0.02,
    model: str = "builtin",
    csv_jet_speed: float | None = None,
    config: str | None = None,
    task: str | None = None,
    wind: str | dict[str, object] | None = None,
) -> dict[str, np.ndarray]: ...
def trim(
    airspeed: float, gamma_deg: float | None = None, config: str | None = None
) -> dict[str, float]: ...
def check_config(config: str) -> None: ...
def wls_alloc(
    g: npt.NDArray[np.float64],
    v: _F,
    u_min: _F,
    u_max: _F,
    wv: _F | None = None,
    wu: _F | None = None,
    u_pref: _F | None = None,
    gamma: float = 1e6,
    u_init: _F | None = None,
    max_iter: int = 100,
) -> tuple[_F, dict[str, object]]: ...
def fly(
    setpoint: list[float],
    seconds: float,
    wind_speed: float,
    slope_deg: float,
    seed: int = 0,
    turbulence: bool = True,
    every: int = 1,
    start: list[float] | None = None,
    config: str | None = None,
    wind: str | dict[str, object] | None = None,
) -> dict[str, object]: ...
def task_names() -> list[str]: ...
def task_settings(
    task: str,
    config: str | None = None,
) -> tuple[tuple[tuple[float, float], tuple[float, float]], tuple[float, float, float, float]]: ...

@final
class WindComparison:
    def __new__(
        cls,
        path: str,
        slope_deg: float,
        jet_speed_mps: float,
        placement: tuple[float, float] | None = None,
        x_from_edge_m: tuple[float, float] | list[float] | None = None,
        z_above_edge_m: tuple[float, float] | list[float] | None = None,
        min_speed_ratio: float | None = None,
        config: str | None = None,
    ) -> WindComparison: ...
    @staticmethod
    def parameter_keys() -> list[tuple[str, float, float]]: ...
    @staticmethod
    def wind_toml(config: str | None = None) -> str: ...
    def parameters(self) -> list[tuple[str, float, float, float]]: ...
    def errors(self, values: dict[str, float]) -> tuple[float, float, int]: ...
    def model(self, values: dict[str, float]) -> tuple[_F, _F]: ...
    def points(self) -> tuple[_F, _F, _F, _F]: ...
    @property
    def name(self) -> str: ...
    @property
    def slope_deg(self) -> float: ...
    @property
    def jet_speed_mps(self) -> float: ...

@final
class EnvCore:
    def __new__(
        cls,
        task: str,
        turbulence: bool = True,
        decision_period_s: float | None = None,
        horizon_s: float | None = None,
        config: str | None = None,
        wind: str | dict[str, object] | None = None,
    ) -> EnvCore: ...
    # The observation: float32, shape (OBSERVATION_LEN,).
    def reset(
        self,
        seed: int | None = None,
        jet_speed_mps: _Condition | None = None,
        slope_deg: _Condition | None = None,
        start_position_m: list[float] | None = None,
        standby: tuple[float, float] | None = None,
        turbulence_seed: int | None = None,
    ) -> tuple[npt.NDArray[np.float32], dict[str, object]]: ...
    def get_state(self) -> bytes: ...
    def set_state(self, state: bytes) -> None: ...
    @property
    def observation_bounds(self) -> tuple[list[float], list[float]]: ...
    def step(
        self, a: float, b: float, action_mode: str = "delta"
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, object]]: ...
    def trace(self) -> dict[str, _F]: ...
    trace_every: int
    def sample(self) -> dict[str, _F]: ...
    def region(self) -> tuple[tuple[float, float], tuple[float, float]]: ...
    def top_edge(self) -> tuple[float, float]: ...
    def setpoint(self) -> list[float]: ...
    @property
    def decision_period_s(self) -> float: ...
    @property
    def horizon_s(self) -> float: ...
    @property
    def max_step_m(self) -> float: ...
    @property
    def region_from_edge(self) -> tuple[tuple[float, float], tuple[float, float]]: ...
    @property
    def task_name(self) -> str: ...
    @property
    def cost_gains(self) -> tuple[float, float, float, float]: ...
    @property
    def soared_throttle_pct(self) -> float: ...

@final
class VecEnvCore:
    def __new__(
        cls,
        task: str,
        num_envs: int,
        action_mode: str = "delta",
        turbulence: bool = True,
        decision_period_s: float | None = None,
        horizon_s: float | None = None,
        threads: int | None = None,
        config: str | None = None,
        autoreset: str = "next_step",
        wind: str | dict[str, object] | None = None,
    ) -> VecEnvCore: ...
    # `obs` and `final_obs`: float32, shape (num_envs, OBSERVATION_LEN), written in place.
    def reset(
        self,
        seeds: list[int | None],
        obs: npt.NDArray[np.float32],
        mask: list[bool] | None = None,
        jet_speed_mps: _Condition | None = None,
        slope_deg: _Condition | None = None,
        start_position_m: list[float] | None = None,
        standby: tuple[float, float] | None = None,
        turbulence_seed: int | None = None,
    ) -> None: ...
    @property
    def observation_bounds(self) -> tuple[list[float], list[float]]: ...
    # "error" where an error ended the env's episode on the last step; `errors()` the message.
    def terminations(self) -> list[str | None]: ...
    def errors(self) -> list[str | None]: ...
    # For tests: env i's next step fails with `message`, as a controller or plant error would.
    def _fail_next_step(self, i: int, message: str) -> None: ...
    # Ctrl-C (any signal whose handler raises) rolls the step back whole and propagates.
    def step(
        self,
        actions: npt.NDArray[np.float64],
        obs: npt.NDArray[np.float32],
        reward: npt.NDArray[np.float64],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        info: npt.NDArray[np.float64],
        final_obs: npt.NDArray[np.float32],
    ) -> None: ...
    def current_info(self, out: npt.NDArray[np.float64]) -> None: ...
    @property
    def num_envs(self) -> int: ...
