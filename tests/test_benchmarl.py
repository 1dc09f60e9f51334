"""BenchMARL runs the sweep environment as a task of its own: one MAPPO iteration, unmodified."""

from __future__ import annotations

import pytest

pytest.importorskip("benchmarl")

from benchmarl.algorithms import MappoConfig  # noqa: E402
from benchmarl.experiment import Experiment, ExperimentConfig  # noqa: E402
from benchmarl.models import MlpConfig  # noqa: E402

from baselines.benchmarl_task import CONFIG, SweepTask  # noqa: E402

TINY = {"area": "cross", "n_robots": 2, "max_cycles": 10, "robot_sets": False}


def _config(tmp_path) -> ExperimentConfig:
    config = ExperimentConfig.get_from_yaml()
    config.max_n_iters = 1
    config.on_policy_collected_frames_per_batch = 40  # 4 episodes of 10 steps
    config.on_policy_n_envs_per_worker = 2
    config.on_policy_n_minibatch_iters = 1
    config.on_policy_minibatch_size = 20
    config.evaluation = False
    config.render = False
    config.loggers = []
    config.create_json = False
    config.save_folder = str(tmp_path)
    config.checkpoint_interval = 0
    config.checkpoint_at_end = False
    return config


def test_one_mappo_iteration(tmp_path):
    task = SweepTask.SWEEP.get_task(config=dict(TINY))
    experiment = Experiment(task=task, algorithm_config=MappoConfig.get_from_yaml(),
                            model_config=MlpConfig.get_from_yaml(), critic_model_config=MlpConfig.get_from_yaml(),
                            seed=0, config=_config(tmp_path))
    before = [p.detach().clone() for p in experiment.policy.parameters()]
    experiment.run()
    assert experiment.n_iters_performed == 1 and experiment.total_frames == 40
    after = list(experiment.policy.parameters())
    assert any(not (a == b).all() for a, b in zip(before, after, strict=True))  # the iteration trained


def test_yaml_config_and_log_info():
    task = SweepTask.SWEEP.get_from_yaml()
    assert CONFIG.is_file() and task.config["area"] == "random" and task.config["n_robots"] == 5
    task = SweepTask.SWEEP.get_task(config=dict(TINY))
    env = task.get_env_fun(num_envs=1, continuous_actions=True, seed=0, device="cpu")()
    assert set(task.observation_spec(env)["robot"].keys()) == {"observation"}
    assert "state" in task.state_spec(env).keys() and task.action_mask_spec(env) is None
    td = env.rollout(10, break_when_any_done=False)
    info = task.log_info(td)
    assert 0 < info["coverage"] <= 1
    assert task.log_info(td[:5]) == {}  # no episode ended in the first 5 steps
    with pytest.raises(ValueError, match="continuous"):
        task.get_env_fun(num_envs=1, continuous_actions=False, seed=0, device="cpu")
    with pytest.raises(ValueError, match="no task config"):
        SweepTask.SWEEP.get_from_yaml("no_such.yaml")
