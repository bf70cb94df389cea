# One gate: the hook runs the same `make lint` as `make test` and CI (.ci/run).
# Install once with `.venv/bin/pre-commit install` (pre-commit is in the `test` extra).
repos:
  - repo: local
    hooks:
      - id: make-lint
        name: make lint (cargo fmt, clippy, cargo doc, ruff, mypy, stubtest, lint-imports)
        entry: make lint
        language: system
        pass_filenames: false
        always_run: true
