# The two commands a newcomer needs:  `make demo`  and  `make test`.
# Both create .venv (Python 3.11) and install what is missing, once; `make test` lints the code (ruff)
# and the workflow (snakemake --lint) first.
VENV   ?= .venv
PYTHON ?= python3
CORES  ?= 2
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.wrivinder-installed
LEARNED_STAMP := $(VENV)/.wrivinder-learned-installed

.PHONY: install demo demo-quick test lint nightly clean-results

install: $(STAMP)

$(STAMP): requirements.txt pyproject.toml scripts/system_deps.sh
	bash scripts/system_deps.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

$(LEARNED_STAMP): $(STAMP) requirements-learned.txt
	$(BIN)/python -m pip install --quiet -r requirements-learned.txt
	touch $@

demo: $(STAMP)
	PATH=$(abspath $(BIN)):$$PATH snakemake --cores $(CORES) --profile profiles/local demo

demo-quick: $(STAMP)
	PATH=$(abspath $(BIN)):$$PATH snakemake --cores $(CORES) --profile profiles/local \
		--configfile config.yaml configs/demo-quick.yaml -- results/synth_tiny/metrics.json results/synth_tiny/overlay.png \
		results/synth_tiny/georeferenced.json

test: $(STAMP) $(LEARNED_STAMP)
	PATH=$(abspath $(BIN)):$$PATH ruff check .
	PATH=$(abspath $(BIN)):$$PATH snakemake --lint
	PATH=$(abspath $(BIN)):$$PATH python -m pytest -q

# Every scene with data (synthetic, validation, real) through the workflow; the table copied to
# benchmarks/results/ and appended to its history with the date and commit; the trend plot and
# the Snakemake report (results/report.html) that shows both.
nightly: $(STAMP)
	PATH=$(abspath $(BIN)):$$PATH python -m benchmarks.results_table --cores $(CORES) --target all_scenes
	PATH=$(abspath $(BIN)):$$PATH snakemake --cores $(CORES) results/trend.png
	PATH=$(abspath $(BIN)):$$PATH snakemake --report results/report.html all_scenes

lint: $(STAMP)
	PATH=$(abspath $(BIN)):$$PATH ruff check .
	PATH=$(abspath $(BIN)):$$PATH snakemake --lint

clean-results:
	rm -rf results .snakemake/metadata
