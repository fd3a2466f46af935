# The documentation site: `make docs` builds it strictly into site/, `make docs-serve` previews it.
# To add a page: write docs/<topic>.md and add one line to `nav` below (a page left out of
# `nav` fails the strict build). Relative links only; the site is self-contained and offline.
site_name: baornn
site_description: Batch experiments with the BAORNN tracking and obstacle-avoidance controller
docs_dir: docs
site_dir: site
use_directory_urls: false  # site/*.html opens from the file system, no server needed
strict: true
hooks:
  - scripts/mkdocs_hooks.py

theme:
  name: material
  font: false  # the system's fonts: nothing fetched at build or view time
  features:
    - navigation.sections
    - navigation.top
    - search.highlight
    - content.code.copy
  palette:
    - scheme: default
      primary: indigo
      toggle: {icon: material/brightness-7, name: Dark mode}
    - scheme: slate
      primary: indigo
      toggle: {icon: material/brightness-4, name: Light mode}

plugins:
  - search   # built in: a local index, no external service
  - offline  # built in: the index as a script, so search works from site/ on the file system
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            heading_level: 3

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Using it:
      - Running, options, exit codes: options.md
      - Input files: inputs.md
      - Your own robot: own-robot.md
      - MoveIt SRDF, hands and grippers: srdf.md
      - Joint velocity and acceleration limits: limits.md
      - Tool orientation: orientation.md
      - Two arms: two-arms.md
      - Worlds beyond the paper: beyond.md
      - The run log and Foxglove: runlog.md
      - Reports: reports.md
      - Figures: figures.md
      - Sweeps and clusters: sweeps.md
      - Baselines and make compare: baselines.md
      - Writing a controller: controllers.md
      - Python API: api.md
      - ROS 2: ros2.md
  - Inside:
      - Engines and exactness: engines.md
      - Speed: speed.md
      - The cache: cache.md
      - Reproducing the paper: paper.md
      - The method: method.md
      - Code layout: layout.md
  - Changelog: changelog.md

extra:
  generator: false  # no "Made with" footer link
  # The offline plugin would load this Web Worker shim (search from the file system) from a
  # CDN; the same file (iframe-worker 1.0.4, MIT, from npm) ships in docs/assets instead.
  polyfills:
    - assets/iframe-worker/shim.js
