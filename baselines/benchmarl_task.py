"""The sweep environment as a BenchMARL task (``pip install 'coopsweep[benchmarl]'``).

:class:`SweepTask` is a BenchMARL :class:`~benchmarl.environments.Task` enum with one
member, ``SWEEP``, whose environment is :func:`sweep_env.torchrl_env` (group
``"robot"``, the global ``state()`` for centralised critics, tensor-friendly infos);
its defaults are the YAML file :data:`CONFIG` (``baselines/conf/benchmarl_sweep.yaml``),
whose keys are :class:`~sweep_env.sweep.SweepEnv` arguments::

    from benchmarl.algorithms import MappoConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models import MlpConfig
    from baselines.benchmarl_task import SweepTask

    task = SweepTask.SWEEP.get_from_yaml()            # or .get_task(config={...}) for your own
    Experiment(task=task, algorithm_config=MappoConfig.get_from_yaml(), model_config=MlpConfig.get_from_yaml(),
               critic_model_config=MlpConfig.get_from_yaml(), seed=0,
               config=ExperimentConfig.get_from_yaml()).run()

The robots' actions are continuous (``prefer_continuous_actions`` must stay True).
BenchMARL logs the mean final coverage of the episodes a batch ended as ``coverage``
(:meth:`SweepTaskClass.log_info`).
"""

from __future__ import annotations

from pathlib import Path

import yaml
from benchmarl.environments.common import Task, TaskClass

__all__ = ["CONFIG", "SweepTask", "SweepTaskClass"]

#: The default task config (``SweepTask.SWEEP.get_from_yaml()``).
CONFIG = Path(__file__).resolve().parent / "conf" / "benchmarl_sweep.yaml"


class SweepTaskClass(TaskClass):
    """How BenchMARL builds and reads the sweep environment (one group, ``"robot"``).

    Examples
    --------
    >>> task = SweepTask.SWEEP.get_task(config={"area": "cross", "n_robots": 2, "max_cycles": 5})
    >>> env = task.get_env_fun(num_envs=1, continuous_actions=True, seed=0, device="cpu")()
    >>> task.group_map(env), task.max_steps(env)
    ({'robot': ['robot_0', 'robot_1']}, 5)
    """

    def get_env_fun(self, num_envs: int, continuous_actions: bool, seed, device):
        if not continuous_actions:
            raise ValueError("the sweep environment's actions are continuous: keep prefer_continuous_actions=True")
        from functools import partial

        from sweep_env import torchrl_env

        return partial(torchrl_env, seed=seed, device=device, **dict(self.config))

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return False

    def max_steps(self, env) -> int:
        return int(self.config.get("max_cycles", 3000))

    def has_render(self, env) -> bool:
        return False  # frames need the render extra; BenchMARL renders only where this is True

    def group_map(self, env) -> dict:
        return env.group_map

    def _only(self, env, key: str):
        spec = env.observation_spec.clone()
        for group in self.group_map(env):
            for k in list(spec[group].keys()):
                if k != key:
                    del spec[group][k]
        if "state" in spec.keys():
            del spec["state"]
        return spec

    def observation_spec(self, env):
        return self._only(env, "observation")

    def info_spec(self, env):
        return self._only(env, "info")

    def state_spec(self, env):
        from torchrl.data import Composite

        return Composite({"state": env.observation_spec["state"].clone()}) if "state" in env.observation_spec else None

    def action_spec(self, env):
        return env.full_action_spec

    def action_mask_spec(self, env):
        return None  # every action is always allowed

    @staticmethod
    def log_info(batch) -> dict:
        """The mean final coverage of the episodes that ended in ``batch`` (nothing if none ended)."""
        done = batch.get(("next", "done")).squeeze(-1)
        if not bool(done.any()):
            return {}
        cov = batch.get(("next", "robot", "info", "metric_coverage"))[..., 0][done]
        return {"coverage": float(cov.mean())}

    @staticmethod
    def env_name() -> str:
        return "coopsweep"


class SweepTask(Task):
    """The sweep environment's BenchMARL tasks: ``SWEEP`` (defaults: :data:`CONFIG`)."""

    SWEEP = None

    @staticmethod
    def associated_class():
        return SweepTaskClass

    def get_from_yaml(self, path: str | None = None) -> SweepTaskClass:
        """The task with the config of the YAML file ``path`` (default :data:`CONFIG`)."""
        p = Path(CONFIG if path is None else path)
        if not p.is_file():
            raise ValueError(f"no task config at {str(p)!r}: pass the path of a YAML file of SweepEnv arguments")
        config = yaml.safe_load(p.read_text()) or {}
        if not isinstance(config, dict):
            raise ValueError(f"{str(p)!r} must hold a mapping of SweepEnv arguments, got {type(config).__name__}")
        return self.get_task(config=config)
