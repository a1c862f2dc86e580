# Documentation site: pip install -e ".[dev]" && mkdocs build --strict  (output in site/).
# The built site is browsable from site/index.html as files, without a server: page links
# end in .html (use_directory_urls: false), search runs offline (the offline plugin) and the
# maths is typeset by the MathJax copy in docs/javascripts/mathjax (no network).
site_name: ptc_ndof
site_description: PTC-RLC robust-learning control for any URDF robot arm (Pinocchio)
docs_dir: docs
strict: true
use_directory_urls: false
exclude_docs: |
  _hooks/
  javascripts/mathjax/README.md

theme:
  name: material
  font: false  # the system fonts: no request to a font service
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
      toggle: {icon: material/brightness-7, name: Dark mode}
    - scheme: slate
      primary: indigo
      toggle: {icon: material/brightness-4, name: Light mode}

hooks:
  - docs/_hooks/readme_sections.py
  - docs/_hooks/cli_reference.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
  - pymdownx.arithmatex:
      generic: true

extra:
  # the offline plugin's search shim, bundled (else it is loaded from a CDN)
  polyfills:
    - javascripts/iframe-worker/shim.js

extra_javascript:
  - javascripts/mathjax-config.js
  - javascripts/mathjax/tex-svg.js

plugins:
  - search
  - offline
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/_hooks/griffe_roles.py:SphinxRoles
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The paper case: paper-case.md
  - Your own robot: your-robot.md
  - Plants and engines: plants.md
  - Tuning: tuning.md
  - Sweeps and clusters: sweeps.md
  - Visualisation: visualisation.md
  - Performance: performance.md
  - Benchmark: benchmark.md
  - Reliability: reliability.md
  - Design: design.md
  - Algorithm (design document): algorithm.md
  - Examples: examples.md
  - Changelog: changelog.md
  - API reference:
      - Overview: api/index.md
      - Scenario, simulation, result: api/scenario.md
      - Robots: api/robots.md
      - Plants: api/plants.md
      - Controllers: api/controllers.md
      - Surface, reaching law, Actor, Critic: api/maths.md
      - References: api/references.md
      - Metrics, gains, certificate: api/analysis.md
      - Tuning and benchmark: api/tune.md
      - Sweeps and studies: api/sweeps.md
      - Figures and viewing: api/viz.md
      - Benchmarks: api/bench.md
      - Errors and validation: api/errors.md
      - Command line: api/cli.md
