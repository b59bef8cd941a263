# The documentation site: `make docs` builds it into out/site (strict: a warning fails
# the build), `.venv/bin/mkdocs serve` serves it while you edit. The pages are docs/,
# the project's specification, as they are on GitHub; tests/test_site.py builds the
# site and tests/test_doc_coverage.py says which test runs each code block on it.
site_name: pathfollow
site_description: A physics-backed 2D simulator of NPC followers for games
docs_dir: docs
site_dir: out/site
strict: true

extra_css:
  - stylesheets/extra.css

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - attr_list
  - admonition
  - pymdownx.highlight
  - pymdownx.superfences
  # The pages are written for GitHub's Markdown: a list may follow a line of text with
  # no blank line between, and nested items are indented by two spaces.
  - mdx_breakless_lists
  - mdx_truly_sane_lists:
      nested_indent: 2

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            # The docstrings are prose with `code` in backticks, not Google, NumPy or
            # Sphinx sections: read them as plain Markdown.
            docstring_style: null
            show_root_heading: true
            show_root_full_path: false
            heading_level: 3
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            show_signature: true
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
            show_source: false
            # a dataclass field's value is its `field(...)` declaration, not a default
            show_attribute_values: false

# A link to a page or anchor that does not exist, or a page left out of the nav, is a
# warning, and so fails the strict build.
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Followers in your game: game.md
  - Tutorials:
      - Companions in a pygame-ce game: tutorials/pygame.md
      - A plain pymunk space, and Arcade: tutorials/pymunk.md
      - Doors that shut and open: tutorials/doors.md
  - Controllers:
      - Guide: controllers.md
      - "The paper's method": pf.md
  - Scenario format: format.md
  - CLI reference: cli.md
  - API reference: api.md
  - Physics: physics.md
  - Follow mode: follow.md
  - Environments: envs.md
  - Benchmarks:
      - Results: results.md
      - Comparators: comparators.md
  - Performance: performance.md
  - Reliability: reliability.md
  - Architecture: architecture.md
