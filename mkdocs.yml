# The documentation site: pages in docs/, built by `mkdocs build --strict` (tests/test_docs.py), served by
# `mkdocs serve`; the `docs` extra installs mkdocs and mkdocs-material. Pages may include parts of README.md and the
# folder READMEs with pymdownx.snippets (`--8<-- "README.md:section"`, paths from the project root).
site_name: trawlgym
site_description: A Gymnasium environment and baselines for a stern trawler keeping its trawl track in Beaufort 6-9
docs_dir: docs
site_dir: site
theme:
  name: material
  features:
    - navigation.sections
    - toc.follow
    - content.code.copy
nav:
  - Home: index.md
  - The benchmark: benchmark.md
  - Controllers: controllers.md
  - Training: training.md
  - Generalisation: generalisation.md
  - Reproducibility: reproducibility.md
  - The environment:
      - Environment: environment.md
      - Environment reference: envs.md
      - Shipped policies: policies.md
  - The model:
      - Validation: validation.md
      - The model: model.md
      - Command lines: commands.md
  - Performance: performance.md
  - Tests: testing.md
  - Architecture: ARCHITECTURE.md
markdown_extensions:
  - tables
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
validation:
  nav:
    omitted_files: info
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: info
    unrecognized_links: warn
