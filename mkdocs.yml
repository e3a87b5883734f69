site_name: monorail-exu
site_description: Vehicle dynamics of straddle-type monorails on Exudyn
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy

exclude_docs: |
  hooks.py

not_in_nav: |
  generated/gallery/mg_execution_times.md

hooks:
  - docs/hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

plugins:
  - search
  - gallery:
      examples_dirs: examples/gallery
      gallery_dirs: docs/generated/gallery
      filename_pattern: /plot_
      within_subsection_order: FileNameSortKey
      download_all_examples: false
      abort_on_example_error: true
      show_memory: false
      image_scrapers: [monorail_docs_figures, matplotlib]
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_source: false
            heading_level: 2
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - What a run writes: outputs.md
      - Case files: case-files.md
      - Parameter studies: studies.md
      - Importing a data logger's file: importing.md
      - The import map: import-map.md
      - The measured-data format: measurement-format.md
      - The diagnosis's output: diagnosis-output.md
      - Fleet monitoring: monitoring.md
      - "Python API: a tour": python-api.md
  - Examples: generated/gallery
  - Theory and verification:
      - Tyres and the vehicle model: theory/tyres.md
      - Air springs: theory/air-spring.md
      - Curves and varying speed: theory/curves.md
      - The flexible guideway: guideway.md
      - The diagnosis: theory/diagnosis.md
      - All checks: verification.md
      - References: references.md
  - API reference:
      - api/index.md
      - Running cases and studies: api/running.md
      - Cases and vehicles: api/cases.md
      - Model and solver: api/model.md
      - Analysis: api/analysis.md
      - Diagnosis: api/diagnosis.md
      - Importing and measured data: api/importing.md
      - Errors: api/errors.md
  - Architecture and contributing: architecture.md
