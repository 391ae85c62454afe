# Two entry points, both self-installing: `make demo` and `make test`.
# The venv route: ROS 2 Jazzy from the ros-jazzy-* wheels on PyPI, no ROS install needed.

VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

# DDS stays on this machine; every run gets its own domain so parallel runs never meet.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= $(shell shuf -i 1-101 -n 1)
export MPLBACKEND ?= Agg

# Where `make docs` renders the demo before copying its plots into docs/.
DOCS_RUN := $(VENV)/docs-run
DEMO_SCENARIOS := profile go_to_pose real_time_factor:=0 show:=false

# `make report`: the report of the newest run of each scenario in $(REPORT_RESULTS)/ (your own
# runs, run_name:= ones included), in $(REPORT_DIR)/: report.md (figures and videos linked)
# and report.pdf (figures embedded). Point 1, the profile and go_to_pose are run first when
# they have no run yet (p3dx_demo real_time_factor:=0 show:=false video:=true), every run
# shown gets its video run.mp4; point 2 is driven by hand (p3dx_demo teleop gui:=true).
# FRESH=1 runs point 1, the profile and go_to_pose again; RUNS="dir dir ..." takes those
# run folders instead; REPORT_LANG=en writes it in English (default: report.yaml's lang,
# else Spanish). The cover and your texts: $(REPORT_RESULTS)/report.yaml (docs/report.md).
REPORT_RESULTS ?= results
REPORT_DIR ?= $(REPORT_RESULTS)/report
REPORT_OPTIONS = --results $(REPORT_RESULTS) --out $(REPORT_DIR) $(if $(FRESH),--fresh) \
	$(if $(RUNS),--runs "$(RUNS)") $(if $(REPORT_LANG),--lang $(REPORT_LANG))

.PHONY: demo test test-load test-kit venv docs bench mutation clean report

venv: $(STAMP)

$(STAMP): requirements.txt setup.py pyproject.toml package.xml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

# `make demo DEMO_RESULTS=DIR` writes its run folders under DIR instead of results/.
DEMO_RESULTS ?=
demo: $(STAMP)
	$(BIN)/pose_calculator --method both
	$(BIN)/p3dx_demo $(DEMO_SCENARIOS)$(if $(DEMO_RESULTS), results_dir:=$(DEMO_RESULTS))

report: $(STAMP)
	$(BIN)/python -m p3dx_kinematics.apps.workshop_report $(REPORT_OPTIONS)

# The real ros2 command line and launch (no wheels on PyPI) for the tests of the ros2 route,
# and the interfaces without wheels (tf2_msgs for /tf), when the kit is there; without it,
# or when a step of it fails (the interfaces need a C++ compiler), those tests skip and
# say how to get them, after one line here (a failed interfaces build gets install.sh's
# stand-in composition_interfaces back, which launch_ros imports).
ROS2_CLI_KIT ?= ../shared/ros2-cli-kit
# The kit copies files with the modes they have in its (read-only) folder: a user who is not
# root could then neither replace them (install-interfaces.sh) nor remove the venv.
KIT_WRITABLE = chmod -R u+w $(VENV)
# Extra pytest arguments: `make test TEST_ARGS='-k hz'`.
TEST_ARGS ?=
SUITE := env QT_QPA_PLATFORM=offscreen bash test/isolated.sh $(BIN)/python -m pytest -q $(TEST_ARGS)

test: $(STAMP) test-kit
	$(SUITE)

# The suite beside two busy loops, as on a loaded 2-core machine; the loops end with it.
test-load: $(STAMP) test-kit
	bash test/beside_busy_loops.sh 2 $(SUITE)

test-kit: $(STAMP)
	@if [ -x $(BIN)/ros2 ] && [ -f $(VENV)/.ros2-cli-kit ]; then :; \
	elif [ ! -f $(ROS2_CLI_KIT)/install.sh ]; then \
	  echo "make test: no $(ROS2_CLI_KIT): the ros2 launch tests will be skipped"; \
	elif bash $(ROS2_CLI_KIT)/install.sh $(VENV) > $(VENV)/ros2-cli-kit.log 2>&1 \
	    && $(KIT_WRITABLE); then \
	  touch $(VENV)/.ros2-cli-kit; \
	else echo "make test: $(ROS2_CLI_KIT)/install.sh failed$$(tail -n 1 $(VENV)/ros2-cli-kit.log | sed 's/.\+/ (&)/'):" \
	  "the ros2 launch tests will be skipped; log: $(VENV)/ros2-cli-kit.log"; fi
	@if [ -f $(VENV)/.ros2-interfaces ]; then :; \
	elif [ ! -f $(ROS2_CLI_KIT)/install-interfaces.sh ]; then \
	  echo "make test: no $(ROS2_CLI_KIT): the /tf tests will be skipped"; \
	elif bash $(ROS2_CLI_KIT)/install-interfaces.sh $(VENV) > $(VENV)/ros2-interfaces.log 2>&1 \
	    && $(KIT_WRITABLE); then \
	  touch $(VENV)/.ros2-interfaces; \
	else echo "make test: $(ROS2_CLI_KIT)/install-interfaces.sh failed$$(tail -n 1 $(VENV)/ros2-interfaces.log | sed 's/.\+/ (&)/'):" \
	  "the /tf tests will be skipped; log: $(VENV)/ros2-interfaces.log"; \
	  if [ -f $(VENV)/.ros2-cli-kit ] && ! { bash $(ROS2_CLI_KIT)/install.sh $(VENV) \
	    >> $(VENV)/ros2-cli-kit.log 2>&1 && $(KIT_WRITABLE); }; then rm -f $(VENV)/.ros2-cli-kit; \
	    echo "make test: install.sh, run again for its composition_interfaces stand-in," \
	      "failed too: launch_ros may not import; log: $(VENV)/ros2-cli-kit.log"; fi; fi

# Refresh the pictures of the README: the plots of `make report`'s runs, a frame of the
# go_to_pose video, a page of the report, and the speed GUI.
docs: $(STAMP)
	rm -rf $(DOCS_RUN)
	$(MAKE) report REPORT_RESULTS=$(DOCS_RUN) REPORT_LANG=en
	cp $(DOCS_RUN)/profile/latest/profile_trajectory.png \
	   $(DOCS_RUN)/profile/latest/profile_error.png \
	   $(DOCS_RUN)/go_to_pose/latest/go_to_pose_trajectory.png \
	   $(DOCS_RUN)/go_to_pose/latest/go_to_pose_error.png \
	   $(DOCS_RUN)/go_to_pose/latest/go_to_pose_controller.png docs/
	$(BIN)/python docs/grab_handin_pictures.py $(DOCS_RUN) docs
	QT_QPA_PLATFORM=offscreen $(BIN)/python docs/grab_speed_gui.py docs/speed_gui.png

bench: $(STAMP)
	$(BIN)/python bench/bench_simulator.py
	$(BIN)/python bench/bench_lockstep.py
	$(BIN)/python bench/bench_long_profile.py
	$(BIN)/python bench/bench_motors.py
	$(BIN)/python bench/bench_profile_error.py
	$(BIN)/python bench/bench_go_to_pose.py
	QT_QPA_PLATFORM=offscreen $(BIN)/python bench/bench_live_window.py
	$(BIN)/python bench/bench_replay.py
	$(BIN)/python bench/bench_teleop_release.py
	$(BIN)/python bench/bench_bag.py

# Mutation testing of the core modules against their unit tests (about 7 min on 2 idle cores);
# not part of `make test`. Kill rates: docs/testing.md.
mutation: $(STAMP)
	$(BIN)/python -m pip install --quiet -r requirements-dev.txt
	$(BIN)/python bench/bench_mutation.py

clean:
	rm -rf build install log .pytest_cache *.egg-info
