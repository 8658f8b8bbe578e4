site_name: acokit
site_description: Build, run and compare Ant Colony Optimization variants from plugins; PFACO for grid path planning.
docs_dir: docs
strict: true
# Pages as NAME.html, so the site works opened from disk (file://) as well as served.
use_directory_urls: false
hooks:
  - docs/hooks/figures.py
  - docs/hooks/measurements.py
  - docs/hooks/diagrams.py
# Broken links and anchors between pages are warnings, which strict turns into errors.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  font: false  # system fonts: the site makes no third-party requests
  features:
    - navigation.sections
    - content.code.copy
  palette:
    - scheme: default
      primary: deep orange

extra_css:
  - stylesheets/extra.css

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Solving maps: solving.md
      - Variants and their sources: variants.md
      - Experiments: experiments.md
      - Reading the tables: tables.md
      - Comparing variants: comparing.md
      - Tuning variants: tuning.md
      - Figures: figures.md
      - What acokit guarantees: guarantees.md
  - Extending acokit:
      - Writing a plugin: plugins.md
      - Architecture: architecture.md
      - Hook reference: hooks.md
  - API reference: api.md

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight:
      # a block's language as a class and each line a span: extra.css wraps text blocks
      # long lines with a hanging indent
      pygments_lang_class: true
      line_spans: __span
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src, plugins]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            separate_signature: true
            heading_level: 3
            members_order: source
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
