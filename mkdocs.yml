site_name: colavgym
site_description: Gymnasium environments for COLREGs collision avoidance of water-jet USVs, backed by Rust
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks.py
hooks:
  - docs/hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            merge_init_into_class: true
nav:
  - Home: index.md
  - Environments:
      - Formation-v0: envs/formation.md
      - SingleUSV-v0: envs/single_usv.md
      - "Two agents (PettingZoo)": multiagent.md
      - Observation fields: observation.md
      - Episode statistics: statistics.md
  - Recipes: recipes.md
  - Command line: cli.md
  - Design:
      - Design specification: design/spec.md
      - Errata of the thesis: design/errata.md
      - Architecture: design/architecture.md
      - The plant: design/plant.md
      - Guidance (NSB): design/guidance.md
      - The CAA policy: design/caa.md
      - The COLREGs referee: design/referee.md
      - The towed sweep cable: design/cable.md
      - Reactive traffic: design/traffic.md
      - "Chapter 7: the safety bound": design/chapter7.md
      - Decisions and measurements: design/decisions.md
  - Thesis reproduction: reproduction.md
  - "Learned vs analytic": results.md
  - Python API:
      - colavgym: api/index.md
      - colavgym.env: api/env.md
      - colavgym.vector: api/vector.md
      - colavgym.stats: api/stats.md
      - colavgym.policies: api/policies.md
      - colavgym.bench: api/bench.md
      - colavgym.sb3: api/sb3.md
      - colavgym.render: api/render.md
      - colavgym.multiagent: api/multiagent.md
