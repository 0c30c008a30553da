# view_graph_nav — the user's entry point. `make help` lists the targets.
#
# Builds the catkin package into build/ (devel space build/devel); catkin needs Debian's own
# /usr/bin/python3, whatever `python3` is on PATH.

SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c

BUILD_DIR := $(CURDIR)/build
DEVEL_DIR := $(BUILD_DIR)/devel
RESULTS_DIR ?= $(CURDIR)/results
JOBS ?= 2
RVIZ ?= 0
SEED ?= 1
FULL ?= 0
# make demo: the exploration of section 4 through the nodes, in the 9 m^2 arena; a node budget keeps it
# to about 3 minutes on 2 cores (FULL=1: no node budget, until the planner ends by itself or at the
# sim-time safety net).
DEMO_RATE ?= 20
DEMO_NODES ?= 50
# FULL=1: the sim-time safety net of `vgn explore` (the run ends by itself, or here at the latest).
FULL_SIM_TIME_S ?= 50000
# Real pose graphs for the graph benchmarks (read by path, never committed).
POSEGRAPH_DIR ?= $(abspath $(CURDIR)/../shared/data/posegraph)

export ROS_HOME := $(BUILD_DIR)/ros_home
export ROS_LOG_DIR := $(BUILD_DIR)/ros_home/log
ROS_ENV := source $(DEVEL_DIR)/setup.bash

CMAKE_ARGS := -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_DEVEL_PREFIX=$(DEVEL_DIR) \
              -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCATKIN_ENABLE_TESTING=ON

.PHONY: help setup build test demo reconstruction-demo spiral-demo bench clean

help:
	@echo "make demo     install what is missing, build, run the main job headless: autonomous exploration of the"
	@echo "              300 x 300 cm arena through the ROS nodes (section 4; $(DEMO_NODES)-node budget, FULL=1: until it"
	@echo "              ends by itself), print where its figures and summary are (RVIZ=1: with rviz; SEED=N)"
	@echo "make reconstruction-demo  the trajectory reconstruction of section 5.1 through the nodes (Fig. 7)"
	@echo "make spiral-demo  the foundation's demo: the spiral in the 300 x 300 arena, true vs odometry trajectory"
	@echo "make test     install, build, run every gtest and rostest, print catkin_test_results (non-zero on failure)"
	@echo "make build    install and build into build/"
	@echo "make bench    build and run the benchmarks (Google Benchmark) under bench/"
	@echo "make clean    remove build/ and results/"

setup:
	@bash scripts/setup.sh

$(BUILD_DIR)/Makefile: CMakeLists.txt package.xml | setup
	cmake -S . -B $(BUILD_DIR) $(CMAKE_ARGS)

build: setup $(BUILD_DIR)/Makefile
	cmake -S . -B $(BUILD_DIR) $(CMAKE_ARGS) > /dev/null
	cmake --build $(BUILD_DIR) -- -j$(JOBS)

test: build
	rm -rf $(BUILD_DIR)/test_results
	cmake --build $(BUILD_DIR) --target tests -- -j$(JOBS)
	$(ROS_ENV) && cmake --build $(BUILD_DIR) --target run_tests -- -j1 || true
	$(ROS_ENV) && catkin_test_results $(BUILD_DIR)/test_results --all | tail -n 25
	@$(ROS_ENV) && catkin_test_results $(BUILD_DIR)/test_results | awk '/^Summary:/ { \
	    gsub(",", ""); t = $$2; e = $$4; f = $$6; s = $$8; \
	    printf "tests: %d passed, %d failed, %d skipped\n", t - e - f - s, e + f, s }'
	@$(ROS_ENV) && catkin_test_results $(BUILD_DIR)/test_results > /dev/null

demo: build
	@mkdir -p $(RESULTS_DIR)
	$(ROS_ENV) && time roslaunch view_graph_nav exploration.launch \
	    rviz:=$(if $(filter 1 true,$(RVIZ)),true,false) seed:=$(SEED) rate:=$(DEMO_RATE) \
	    max_nodes:=$(if $(filter 1 true,$(FULL)),0,$(DEMO_NODES)) \
	    max_time_s:=$(if $(filter 1 true,$(FULL)),$(FULL_SIM_TIME_S),0) output_dir:=$(RESULTS_DIR)/exploration
	@echo
	@echo "demo results: $(RESULTS_DIR)/exploration (figures: fig8.png, fig9.png, fig10a.png; summary.yaml; *.tum; graph.yaml)"
	@cat $(RESULTS_DIR)/exploration/summary.yaml

reconstruction-demo: build
	@mkdir -p $(RESULTS_DIR)
	$(ROS_ENV) && roslaunch --screen view_graph_nav trajectory_reconstruction.launch \
	    rviz:=$(if $(filter 1 true,$(RVIZ)),true,false) seed:=$(SEED) output_dir:=$(RESULTS_DIR)/demo
	@echo
	@echo "reconstruction demo results: $(RESULTS_DIR)/demo (figure: fig7.png, table: table.csv, graph_mapper: mapper.yaml)"
	@cat $(RESULTS_DIR)/demo/table.csv
	@grep -E "^(rmse_rigid_cm|scale):" $(RESULTS_DIR)/demo/mapper.yaml | sed 's/^/graph_mapper /'

spiral-demo: build
	@mkdir -p $(RESULTS_DIR)
	$(ROS_ENV) && roslaunch --screen view_graph_nav demo.launch rviz:=$(if $(filter 1 true,$(RVIZ)),true,false) \
	    seed:=$(SEED) output_dir:=$(RESULTS_DIR)/spiral_demo
	@echo
	@echo "spiral demo results: $(RESULTS_DIR)/spiral_demo"
	@cat $(RESULTS_DIR)/spiral_demo/summary.yaml

bench: setup
	cmake -S . -B $(BUILD_DIR) $(CMAKE_ARGS) -DVGN_BUILD_BENCHMARKS=ON > /dev/null
	cmake --build $(BUILD_DIR) --target bench_exploration bench_graph bench_renderer bench_simulation bench_warping -- -j$(JOBS)
	$(BUILD_DIR)/devel/lib/view_graph_nav/bench_renderer
	$(BUILD_DIR)/devel/lib/view_graph_nav/bench_simulation
	$(BUILD_DIR)/devel/lib/view_graph_nav/bench_warping
	$(BUILD_DIR)/devel/lib/view_graph_nav/bench_graph $(POSEGRAPH_DIR)
	$(BUILD_DIR)/devel/lib/view_graph_nav/bench_exploration
	bash bench/measure_rtf.sh

clean:
	rm -rf $(BUILD_DIR) $(RESULTS_DIR)
