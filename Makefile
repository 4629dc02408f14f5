# hgg — developer and user entry points. `make test` and `make demo` work on a fresh clone:
# they create and fill the local virtual environment .venv first when it is missing.
PY      ?= python3
VENV    ?= .venv
BIN     := $(VENV)/bin
PYTHON  := $(BIN)/python
STAMP   := $(VENV)/.installed
TORCH   := torch==2.13.0
CONFIG  ?= zoo_configs/ppo_lstm_optim.yml
# seed 24: the shipped policy's (on the project's VM, make train reproduced models/ppo_lstm_optim/
# byte for byte; other CPUs or library builds may round differently)
SEED    ?= 24
EPISODES ?= 5000
WORKERS ?= 2
# TensorBoard run for Figs. 4-5 (make figures LOGDIR=runs/<run>); default: newest under runs/
LOGDIR  ?=

.PHONY: install test test-fast bench lint demo train tensorboard eval eval-all eval-lqr bench-eval \
        reference figures tables bench-train study robustness clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip
	# The pinned CPU build of torch first, so no dependency pulls a CUDA build.
	$(BIN)/pip install $(TORCH)
	$(BIN)/pip install -e ".[dev,ray,deploy]"
	touch $(STAMP)

install: $(STAMP)  ## create .venv and install hgg with its dev tools

test: $(STAMP)  ## run the test suite
	$(BIN)/pytest -n 2 -q

test-fast: $(STAMP)
	$(BIN)/pytest -n 2 -q -m "not slow"

bench: $(STAMP)  ## env and learner throughput, deploy latency, the NPC's ms per episode (bench_out/)
	$(PYTHON) -m hgg.experiments.bench --out bench_out

lint: $(STAMP)  ## ruff, mypy and the import layers (pyproject.toml [tool.importlinter])
	$(BIN)/ruff check hgg callbacks tests
	$(BIN)/mypy
	$(BIN)/lint-imports

demo: $(STAMP)  ## fly the shipped policy on a few Optim episodes
	$(BIN)/hgg demo

train: $(STAMP)  ## train RecurrentPPO on Optim (runs/)
	$(BIN)/hgg train --config $(CONFIG) --seed $(SEED)

# seeds 18-33: those of the committed study (docs/study/, round 39 on 18-25 and 26-33; issue 25 asks for 8 or more)
STUDY_SEEDS ?= 18-33
STUDY_EPISODES ?= 2000
study: $(STAMP)  ## the main recipe on 16 seeds, each policy chosen by validation, every Table 7 row
	$(BIN)/hgg study --config $(CONFIG) --seeds $(STUDY_SEEDS) --episodes $(STUDY_EPISODES) \
		--out docs/study --runs-dir runs/study

bench-train: $(STAMP)  ## time to 99 % success from scratch
	$(PYTHON) -m hgg.experiments.bench_train --config $(CONFIG) --seed $(SEED)

tensorboard: $(STAMP)  ## TensorBoard on runs/, opening on the Mission view (custom scalars)
	$(PYTHON) -m callbacks.dashboard --logdir runs

eval-all: $(STAMP)  ## Tables 7, 8 (and 10, 11) with the shipped policy, figures, results page
	$(BIN)/hgg eval-all --episodes $(EPISODES) --workers $(WORKERS) --out results --page docs/results.md

bench-eval: $(STAMP)  ## time 10 scenarios x 5000 episodes (target <= 300 s on 2 cores)
	$(BIN)/hgg eval --benchmark --controller bench --episodes $(EPISODES) --workers $(WORKERS)

eval-lqr: $(STAMP)  ## Tables 10, 11: the LQR (and the policy) on the -E cases
	$(BIN)/hgg eval-lqr --episodes $(EPISODES) --workers $(WORKERS) --with-policy --out results

reference: $(STAMP)  ## re-solve the optimal reference trajectories (CasADi/IPOPT)
	$(BIN)/hgg reference

figures: $(STAMP)  ## redraw Figs. 4-8 from results/ and runs/
	$(BIN)/hgg figures --results results $(if $(LOGDIR),--logdir $(LOGDIR))

tables: $(STAMP)  ## rebuild the tables and docs/results.md from results/
	$(BIN)/hgg tables --results results --page docs/results.md

ROBUST_EPISODES ?= 2000
ROBUST_BASE ?= Optim
robustness: $(STAMP)  ## robustness curves (policy, LQR and NPC) into results/robustness and docs/robustness.md
	$(BIN)/hgg sweep --standard --controllers policy,lqr,npc --base $(ROBUST_BASE) \
		--episodes $(ROBUST_EPISODES) --workers $(WORKERS) --no-progress \
		--out results/robustness --page docs/robustness.md

clean:
	rm -rf bench_out .pytest_cache .hypothesis
