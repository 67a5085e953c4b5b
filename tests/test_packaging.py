"""The two distributions and the one-way dependency between them: the env (``aosoar_env``) never
imports the baselines (``aosoar_baselines``), which register their policies and their benchmark
with the env's command line through entry points."""

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

import aosoar_env  # noqa: F401
from aosoar_env import cli, policy

REPO = Path(__file__).resolve().parents[1]
BASELINES_POLICIES = ("aosearch", "aosearch_ref", "ppo", "sac")


def _imported_modules(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


def test_the_env_package_imports_no_baselines():
    for path in sorted((REPO / "aosoar_env").glob("*.py")):
        top = {name.split(".")[0] for name in _imported_modules(path)}
        assert not top & {"aosoar_baselines", "baselines"}, path


def test_the_env_runs_with_the_baselines_blocked(tmp_path):
    """Every module of the env imports, and ``aosoar fly`` with each built-in policy runs, in a
    process where importing ``aosoar_baselines`` fails."""
    code = f"""
import importlib, json, pkgutil, sys
sys.modules["aosoar_baselines"] = None  # any import of it raises ImportError
import aosoar_env
for m in pkgutil.iter_modules(aosoar_env.__path__):
    importlib.import_module("aosoar_env." + m.name)
from aosoar_env import cli, policy
short = ["--horizon-s", "2", "--decision-period-s", "1", "--quiet"]
fly = cli.main(["fly", "--policy", "hold", *short, "--out", {str(tmp_path / "fly")!r}])
rnd = cli.main(["fly", "--policy", "random", *short, "--out", {str(tmp_path / "r")!r}])
print(json.dumps({{"fly": fly, "random": rnd}}))
"""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(REPO)
    p = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env
    )
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout.splitlines()[-1]) == {"fly": 0, "random": 0}


def test_the_registry_finds_the_baselines_entry_points():
    from aosoar_baselines import benchmark, policies

    names = policy.available()
    assert names[:2] == ["hold", "random"]
    for name in (*BASELINES_POLICIES, "*.zip", "ppo:*", "sac:*"):
        assert name in names
    for spec in (*BASELINES_POLICIES, "out/my_model.zip", "ppo:out/model", "sac:m.zip"):
        assert policy.factory(spec) is policies.make_policy
    assert policy.factory("hold") is policy.BUILT_IN["hold"]
    assert cli._policy_benchmark() is benchmark.main

    env = gym.make("AOSoar-v0", task="no_ramp", decision_period_s=1.0)
    obs, _ = env.reset(seed=0)
    for name in ("hold", "random", "aosearch", "aosearch_ref"):
        agent = policy.make_policy(name, env, seed=1)
        assert isinstance(agent, policy.Policy)
        a, _ = agent.predict(obs)
        assert env.action_space.contains(a)
    assert type(policy.make_policy("aosearch", env)).__module__ == "aosoar_baselines.aosearch"
    with pytest.raises(policy.PolicyNotFound, match="'annealing' .available: hold, random"):
        policy.make_policy("annealing", env)
    absolute = gym.make("AOSoar-v0", task="no_ramp", action_mode="absolute")
    with pytest.raises(ValueError, match="action_mode='delta'"):
        policy.make_policy("hold", absolute)


def test_without_the_baselines_their_names_say_where_they_come_from(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(policy, "_entry_points", lambda: [])
    monkeypatch.setattr(cli, "_policy_benchmark", lambda: None)
    assert policy.available() == ["hold", "random"]
    with pytest.raises(policy.PolicyNotFound, match="aosoar-baselines distribution"):
        policy.make_policy("aosearch")
    out = tmp_path / "fly"
    assert cli.main(["fly", "--policy", "aosearch", "--quiet", "--out", str(out)]) == 2
    assert "aosoar fly: policy: no installed package provides 'aosearch'" in capsys.readouterr().err
    assert not out.exists()
    assert cli.main(["bench", "--policies", "aosearch"]) == 2
    assert "comes with the aosoar-baselines distribution" in capsys.readouterr().err


def test_the_baselines_package_and_its_data():
    import aosoar_baselines
    from aosoar_baselines import _configs, aosearch, policies

    assert aosoar_baselines.__name__ == "aosoar_baselines"
    here = Path(aosoar_baselines.__file__).parent
    # The trained models are the package's data; the built-in settings are the checkout's
    # configs/ here (an editable install) and copies inside a wheel.
    assert Path(policies.TRAINED) == here / "trained"
    assert (here / "trained" / "ppo_default.zip").is_file()
    for name in _configs.FILES:
        assert Path(_configs.builtin(name)).is_file()
    assert Path(aosearch.CONFIG).read_bytes() == (REPO / "configs" / "aosearch.toml").read_bytes()


def test_the_folder_is_not_a_top_level_baselines_package():
    """From the checkout's root (on sys.path there) ``import baselines`` is refused: it would
    work only in the checkout, and would shadow OpenAI's old package of that name."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run(
        [sys.executable, "-c", "import baselines"],
        capture_output=True,
        text=True,
        cwd=REPO,
        env=env,
    )
    assert p.returncode != 0
    assert "import aosoar_baselines" in p.stderr
