"""The baselines of AOSoar: AOSearch (the paper's search), the trained PPO and SAC policies,
their training, the benchmark and the demo. The distribution ``aosoar-baselines``
(``baselines/pyproject.toml``) installs this folder as the package ``aosoar_baselines``; its
entry points register its policies and the benchmark with ``aosoar`` (:mod:`aosoar_env.policy`).
"""

if __name__ != "aosoar_baselines":
    # The folder seen as a top-level package (the checkout's root on sys.path): an import that
    # would work only there, and would shadow OpenAI's old ``baselines`` package.
    raise ImportError(
        f"this folder is the package aosoar_baselines, not {__name__!r}: import aosoar_baselines"
        " (install it: pip install -e baselines, or its wheel)"
    )
