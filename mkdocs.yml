site_name: geoflap
site_description: Geometric mechanics of swimming in a perfect fluid
docs_dir: docs
site_dir: site
strict: true

exclude_docs: |
  /_tooling/

hooks:
  - docs/_tooling/hooks.py

theme:
  name: readthedocs
  navigation_depth: 3

nav:
  - Home: index.md
  - The model: physics.md
  - User guide:
      - Command line: cli.md
      - Models and frames: models.md
      - Coordinates: coordinates.md
      - Continuous strokes: continuous-strokes.md
      - Parameter sweeps: sweeps.md
      - Explorer: explorer.md
  - Methods:
      - Optimal strokes (SCP): methods/scp.md
      - The optimiser: optimizer.md
      - Small-stroke limit: methods/small-strokes.md
      - The frontier: methods/frontier.md
      - Relaxation and certified bound: methods/relaxation.md
      - Fastest swimming (torque limits): time-optimal.md
  - Benchmarks: benchmarks.md
  - API reference:
      - Overview: api/index.md
      - api/geoflap.md
      - api/model.md
      - api/geometry.md
      - api/stroke.md
      - api/dynamics.md
      - api/admissible.md
      - api/optimize.md
      - api/analysis.md
      - api/relax.md
      - api/plot.md
      - api/jobs.md
      - api/coordinates.md
      - api/sweep.md
      - api/explore.md
      - api/cli.md
  - Changelog: changelog.md

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            extensions:
              - docs/_tooling/griffe_roles.py:RolesToLinks
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_if_no_docstring: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            heading_level: 2
            filters: ["!^_"]

validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
