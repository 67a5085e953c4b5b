"""Train a stable-baselines3 agent (PPO or SAC) on AOSoar-v0 over the native vector env.

    python -m aosoar_baselines.train --algo ppo --seed 0   # settings: configs/train_ppo.toml
    python -m aosoar_baselines.train --algo sac --timesteps 20000   # a shorter run

Writes into ``--out`` (default ``baselines/trained``): ``<algo>_<task>.zip`` (the model),
``<algo>_<task>_vecnormalize.pkl`` (observation statistics, when the config normalises),
``<algo>_<task>.json`` (the command, seed, decisions, wall time and the env's ``max_step_m``
that produced it), checkpoints under ``checkpoints/`` and TensorBoard logs under
``tensorboard/`` (``tensorboard --logdir``).
A progress bar shows the decisions done. ``<task>`` is a task path's file stem. An
``env_config`` key in the TOML names the env's configuration folder (a copy of ``configs/`` with
an aircraft, tunnel or wind of your own; relative to the TOML); unknown keys are an error.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
import tomllib

from ._configs import builtin

HERE = os.path.dirname(os.path.abspath(__file__))


def load_config(algo: str, path: str | None = None) -> dict:
    """The training settings for ``algo``, checked.

    Args:
        algo: ``"ppo"`` or ``"sac"`` (names the built-in file).
        path: a TOML of those keys; None: the built-in ``configs/train_<algo>.toml``.

    Returns:
        The settings: ``task``, ``num_envs``, ``total_timesteps``, ``hyperparameters`` and, if
        given, ``normalize_obs``, ``normalize_reward`` and ``env_config`` (a path from the
        TOML's folder).

    Raises:
        ValueError: a key missing or unknown, or ``num_envs`` or ``total_timesteps`` not a
            whole number >= 1.
    """
    path = path or builtin(f"train_{algo}.toml")
    with open(path, "rb") as f:
        cfg = tomllib.load(f)
    for key in ("task", "num_envs", "total_timesteps", "hyperparameters"):
        if key not in cfg:
            raise ValueError(f"{path}: missing key {key!r}")
    known = {"task", "num_envs", "total_timesteps", "hyperparameters", "normalize_obs",
             "normalize_reward", "env_config"}  # fmt: skip
    unknown = sorted(set(cfg) - known)
    if unknown:
        raise ValueError(
            f"{path}: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
        )
    if "env_config" in cfg:
        # The env's configuration folder (aircraft, tunnel, wind, ...), relative to this file.
        cfg["env_config"] = os.path.join(os.path.dirname(os.path.abspath(path)), cfg["env_config"])
    from aosoar_env._args import whole_number

    for key in ("num_envs", "total_timesteps"):
        cfg[key] = whole_number(cfg[key], f"{path}: {key}", 1)
    return cfg


def train(
    algo: str,
    *,
    seed: int = 0,
    timesteps: int | None = None,
    out: str = os.path.join(HERE, "trained"),
    config: str | None = None,
    progress: bool = True,
) -> dict:
    """Train an agent over the native vector env and save it (the files: the module's doc).

    Args:
        algo: ``"ppo"`` or ``"sac"``.
        seed: the seed of the envs and of the learner.
        timesteps: the decisions to train for (None: the settings' ``total_timesteps``).
        out: the folder to write into (default ``baselines/trained``).
        config: the training settings' TOML (None: ``configs/train_<algo>.toml``;
            :func:`load_config`).
        progress: show a progress bar.

    Returns:
        The run's record, as written to ``<algo>_<task>.json``.

    Raises:
        ValueError: an unknown ``algo``, or bad settings (:func:`load_config`).
    """
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import CheckpointCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from aosoar_env.sb3 import AOSoarSB3VecEnv

    if algo not in ("ppo", "sac"):
        raise ValueError(f"algo: {algo!r} is not 'ppo' or 'sac'")
    cfg = load_config(algo, config)
    hp = dict(cfg["hyperparameters"])
    net_arch = hp.pop("net_arch", [64, 64])
    total = int(timesteps or cfg["total_timesteps"])
    task = cfg["task"]
    # The Rust batch uses both cores while the learner waits; one torch thread avoids contention.
    torch.set_num_threads(1)
    os.makedirs(out, exist_ok=True)
    base = AOSoarSB3VecEnv(int(cfg["num_envs"]), task, config=cfg.get("env_config"))
    venv = VecMonitor(base)
    norm_obs, norm_reward = cfg.get("normalize_obs", False), cfg.get("normalize_reward", False)
    if norm_obs or norm_reward:
        venv = VecNormalize(
            venv, norm_obs=norm_obs, norm_reward=norm_reward, gamma=hp.get("gamma", 0.99)
        )
    venv.seed(seed)
    cls = PPO if algo == "ppo" else SAC
    model = cls(
        "MlpPolicy",
        venv,
        seed=seed,
        device="cpu",
        verbose=0,
        tensorboard_log=os.path.join(out, "tensorboard"),
        policy_kwargs={"net_arch": list(net_arch)},
        **hp,
    )
    from .benchmark import file_label

    name = f"{algo}_{file_label(task)}"
    checkpoints = CheckpointCallback(
        save_freq=max(1, 50_000 // int(cfg["num_envs"])),
        save_path=os.path.join(out, "checkpoints"),
        name_prefix=name,
        save_vecnormalize=True,
    )
    t0 = time.perf_counter()
    model.learn(
        total_timesteps=total, callback=checkpoints, progress_bar=progress, tb_log_name=name
    )
    wall = time.perf_counter() - t0
    model_path = os.path.join(out, f"{name}.zip")
    model.save(model_path)
    record = {
        "algo": algo,
        "task": task,
        "seed": seed,
        "decisions": total,
        "wall_time_s": round(wall, 1),
        "command": "python -m aosoar_baselines.train " + shlex.join(sys.argv[1:]),
        "config": cfg,
        "model": os.path.basename(model_path),
        # The delta action's largest move it learned with (aosoar_baselines.sb3_models rescales
        # its actions in an env whose max_step_m differs).
        "max_step_m": base.max_step_m,
    }
    if isinstance(venv, VecNormalize):
        stats = os.path.join(out, f"{name}_vecnormalize.pkl")
        venv.save(stats)
        record["vecnormalize"] = os.path.basename(stats)
    with open(os.path.join(out, f"{name}.json"), "w") as f:
        json.dump(record, f, indent=2)
    return record


def main(argv: list[str] | None = None) -> int:
    """The command line: train, then print the run's record (without its settings).

    Args:
        argv: the arguments (None: ``sys.argv[1:]``).

    Returns:
        The exit status, 0.
    """
    parser = argparse.ArgumentParser(
        prog="python -m aosoar_baselines.train",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--algo", choices=("ppo", "sac"), required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timesteps", type=int, default=None, help="decisions (default: config)")
    parser.add_argument("--config", default=None, help="TOML (default: configs/train_<algo>.toml)")
    parser.add_argument("--out", default=os.path.join(HERE, "trained"))
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    record = train(
        args.algo,
        seed=args.seed,
        timesteps=args.timesteps,
        out=args.out,
        config=args.config,
        progress=not args.no_progress,
    )
    print(json.dumps({k: v for k, v in record.items() if k != "config"}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
