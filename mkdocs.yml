# The documentation site: `pip install -e ".[docs]" && mkdocs build --strict` (CI runs it).
# The references are generated from the schemas and the parser while the site builds, and
# the gallery's examples run then: a stale page or a broken example fails the build.
site_name: towopt
site_description: Dynamics, design and optimal control of underwater cable-towed-body systems
repo_url: https://github.com/towopt/towopt
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  *.py
hooks:
  - docs/hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - pymdownx.details
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
plugins:
  - search
  - markdown-exec
  - mkdocstrings:
      handlers:
        python:
          options:
            show_source: false
            show_root_heading: true
            heading_level: 3
            docstring_style: google
            docstring_section_style: list
            merge_init_into_class: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The model: model.md
  - Gallery:
      - gallery/index.md
      - Steady tow and a design chart: gallery/steady-design.md
      - A U-turn in time: gallery/uturn.md
      - A design envelope: gallery/sweep-envelope.md
      - The fastest U-turn: gallery/optimal-uturn.md
      - Feedback control: gallery/feedback-control.md
      - Generated C: gallery/generated-c.md
      - Currents, waves and the winch: gallery/sea-and-operations.md
  - Reference:
      - Scenario files: reference/scenario.md
      - Sweep files: reference/sweep.md
      - Problem files: reference/problem.md
      - Data files and results: reference/formats.md
      - Command line: reference/cli.md
      - Python API: reference/api.md
