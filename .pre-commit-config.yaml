# The same checks as `make lint`, run on each commit (pre-commit install).
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format --check
        language: system
        types: [python]
      - id: mypy
        name: mypy (strict, semnet_cli)
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
