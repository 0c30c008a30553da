#!/usr/bin/python3
"""Starts arena_sim on malformed arena files and checks that it exits non-zero with one FATAL line that
names the file and the offending key in the YAML reader's wording, and that a valid arena starts (and is then stopped)."""
import os
import subprocess
import tempfile
import time
import unittest

import rospkg
import rostest
from roslib.packages import find_node

PKG = "view_graph_nav"

GOOD_HEADER = """format: view_graph_nav/arena
version: 1
size_m: [1.0, 1.0]
wall: {height_m: 0.3, reflectance: 0.9}
start: {x_m: 0.0, y_m: 0.0, theta_rad: 0.0}
"""

# case: (file text, what the FATAL line must contain: the key, in the reader's one wording and line)
CASES = {
    "missing_size": (GOOD_HEADER.replace("size_m: [1.0, 1.0]\n", ""),
                     "size_m: expected a list of 2 numbers [width, height], got nothing (missing key) (line 1)"),
    "negative_radius": (GOOD_HEADER + "obstacles:\n  - {type: circle, center_m: [0.3, 0.3], radius_m: -0.05, "
                        "height_m: 0.1, reflectance: 0.5}\n",
                        "obstacles[0].radius_m: expected a positive number, got '-0.05' (line 7)"),
    "outside": (GOOD_HEADER + "obstacles:\n  - {type: circle, center_m: [0.9, 0.0], radius_m: 0.05, "
                "height_m: 0.1, reflectance: 0.5}\n", "obstacles[0]: expected an obstacle inside the walls"),
    "on_start": (GOOD_HEADER + "obstacles:\n  - {type: circle, center_m: [0.02, 0.0], radius_m: 0.05, "
                 "height_m: 0.1, reflectance: 0.5}\n", "start: expected a position whose robot disc"),
    "wrong_type": (GOOD_HEADER.replace("reflectance: 0.9", "reflectance: white"),
                   "wall.reflectance: expected a number in [0, 1], got 'white' (line 4)"),
    "unknown_key": (GOOD_HEADER + "sky_reflectanse: 0.5\n",
                    "sky_reflectanse: expected a known key ("),
    "duplicate_key": (GOOD_HEADER + "size_m: [2.0, 2.0]\n",
                      "size_m: expected each key once, got a duplicate key (line 6)"),
    "not_yaml": ("format: [unclosed\n", "(document): expected valid YAML, got a syntax error"),
}


class MalformedArena(unittest.TestCase):
    def setUp(self):
        self.binary = find_node(PKG, "arena_sim")
        self.assertTrue(self.binary, "arena_sim executable not found")
        self.binary = self.binary[0]
        self.robot = os.path.join(rospkg.RosPack().get_path(PKG), "config", "robot.yaml")
        self.folder = tempfile.mkdtemp(prefix="vgn_malformed_")

    def run_sim(self, arena_path, name, timeout=20.0):
        args = [self.binary, "__name:=" + name, "_arena_file:=" + arena_path, "_robot_file:=" + self.robot,
                "_real_time_factor:=1.0"]
        return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def test_each_malformed_arena_exits_with_one_line(self):
        for case, (text, wanted) in sorted(CASES.items()):
            path = os.path.join(self.folder, case + ".yaml")
            with open(path, "w") as f:
                f.write(text)
            proc = self.run_sim(path, "sim_" + case)
            try:
                out, err = proc.communicate(timeout=30.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                self.fail("%s: arena_sim did not exit on a malformed arena" % case)
            self.assertNotEqual(proc.returncode, 0, "%s: exit code 0" % case)
            fatal = [line for line in (out + err).splitlines() if "FATAL" in line]
            self.assertEqual(len(fatal), 1, "%s: expected one FATAL line, got:\n%s%s" % (case, out, err))
            self.assertIn(path, fatal[0], case)
            self.assertIn(path + ": " + wanted, fatal[0], case)

    def test_valid_arena_keeps_running(self):
        path = os.path.join(self.folder, "good.yaml")
        with open(path, "w") as f:
            f.write(GOOD_HEADER)
        proc = self.run_sim(path, "sim_good")
        time.sleep(3.0)
        if proc.poll() is not None:
            self.fail("arena_sim exited on a valid arena: %s" % (proc.communicate()[1],))
        proc.terminate()
        proc.wait(timeout=20.0)


if __name__ == "__main__":
    rostest.rosrun(PKG, "malformed_arena", MalformedArena)
