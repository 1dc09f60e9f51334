"""Random robots in the sweeping environment: the PettingZoo usage loop.

Run ``python examples/random_rollout.py --steps 300 --gif rollout.gif``: it resets
the environment, steps with random actions until the episode ends (or ``--steps``
steps), prints the episode metrics and, if the render extra is installed
(``pip install coopsweep[render]``), writes an animated GIF.
"""

from __future__ import annotations

import argparse
import importlib.util
import json

import sweep_env


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="step budget (default 3000)")
    parser.add_argument("--gif", default=None, help="write the episode to this GIF/MP4 file")
    parser.add_argument("--area", default="kurabayashi1996", help="map name, file, or 'random'")
    parser.add_argument("--robots", type=int, default=5, help="number of robots (default 5)")
    parser.add_argument("--seed", type=int, default=0, help="reset seed (default 0)")
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error("--steps must be >= 1")

    can_render = args.gif is not None and importlib.util.find_spec("pygame") is not None
    env = sweep_env.parallel_env(
        area=args.area,
        n_robots=args.robots,
        max_cycles=args.steps,
        render_mode="rgb_array" if can_render else None,
    )
    observations, infos = env.reset(seed=args.seed)
    for agent in env.possible_agents:
        env.action_space(agent).seed(args.seed + env.possible_agents.index(agent))
    frames = [env.render()] if can_render else []
    episode_return = 0.0
    while env.agents:
        actions = {agent: env.action_space(agent).sample() for agent in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)
        episode_return += sum(rewards.values())
        if can_render:
            frames.append(env.render())
    metrics = env.unwrapped.metrics()
    print(json.dumps(metrics, indent=2))
    print(f"team return: {episode_return:.4f}")
    if args.gif is not None:
        if can_render:
            from sweep_env.render import write_video

            path = write_video(frames, args.gif, fps=env.metadata["render_fps"])
            print(f"wrote {path}")
        else:
            print("pygame is not installed: no GIF written (pip install coopsweep[render])")
    env.close()
    return metrics


if __name__ == "__main__":
    main()
