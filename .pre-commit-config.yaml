# The same checks as .ci/run: ruff and mypy on each commit, the quick loop before each push
# (`pip install -e '.[dev]' && pre-commit install -t pre-commit -t pre-push`).
# Local hooks run the tools of the project's own venv (no hook repositories are fetched).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check (lint and import order)
        entry: ruff check
        language: system
        types: [python]
      - id: mypy
        name: mypy (the package)
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
      - id: quick-tests
        name: pytest -m "not slow" (the quick loop)
        entry: python -m pytest -q -m "not slow" -x
        language: system
        types: [python]
        pass_filenames: false
        stages: [pre-push]
