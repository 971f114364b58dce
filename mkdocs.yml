site_name: aerojax
site_description: Differentiable nonlinear aeroelastic solver for high-aspect-ratio wings, on JAX
docs_dir: docs
site_dir: site
exclude_docs: |
  /_hooks/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      primary: indigo
      toggle:
        icon: material/brightness-4
        name: Light mode

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

hooks:
  - docs/_hooks/pages.py

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

extra_css:
  - stylesheets/extra.css

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: false
      ignore_h1_titles: true
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/_hooks/sphinx_roles.py:SphinxRoles
            docstring_style: google
            docstring_options:
              warn_missing_types: false
              warn_unknown_params: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            show_source: false
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]

nav:
  - Home: index.md
  - How do I …: how-do-i.md
  - Tutorials:
      - tutorials/index.md
      - 01 Linear stability: notebooks/01_linear_stability.ipynb
      - 02 Parameter study: notebooks/02_parameter_study.ipynb
      - 03 Gradient tuning: notebooks/03_gradient_tuning.ipynb
      - 04 Limit cycles: notebooks/04_limit_cycles.ipynb
      - 05 Unsteady aerodynamics, validation: notebooks/05_unsteady_and_validation.ipynb
      - 06 Periodic orbits: notebooks/06_periodic_orbits.ipynb
      - 07 Real wings: notebooks/07_real_wings.ipynb
      - 08 The deformed wing: notebooks/08_deformed_flutter.ipynb
  - Guide:
      - guide/conventions.md
      - guide/python.md
      - guide/command-line.md
      - guide/paper.md
      - guide/limit-cycles.md
      - guide/periodic-orbits.md
      - guide/deformed-wing.md
      - guide/unsteady.md
      - guide/real-wings.md
      - guide/sweeps.md
      - guide/performance.md
      - guide/limitations.md
      - guide/development.md
  - Validation: validation.md
  - Theory manual: theory.md
  - Architecture: architecture.md
  - Command line: cli.md
  - API reference:
      - api/index.md
      - api/core.md
      - api/models.md
      - api/aerodynamics.md
      - api/static.md
      - api/linear.md
      - api/nonlinear.md
      - api/studies.md
      - api/plots.md
