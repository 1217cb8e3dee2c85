"""The Python module against the C++ system: the PettingZoo Parallel API's rules (as PettingZoo's
parallel_api_test checks them; that package is not in Debian), episodes equal to `mapless eval`'s
records with loss on, the batched environment's views and autoreset, policy files acting as the
agents do, and bad input refused with an exception that names it.

Run by CTest (label python) with PYTHONPATH at the build tree's python/ folder and MAPLESS_BIN,
MAPLESS_ROOT set.
"""

import os
import re
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import mapless

ROOT = os.environ.get("MAPLESS_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("MAPLESS_BIN", os.path.join(ROOT, "build", "bin"))
LOSSY = os.path.join(ROOT, "tests", "data", "parity_2robots_loss25.pbtxt")  # 2 robots, 25 % loss
TEAM = os.path.join(ROOT, "tests", "data", "frontier_4robots_delay.pbtxt")  # 4 robots, office, loss, delay


def read_records(folder):
    """Each episode_K.pbtxt of `mapless eval --records` as a list of steps: per robot
    (action, cell_x, cell_y, reward, new_cells, collided), then (team_exploration_rate, done)."""
    episodes = []
    k = 0
    while os.path.exists(os.path.join(folder, f"episode_{k}.pbtxt")):
        with open(os.path.join(folder, f"episode_{k}.pbtxt")) as f:
            text = f.read()
        steps = []
        for block in text.split("\nstep {")[1:]:
            robots = []
            for r in re.findall(r"robot \{(.*?)\}", block, re.S):
                f = dict(re.findall(r"(\w+): (\S+)", r))
                robots.append((int(f.get("action", 0)), int(f.get("cell_x", 0)), int(f.get("cell_y", 0)),
                               float(f.get("reward", 0)), int(f.get("new_cells", 0)), f.get("collided") == "true"))
            team = dict(re.findall(r"\n  (team_exploration_rate|done): (\S+)", block))
            steps.append((robots, float(team["team_exploration_rate"]), team.get("done") == "true"))
        episodes.append(steps)
        k += 1
    return episodes


def eval_records(*args):
    with tempfile.TemporaryDirectory(prefix="mapless_py_") as folder:
        subprocess.run([os.path.join(BIN, "mapless"), "eval", *args, "--records", folder], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return read_records(folder)


def step_of(env, info_rewards, infos, actions):
    robots = []
    for r, a in enumerate(env.possible_agents):
        i = infos[a]
        robots.append((int(actions[a]), i["cell"][0], i["cell"][1], info_rewards[a], i["new_cells"], i["collided"]))
    return robots


class ParallelApi(unittest.TestCase):
    """What PettingZoo's parallel_api_test checks, written out."""

    def setUp(self):
        self.env = mapless.ParallelEnv(LOSSY, seed=3, render_mode="rgb_array")

    def test_agents_spaces_and_the_types_reset_and_step_return(self):
        env = self.env
        self.assertEqual(env.possible_agents, ["robot_0", "robot_1"])
        self.assertEqual(env.agents, [])
        observations, infos = env.reset()
        self.assertEqual(env.agents, env.possible_agents)
        self.assertEqual(set(observations), set(env.agents))
        self.assertEqual(set(infos), set(env.agents))
        for a in env.agents:
            space = env.observation_space(a)
            self.assertIs(space, env.observation_space(a), "the same space object every call")
            self.assertEqual(observations[a].shape, space.shape)
            self.assertEqual(observations[a].dtype, np.float32)
            self.assertTrue(space.contains(observations[a]))
            self.assertEqual(env.action_space(a).n, 4)
            mask = infos[a]["action_mask"]
            self.assertEqual(mask.shape, (4,))
            self.assertEqual(mask.dtype, np.int8)
        # The robots' states are those of their policies: robot 0 does not listen (108), robot 1 does.
        self.assertEqual(env.observation_space("robot_0").shape, (108,))
        self.assertEqual(env.observation_space("robot_1").shape, (208,))
        steps = 0
        while env.agents:
            live = list(env.agents)
            masks = {a: infos[a]["action_mask"] for a in live}
            actions = {a: env.action_space(a).sample(masks[a]) for a in live}
            observations, rewards, terminations, truncations, infos = env.step(actions)
            steps += 1
            for d in (observations, rewards, terminations, truncations, infos):
                self.assertEqual(set(d), set(live))
            for a in live:
                self.assertIsInstance(rewards[a], float)
                self.assertIsInstance(terminations[a], bool)
                self.assertIsInstance(truncations[a], bool)
                self.assertFalse(terminations[a] and truncations[a])
                self.assertEqual(masks[a][actions[a]], 1, "a legal move was taken")
            if any(terminations.values()) or any(truncations.values()):
                self.assertEqual(env.agents, [], "every robot leaves when the team's episode ends")
        self.assertGreater(steps, 1)
        with self.assertRaisesRegex(RuntimeError, "call reset"):
            env.step({})
        image = env.render()
        self.assertEqual(image.dtype, np.uint8)
        self.assertEqual(image.ndim, 3)
        self.assertEqual(image.shape[2], 3)
        self.assertGreater(len(np.unique(image.reshape(-1, 3), axis=0)), 3, "obstacles, free, explored, robots")
        env.close()

    def test_the_same_seed_gives_the_same_episode(self):
        def run(seed):
            observations, infos = self.env.reset(seed=seed)
            rng = np.random.default_rng(0)
            trace = [observations["robot_1"].copy()]
            while self.env.agents:
                actions = {a: int(rng.integers(4)) for a in self.env.agents}
                observations, rewards, *_ = self.env.step(actions)
                trace.append(observations["robot_1"].copy())
                trace.append(np.array([rewards["robot_0"], rewards["robot_1"]]))
            return trace
        a, b, c = run(11), run(11), run(12)
        self.assertEqual(len(a), len(b))
        self.assertTrue(all(np.array_equal(x, y) for x, y in zip(a, b)))
        self.assertFalse(len(a) == len(c) and all(np.array_equal(x, y) for x, y in zip(a, c)))


class SameEpisodesAsTheCommandLine(unittest.TestCase):
    def test_random_moves_replayed_give_the_records_of_mapless_eval_with_loss(self):
        # Given `mapless eval`'s records of 3 random-walk episodes on seed 5, at 25 % loss
        records = eval_records("--config", LOSSY, "--baseline", "random", "--episodes", "3", "--seed", "5")
        self.assertEqual(len(records), 3)
        env = mapless.ParallelEnv(LOSSY)
        for k, steps in enumerate(records):
            # When Python plays the same moves from the same seed's episode k
            observations, infos = env.reset(seed=5) if k == 0 else env.reset()
            for t, (robots, rate, done) in enumerate(steps):
                actions = {a: robots[r][0] for r, a in enumerate(env.possible_agents)}
                observations, rewards, terminations, truncations, infos = env.step(actions)
                # Then every field of every step is the record's
                self.assertEqual(step_of(env, rewards, infos, actions), robots, f"episode {k} step {t}")
                self.assertEqual(infos["robot_0"]["exploration_rate"], rate)
                self.assertEqual(not env.agents, done)
            self.assertEqual(env.agents, [])

    def test_the_shipped_policies_act_as_mapless_eval_greedy(self):
        # Given `mapless eval --greedy`'s records of the experiment's two policies, at 25 % loss
        records = eval_records("--config", LOSSY, "--greedy", "--episodes", "2", "--seed", "9")
        env = mapless.ParallelEnv(LOSSY, seed=9)
        policies = [mapless.Policy.load(os.path.join(ROOT, "deploy/policies/reference/robot0.ckpt")),
                    mapless.Policy.load(os.path.join(ROOT, "deploy/policies/reference_2robots/robot1.ckpt"))]
        self.assertEqual([p.state_size for p in policies], [108, 208])
        for k, steps in enumerate(records):
            observations, infos = env.reset()
            for p in policies:
                p.reset()
            played = []
            while env.agents:
                # When each robot's policy file picks its move from its observation and mask
                actions = {a: policies[r].act(observations[a], infos[a]["action_mask"])
                           for r, a in enumerate(env.possible_agents)}
                observations, rewards, _, _, infos = env.step(actions)
                played.append(step_of(env, rewards, infos, actions))
            # Then the episode is the command line's, move for move
            self.assertEqual(played, [robots for robots, _, _ in steps], f"episode {k}")


class Vectorised(unittest.TestCase):
    def test_views_shapes_and_autoreset(self):
        v = mapless.VectorEnv(TEAM, num_envs=6, seed=2, threads=2)
        observations, infos = v.reset()
        self.assertEqual(observations.shape, (6, 4, v.single_observation_space.shape[1]))
        self.assertEqual(observations.dtype, np.float32)
        self.assertEqual(infos["action_mask"].shape, (6, 4, 4))
        rng = np.random.default_rng(1)
        ended = 0
        for _ in range(400):
            masks = infos["action_mask"]
            actions = np.array([[rng.choice(np.flatnonzero(m)) if m.any() else 0 for m in env] for env in masks])
            before = observations.copy()
            o, rewards, terminations, truncations, infos = v.step(actions)
            # The arrays are views of the same buffers, overwritten in place
            self.assertTrue(np.shares_memory(o, observations))
            self.assertEqual(rewards.shape, (6, 4))
            self.assertEqual(terminations.dtype, np.bool_)
            done = terminations | truncations
            for e in np.flatnonzero(done):
                # An ended environment starts its next episode in the same step; its last
                # observations are kept apart
                self.assertFalse(np.array_equal(infos["final_observation"][e], o[e]))
                ended += 1
            self.assertFalse(np.array_equal(before, o))
        self.assertGreater(ended, 0, "some episodes ended within 400 steps (250-step budget)")

    def test_the_same_seed_gives_the_same_batch_whatever_the_threads(self):
        def run(threads):
            v = mapless.VectorEnv(TEAM, num_envs=4, seed=8, threads=threads)
            o, _ = v.reset()
            out = [o.copy()]
            for t in range(30):
                o, r, *_ = v.step(np.full((4, 4), t % 4))
                out.append(o.copy())
                out.append(r.copy())
            return out
        a, b = run(1), run(2)
        self.assertTrue(all(np.array_equal(x, y) for x, y in zip(a, b)))


class PolicyFiles(unittest.TestCase):
    def test_an_mlp_trained_elsewhere_is_saved_as_a_checkpoint_that_acts_as_its_forward(self):
        # Given an MLP of 208 inputs, 64 and 32 tanh units and 4 logits, as torch.nn.Linear holds it
        rng = np.random.default_rng(4)
        shapes = [(64, 208), (32, 64), (4, 32)]
        layers = [(rng.normal(0, 0.3, s).astype(np.float32), rng.normal(0, 0.1, s[0]).astype(np.float32)) for s in shapes]
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "robot0.ckpt")
            # When it is saved as a checkpoint and loaded back as the agents load one
            policy = mapless.Policy.save_mlp(path, layers, experiment=LOSSY)
            self.assertEqual(policy.state_size, 208)
            # Then its logits are the network's forward (tanh between layers) on any state
            for _ in range(20):
                x = rng.normal(0, 1, 208).astype(np.float32)
                h = x
                for k, (w, b) in enumerate(layers):
                    h = w.astype(np.float64) @ h + b
                    if k < len(layers) - 1:
                        h = np.tanh(h)
                np.testing.assert_allclose(policy.logits(x), h, rtol=1e-5, atol=1e-5)
            # and `mapless eval` runs it as robot 1's policy
            out = subprocess.run([os.path.join(BIN, "mapless"), "eval", "--config", LOSSY, "--episodes", "1",
                                  "--policy", f"1={path}"], capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            with self.assertRaisesRegex(ValueError, "4 outputs"):
                mapless.Policy.save_mlp(path, layers[:2])
            with self.assertRaisesRegex(ValueError, "layer 1: 63 inputs"):
                mapless.Policy.save_mlp(path, [layers[0], (np.zeros((4, 63)), np.zeros(4))])


class Readme(unittest.TestCase):
    def test_the_readmes_python_snippet_runs_as_written(self):
        # Every fenced python block after a line "<!-- runnable-python -->" in README.md and docs/,
        # run from the repository's root by this interpreter.
        blocks = []
        for page in [os.path.join(ROOT, "README.md")] + sorted(
                os.path.join(ROOT, "docs", f) for f in os.listdir(os.path.join(ROOT, "docs")) if f.endswith(".md")):
            with open(page) as f:
                blocks += re.findall(r"<!-- runnable-python -->\n```python\n(.*?)```", f.read(), re.S)
        self.assertGreaterEqual(len(blocks), 1)
        for code in blocks:
            out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120,
                                 env=dict(os.environ))
            self.assertEqual(out.returncode, 0, out.stderr)
            rate, steps = out.stdout.split()
            self.assertGreater(float(rate), 0.0)
            self.assertGreater(int(steps), 0)


ROOM = os.path.join(ROOT, "deploy", "experiments", "simple_room.pbtxt")


def trained_briefly(folder, network):
    """A checkpoint of `mapless train` on the simple room after two updates, with ppo.network
    `network` (a recurrent core, a point encoder)."""
    with open(ROOM) as f:
        text = f.read().replace('"../../', '"' + ROOT + "/").replace('"../policies', '"' + ROOT + "/deploy/policies")
    config = os.path.join(folder, "brief.pbtxt")
    with open(config, "w") as f:
        f.write(text + "\nppo { network { " + network + " } }\n")
    subprocess.run([os.path.join(BIN, "mapless"), "train", "--config", config, "--steps", "1024", "--out", folder],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return os.path.join(folder, "robot0.ckpt")


class Onnx(unittest.TestCase):
    def check_with_onnx_runtime(self, ckpt, config, agent_index, folder):
        import json
        import onnx
        model = os.path.join(folder, "actor.onnx")
        # Given a policy exported as ONNX
        subprocess.run([os.path.join(BIN, "mapless"), "export", "--policy", ckpt, "--onnx", model], check=True,
                       stdout=subprocess.DEVNULL)
        # Then ONNX's own checker finds it valid, shapes inferred
        onnx.checker.check_model(onnx.load(model), full_check=True)
        # and, on 1,000 states of episodes, ONNX Runtime gives our forward's logits (and core states)
        env = mapless.ParallelEnv(config, seed=21)
        agent = env.possible_agents[agent_index]
        policy = mapless.Policy.load(ckpt, env.observation_space(agent).shape[0])
        cases = {"inputs": policy.state_size, "states": [], "logits": []}
        if policy.recurrent:
            cases.update({"hidden": len(policy.core_state), "h": [], "h_next": []})
        rng = np.random.default_rng(agent_index)
        observations, infos = env.reset()
        policy.reset()
        while len(cases["logits"]) < 4000:
            if not env.agents:
                observations, infos = env.reset()
                policy.reset()
            cases["states"] += observations[agent].astype(float).tolist()
            if policy.recurrent:
                cases["h"] += policy.core_state.astype(float).tolist()
            cases["logits"] += policy.logits(observations[agent]).astype(float).tolist()
            if policy.recurrent:
                cases["h_next"] += policy.core_state.astype(float).tolist()
            # Seeded draws, so that the states, and the figure, are the same every run.
            actions = {a: int(rng.choice(np.flatnonzero(infos[a]["action_mask"]))) for a in env.agents}
            observations, _, _, _, infos = env.step(actions)
        path = os.path.join(folder, "cases.json")
        with open(path, "w") as f:
            json.dump(cases, f)
        node_dir = os.path.join(ROOT, "tests", "node")
        out = subprocess.run(["node", os.path.join(node_dir, "onnx_check.js"), model, path], capture_output=True, text=True,
                             cwd=node_dir)
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        self.assertIn("1000 states", out.stdout)
        print(os.path.basename(os.path.dirname(ckpt)) + ": " + out.stdout.strip())
        return out.stdout

    def test_the_shipped_policies_exported_run_in_onnx_runtime_as_our_forward(self):
        for robot, ckpt in ((0, "deploy/policies/reference/robot0.ckpt"), (1, "deploy/policies/reference_2robots/robot1.ckpt")):
            with tempfile.TemporaryDirectory() as folder:
                self.check_with_onnx_runtime(os.path.join(ROOT, ckpt), LOSSY, robot, folder)

    def test_a_recurrent_actor_and_one_with_a_point_encoder_run_in_onnx_runtime_as_our_forward(self):
        for network in ("gru_hidden: 8", "point_features: 8"):
            with tempfile.TemporaryDirectory() as folder:
                ckpt = trained_briefly(folder, network)
                out = self.check_with_onnx_runtime(ckpt, ROOM, 0, folder)
                if "gru" in network:
                    self.assertIn("a core of 8", out)

    def test_a_missing_policy_file_is_named_and_nothing_is_written(self):
        with tempfile.TemporaryDirectory() as folder:
            out = subprocess.run([os.path.join(BIN, "mapless"), "export", "--policy", "/nonexistent.ckpt", "--onnx",
                                  os.path.join(folder, "x.onnx")], capture_output=True, text=True)
            self.assertNotEqual(out.returncode, 0)
            self.assertIn("/nonexistent.ckpt", out.stderr)
            self.assertFalse(os.path.exists(os.path.join(folder, "x.onnx")))


class BadInput(unittest.TestCase):
    def test_a_missing_or_malformed_experiment_file_is_named(self):
        with self.assertRaisesRegex(ValueError, "no_such_file.pbtxt"):
            mapless.ParallelEnv("/nonexistent/no_such_file.pbtxt")
        with tempfile.TemporaryDirectory() as folder:
            bad = os.path.join(folder, "bad.pbtxt")
            with open(bad, "w") as f:
                f.write("world { num_robots: -3 }\n")
            with self.assertRaisesRegex(ValueError, "(?s)bad.pbtxt.*num_robots"):
                mapless.ParallelEnv(bad)
            with open(bad, "w") as f:
                f.write("world { num_robots: 2 \n")
            with self.assertRaisesRegex(ValueError, "bad.pbtxt"):
                mapless.ParallelEnv(bad)
        with self.assertRaisesRegex(ValueError, "robots = 40"):
            mapless.ParallelEnv(LOSSY, robots=40)

    def test_unknown_agents_and_bad_moves_are_named(self):
        env = mapless.ParallelEnv(LOSSY)
        with self.assertRaisesRegex(ValueError, "unknown agent 'robot_7'"):
            env.observation_space("robot_7")
        env.reset()
        with self.assertRaisesRegex(ValueError, "unknown agent 'robot_9'"):
            env.step({"robot_0": 0, "robot_1": 0, "robot_9": 1})
        with self.assertRaisesRegex(ValueError, "no action for robot_1"):
            env.step({"robot_0": 0})
        with self.assertRaisesRegex(ValueError, "move 4 is outside 0 to 3"):
            env.step({"robot_0": 4, "robot_1": 0})
        with self.assertRaisesRegex(ValueError, "a move 0 to 3 expected"):
            env.step({"robot_0": 1.5, "robot_1": 0})
        with self.assertRaisesRegex(ValueError, "seed -1"):
            env.reset(seed=-1)
        env.step({"robot_0": 0, "robot_1": 0})  # still usable

    def test_wrong_action_arrays_are_named(self):
        v = mapless.VectorEnv(TEAM, num_envs=3)
        v.reset()
        with self.assertRaisesRegex(ValueError, r"shape \(3, 4\) expected, got \(4, 3\)"):
            v.step(np.zeros((4, 3), dtype=np.int64))
        with self.assertRaisesRegex(ValueError, "2 dimension"):
            v.step(np.zeros(12, dtype=np.int64))
        with self.assertRaisesRegex(IndexError, "move -1 at index 5"):
            a = np.zeros((3, 4), dtype=np.int64)
            a[1, 1] = -1
            v.step(a)
        with self.assertRaisesRegex(ValueError, "integers expected"):
            v.step(np.zeros((3, 4), dtype=np.float32))
        with self.assertRaisesRegex(ValueError, "threads = 0"):
            mapless.VectorEnv(TEAM, num_envs=2, threads=0)
        with self.assertRaisesRegex(ValueError, "differ in size"):
            mapless.VectorEnv(LOSSY, num_envs=2)

    def test_a_policy_file_of_another_size_or_a_wrong_state_is_named(self):
        path = os.path.join(ROOT, "deploy/policies/reference/robot0.ckpt")
        with self.assertRaisesRegex(ValueError, "208"):
            mapless.Policy.load(path, state_size=208)
        with self.assertRaisesRegex(ValueError, "no_policy.ckpt"):
            mapless.Policy.load("/nonexistent/no_policy.ckpt")
        p = mapless.Policy.load(path)
        with self.assertRaisesRegex(ValueError, "108 numbers expected"):
            p.act(np.zeros(10, dtype=np.float32))


if __name__ == "__main__":
    unittest.main()
