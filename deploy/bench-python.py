"""VectorEnv stepped from Python against the same loop in C++, in one run (deploy/bench.sh).

64 environments of an experiment (default: deploy/experiments/reference.pbtxt, 2 robots) take
uniformly drawn legal moves: from Python, the moves drawn with numpy from the masks the step
returned and handed to VectorEnv.step; in C++, the same draws and steps without Python
(VectorEnv's core, step_random). Each side runs REPS times in alternation; the medians' ratio is
the figure. JSON: {num_envs, robots, threads, steps, python_env_steps_per_s, cpp_env_steps_per_s,
ratio}, an env step being one step of one environment's whole team; then the PyTorch PPO example
(examples/python/ppo.py) trained on VectorEnv and on the pure-Python anchor (deploy/anchor_world.py,
the simple room in numpy), the same PPO: ppo_env_steps_per_s, ppo_anchor_env_steps_per_s,
ppo_speedup.
usage: bench-python.py OUT.json [CONFIG [NUM_ENVS [ROBOTS [THREADS [STEPS [REPS]]]]]]
"""

import json
import os
import statistics
import sys
import time

import numpy as np

import mapless

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
out = sys.argv[1]
config = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "deploy", "experiments", "reference.pbtxt")
num_envs, robots, threads, steps, reps = (int(a) for a in (sys.argv[3:8] + ["64", "2", str(os.cpu_count()), "2000", "5"][len(sys.argv[3:8]):]))

v = mapless.VectorEnv(config, num_envs=num_envs, robots=robots, seed=1, threads=threads)
rng = np.random.default_rng(0)


def python_side():
    _, infos = v.reset(seed=1)
    masks = infos["action_mask"]
    start = time.perf_counter()
    for _ in range(steps):
        # A uniform legal move per robot: the argmax of random keys over the allowed moves.
        keys = rng.random(masks.shape) * masks
        v.step(keys.argmax(axis=2))
    return num_envs * steps / (time.perf_counter() - start)


def cpp_side():
    v.reset(seed=1)
    start = time.perf_counter()
    taken = v._v.step_random(steps, 1)
    return taken / (time.perf_counter() - start)


def ppo_rates(reps_ppo=3):
    """The PyTorch PPO example's training rate on VectorEnv (the simple room, 16 environments)
    against the same PPO on the pure-Python anchor (deploy/anchor_world.py: the room in numpy)."""
    sys.path.insert(0, os.path.join(root, "examples", "python"))
    sys.path.insert(0, os.path.join(root, "deploy"))
    import anchor_world
    import ppo
    room = os.path.join(root, "deploy", "experiments", "simple_room.pbtxt")
    ours, anchor = [], []
    for _ in range(reps_ppo):
        a = ppo.parse_args(["--config", room, "--steps", "200000", "--envs", "16"])
        ours.append(ppo.train(mapless.VectorEnv(room, num_envs=16, seed=1), a, log=lambda line: None)[1])
        a = ppo.parse_args(["--config", room, "--steps", "30000", "--envs", "16"])
        anchor.append(ppo.train(anchor_world.simple_room(16), a, log=lambda line: None)[1])
    return statistics.median(ours), statistics.median(anchor)


py_rates, cpp_rates = [], []
for _ in range(reps):
    py_rates.append(python_side())
    cpp_rates.append(cpp_side())
result = {
    "config": os.path.relpath(config, root), "num_envs": num_envs, "robots": robots, "threads": threads, "steps": steps,
    "python_env_steps_per_s": statistics.median(py_rates), "cpp_env_steps_per_s": statistics.median(cpp_rates),
}
result["ratio"] = result["python_env_steps_per_s"] / result["cpp_env_steps_per_s"]
ours, anchor = ppo_rates()
result["ppo_env_steps_per_s"] = ours
result["ppo_anchor_env_steps_per_s"] = anchor
result["ppo_speedup"] = ours / anchor
with open(out, "w") as f:
    json.dump(result, f, indent=2)
print(f"VectorEnv, {num_envs} environments of {robots} robot(s), {threads} thread(s): from Python "
      f"{result['python_env_steps_per_s']:.0f} env-steps/s, in C++ {result['cpp_env_steps_per_s']:.0f} "
      f"(median of {reps}): {100 * result['ratio']:.0f} %", file=sys.stderr)
print(f"PyTorch PPO on the simple room, 16 environments: on VectorEnv {ours:.0f} env-steps/s, on the numpy "
      f"anchor {anchor:.0f} (median of 3): {result['ppo_speedup']:.1f} x", file=sys.stderr)
