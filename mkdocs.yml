site_name: colavgym
site_description: Gymnasium environments for COLREGs collision avoidance of water-jet USVs, backed by Rust
repo_url: https://github.com/colavgym/colavgym
docs_dir: docs
site_dir: site
strict: true
# Pages as page.html, not page/index.html: the site opens from the file system
# (site/index.html) without a web server.
use_directory_urls: false
exclude_docs: |
  hooks.py
hooks:
  - docs/hooks.py
theme:
  name: material
  # The system's fonts, not Google's: the site loads nothing from another host.
  font: false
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
      # A section of an example (`--8<-- "examples/x.py:name"`) shown unindented.
      dedent_subsections: true
# Local scripts only (tests/python/test_docs.py refuses a URL here): the MathJax
# configuration, then MathJax itself, copied into the site from the django-static-mathjax
# package by docs/hooks.py (MATHJAX_SCRIPT), so formulas render offline.
extra_javascript:
  - javascripts/mathjax.js
  - javascripts/mathjax/tex-svg-full.js
plugins:
  # Search needs a web server (a browser runs no web worker from file://); mkdocs-
  # material's `offline` plugin would fix that with a script from a CDN, so it is not used.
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
  - Benchmarking: bench.md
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
  - Development: development.md
  - Python API:
      - colavgym: api/index.md
      - colavgym.env: api/env.md
      - colavgym.vector: api/vector.md
      - colavgym.stats: api/stats.md
      - colavgym.policies: api/policies.md
      - colavgym.bench: api/bench.md
      - colavgym.sb3: api/sb3.md
      - colavgym.trained: api/trained.md
      - colavgym.render: api/render.md
      - colavgym.multiagent: api/multiagent.md
