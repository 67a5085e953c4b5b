"""PPO and SAC on AOSoar-v0 through Ray RLlib (new API stack), for runs beyond one machine.

    python -m aosoar_baselines.rllib --algo ppo --seed 0 --iterations 50 --out out/rllib/ppo_s0
    python -m aosoar_baselines.rllib --algo sac --seed 0 --timesteps 20000 --env-runners 2
    python -m aosoar_baselines.rllib --algo ppo --restore out/rllib/ppo_s0/checkpoint \
        --iterations 10
    python -m aosoar_baselines.rllib --throughput 1 2 --iterations 3   # decisions/s per runners

Needs the ``ray`` extra of aosoar-baselines (``pip install -e "./baselines[ray]"``; ``ray[rllib]``
and torch). Without
``--address`` it starts a Ray on this machine (``ray.init()``); ``--address auto`` joins a running
cluster (``ray start --head`` on one node, ``ray start --address=HEAD:6379`` on the others:
docs/scale-out.md).

Each env runner (a Ray actor, its own process) steps one native Rust batch of
``--envs-per-runner`` envs (:class:`aosoar_env.vector.AOSoarVectorEnv`, all stepped in Rust
threads with the GIL released; RLlib's ``gym_env_vectorize_mode="vector_entry_point"``, so RLlib
does not wrap single envs in a Python loop). Observations go through RLlib's ``MeanStdFilter``
(running mean and spread, merged over the env runners and saved in checkpoints), the counterpart
of the stable-baselines3 runs' ``VecNormalize``; rewards are multiplied by ``reward_scale``
(default 0.01: a decision's cost is tens, so that returns are of order one; RLlib's episode
returns are in these units, the benchmark's metrics are not affected).

Seeds: ``--seed`` seeds RLlib (``config.debugging(seed=...)``: torch, numpy and ``random`` in
the learner and in every env runner) and the envs: env i of env runner w starts on the episode
``reset(seed=(seed + w) * envs_per_runner + i)`` of a single env, so that no two envs of a run
fly the same episodes; later episodes follow each env's own stream. The same command on the same
machine repeats a run (tests/test_rllib.py checks one iteration).

Writes into ``--out``: ``checkpoint/`` (``Algorithm.save_to_path``; restore it with
``Algorithm.from_checkpoint``, or ``--restore`` to train on), ``progress.csv`` (one row per
iteration) and ``run.json`` (the command, seed, decisions, wall time).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shlex
import sys
import time

import numpy as np

#: The name RLlib's env runners make their env by (``ray.tune.registry.register_env``).
ENV_ID = "AOSoar-rllib"
#: The keys of ``env_config`` this module reads itself; every other key is an argument of
#: :class:`aosoar_env.vector.AOSoarVectorEnv` (``task``, ``turbulence``, ``horizon_s``, ...).
OWN_KEYS = ("num_envs", "reward_scale")
DEFAULT_REWARD_SCALE = 0.01

# RLlib's names for what configs/train_ppo.toml and configs/train_sac.toml give
# stable-baselines3 (the same values where the two libraries share a meaning).
PPO_DEFAULTS = {
    "lr": 3e-4,
    "gamma": 0.98,  # ~50 decisions (4 min) of look-ahead, as the SB3 runs
    "lambda_": 0.95,
    "clip_param": 0.2,
    "entropy_coeff": 0.0,
    "num_epochs": 10,
    "minibatch_size": 256,
    "train_batch_size_per_learner": 2048,  # decisions per iteration (SB3: 8 envs x 256 steps)
}
SAC_DEFAULTS = {
    "actor_lr": 3e-4,
    "critic_lr": 3e-4,
    "alpha_lr": 3e-4,
    "gamma": 0.98,
    "tau": 0.005,
    "train_batch_size_per_learner": 256,
    "num_steps_sampled_before_learning_starts": 2000,
    "replay_buffer_config": {"type": "EpisodeReplayBuffer", "capacity": 100_000},
}
NET_ARCH = [64, 64]


def _vector_wrapper():
    """:class:`SpreadSeeds`, defined on first use (Gymnasium's wrapper base class)."""
    from gymnasium.vector import VectorWrapper

    class SpreadSeeds(VectorWrapper):
        """An AOSoar vector env as an RLlib env runner uses it.

        RLlib resets env runner w's vector env with ``seed + w``; the native batch starts env i
        on ``seed + w + i``, so env runners' envs would share seeds. This resets it with
        ``(seed + w) * num_envs``: env i of runner w flies ``(seed + w) * num_envs + i``.
        Rewards are multiplied by ``reward_scale``."""

        def __init__(self, env, reward_scale: float):
            super().__init__(env)
            self.reward_scale = float(reward_scale)

        def reset(self, *, seed=None, options=None):
            if seed is not None:
                seed = int(seed) * self.num_envs
            return self.env.reset(seed=seed, options=options)

        def step(self, actions):
            obs, reward, terminated, truncated, infos = self.env.step(actions)
            return obs, reward * self.reward_scale, terminated, truncated, infos

    return SpreadSeeds


def make_env(env_config: dict):
    """RLlib's env creator: with ``num_envs`` in ``env_config`` (RLlib's vector entry point) the
    native batch of that many envs (wrapped by ``SpreadSeeds``); without it one ``AOSoarEnv``.
    Imports ``aosoar_env`` itself: env runners are separate processes."""
    from aosoar_env.env import AOSoarEnv
    from aosoar_env.vector import AOSoarVectorEnv

    cfg = dict(env_config)
    num_envs = cfg.pop("num_envs", None)
    reward_scale = cfg.pop("reward_scale", DEFAULT_REWARD_SCALE)
    if num_envs is None:
        return AOSoarEnv(**cfg)
    return _vector_wrapper()(AOSoarVectorEnv(int(num_envs), **cfg), reward_scale)


def register() -> None:
    """Register :func:`make_env` with Ray under :data:`ENV_ID` (before building an algorithm or
    restoring a checkpoint)."""
    from ray.tune.registry import register_env

    register_env(ENV_ID, make_env)


def obs_filter(env=None, spaces=None, device=None):
    """The env-to-module connector: RLlib's running mean/std filter of the observations."""
    from ray.rllib.connectors.env_to_module import MeanStdFilter

    return MeanStdFilter()


def build_config(
    algo: str,
    *,
    seed: int = 0,
    env_config: dict | None = None,
    num_env_runners: int = 1,
    num_envs_per_env_runner: int = 4,
    training: dict | None = None,
):
    """An RLlib ``PPOConfig`` / ``SACConfig`` on AOSoar-v0: ``env_config`` goes to the native
    batch (``task``, ``turbulence``, ``horizon_s``, ``decision_period_s``, ``reward_scale``...),
    ``training`` overrides :data:`PPO_DEFAULTS` / :data:`SAC_DEFAULTS`."""
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    if algo == "ppo":
        from ray.rllib.algorithms.ppo import PPOConfig as Config

        hp = dict(PPO_DEFAULTS)
    elif algo == "sac":
        from ray.rllib.algorithms.sac import SACConfig as Config

        hp = dict(SAC_DEFAULTS)
    else:
        raise ValueError(f"algo: {algo!r} is not 'ppo' or 'sac'")
    hp.update(training or {})
    register()
    env_config = {"task": "default", **(env_config or {})}
    config = (
        Config()
        .environment(ENV_ID, env_config=env_config)
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            gym_env_vectorize_mode="vector_entry_point",
            env_to_module_connector=obs_filter,
            # The Rust batch runs on its own threads; the learner's torch on one.
            num_cpus_per_env_runner=1,
        )
        .learners(num_learners=0)
        .training(**hp)
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=list(NET_ARCH)))
        .debugging(seed=int(seed))
    )
    if algo == "ppo":
        # As stable-baselines3's PPO rollouts: whole batches of per-env fragments.
        frag = max(1, hp["train_batch_size_per_learner"] // max(1, num_env_runners))
        config.env_runners(rollout_fragment_length=max(1, frag // num_envs_per_env_runner))
    return config


def _finite(x) -> bool:
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


def summary(result: dict) -> dict:
    """The numbers of one ``algo.train()`` result this module reports (NaN where absent)."""
    runners = result.get("env_runners", {})
    learner = result.get("learners", {}).get("default_policy", {})
    timers = result.get("timers", {})
    return {
        "iteration": result.get("training_iteration"),
        "decisions": runners.get("num_env_steps_sampled_lifetime", float("nan")),
        "decisions_this_iter": runners.get("num_env_steps_sampled", float("nan")),
        "episode_return_mean": runners.get("episode_return_mean", float("nan")),
        "episode_len_mean": runners.get("episode_len_mean", float("nan")),
        "total_loss": learner.get("total_loss", float("nan")),
        "iteration_s": timers.get("training_iteration", float("nan")),
        "sample_s": timers.get("env_runner_sampling_timer", float("nan")),
    }


def train(
    algo: str,
    *,
    seed: int = 0,
    iterations: int | None = None,
    timesteps: int | None = None,
    out: str = "out/rllib",
    env_config: dict | None = None,
    num_env_runners: int = 1,
    num_envs_per_env_runner: int = 4,
    training: dict | None = None,
    restore: str | None = None,
    progress: bool = True,
) -> dict:
    """Train until ``iterations`` or ``timesteps`` decisions (the first reached); checkpoint to
    ``out/checkpoint``. Ray must be initialised (``ray.init``)."""
    if iterations is None and timesteps is None:
        raise ValueError("train: give iterations or timesteps")
    config = build_config(
        algo, seed=seed, env_config=env_config, num_env_runners=num_env_runners,
        num_envs_per_env_runner=num_envs_per_env_runner, training=training,
    )  # fmt: skip
    if restore:
        from ray.rllib.algorithms.algorithm import Algorithm

        register()
        agent = Algorithm.from_checkpoint(os.path.abspath(restore))
    else:
        agent = config.build_algo()
    os.makedirs(out, exist_ok=True)
    rows, t0 = [], time.perf_counter()
    with open(os.path.join(out, "progress.csv"), "w", newline="") as f:
        writer = None
        while True:
            row = summary(agent.train())
            rows.append(row)
            if writer is None:
                writer = csv.DictWriter(f, fieldnames=list(row))
                writer.writeheader()
            writer.writerow(row)
            f.flush()
            if progress:
                print(
                    f"iter {row['iteration']}: {row['decisions']} decisions, return "
                    f"{row['episode_return_mean']:.3g}, loss {row['total_loss']:.3g}, "
                    f"{row['decisions_this_iter'] / row['iteration_s']:.0f} decisions/s",
                    flush=True,
                )
            if iterations is not None and len(rows) >= iterations:
                break
            if timesteps is not None and row["decisions"] >= timesteps:
                break
    wall = time.perf_counter() - t0
    checkpoint = agent.save_to_path(os.path.abspath(os.path.join(out, "checkpoint")))
    record = {
        "algo": algo,
        "seed": seed,
        "iterations": len(rows),
        "decisions": rows[-1]["decisions"],
        "wall_time_s": round(wall, 1),
        "final": rows[-1],
        "command": "python -m aosoar_baselines.rllib " + shlex.join(sys.argv[1:]),
        "env_config": config.env_config,
        "num_env_runners": num_env_runners,
        "num_envs_per_env_runner": num_envs_per_env_runner,
        "checkpoint": checkpoint,
    }
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(record, f, indent=2, default=str)
    agent.stop()
    return record


class RLlibPolicy:
    """A trained RLlib agent behind stable-baselines3's ``predict(obs, state=None,
    episode_start=None, deterministic=True) -> (action, state)``, for the benchmark: the RLModule's
    ``forward_inference`` on the observation filtered with the training run's frozen mean/std
    statistics, its action distribution's deterministic action (``deterministic=False``: a
    sample), then unsquashed to the action space as RLlib's env runners do."""

    def __init__(self, module, filter_state, observation_space, action_space, normalize_actions):
        self.module = module
        self.observation_space = observation_space
        self.action_space = action_space
        self.normalize_actions = bool(normalize_actions)
        self.filter = None
        if filter_state is not None:
            self.filter = self._frozen_filter()
            self.filter.set_state(filter_state)

    def _frozen_filter(self):
        """A ``MeanStdFilter`` of this policy's spaces that does not update its statistics."""
        from ray.rllib.connectors.env_to_module import MeanStdFilter

        f = MeanStdFilter(update_stats=False)
        # Given to the constructor, the spaces are read before its clipping is set.
        f.input_action_space = self.action_space
        f.input_observation_space = self.observation_space
        return f

    @classmethod
    def from_algorithm(cls, agent) -> RLlibPolicy:
        """The policy of a built or restored ``Algorithm`` (its local env runner's module and
        observation filter, synchronised after every iteration)."""
        from ray.rllib.core import COMPONENT_ENV_TO_MODULE_CONNECTOR

        runner = agent.env_runner
        state = runner.get_state(components=COMPONENT_ENV_TO_MODULE_CONNECTOR)
        filter_state = state.get(COMPONENT_ENV_TO_MODULE_CONNECTOR, {}).get("MeanStdFilter")
        # The env's own spaces (the module sees the filter's output space).
        env = make_env(dict(agent.config.env_config))
        spaces = env.observation_space, env.action_space
        env.close()
        return cls(agent.get_module(), filter_state, *spaces, agent.config.normalize_actions)

    @classmethod
    def from_checkpoint(cls, path: str | os.PathLike, env, normalize_actions: bool = True):
        """The policy of a checkpoint from :func:`train` or a Tune trial, for ``env`` (an
        AOSoar-v0 env, for its spaces), without starting an algorithm: the RLModule
        (``RLModule.from_checkpoint``) and the env runner's observation filter.
        ``normalize_actions``: the run's setting (RLlib's default, True, in this module)."""
        from ray.rllib.core import (
            COMPONENT_ENV_RUNNER,
            COMPONENT_ENV_TO_MODULE_CONNECTOR,
            COMPONENT_LEARNER,
            COMPONENT_LEARNER_GROUP,
            COMPONENT_RL_MODULE,
            DEFAULT_MODULE_ID,
        )
        from ray.rllib.core.rl_module.rl_module import RLModule

        path = os.path.abspath(os.fspath(path))
        module = RLModule.from_checkpoint(
            os.path.join(path, COMPONENT_LEARNER_GROUP, COMPONENT_LEARNER, COMPONENT_RL_MODULE,
                         DEFAULT_MODULE_ID)
        )  # fmt: skip
        stats = os.path.join(path, COMPONENT_ENV_RUNNER, COMPONENT_ENV_TO_MODULE_CONNECTOR,
                             "MeanStdFilter")  # fmt: skip
        obs_space = getattr(env, "single_observation_space", env.observation_space)
        act_space = getattr(env, "single_action_space", env.action_space)
        policy = cls(module, None, obs_space, act_space, normalize_actions)
        if os.path.isdir(stats):
            policy.filter = policy._frozen_filter()
            policy.filter.restore_from_path(stats)
        return policy

    def _normalise(self, obs: np.ndarray) -> np.ndarray:
        if self.filter is None:
            return obs
        from ray.rllib.env.single_agent_episode import SingleAgentEpisode

        out = []
        for o in obs:
            episode = SingleAgentEpisode(
                observations=[o],
                observation_space=self.observation_space,
                action_space=self.action_space,
            )
            self.filter(rl_module=self.module, batch={}, episodes=[episode])
            out.append(episode.get_observations(-1))
        return np.asarray(out, np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        import torch
        from ray.rllib.core.columns import Columns
        from ray.rllib.utils.spaces.space_utils import clip_action, unsquash_action

        obs = np.asarray(observation, np.float32)
        single = obs.ndim == 1
        batch = self._normalise(obs[None] if single else obs)
        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: torch.from_numpy(batch)})
            if Columns.ACTIONS in out:
                actions = out[Columns.ACTIONS]
            else:
                dist = self.module.get_inference_action_dist_cls().from_logits(
                    out[Columns.ACTION_DIST_INPUTS]
                )
                actions = (dist.to_deterministic() if deterministic else dist).sample()
        actions = actions.cpu().numpy()
        fit = unsquash_action if self.normalize_actions else clip_action
        actions = np.stack([fit(a, self.action_space) for a in actions]).astype(np.float32)
        return (actions[0] if single else actions), state


def throughput(
    runners: list[int],
    *,
    iterations: int = 3,
    num_envs_per_env_runner: int = 4,
    env_config: dict | None = None,
    seed: int = 0,
) -> list[dict]:
    """Sampling throughput of PPO with each number of env runners in ``runners`` (in one
    process, alternated over the same Ray): decisions/s of the env runners' sampling (the
    iteration's decisions over its sampling time; the first iteration, with the start, is
    dropped) and plant ticks/s (decisions x ticks per decision)."""
    from aosoar_env import _core

    cfg = {"task": "default", **(env_config or {})}
    single = _core.EnvCore(
        cfg["task"], decision_period_s=cfg.get("decision_period_s"), config=cfg.get("config")
    )
    ticks_per_decision = round(single.decision_period_s * _tick_hz(cfg.get("config")))
    out = []
    for n in runners:
        config = build_config(
            "ppo", seed=seed, env_config=cfg, num_env_runners=n,
            num_envs_per_env_runner=num_envs_per_env_runner,
        )  # fmt: skip
        agent = config.build_algo()
        rows = [summary(agent.train()) for _ in range(iterations + 1)][1:]
        agent.stop()
        decisions = int(sum(r["decisions_this_iter"] for r in rows))
        sample_s = sum(r["sample_s"] for r in rows)
        iter_s = sum(r["iteration_s"] for r in rows)
        out.append({
            "env_runners": n,
            "envs_per_runner": num_envs_per_env_runner,
            "iterations": len(rows),
            "decisions": decisions,
            "decisions_per_s_sampling": decisions / sample_s,
            "ticks_per_s_sampling": decisions * ticks_per_decision / sample_s,
            "decisions_per_s_iteration": decisions / iter_s,
        })  # fmt: skip
    return out


def _tick_hz(config: str | None) -> float:
    """The plant's rate (``simulation.toml``'s ``tick_hz``) of a configuration folder."""
    import tomllib

    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "configs")
    for folder in (config, here):
        path = os.path.join(folder, "simulation.toml") if folder else None
        if path and os.path.isfile(path):
            with open(path, "rb") as f:
                return float(tomllib.load(f)["simulation"]["tick_hz"])
    raise ValueError("no simulation.toml with tick_hz found")


def env_config_from(args) -> dict:
    cfg = {"task": args.task, "turbulence": not args.no_turbulence}
    if args.horizon_s is not None:
        cfg["horizon_s"] = args.horizon_s
    if args.decision_period_s is not None:
        cfg["decision_period_s"] = args.decision_period_s
    if args.config is not None:
        cfg["config"] = args.config
    if args.reward_scale is not None:
        cfg["reward_scale"] = args.reward_scale
    return cfg


def add_env_arguments(parser: argparse.ArgumentParser) -> None:
    """The env and Ray options :mod:`aosoar_baselines.rllib` and
    :mod:`aosoar_baselines.tune_sweep` share."""
    parser.add_argument("--task", default="default")
    parser.add_argument("--horizon-s", type=float, default=None, help="default: the task's")
    parser.add_argument("--decision-period-s", type=float, default=None)
    parser.add_argument("--no-turbulence", action="store_true")
    parser.add_argument("--config", default=None, help="the env's configuration folder")
    parser.add_argument(
        "--reward-scale", type=float, default=None, help=f"default {DEFAULT_REWARD_SCALE}"
    )
    parser.add_argument("--env-runners", type=int, default=1, help="Ray actors sampling")
    parser.add_argument("--envs-per-runner", type=int, default=4, help="native batch size")
    parser.add_argument(
        "--address", default=None, help="a running Ray cluster ('auto'); default: start one"
    )
    parser.add_argument("--num-cpus", type=int, default=None, help="CPUs of a local Ray")


def init_ray(args) -> None:
    import ray

    if args.address is not None:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=args.num_cpus)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m aosoar_baselines.rllib",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--algo", choices=("ppo", "sac"), default="ppo")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--iterations", type=int, default=None)
    parser.add_argument("--timesteps", type=int, default=None, help="decisions")
    parser.add_argument("--lr", type=float, default=None, help="PPO's lr, SAC's actor_lr")
    parser.add_argument("--out", default="out/rllib")
    parser.add_argument("--restore", default=None, help="a checkpoint to train on from")
    parser.add_argument(
        "--throughput", type=int, nargs="+", default=None, metavar="N",
        help="measure PPO's sampling with N env runners (each N in turn) instead of training",
    )  # fmt: skip
    parser.add_argument("--no-progress", action="store_true")
    add_env_arguments(parser)
    args = parser.parse_args(argv)
    env_config = env_config_from(args)
    init_ray(args)
    if args.throughput:
        rows = throughput(
            args.throughput, iterations=args.iterations or 3,
            num_envs_per_env_runner=args.envs_per_runner, env_config=env_config, seed=args.seed,
        )  # fmt: skip
        for r in rows:
            print(json.dumps({k: round(float(v), 1) for k, v in r.items()}))
        return 0
    if args.iterations is None and args.timesteps is None:
        parser.error("give --iterations or --timesteps")
    training = None
    if args.lr is not None:
        training = {"lr" if args.algo == "ppo" else "actor_lr": args.lr}
    record = train(
        args.algo, seed=args.seed, iterations=args.iterations, timesteps=args.timesteps,
        out=args.out, env_config=env_config, num_env_runners=args.env_runners,
        num_envs_per_env_runner=args.envs_per_runner, training=training, restore=args.restore,
        progress=not args.no_progress,
    )  # fmt: skip
    print(json.dumps({k: v for k, v in record.items() if k != "final"}, indent=2, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
