"""The PyTorch PPO example (examples/python/ppo.py) learns: a short run raises the simple room's
greedy success from the random walk's to at least 0.9, and the network it writes runs in C++
(`mapless eval --policy`) as well. About 20 s here."""

import os
import re
import subprocess
import sys
import tempfile
import unittest

ROOT = os.environ.get("MAPLESS_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("MAPLESS_BIN", os.path.join(ROOT, "build", "bin"))
ROOM = os.path.join(ROOT, "deploy", "experiments", "simple_room.pbtxt")


def success_of_eval(*args):
    out = subprocess.run([os.path.join(BIN, "mapless"), "eval", "--config", ROOM, "--episodes", "50", *args],
                         capture_output=True, text=True, check=True).stdout
    # The table's row: rate | std | path | std | success | collisions
    row = [line for line in out.splitlines() if re.match(r"^\| [0-9.]+ \|", line)][-1]
    return float(row.split("|")[5])


class PpoExample(unittest.TestCase):
    def test_it_learns_the_simple_room_and_its_network_runs_in_cpp(self):
        random_walk = success_of_eval("--baseline", "random")
        with tempfile.TemporaryDirectory() as folder:
            ckpt = os.path.join(folder, "room.ckpt")
            out = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python", "ppo.py"), "--config", ROOM,
                                  "--out", ckpt], capture_output=True, text=True, cwd=ROOT, timeout=600)
            self.assertEqual(out.returncode, 0, out.stderr)
            learned = float(re.search(r"greedy evaluation: success ([0-9.]+)", out.stdout).group(1))
            in_cpp = success_of_eval("--greedy", "--policy", f"0={ckpt}")
        print(f"simple room, success: random walk {random_walk:.2f}, PPO from Python {learned:.2f} "
              f"(mapless eval of its checkpoint {in_cpp:.2f})")
        self.assertLess(random_walk, 0.5)
        self.assertGreaterEqual(learned, 0.9, out.stdout)
        self.assertGreaterEqual(in_cpp, 0.9)


if __name__ == "__main__":
    unittest.main()
