#!/usr/bin/python3
"""rostest checker for launch/trajectory_reconstruction.launch: waits (sim time) for the driver's result
folder, then checks the paper's claims on its table: (d) combined_optimised beats (c) combined_chained on
position RMSE after a rigid alignment, (d)'s scale is within the tolerance of 1, (b) has a better shape
than (a); and the mapper's solution of (d) matches the in-process one."""
import csv
import os
import unittest

import rospy
import rostest
import yaml

PKG = "view_graph_nav"


class ReconstructionTest(unittest.TestCase):
    def test_runs_to_completion_with_the_papers_ordering(self):
        rospy.init_node("reconstruction_checker")
        folder = rospy.get_param("~output_dir")
        limit = float(rospy.get_param("~sim_time_limit_s"))
        tolerance = float(rospy.get_param("~scale_tolerance"))
        mapper_file = os.path.join(folder, "mapper.yaml")  # written last
        if os.path.exists(mapper_file):
            os.remove(mapper_file)
        while rospy.Time.now().to_sec() == 0.0 and not rospy.is_shutdown():
            rospy.sleep(0.1)
        start = rospy.Time.now()
        while not os.path.exists(mapper_file):
            self.assertLess((rospy.Time.now() - start).to_sec(), limit, "no result within the sim-time limit")
            rospy.sleep(1.0)
        rows = {r["condition"]: r for r in csv.DictReader(open(os.path.join(folder, "table.csv")))}
        mapper = yaml.safe_load(open(mapper_file))
        for name in ("vision_chained", "vision_optimised", "combined_chained", "combined_optimised"):
            r = rows[name]
            print("reconstruction: %-18s rigid %.2f cm, similarity %.2f cm, scale %.3f" % (
                name, float(r["rmse_rigid_cm"]), float(r["rmse_similarity_cm"]), float(r["scale"])))
        print("reconstruction: graph_mapper       rigid %.2f cm, similarity %.2f cm, scale %.3f, %d nodes" % (
            mapper["rmse_rigid_cm"], mapper["rmse_similarity_cm"], mapper["scale"], mapper["nodes"]))
        d, c = rows["combined_optimised"], rows["combined_chained"]
        self.assertLess(float(d["rmse_rigid_cm"]), float(c["rmse_rigid_cm"]))
        self.assertLess(abs(float(d["scale"]) - 1.0), tolerance)
        a, b = rows["vision_chained"], rows["vision_optimised"]
        self.assertLess(float(b["rmse_similarity_cm"]), float(a["rmse_similarity_cm"]))
        self.assertGreater(mapper["nodes"], 30)
        self.assertAlmostEqual(mapper["rmse_rigid_cm"], float(d["rmse_rigid_cm"]), delta=0.2)
        for f in ("fig7.png", "summary.yaml", "nodes_truth.tum", "nodes_combined_optimised.tum", "nodes_mapper.tum"):
            self.assertTrue(os.path.exists(os.path.join(folder, f)), f)


if __name__ == "__main__":
    rostest.rosrun(PKG, "reconstruction_integration", ReconstructionTest)
