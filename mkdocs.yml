# The API reference site: `make docs` builds it into site/ (strict: any warning fails the build).
site_name: anchor-recovery
site_description: Perceptual anchoring with recovery planning (Broxvall et al., AAAI 2005)
docs_dir: docs
site_dir: site
use_directory_urls: false  # the site works opened from disk (site/index.html)
strict: true
exclude_docs: |
  *.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
markdown_extensions:
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_pages.py
  - literate-nav:
      nav_file: SUMMARY.md
  - mkdocs-jupyter:
      include: ["notebooks/*.ipynb"]
      ignore: ["*.md"]  # the pages are Markdown, not jupytext notebooks: skip reading each
      execute: false
      include_source: false
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            filters: ["!^_"]  # no private names, nor the dunders that dataclasses write
            show_root_heading: false
            show_source: false
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            line_length: 100
            show_signature_annotations: true
            signature_crossrefs: true
            heading_level: 2
            allow_inspection: false
nav:
  - Home: index.md
  - Design notes:
      - anchoring.md
      - belief.md
      - planning.md
      - recovery.md
      - sensors.md
      - faults.md
      - benchmark.md
      - table1-notes.md
  - Notebooks: notebooks/
  - API reference: reference/
