"""mapless from Python: the team environment with the PettingZoo Parallel API, a batched
environment for learners, and policy files that act as the agents do.

    import mapless
    env = mapless.ParallelEnv("deploy/experiments/general.pbtxt", robots=4, seed=7)
    observations, infos = env.reset()
    while env.agents:
        actions = {a: env.action_space(a).sample(infos[a]["action_mask"]) for a in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)

Everything runs in the C++ core (_mapless): the world, the exploration modules and the
communication modules with the experiment's loss models, as `mapless train` and `mapless eval`
run them. docs/python.md has the API, the spaces and the seeds.
"""

import numpy as np

from . import _mapless
from .spaces import box, discrete

__all__ = ["ParallelEnv", "VectorEnv", "Policy", "NUM_ACTIONS"]

NUM_ACTIONS = _mapless.NUM_ACTIONS


def _agent_name(r):
    return f"robot_{r}"


def _check_seed(seed):
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed {seed!r}: expected an integer >= 0 (or None: the experiment's)")


class ParallelEnv:
    """A team of robots in one world, with PettingZoo's Parallel API.

    config: an experiment file (text-format Protobuf, idl/mapless_config.proto).
    robots: the team size (default: the experiment's world.num_robots).
    map: a map file or folder instead of the experiment's maps.
    seed: the seed of the episodes (default: the experiment's seed); reset(seed=S) restarts the
        stream: episode k after it is `mapless eval --seed S`'s episode k.
    render_mode: "rgb_array" or None.

    Agents are "robot_0" ... ; an observation is the state that robot's policy reads (zones, its
    trajectory, its teammates' trajectories as its communication module received them, and the
    experiment's extras), float32; an action is a move 0..3 (+x, -x, +y, -y). infos[agent] has
    "action_mask" (int8, 1 = allowed: the moves the agents may take), and the robot's cell, pose,
    path length and collisions, with the team's exploration rate. The robots' episodes end
    together: termination on success or collision, truncation at the step limit or path budget.
    """

    metadata = {"render_modes": ["rgb_array"], "name": "mapless_v0", "is_parallelizable": True}

    def __init__(self, config, robots=None, map=None, seed=None, render_mode=None):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: expected 'rgb_array' or None")
        if robots is not None and (not isinstance(robots, (int, np.integer)) or isinstance(robots, bool)):
            raise TypeError(f"robots must be an integer, got {type(robots).__name__}")
        self.render_mode = render_mode
        _check_seed(seed)
        self._team = _mapless.Team(str(config), int(robots or 0), None if map is None else str(map),
                                   None if seed is None else int(seed))
        n = self._team.robots
        self.possible_agents = [_agent_name(r) for r in range(n)]
        self._index = {a: r for r, a in enumerate(self.possible_agents)}
        self.agents = []
        self._observation_spaces = {
            a: box(-np.inf, np.inf, (self._team.state_size(r),), np.float32) for a, r in self._index.items()
        }
        self._action_spaces = {a: discrete(NUM_ACTIONS) for a in self.possible_agents}

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def _robot(self, agent):
        try:
            return self._index[agent]
        except (KeyError, TypeError):
            raise ValueError(f"unknown agent {agent!r}: the agents are {', '.join(self.possible_agents)}") from None

    def observation_space(self, agent):
        return self._observation_spaces[self.possible_agents[self._robot(agent)]]

    def action_space(self, agent):
        return self._action_spaces[self.possible_agents[self._robot(agent)]]

    def _observations(self):
        return {a: self._team.state(r) for a, r in self._index.items()}

    def _infos(self):
        team = self._team.team()
        infos = {}
        for a, r in self._index.items():
            info = self._team.robot(r)
            info["action_mask"] = self._team.mask(r)
            info["exploration_rate"] = team["exploration_rate"]
            info["success"] = team["success"]
            info["step"] = team["step"]
            infos[a] = info
        return infos

    def reset(self, seed=None, options=None):
        """Starts the next episode (with `seed`, episode 0 of that seed's stream); returns
        (observations, infos)."""
        _check_seed(seed)
        if options is not None and not isinstance(options, dict):
            raise TypeError("options must be a dict or None")
        self._team.reset(None if seed is None else int(seed))
        self.agents = list(self.possible_agents)
        return self._observations(), self._infos()

    def step(self, actions):
        """Moves every live agent by actions[agent]; returns (observations, rewards,
        terminations, truncations, infos), then the agents whose episode ended leave `agents`."""
        if not self.agents:
            raise RuntimeError("step() with no live agents: the episode ended, call reset()")
        if not isinstance(actions, dict):
            raise TypeError(f"actions must be a dict of agent to move, got {type(actions).__name__}")
        for a in actions:
            self._robot(a)
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"no action for {', '.join(missing)}: every live agent moves each step")
        moves = np.empty(len(self.possible_agents), dtype=np.int64)
        for a, r in self._index.items():
            v = actions[a]
            if isinstance(v, np.ndarray) and v.shape == ():
                v = v.item()
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise ValueError(f"action of {a}: a move 0 to 3 expected, got {v!r}")
            if not 0 <= v < NUM_ACTIONS:
                raise ValueError(f"action of {a}: move {v} is outside 0 to 3 (+x, -x, +y, -y)")
            moves[r] = v
        self._team.step(moves)
        team = self._team.team()
        observations = self._observations()
        infos = self._infos()
        rewards = {a: float(infos[a]["reward"]) for a in self.possible_agents}
        ended = team["done"]
        terminations = {a: bool(ended and not team["truncated"]) for a in self.possible_agents}
        truncations = {a: bool(team["truncated"]) for a in self.possible_agents}
        if ended:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def render(self, cell_px=8):
        """The world as it stands, as an RGB array (height, width, 3) of uint8: obstacles, explored
        cells, each robot's path this episode."""
        if self.render_mode is None:
            return None
        return self._team.render(cell_px)

    def state(self):
        """Every robot's observation, stacked (robots, state) when their sizes agree."""
        return np.stack([self._team.state(r) for r in range(len(self.possible_agents))])

    def close(self):
        self.agents = []

    @property
    def unwrapped(self):
        return self


class VectorEnv:
    """num_envs teams stepped together in C++, on `threads` threads with the GIL released.

    step(actions) takes an (num_envs, robots) integer array and returns (observations, rewards,
    terminations, truncations, infos): observations (num_envs, robots, state) float32, rewards
    (num_envs, robots) float32, terminations and truncations (num_envs,) bool (a team's robots end
    together). The arrays view the core's buffers without a copy and are overwritten by the next
    step: copy what you keep. Autoreset in the same step (Gymnasium's SAME_STEP mode): an
    environment whose episode ended is reset at once, its observations are the new episode's,
    and infos["final_observation"] holds the last ones of the episode that ended (valid where
    terminations | truncations). infos["action_mask"] is (num_envs, robots, 4) int8. Episode k of
    environment e has seed hash(seed, e, k).
    """

    def __init__(self, config, num_envs=64, robots=None, map=None, seed=None, threads=1):
        _check_seed(seed)
        self._v = _mapless.Vector(str(config), int(num_envs), int(robots or 0), None if map is None else str(map),
                                  None if seed is None else int(seed), int(threads))
        self.num_envs = self._v.num_envs
        self.num_robots = self._v.robots
        self.single_observation_space = box(-np.inf, np.inf, (self.num_robots, self._v.state_size), np.float32)
        self.single_action_space = discrete(NUM_ACTIONS)
        self.autoreset_mode = "same_step"

    def _infos(self):
        return {"action_mask": self._v.masks(), "final_observation": self._v.final_observations(),
                "exploration_rate": self._v.exploration_rates(), "success": self._v.successes()}

    def reset(self, seed=None, options=None):
        """Every environment's next episode (with `seed`: episode 0 of that seed's streams, on fresh
        teams); returns (observations, infos)."""
        _check_seed(seed)
        self._v.reset(None if seed is None else int(seed))
        return self._v.observations(), self._infos()

    def step(self, actions):
        self._v.step(np.asarray(actions))
        return self._v.observations(), self._v.rewards(), self._v.terminations(), self._v.truncations(), self._infos()

    def close(self):
        pass


class Policy:
    """A policy file's actor (a checkpoint of `mapless train`, or its export), acting as the agents do."""

    def __init__(self, core):
        self._p = core

    @staticmethod
    def load(path, state_size=None):
        """The actor of checkpoint `path`; `state_size` is needed only for a recurrent actor or one
        with a point encoder (an env's observation_space(agent).shape[0])."""
        return Policy(_mapless.Policy(str(path), int(state_size or 0)))

    @staticmethod
    def save_mlp(path, layers, robot=0, experiment=None):
        """Writes an MLP trained elsewhere (PyTorch, say) as a checkpoint the agents and `mapless
        eval --policy` run: `layers` is [(W, b), ...], W of shape (outputs, inputs) as
        torch.nn.Linear holds it, tanh between layers, 4 outputs (the moves' logits); `experiment`
        (a file) is recorded in it. Feedforward actors only. Returns the loaded Policy."""
        sizes, params = [], []
        for k, (w, b) in enumerate(layers):
            w, b = np.asarray(w, dtype=np.float32), np.asarray(b, dtype=np.float32)
            if w.ndim != 2 or b.shape != (w.shape[0],):
                raise ValueError(f"layer {k}: W of shape (outputs, inputs) and b of shape (outputs,) expected, got {w.shape} and {b.shape}")
            if sizes and sizes[-1] != w.shape[1]:
                raise ValueError(f"layer {k}: {w.shape[1]} inputs after a layer of {sizes[-1]} outputs")
            if not sizes:
                sizes.append(w.shape[1])
            sizes.append(w.shape[0])
            params.append(w.flatten(order="F"))
            params.append(b)
        if not sizes:
            raise ValueError("layers: at least one (W, b)")
        _mapless.save_actor(str(path), sizes, np.concatenate(params), int(robot), None if experiment is None else str(experiment))
        return Policy.load(path)

    @property
    def state_size(self):
        return self._p.state_size

    def reset(self):
        """Zeroes a recurrent actor's state (at the start of an episode, as the agents do)."""
        self._p.reset()

    @property
    def recurrent(self):
        return self._p.recurrent

    @property
    def core_state(self):
        """A recurrent actor's state (a copy), from which the next decision starts."""
        return self._p.core_state

    def logits(self, observation):
        return self._p.logits(np.asarray(observation, dtype=np.float32))

    def act(self, observation, action_mask=None):
        """The most likely move among those the mask allows (mapless eval --greedy's choice)."""
        return self._p.act(np.asarray(observation, dtype=np.float32), None if action_mask is None else np.asarray(action_mask))
