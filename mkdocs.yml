site_name: rnea
site_description: Robot inverse dynamics by the recursive Newton–Euler algorithm, for trajectory files and shell pipelines
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

nav:
  - Overview: index.md
  - User guide:
      - Robot descriptions: robots.md
      - Trajectory tables and output: tables.md
      - "Real logs: ROS bags, job files, motor sizing": logs.md
      - From a log to an identified robot: from-a-log.md
      - Errors and guarantees: guarantees.md
      - "M(q), c, g, loads, forward dynamics, simulation": dynamics.md
      - "Kinematics: frames, centre of mass, momentum": kinematics.md
      - "Contacts: wrenches from a floating-base log": contacts.md
      - URDF and MJCF import: importers.md
      - Debugging and teaching: debugging.md
      - Many files and Dask: batches.md
      - Performance: performance.md
  - Reference:
      - Command line: cli.md
      - Python API: api.md
  - Maintainers:
      - Internals: internals.md

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
  - mkdocs-click

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            # Arrays are documented by their shapes in the text, not by annotations.
            docstring_options:
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
