format: jb-book
root: intro
# Three parts: the scorecard at a glance (unnumbered), the numbered chapters, and the reference
# (unnumbered, last): the notation page and the library's API. Per-chapter numbers (Figure 3.2,
# Table 3.1, eq. (3.4)) come from `numbered: true` on the chapters part; the paper's numbers are
# written "the paper's Figure 7".
parts:
  - caption: At a glance
    chapters:
      - file: chapters/scorecard
  - caption: Chapters
    numbered: true
    chapters:
      - file: chapters/01_derivation
      - file: chapters/02_friction_models
      - file: chapters/03_smc_tuning
        sections:
          - file: chapters/03b_readings
      - file: chapters/04_v1_design
      - file: chapters/05_noise_robustness
      - file: chapters/06_boundary_layer
      - file: chapters/07_identification
      - file: chapters/08_adaptive_smc
      - file: chapters/09_real_friction
      - file: chapters/10_study
  - caption: Reference
    chapters:
      - file: notation
      - file: api
