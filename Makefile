# One quality gate, the same locally and in CI (.ci/run calls `make test`).
#   make test    set up .venv, build the Rust extension, lint, cargo test, pytest
#   make report  set up, then run the main job on the paper's design (writes out/report)
#   make bench   criterion benches and the Python benchmark (figures in benches/results.md)
#   make fuzz    the reliability campaign (minutes, bounded by FUZZ_TIMEOUT per part; not in test)
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(abspath $(VENV))/bin:$(PATH)
CARGO_TEST_FLAGS ?= --release --workspace

.PHONY: all setup browser dev lint test test-rust test-python report bench fuzz clean

all: test

# The virtualenv with the build tool and every Python dependency (re-made when pyproject changes).
$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "maturin>=1.5,<2"
	$(PY) -m pip install --quiet -e ".[test]"
	touch $@

setup: $(VENV)/.installed

# Headless Chromium for the report's HTML test (tests/test_report.py); CI runs as root on Debian.
browser:
	command -v chromium >/dev/null || (apt-get update && apt-get install -y chromium)

# Rebuild the extension in place (a no-op build when the Rust code is unchanged).
dev: setup
	$(VENV)/bin/maturin develop --release --quiet

# rustdoc with warnings as errors. TEMPORARY: two link lints allowed until the Rust part of issue 9
# escapes the matrix brackets of its doc comments ([G_u^A], [S], ... read as links; 18 sites) and
# stops linking private items from public docs; then this is just "-D warnings".
RUSTDOCFLAGS_LINT ?= -D warnings -A rustdoc::broken-intra-doc-links -A rustdoc::private-intra-doc-links
PY_SOURCES := python tests benches examples fuzz

# stubtest imports the compiled module, so lint builds it first (dev).
lint: dev
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	# One crate per call: the ffi crate's lib is also named `parahaptic` (the same output path).
	# Not parahaptic-py: rustdoc 1.95 ICEs on it ("no resolution for ToPyArray::to_pyarray
	# MacroNS" in collect_intra_doc_links, the class of rust-lang/rust#114290), and it is a
	# cdylib with no Rust API to document.
	RUSTDOCFLAGS="$(RUSTDOCFLAGS_LINT)" cargo doc --no-deps -p parahaptic
	RUSTDOCFLAGS="$(RUSTDOCFLAGS_LINT)" cargo doc --no-deps -p parahaptic-ffi
	$(VENV)/bin/ruff check $(PY_SOURCES)
	$(VENV)/bin/ruff format --check $(PY_SOURCES)
	$(VENV)/bin/mypy
	$(PY) -m mypy.stubtest parahaptic._core --allowlist stubtest-allowlist.txt
	$(VENV)/bin/lint-imports

test-rust:
	cargo test $(CARGO_TEST_FLAGS)

test-python: dev browser
	$(PY) -m pytest -q

test: lint test-rust test-python

report: dev
	$(VENV)/bin/parahaptic report --out out/report

# Criterion, then the Python bench (every batch call on the same 200 000 poses, the NumPy
# baseline, the dexterous workspace); both sets of figures go to benches/results.md.
bench: dev
	cargo bench -p parahaptic
	$(PY) benches/bench_python.py --criterion target/criterion --out benches/results.md

# The fuzz campaign of issue 11: the servo (FUZZ_SERVO_STEPS steps with and without θ5, noise,
# faults, bursts), proptest over the C ABI (FUZZ_CASES cases per fuzzer), hypothesis over the
# Python API and the CLI (FUZZ_EXAMPLES per part), kill -9 / resume, spoiled checkpoints and a
# Dask worker lost mid-run. Every part prints "FUZZ ..." figures and fails on a crash or a silent
# wrong answer; each is bounded by FUZZ_TIMEOUT seconds.
FUZZ_SERVO_STEPS ?= 1000000
FUZZ_CASES ?= 20000
FUZZ_EXAMPLES ?= 3000
FUZZ_TIMEOUT ?= 900
fuzz: dev
	FUZZ_SERVO_STEPS=$(FUZZ_SERVO_STEPS) timeout $(FUZZ_TIMEOUT) cargo test --release -p parahaptic --test fuzz_servo -- --ignored --nocapture
	FUZZ_CASES=$(FUZZ_CASES) timeout $(FUZZ_TIMEOUT) cargo test --release -p parahaptic-ffi fuzz_ -- --nocapture
	timeout $(FUZZ_TIMEOUT) $(PY) fuzz/fuzz_python.py --examples $(FUZZ_EXAMPLES)
	timeout $(FUZZ_TIMEOUT) $(PY) fuzz/fuzz_resume.py

clean:
	rm -rf $(VENV) target out
