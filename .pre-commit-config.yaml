# pre-commit install: ruff (lint + format) and mypy on every commit, as CI runs them.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --fix
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types: [python]
      - id: mypy
        name: mypy (package, strict on the model modules)
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
