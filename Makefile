# All set-up is done by these targets on a fresh machine with Python 3.11 and pip.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.fsmm-installed

LOCK := requirements.lock
# the extras of the lock: all of them (not [all], which names the package itself)
EXTRAS := train video ray dev

.PHONY: install lock docs leaderboard leaderboard-test test bench agents clean

# The exact versions of requirements.lock, hash-checked, then the package itself without
# resolving anything again; pyproject.toml keeps ranges for library users.
$(STAMP): pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	# torch first: the CPU wheel pinned here avoids pulling a multi-GB CUDA build
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet --require-hashes -r $(LOCK)
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

install: $(STAMP)

# Re-resolve the lock after a change of pyproject.toml's dependencies (pins already in the
# lock are kept where they still fit; add --upgrade to move them). torch is left out of the
# lock (--unsafe-package): it is installed first, by version, so that each machine takes its
# own build (the CPU wheel here, a CUDA one elsewhere) and the lock's hashes fit every machine.
# Left out with it: the packages of torch's CUDA build (PyPI's Linux wheel of torch 2.13 pulls them; the CPU
# wheel does not), and pip and setuptools, the venv's own (naming any --unsafe-package replaces pip-compile's
# default list of those two).
UNSAFE_PACKAGES := torch pip setuptools triton cuda-bindings cuda-pathfinder cuda-toolkit \
	$(addprefix nvidia-,cublas cuda-cccl cuda-cupti cuda-nvrtc cuda-runtime cudnn-cu13 cufft cufile cusolver cusparse \
	cusparselt-cu13 nccl-cu13 nvjitlink nvshmem-cu13 nvtx)
lock: install
	CUSTOM_COMPILE_COMMAND="make lock" $(VENV)/bin/pip-compile --quiet --generate-hashes --strip-extras \
		--no-emit-find-links --no-emit-index-url $(addprefix --unsafe-package ,$(UNSAFE_PACKAGES)) \
		$(addprefix --extra ,$(EXTRAS)) --output-file $(LOCK) pyproject.toml

docs: install
	$(VENV)/bin/mkdocs build --strict --site-dir site

# the tasks the gate admits (fsmm_gym.evaluation.suites.GATED_TASKS) and the suite's other three
GATED_TASKS := force_tracking layered_wall degraded_sensing
OTHER_TASKS := contact_acquisition base_shaker surface_follow
# the analytical rivals of every task's stress screen; each task's learned rows are the entries named for it:
# residual PPO and variable-impedance SAC on every task, the searched residual PPO where its search
# (configs/sweeps/ppo_integral_<task>.yaml) chose other settings than the shipped ones (on contact acquisition it
# chose those: the shipped row is the searched one), the searched variable-impedance SAC where its search ran
# (configs/sweeps/sac_variable_impedance_<task>.yaml), and that choice on the task's tuned law where it was trained
PPO_SEARCHED_TASKS := $(GATED_TASKS) base_shaker surface_follow
# the residual PPO searched again with its training reward's vibration weight as an axis
# (configs/sweeps/ppo_integral_force_reward_<task>.yaml): residual_ppo_integral_force_reward_tuned_<task>
FORCE_REWARD_TASKS := base_shaker
# that row with its residual low-passed, the corner chosen on a design set of stress episodes
# (scripts/lowpass_choice.py): residual_ppo_integral_force_reward_lowpass_tuned_<task>
LOWPASS_TASKS := base_shaker
# that row (unfiltered) under a residual supervisor, the threshold chosen on the same design set
# (scripts/supervisor_choice.py): residual_ppo_integral_force_reward_supervised_tuned_<task>
SUPERVISED_TASKS := base_shaker
VI_SEARCHED_TASKS := $(GATED_TASKS) $(OTHER_TASKS)
# the searched variable-impedance SAC's choice also scheduling the task's tuned law: sac_variable_impedance_on_tuned_<task>
VI_ON_TUNED_TASKS := force_tracking
RIVAL_ENTRIES := robust_force_tuned robust_position_tuned accel_feedback_tuned pi_robust_force_tuned adaptive_robust_force

# FSMMContact-v0's leaderboard, the suite's (every task; docs/suite.md), the adaptation-gap gate
# (docs/gap.md), the rivals of every task on its stress screen and the oracle on its standard
# episodes (docs/rivals.md); each resumes from the episodes it finds in its --out
leaderboard: install
	$(VENV)/bin/fsmm leaderboard --suite standard --out results
	$(VENV)/bin/fsmm leaderboard --task all --suite standard --out results/suite
	$(VENV)/bin/fsmm gap --out results/gap
	for task in $(GATED_TASKS) $(OTHER_TASKS); do \
		learned="residual_ppo_integral_$$task sac_variable_impedance_$$task"; \
		case " $(PPO_SEARCHED_TASKS) " in *" $$task "*) learned="$$learned residual_ppo_integral_tuned_$$task";; esac; \
		case " $(FORCE_REWARD_TASKS) " in *" $$task "*) \
			learned="$$learned residual_ppo_integral_force_reward_tuned_$$task";; esac; \
		case " $(LOWPASS_TASKS) " in *" $$task "*) \
			learned="$$learned residual_ppo_integral_force_reward_lowpass_tuned_$$task";; esac; \
		case " $(SUPERVISED_TASKS) " in *" $$task "*) \
			learned="$$learned residual_ppo_integral_force_reward_supervised_tuned_$$task";; esac; \
		case " $(VI_SEARCHED_TASKS) " in *" $$task "*) \
			learned="$$learned sac_variable_impedance_tuned_$$task";; esac; \
		case " $(VI_ON_TUNED_TASKS) " in *" $$task "*) \
			learned="$$learned sac_variable_impedance_on_tuned_$$task";; esac; \
		$(VENV)/bin/fsmm leaderboard --suite $$task/stress_screen --entries $(RIVAL_ENTRIES) $$learned robust_force_fig4_7 \
			--out results/rivals/stress/$$task --no-plots || exit 1; done
	$(PY) scripts/oracle_rows.py
	$(PY) scripts/rivals_table.py

leaderboard-test: install
	$(VENV)/bin/fsmm leaderboard --suite test --out results/test

agents: install
	scripts/train_agents.sh

# The suite in TEST_WORKERS processes (pytest-xdist), each test file on one of them (module fixtures
# such as the Ray tests' local cluster are built once); `make test TEST_WORKERS=0` runs it in one.
TEST_WORKERS ?= 2
test: install
	$(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadfile

bench: install
	$(PY) bench/env_throughput.py

clean:
	rm -rf $(VENV) build site *.egg-info
