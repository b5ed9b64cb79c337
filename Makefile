# junctura: `make demo` runs the main job on a built-in example; `make test` runs every test.
# Both set themselves up: a .venv with the pinned packages of requirements-dev.txt, the
# abi3 manylinux2014 wheel built (maturin + zig) and installed into it.

SHELL := /bin/bash
PYTHON ?= python3.11
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
export PATH := $(CURDIR)/$(VENV)/bin:$(PATH)
STAMP := $(VENV)/.installed
WHEEL_DIR := target/wheels
WHEEL_STAMP := $(WHEEL_DIR)/.built
RUST_SOURCES := $(shell find src -name '*.rs') Cargo.toml Cargo.lock pyproject.toml $(wildcard python/junctura/*) scripts/blender_convert.py

.PHONY: all venv wheel demo test test-rust test-py stubtest bench bench-batch evaluate-sample evaluate evaluate-rig evaluate-invariance ray-seeds fit-cuts cross-validate fuzz lint clean
all: wheel

$(STAMP): requirements-dev.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -r requirements-dev.txt
	touch $@

venv: $(STAMP)

$(WHEEL_STAMP): $(STAMP) $(RUST_SOURCES)
	rm -f $(WHEEL_DIR)/junctura-*.whl
	maturin build --quiet --release --zig --compatibility manylinux2014 -o $(WHEEL_DIR)
	$(PIP) install --quiet --force-reinstall --no-deps $(WHEEL_DIR)/junctura-*.whl
	touch $@

wheel: $(WHEEL_STAMP)

test-rust:
	cargo test --release --all-targets
	cargo test --release --doc

test-py: $(WHEEL_STAMP)
	$(PY) -m pytest -q tests/py

# The type stub (python/junctura/_native.pyi) against the installed module, with mypy.
stubtest: $(WHEEL_STAMP)
	MYPY_CACHE_DIR=target/mypy-cache $(PY) -m mypy.stubtest junctura

test: test-rust test-py stubtest test-blender

# The Blender demo (mk/addon.mk): builds and installs the extension into a throw-away user
# folder, analyses a built-in articulated figure, saves demo/junctura_demo.blend and renders
# demo/junctura_demo.png.
demo: demo-blender

bench: $(WHEEL_STAMP)
	cargo bench --bench stages
	$(PY) scripts/bench.py

# The shape radius from a subset of the vertices (sample="sparse") against every vertex's
# own rays, on the PSB models, a subdivided teddy and the 1M shape; then the PSB table with
# sample="all" and "sparse" (docs/benchmarks.md).
evaluate-sample: $(WHEEL_STAMP)
	cargo build --release
	$(PY) scripts/sample_error.py --psb $(PSB)

# Meshes per minute of batch runs over the 80 PSB models: the CLI, local processes and a
# two-worker Dask LocalCluster (docs/benchmarks.md).
bench-batch: $(WHEEL_STAMP)
	cargo build --release
	$(PY) scripts/bench_batch.py --psb $(PSB)

evaluate:
	cargo build --release
	$(PY) scripts/eval_tables.py --out docs/evaluation.md

# Skeletons against artist rigs (needs ../shared/rigged): junctura's own, then the Rigify
# metarig fitted in Blender and generated (docs/rigging.md).
RIGS ?= ../shared/rigged
evaluate-rig: addon
	cargo build --release
	./target/release/junctura evaluate-rig --rigs $(RIGS)
	$(PY) scripts/rigify_fit_eval.py --rigs $(RIGS) --zip $(ADDON_ZIP)

# Remesh, rescale and perturbation invariance on a PSB folder (docs/invariance.md): every
# model against its copies subdivided once, decimated to half, scaled by 1e-3 and 1e3 and
# perturbed by 1e-6 of the diagonal.
evaluate-invariance:
	cargo build --release
	./target/release/junctura evaluate-invariance --psb $(PSB) --json target/invariance.json

# The default row for ray seeds 0-7: how much of each category's F1 is ray noise.
ray-seeds:
	cargo build --release
	$(PY) scripts/ray_seeds.py --out docs/ray-seeds.md

# Refit the junctura method's cut classifier (src/junction/cut_model.rs) on a PSB folder:
# dump every candidate cut with its features and its agreement with each human cut, then
# fit gradient-boosted trees (scikit-learn, in its own venv) and print the per-category
# check with each category held out. See docs/quality-log.md.
FIT_VENV ?= .venv-fit
PSB ?= ../shared/psb
fit-cuts:
	test -x $(FIT_VENV)/bin/python || $(PYTHON) -m venv $(FIT_VENV)
	$(FIT_VENV)/bin/pip install --quiet -r requirements-fit.txt
	cargo run --release --example cut_candidates -- $(PSB) target/cut_candidates.jsonl
	$(FIT_VENV)/bin/python scripts/fit_cut_model.py target/cut_candidates.jsonl --out src/junction/cut_model.rs

# The cut classifier cross-validated by model (docs/evaluation.md): the PSB models in CV_FOLDS
# folds (stratified by category, seed CV_SEED); each fold's models are run by `junctura
# evaluate --models ... --cut-model` with trees fitted, as fit-cuts fits them, on the other
# folds' candidates only; the merged loops are scored and printed beside the in-sample and
# human rows. Reuses target/cut_candidates.jsonl when it is there (delete it after a change
# to the candidates); the compiled classifier is not touched.
CV_FOLDS ?= 5
CV_SEED ?= 0
cross-validate:
	test -x $(FIT_VENV)/bin/python || $(PYTHON) -m venv $(FIT_VENV)
	$(FIT_VENV)/bin/pip install --quiet -r requirements-fit.txt
	cargo build --release
	test -f target/cut_candidates.jsonl || cargo run --release --example cut_candidates -- $(PSB) target/cut_candidates.jsonl
	$(FIT_VENV)/bin/python scripts/cross_validate.py target/cut_candidates.jsonl --psb $(PSB) --folds $(CV_FOLDS) --seed $(CV_SEED)

# The pipeline fuzzer (libFuzzer through cargo fuzz, on the stable toolchain) for a fixed
# time, FUZZ_SECONDS (default 600), in FUZZ_JOBS processes (default 2); prints the
# executions and the crashes (docs/fuzzing.md). Not part of `make test`: cargo test runs
# a short fixed-count version (tests/fuzz_pipeline.rs).
FUZZ_SECONDS ?= 600
FUZZ_JOBS ?= 2
fuzz:
	FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_JOBS=$(FUZZ_JOBS) bash scripts/fuzz.sh

lint:
	cargo fmt --all -- --check
	cargo clippy --all-targets -- -D warnings
	cargo clippy --lib --no-default-features --features python -- -D warnings

clean:
	cargo clean
	rm -rf $(VENV) dist addon/wheels demo

# Fragments for the Blender extension and other large parts.
-include mk/*.mk
