site_name: warpsonar
site_description: FDTD simulation of the active-sonar process on NVIDIA Warp
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: false
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 3
            merge_init_into_class: true
            show_if_no_docstring: false
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
nav:
  - Home: index.md
  - Physics: physics.md
  - Numerical methods: numerics.md
  - Absorbing edges: absorbing.md
  - Realistic media: media.md
  - Tiles: tiles.md
  - Accuracy and cost: accuracy.md
  - Scene format: scene.md
  - Output format: output.md
  - Command line: cli.md
  - Sidescan: sidescan.md
  - Signal processing: processing.md
  - Python API: api.md
  - API reference: reference.md
  - Exact solutions: exact.md
  - Validation: validation.md
  - Comparison with other models: comparison.md
  - Examples:
      - Reference solution: examples/reference_solution.md
      - Sonar array: examples/sonar_array.md
      - Sound channel: examples/sound_channel.md
      - Fractal seabed: examples/fractal_seabed.md
      - Sidescan image: examples/sidescan_image.md
      - Beamformed image: examples/beamformed_image.md
      - Tiled water column: examples/tiled_column.md
      - Fine patch around a target: examples/tiled_patch.md
  - Benchmarks: benchmarks.md
