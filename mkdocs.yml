# The documentation site: `mkdocs build --strict` (CI builds it; warnings fail).
site_name: wbc
site_description: Real-time whole-body control for humanoid robots
docs_dir: docs
site_dir: target/site
strict: true
nav:
  - Home: index.md
  - Bring your own robot: own-robot.md
  - Configuration reference: configuration.md
  - Design notes: design.md
  - Speed, run by run: benchmarks.md
  - The stabilizer: stabilizer.md
  - Scenarios: scenarios.md
  - Plants: plants.md
  - Robustness sweeps: sweeps.md
  - Logs in Foxglove: foxglove.md
  - Python API: api.md
validation:
  links:
    anchors: warn
    unrecognized_links: warn
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          # The API is read from the sources and the compiled core's stub
          # (python/wbc/_wbc.pyi), so the docs build without compiling.
          paths: [python]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
