"""The pure-Python anchor of the Python benchmarks: the simple room's world written in numpy, as a
researcher without the mapless core would write it, behind VectorEnv's interface.

It keeps what the core's world does (docs/model.md), in numpy: 0.2 m cells, 4 moves, a 360-beam
laser marched along each beam, cells within the exploration radius and in view counted as
explored, 8 proximity zones, the last 50 positions as the trajectory vector, the reward of
simple_room.pbtxt (+1 a new cell, -1 a new position, -5 an old one, -100 a collision, +100 on
success at 98 % explored, at most 400 steps). It is not the core's world step for step (its laser
and coverage are approximations); it is the rate a numpy world reaches, the anchor the PyTorch
PPO example on VectorEnv is compared with (deploy/bench-python.py).
"""

import os

import numpy as np

CELL = 0.2
MOVES = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]])


class Spaces:
    def __init__(self, shape):
        self.shape = shape


class NumpyRoom:
    def __init__(self, map_path, num_envs, seed=1, laser_range=3.5, radius=0.8, points=50, success_rate=0.98,
                 max_steps=400):
        rows = [line.rstrip("\n") for line in open(map_path) if line.strip()]
        h = len(rows)
        # Row 0 of the file is the top: y grows upwards.
        self.free = np.array([[c != "#" for c in row] for row in reversed(rows)])  # [y, x]
        self.h, self.w = self.free.shape
        self.num_envs, self.num_robots = num_envs, 1
        self.points, self.success_rate, self.max_steps = points, success_rate, max_steps
        self.laser_range, self.radius = laser_range, radius
        self.single_observation_space = Spaces((1, 8 + 2 * points))
        self.rng = np.random.default_rng(seed)
        # Each beam marched from the cell's centre in steps of half a cell, as cell offsets (the
        # robot always stands at a cell's centre): computed once.
        angles = np.deg2rad(np.arange(360))
        steps = np.arange(0.75 * CELL, laser_range + 1e-9, CELL / 2)
        self.ray_dx = np.floor(0.5 + np.cos(angles)[:, None] * steps[None, :] / CELL).astype(int)  # [beam, sample]
        self.ray_dy = np.floor(0.5 + np.sin(angles)[:, None] * steps[None, :] / CELL).astype(int)
        self.ray_dist = np.ascontiguousarray(np.broadcast_to(steps, self.ray_dx.shape))
        yy, xx = np.mgrid[0:self.h, 0:self.w]
        self.cell_xy = np.stack([xx.ravel(), yy.ravel()], 1)
        self.reachable = self.free.sum()
        free_cells = np.argwhere(self.free)
        self.starts = free_cells[:, ::-1]  # (x, y)
        n = num_envs
        self.pos = np.zeros((n, 2), dtype=int)
        self.explored = np.zeros((n, self.h, self.w), dtype=bool)
        self.visited = np.zeros((n, self.h, self.w), dtype=bool)
        self.traj = np.zeros((n, points, 2), dtype=np.float32)
        self.steps = np.zeros(n, dtype=int)
        self.obs = np.zeros((n, 1, 8 + 2 * points), dtype=np.float32)
        self.final = np.zeros_like(self.obs)
        self.masks = np.ones((n, 1, 4), dtype=np.int8)

    def _observe(self, envs, new_counts=None):
        """Scans and observes environments `envs` at once (vectorised over them, as a numpy world
        is best written); returns the cells each newly explored."""
        cx = (self.pos[envs, 0, None, None] + self.ray_dx[None]).clip(0, self.w - 1)
        cy = (self.pos[envs, 1, None, None] + self.ray_dy[None]).clip(0, self.h - 1)
        blocked = ~self.free[cy, cx]  # [env, beam, sample]
        hit = blocked.any(2)
        first = np.where(hit, blocked.argmax(2), blocked.shape[2] - 1)
        ranges = np.where(hit, self.ray_dist[0][first], self.laser_range)
        # Cells in view within the exploration radius: those the beams crossed before their hit.
        within = (self.ray_dist[None] <= self.radius) & (np.arange(blocked.shape[2])[None, None, :] <= first[..., None])
        e_idx = np.broadcast_to(np.asarray(envs)[:, None, None], within.shape)[within]
        flat = self.explored.reshape(self.num_envs, -1)
        before = flat[envs].sum(1)
        flat[e_idx, (cy * self.w + cx)[within]] = True
        new = flat[envs].sum(1) - before
        sectors = ranges.reshape(len(envs), 8, 45).min(2)  # 8 zones of 45 beams, then 4 levels
        self.obs[envs, 0, :8] = 1 + np.digitize(sectors, [0.3, 0.6, 1.2])
        self.obs[envs, 0, 8:] = self.traj[envs].reshape(len(envs), -1)
        return new

    def _begin(self, envs):
        envs = np.asarray(envs)
        self.pos[envs] = self.starts[self.rng.integers(len(self.starts), size=len(envs))]
        self.explored[envs] = False
        self.visited[envs] = False
        self.visited[envs, self.pos[envs, 1], self.pos[envs, 0]] = True
        self.traj[envs] = ((self.pos[envs] + 0.5) * CELL)[:, None, :]
        self.steps[envs] = 0
        self._observe(envs)

    def reset(self, seed=None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self._begin(np.arange(self.num_envs))
        return self.obs, {"action_mask": self.masks, "final_observation": self.final, "success": np.zeros(self.num_envs, bool)}

    def step(self, actions):
        n = self.num_envs
        target = self.pos + MOVES[np.asarray(actions)[:, 0]]
        self.steps += 1
        ok = self.free[target[:, 1], target[:, 0]]
        rewards = np.where(ok, 0.0, -100.0).astype(np.float32)[:, None]
        term = ~ok
        moved = np.flatnonzero(ok)
        self.pos[moved] = target[moved]
        old = self.visited[moved, self.pos[moved, 1], self.pos[moved, 0]]
        self.visited[moved, self.pos[moved, 1], self.pos[moved, 0]] = True
        self.traj[moved] = np.roll(self.traj[moved], 1, axis=1)
        self.traj[moved, 0] = (self.pos[moved] + 0.5) * CELL
        success = np.zeros(n, bool)
        if len(moved):
            new = self._observe(moved)
            rewards[moved, 0] = new + np.where(old, -5.0, -1.0)
            done_rate = self.explored[moved].reshape(len(moved), -1).sum(1) >= self.success_rate * self.reachable
            rewards[moved[done_rate], 0] += 100.0
            success[moved[done_rate]] = True
        term |= success
        trunc = ~term & (self.steps >= self.max_steps)
        ended = np.flatnonzero(term | trunc)
        if len(ended):
            self.final[ended] = self.obs[ended]
            self._begin(ended)
        infos = {"action_mask": self.masks, "final_observation": self.final, "success": success}
        return self.obs, rewards, term, trunc, infos


def simple_room(num_envs, seed=1):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return NumpyRoom(os.path.join(root, "simulator", "maps", "seed", "simple_room.txt"), num_envs, seed)
