# BenchMARL task config of coopsweep's sweep environment (baselines/benchmarl_task.py, SweepTask.SWEEP).
# Every key is a SweepEnv argument (see the class docstring of sweep_env.sweep.SweepEnv).
# "random": a new procedural floor plan at every reset; or a built-in map name (areas.map_names()).
area: "random"
n_robots: 5
sweep_radius: 15.0
# steps per episode (dt = 0.1 s): BenchMARL's evaluation rollouts use it as their length
max_cycles: 300
# 0: each robot is rewarded for what it sweeps; 1: everyone gets the team mean
team_ratio: 0.5
# no per-robot swept polygons (faster; the overlap metrics are NaN)
robot_sets: false
