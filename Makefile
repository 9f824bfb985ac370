# One-command set-up on a fresh Debian 12 machine (as root), idempotent:
#   make run    the main job on the small default config
#   make test   the test suite (pytest, real LIGGGHTS runs)
SHELL        := /bin/bash
ROOT         := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV         := $(ROOT)/.venv
PY           := $(VENV)/bin/python
PLUGIN       := $(ROOT)/build/libwalton_contact.so
NP           ?= 2
# Snakemake re-selects jobs once a timespan of --max-jobs-per-timespan (default 100/1s) even
# when every core is busy: re-evaluating the params of every ready job and stat-ing their
# inputs, about 30 % of a core for the atlas' 589 jobs, beside 2 MPI ranks that then wait for
# each other (docs/benchmarks.md). Locally a job can only start when another ends, which wakes
# the scheduler anyway: one re-evaluation a minute loses nothing.
SMK          := $(PY) -m snakemake --max-jobs-per-timespan 1000/1m
# pytest processes of make test / test-fast (pytest-xdist, --dist loadgroup: the tests that start
# LIGGGHTS run one after the other on one of them, the others at nice 19 beside them when
# run as root; tests/conftest.py HEAVY_GROUP, LIGHT_NICENESS)
TEST_WORKERS ?= 2
APT_PACKAGES := liggghts libliggghts-dev libopenmpi-dev openmpi-bin g++ make \
                python3 python3-venv python3-dev

.PHONY: setup apt venv plugin run report test test-fast test-tiers verify bench atlas parametric materials cohesive-choices cohesion slow-drag-plateau slow-drag-bed bench-dry-run bench-sweep-ranks progress clean

setup: apt venv plugin

# apt-get only when a package is missing; needs root then
apt:
	@if ! dpkg -s $(APT_PACKAGES) >/dev/null 2>&1; then \
	  if [ "$$(id -u)" != 0 ]; then echo "make apt: missing Debian packages ($(APT_PACKAGES)); run as root" >&2; exit 1; fi; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(APT_PACKAGES); \
	fi

# A venv is not relocatable (pyvenv.cfg and its scripts' shebangs name its
# path): one whose pip names another place (a copied or moved checkout), or
# that was not finished (no stamp), is made again here.
venv:
	@if [ -e $(VENV) ] && { [ ! -e $(VENV)/.installed ] || \
	    [ "$$(head -n1 $(VENV)/bin/pip 2>/dev/null)" != "#!$(PY)3" ]; }; then \
	  echo "make venv: $(VENV) was not made here (or not finished); making it again"; rm -rf $(VENV); fi
	@$(MAKE) -s --no-print-directory $(VENV)/.installed
$(VENV)/.installed: requirements.lock pyproject.toml
	@[ -x $(PY) ] || python3 -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r requirements.lock
	$(PY) -m pip install -q --disable-pip-version-check --no-deps -e $(ROOT)
	touch $@

plugin: apt
	$(MAKE) -s -C contact_models BUILD=$(ROOT)/build

# main job: the Cd(Fr, alpha_c) sweep of config/config.yaml (Snakemake, NP ranks per run)
CONFIG ?= config/config.yaml
run: setup
	$(SMK) --cores $(NP) --configfile $(CONFIG) --config ranks=$(NP) --rerun-incomplete
	@echo; echo "Cd table:  $$(pwd)/results/cd_table.csv"; echo "fits:      $$(pwd)/results/cd_fits.csv"; \
	 echo "plots:     $$(pwd)/results/plots/"; echo "report:    $$(pwd)/results/report.md (HTML: make report)"

# Snakemake's own HTML report of the sweep that `make run` made (same CONFIG):
# the Cd(Fr) curves and tables, each run's force history and side view, each
# with its caption (workflow/report/); another config's results folder: RESULTS=...
report: setup
	$(SMK) --cores 1 --configfile $(CONFIG) --report $(RESULTS)/report.html
	@echo; echo "HTML report: $$(pwd)/$(RESULTS)/report.html"

# the Cd(Fr, alpha_c) atlas (config/atlas.yaml -> data/): runs whose record is
# committed under data/atlas/runs/ are skipped; FORCE=1 reruns every run
atlas: setup
	$(SMK) atlas --cores $(NP) --rerun-incomplete --keep-going \
	  --config ranks=$(NP) $(if $(FORCE),atlas_force=true --forcerun sample scene_run)
	@echo; echo "atlas: $$(pwd)/data/cd_atlas.csv (fits, plots: data/; records: data/atlas/runs/)"

# the cohesive runs' open choices against the atlas' runs (config/cohesive_choices.yaml ->
# data/cohesive_choices.csv; records: data/cohesive_choices/runs/, commit them);
# a batch: make cohesive-choices SELECT='{"choices": ["tangential_k1"], "methods": ["cannon"]}'
cohesive-choices: setup
	$(SMK) $(if $(SELECT),cohesive_choices_batch,cohesive_choices) --cores $(NP) --rerun-incomplete --keep-going \
	  $(if $(SELECT)$(FORCE),--config $(if $(SELECT),'cohesive_choices_select=$(SELECT)') $(if $(FORCE),cohesive_choices_force=true)) \
	  $(if $(FORCE),--forcerun sample scene_run)
	@echo; echo "cohesive-choices: $$(pwd)/data/cohesive_choices.csv (summary: data/cohesive_choices/summary.md; records: data/cohesive_choices/runs/)"

# each run's state, and for a running one its simulated time against its end
# and the wall time left (a running sweep's results folder: RESULTS=...; the
# sweep's total: CONFIG=its config, else the folders made so far)
RESULTS ?= results
progress:
	@$(PY) workflow/scripts/progress.py $(RESULTS) $(if $(filter command line environment,$(origin CONFIG)),--config $(CONFIG))

# fault injection on tiny sweeps (minutes; not part of make test): kills at three
# moments, damaged files, a full disk (a tmpfs: root), two sweeps at once; each in
# its own folder under FAULTS_DIR, from a copy of the checkout; figures to FAULTS_REPORT
FAULTS_DIR    ?= /tmp/faults
FAULTS_REPORT ?= results/faults.md
faults: setup
	$(PY) workflow/scripts/faults.py --workdir $(FAULTS_DIR) --report $(FAULTS_REPORT) --np $(NP)

# the obstacle's parametric studies (config/parametric.yaml -> data/cd_obstacles.csv,
# data/obstacles/): runs whose record is committed under data/obstacles/runs/ are
# skipped; FORCE=1 reruns every run; a batch: make parametric SELECT='{"alpha_c": [0.0]}'
# (and/or "studies": [...], "Fr": [2.5, 7.2]: the ratios across Fr) computes only those runs' records
parametric: setup
	$(SMK) $(if $(SELECT),parametric_batch,parametric) --cores $(NP) --rerun-incomplete --keep-going \
	  $(if $(SELECT)$(FORCE),--config $(if $(SELECT),'parametric_select=$(SELECT)') $(if $(FORCE),parametric_force=true)) \
	  $(if $(FORCE),--forcerun sample scene_run)
	@echo; echo "parametric: $$(pwd)/data/cd_obstacles.csv (plots, summary: data/obstacles/; records: data/obstacles/runs/)"

# the material studies (config/materials.yaml -> data/cd_materials.csv, data/materials/):
# k_n, e_n, grain-obstacle friction, density and R_m one at a time around the cannon's
# reference set (168 runs, several hours on 2 cores: the stiffest k_n and the smallest
# grains cost 30 and 7 times a base run); runs whose record is committed under
# data/materials/runs/ are skipped; FORCE=1 reruns every run; a batch:
# make materials SELECT='{"studies": ["e_n"]}' (and/or "alpha_c": [...])
materials: setup
	$(SMK) $(if $(SELECT),materials_batch,materials) --cores $(NP) --rerun-incomplete --keep-going \
	  $(if $(SELECT)$(FORCE),--config $(if $(SELECT),'materials_select=$(SELECT)') $(if $(FORCE),materials_force=true)) \
	  $(if $(FORCE),--forcerun sample scene_run)
	@echo; echo "materials: $$(pwd)/data/cd_materials.csv (plots, summary: data/materials/; records: data/materials/runs/)"

# the slow drag's plateau on a 90 cm bed of the reference's depth (config/slow_drag_plateau.yaml:
# Fr 0.32 and 1.6, alpha_c 0, 0.5, 1; about 50 min on 2 cores): each finished run's force
# against travel recorded under data/slow_drag/plateau/runs/ (commit them), then the windows'
# trend tests and the plot (data/slow_drag/plateau.{md,csv,png}; decision 0032)
PLATEAU_RUNS := results/slow_drag_plateau/runs
slow-drag-plateau: setup
	$(SMK) --cores $(NP) --configfile config/slow_drag_plateau.yaml --config ranks=$(NP) \
	  --rerun-incomplete --keep-going
	@mkdir -p data/slow_drag/plateau/runs
	@for d in $(PLATEAU_RUNS)/*/; do [ -e "$$d/provenance.json" ] && \
	  $(PY) workflow/scripts/slow_drag_plateau.py record "$$d" "data/slow_drag/plateau/runs/$$(basename $$d).json"; done; true
	$(PY) workflow/scripts/slow_drag_plateau.py build data/slow_drag data/slow_drag/plateau/runs/*.json \
	  --window 0.06 0.15 --window 0.10 0.30 --window 0.20 0.27 --window 0.20 0.60 --window 0.30 0.60 --window 0.45 0.70 \
	  --chosen 0.20 0.27
	@echo; echo "slow-drag-plateau: $$(pwd)/data/slow_drag/plateau.md (plateau_windows.csv, plateau_profiles.csv, plateau.png)"

# the slow drag at bed depths h_o / h_e 0.75-2 (config/slow_drag_bed.yaml; the reference bed's
# runs are the atlas' records): data/slow_drag_bed.csv, data/slow_drag/bed.*; records under
# data/slow_drag/bed/runs/ (commit them); FORCE=1 reruns all
slow-drag-bed: setup
	$(SMK) slow_drag_bed --cores $(NP) --rerun-incomplete --keep-going --config ranks=$(NP) \
	  $(if $(FORCE),slow_drag_bed_force=true --forcerun sample scene_run)
	@echo; echo "slow-drag-bed: $$(pwd)/data/slow_drag_bed.csv (plot, summary: data/slow_drag/bed.*; records: data/slow_drag/bed/runs/)"

# the cohesion test: shear tests of the model material, c(alpha_c) (config/cohesion.yaml; about 1.5 h on 2 cores)
cohesion: setup
	$(SMK) cohesion --cores $(NP) --rerun-incomplete --keep-going --config ranks=$(NP) \
	  $(if $(FORCE),cohesion_force=true --forcerun sample scene_run)
	@echo; echo "cohesion: $$(pwd)/data/cohesion.csv (tests, plot, summary: data/cohesion/; records: data/cohesion/tests/)"

# after a sweep was killed (kill -9, power loss, OOM): Snakemake's lock stays behind and
# the next run is refused; this removes it. It removes every lock of this checkout:
# only when no other sweep runs here
unlock: setup
	$(SMK) --unlock --cores 1 --configfile $(CONFIG)

# contact-law verification table (binary collisions, 1 vs NP ranks)
verify: setup
	$(PY) workflow/scripts/verify_contact.py --np $(NP)

# pyflakes first: an unused import or name is a defect, found in seconds
test: setup
	$(PY) -m pyflakes $$(git ls-files '*.py' 2>/dev/null || find . -name '*.py' -not -path './.venv/*')
	$(PY) -m pytest tests -q --durations=25 -n $(TEST_WORKERS) --dist loadgroup

# the unit tier only (no LIGGGHTS, no Snakemake subprocess; tests/tiers.json): minutes
test-fast: setup
	GRANULAR_TIER=unit $(PY) -m pytest tests -q -m unit -n $(TEST_WORKERS) --dist loadgroup

# the whole suite, recording each test's tier into tests/tiers.json (commit it)
test-tiers: setup
	GRANULAR_RECORD_TIERS=1 $(PY) -m pytest tests -q

bench: setup
	$(PY) workflow/scripts/bench_all.py $(if $(QUICK),--quick)

# a small sweep with every run on all the cores, then two runs at once on one rank each
bench-sweep-ranks: setup
	$(PY) workflow/scripts/bench_sweep_ranks.py --cores $(NP)

# how long a dry run takes: the default config and a 1 000-run sweep, beside snakemake --version
bench-dry-run: setup
	$(PY) workflow/scripts/bench_dry_run.py

clean:
	rm -rf build results .snakemake
