# Table of contents (Jupyter Book 1.x)
format: jb-book
root: book/intro
parts:
  - caption: Foundations
    numbered: true
    chapters:
      - file: book/notation
      - file: notebooks/reference_flight
      - file: notebooks/one_axis
      - file: notebooks/error_model
      - file: notebooks/derivation
  - caption: Estimation and correction
    numbered: true
    chapters:
      - file: notebooks/injection_correction
      - file: notebooks/kalman_estimation
      - file: notebooks/dashboard
      - file: book/explorer
  - caption: Beyond the thesis
    numbered: true
    chapters:
      - file: notebooks/observability
      - file: notebooks/manoeuvre_observability
      - file: notebooks/montecarlo
      - file: notebooks/aiding
      - file: notebooks/error_state
      - file: notebooks/real_gnss
      - file: notebooks/own_flight
  - caption: The thesis, checked
    numbered: true
    chapters:
      - file: notebooks/errata
      - file: notebooks/thesis_figures
  - caption: Using the workbook
    numbered: true
    chapters:
      - file: book/how-to-run
      - file: book/course-map
      - file: book/sources
      - file: book/glossary
      - file: book/api
        sections:
          - file: book/api/base
          - file: book/api/model
          - file: book/api/estimation
          - file: book/api/experiments
          - file: book/api/errata
          - file: book/api/display
          - file: book/api/commands
          - file: book/api/regen
      - file: book/bibliography
