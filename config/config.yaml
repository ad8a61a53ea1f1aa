# insectmodel configuration. Units: mm, mN, s, degrees unless a key says otherwise.
# Validated against workflow/schemas/config.schema.yaml on every run.
raw_data_dir: raw_data
results_dir: results
reports_dir: reports

validation:
  # relative tolerance on the sample interval before a trace counts as irregularly sampled
  sample_interval_rtol: 0.01
  # resource limits of the readers (issue 11; docs/raw-data-format.md "Damaged and hostile input").
  # Defaults: ~100x the largest shipped file (58401 rows, 1.8 MB decompressed); one reader < 0.5 GiB.
  limits:
    max_file_bytes: 67108864           # any one trace file as stored (64 MiB)
    max_decompressed_bytes: 134217728  # a .csv.gz trace after decompression (128 MiB)
    max_rows_per_trace: 2000000
    max_text_file_bytes: 4194304       # metadata.yaml, trials.csv, patterns/*.csv (4 MiB)
    yaml_max_depth: 16                 # nesting of metadata.yaml
    yaml_max_aliases: 32               # alias uses (*name) in metadata.yaml
    yaml_max_nodes: 10000              # nodes of metadata.yaml after alias expansion
    max_seconds_per_folder: 300        # remaining trials are rejected past this; the process is stopped at 1.5x + 30 s
  # bounds of the semantic checks; every message states the bound it applies
  plausibility:
    max_abs_force_mN: 1000.0           # larger: force in uN instead of mN (shipped animals: <= 287 mN)
    max_abs_length_mm: 5.0             # lever length re rest length; larger: um instead of mm (shipped: <= 0.47 mm)
    min_sample_rate_hz: 50.0           # lower: time in ms instead of s (shipped: 200 Hz - 10 kHz)
    max_sample_rate_hz: 1000000.0
    max_stim_frequency_hz: 1000.0      # thesis trains 40-200 Hz
    max_pulse_width_ms: 10.0           # thesis 0.5 ms
    stim_onset_tolerance_s: 0.002      # first stimulus pulse vs the sheet's settings (at least 2 samples)
    length_offset_tolerance_mm: 0.05   # lever length during a force_length train vs length_offset_mm

virtual_lab:
  # settings of the simulated preparation/lever/session (docs/virtual-lab.md)
  settings: config/virtual_lab.yaml
  # one seed per committed animal: parameter draws and sensor noise of raw_data/<animal>
  seeds: {A: 101, B: 102, C: 103, D: 104, E: 105, F: 106, G: 107, H: 108, I: 109, J: 110}
  # animal whose raw traces the review plots show (Figs 3.1, 3.2, 3.8, 3.10, 3.13)
  review_animal: H

report:
  # A regenerated value is highlighted when |regenerated - published| > abs + rel * |published|.
  # Each entry states why its bound is what it is; `default` applies to items not listed.
  tolerances:
    default: {rel: 0.05, abs: 0.0, why: "default bound"}
    table_2_1: {rel: 0.005, abs: 0.0, why: "read back from the compiled MuJoCo model: float rounding only"}
    table_2_4: {rel: 0.0, abs: 0.0, why: "state names must be equal"}
    table_2_5: {rel: 0.001, abs: 0.0, why: "prescribed controller input, read back from the controller"}
    table_2_7: {rel: 0.0, abs: 0.5, why: "prescribed thresholds in degrees, printed to 0.5 deg"}
    table_2_9: {rel: 0.0, abs: 0.5, why: "prescribed thresholds in degrees, printed to 0.5 deg"}
    table_2_11: {rel: 0.0, abs: 0.5, why: "prescribed thresholds in degrees, printed to 0.5 deg"}
    noise_tolerance: {rel: 0.5, abs: 0.0, why: "break-down noise level found on a coarse sweep grid"}
    r2_summary_chapter_3: {rel: 0.0, abs: 0.03, why: "R² of fits to virtual-lab data calibrated to the thesis's goodness of fit"}
    table_4_1: {rel: 0.15, abs: 0.0, why: "recovery bound of the worst animal (issue 4); k1, k2, v0, c_neg rest on 2-4 points"}
    spearman_chapter_4: {rel: 0.0, abs: 0.0, why: "the set of significant pairs must be equal"}
    table_5_1: {rel: 0.0, abs: 3.0, why: "NRMSD in percentage points; nothing is tuned to the thesis"}
    fig_5_6: {rel: 0.0, abs: 3.0, why: "NRMSD in percentage points; nothing is tuned to the thesis"}
    # issue 13: numbers printed in the text (bounds set from the wording, before the values were computed)
    activation_ttests_5_3_2_2: {rel: 1.0, abs: 0.0, why: "p values of 3-pair t-tests: within a factor 2 of the printed bound; muscle names exact"}
    errors_fig_5_5: {rel: 0.0, abs: 3.0, why: "NRMSD in percentage points, as Table 5.1; muscle name exact"}
    groups_fig_5_6: {rel: 0.0, abs: 3.0, why: "NRMSD in percentage points, as Fig 5.6"}
    configuration_improvement: {rel: 0.0, abs: 0.05, why: "'about 40 %' / 'almost 30 %': the rounding of the wording"}
    deltas_fig_5_10: {rel: 0.0, abs: 1.0, why: "'little less than 10' read as 9 +- 1, 'about 1-2 %' as at most 2 +- 1 (percentage points); condition exact"}
    power_law_fig_4_7: {rel: 0.0, abs: 0.0, why: "the sign of the exponent must be equal"}
stepping:
  # Chapter 2 stepping simulations (issue 6). Modelling choices the thesis does not print live in
  # src/insectmodel/data/stepping_model.yaml; `model:` overrides any of its keys.
  conditions: [middle_sideways, middle_forward, front_forward, hind_forward]
  duration_s: 30.0                   # simulated time of each run after settling
  timestep_s: 0.0005                 # see docs/stepping.md (halving it: stepping_summary.tsv)
  quarter_dt_check: false            # true: also run every condition at dt/4 (convergence beyond dt/2; 4x the cost)
  control_interval_s: 0.0005         # controller update period (whole multiple of timestep_s)
  record_interval_s: 0.005           # sampling of the run tables
  figure_window_s: [10.0, 15.0]      # time window of Figs 2.2-2.5
  # cycles starting before analysis_start_s (start-up transient after the controller starts) are not counted
  criteria: {min_cycles: 20, max_period_cv: 0.1, min_conformity: 1.0, max_half_dt_change: 0.02, analysis_start_s: 1.0}
  robustness:
    conditions: [middle_sideways, middle_forward, front_forward, hind_forward]
    duration_s: 12.0
    seeds: [11, 12, 13]              # add seeds / levels for the larger sweep (opt-in, slower)
    levels:
      angle: [0.0, 0.01, 0.02, 0.05, 0.1]
      activation: [0.0, 0.25, 0.5, 1.0]
    # thesis criterion (stable coordination; max_cycle_fraction catches the collapse into high-frequency
    # stepping of section 2.4.3.1); the strict criterion (every raw sequence normal) is reported beside it
    stable: {min_conformity: 0.8, max_period_cv: 0.1, min_cycle_fraction: 0.5, max_cycle_fraction: 1.5}
  video: {duration_s: 5.0, fps: 20, width: 320, height: 240, camera: leg}
  # working-point map (issue 14): every free model parameter x (1 + level), one at a time, then the two
  # most sensitive on a grid; ~100 runs of 6 s per condition (~2-3 CPU min in all). Full sweep (opt-in):
  # levels [-0.3, -0.2, -0.1, 0.1, 0.2, 0.3], map_levels of 7, duration_s 12.
  working_point:
    conditions: [middle_sideways, middle_forward, front_forward, hind_forward]
    duration_s: 6.0
    levels: [-0.3, 0.3]
    map_levels: [-0.3, -0.15, 0.0, 0.15, 0.3]
  model: {}

simulation:
  # chapter-5 muscle simulations (issue 5); the formulation and every choice: docs/simulation.md
  dt_s: 0.001                        # final simulations; halving it changes no NRMSD by 0.1 pp (tests)
  align_pulses: true                 # pulse edges on the grid: the activation is smooth inside every step
  # activation-independent passive damping (section 5.2.1.3): critical damping of the thesis's 0.2 mg
  # on the SE spring at ~100 mN (2 sqrt(m k_SE) = 0.044 mN s/mm); reduced for CE shortening
  passive_damping_mN_s_per_mm: 0.05
  shortening_damping_factor: 0.2
  window_pre_s: 0.05                 # comparison window: first pulse - pre ... last pulse + post
  window_post_s: 0.5
  compare_interval_s: 0.001          # NRMSD grid (recording interpolated), independent of dt_s
  activation_search:                 # per-trial grid search in log tau x log scaling (docs/simulation.md)
    tau_range_s: [0.003, 0.3]
    scaling_range: [0.3, 100.0]
    levels:
      - {points: 9, dt_s: 0.002, align_pulses: false}
      - {points: 5, half_width: 1.0, dt_s: 0.001, align_pulses: false}
    gauss_newton: {iterations: 3, dt_s: 0.001, align_pulses: false}

extraction:
  # Curve extraction from traces + trial sheet (issue 4, thesis section 3.2.4). The protocol entries
  # default to the thesis's protocol; change them for recordings made with another protocol.
  # passive read-out: 40 s after the slack-removing stimulation at the first (shortest) length, then
  # 60, 80, 100 s after the stretch to each following length (section 3.2.4)
  passive_readout_s: [40, 60, 80, 100]
  passive_readout_window_s: 1.0      # mean force over this window ending at the read-out time
  passive_hold_tolerance_mm: 0.005   # a hold = lever length constant within this
  # activation = stimulation frequency / 200 Hz (section 3.3.3). The thesis plots the twitch as the
  # left-most force-activation point (Fig 3.9) without its activation; assumed: one pulse per 1-s
  # protocol window = 1 Hz / 200 Hz.
  twitch_activation: 0.005
  peak_smoothing_s: 0.005            # moving average before an isometric peak is read
  baseline_window_s: 0.1             # passive force = mean force over this window before stimulation (Fig 3.10)
  quick_release:
    f1_window_s: 0.02                # L1 and the length noise: mean/sd over this window just before the release
    f1_instant_s: 0.001              # F1: mean force over this window just before the release (the SE force at the switch)
    slope_window_s: 0.025            # slow-phase slope window: "initial 25 ms" (section 3.2.4; Fig 3.13 says 20 ms)
    settle_search_s: 0.03            # lengthening releases: the rapid step and the oscillation end within this time
    settle_search_shortening_s: 0.02 # shortening releases: same, and before the first ripple of the 40 Hz tetanus (25 ms)
    settle_noise_factor: 4.0         # slow phase starts where the length stays within k x noise of its line
    min_slope_ratio: 3.0             # slope discontinuity: rapid-phase speed >= k x slow-phase speed
    steady_state_ratio: 0.2          # steady state within the window: late-half speed < k x early-half speed
    rapid_phase_s: 0.003             # the slow-phase line must meet the length reached within this time
    # timing reference for releases that reach steady state within the slope window (section 3.2.4)
    reference: {counter_force_rel: 0.25, frequency_hz: 80}
  fatigue_min_fraction: 0.8          # each repeated isometric force >= 80 % of its maximum (section 3.2.4)
  exclude_fatigued_trials: false     # true: trials below the criterion are left out of the fits
  default_rest_length_mm: null       # used when metadata rest_length_mm is null; null = the thesis's rest length (thesis_reference.yaml)

fits:
  # section 3.3 fits (issue 4)
  k3_source: analytic                # analytic (mean of eq 3.7, feeds Table 4.1) or linear (eq 3.9)
  bootstrap_replicates: 200
  bootstrap_seed: 20100401
  ci_level: 0.95
  c_neg_min: -20.0                   # lower bound of c_neg in the eq 3.33 fit (thesis range -1.26..-1.68)
  passive_fit: log_linear            # eq 3.1: log-linear (ln F on L, R2 of ln F; the thesis's, errata "Passive fit: log-linear") or force
  lengthening_reference: release_f1  # eq 3.33 counter-force relative to F1 before each release, or gompertz (F_A); errata "Eq 3.33 revisited"
  # issue 13: which per-animal table chapters 4 and 5 read: thesis (parameters.tsv, the thesis's procedure) or
  # corrected (parameters_corrected.tsv: session fatigue, recoil-free k3, intervals with the corrections'
  # uncertainty; insectmodel.fitting.corrected, docs/errata.md "Corrected estimators")
  estimator: thesis
  corrected:
    fatigue: true                    # active forces divided by 1 - phi x (x: share of the session's pulses so far)
    recoil: true                     # k3 from the recoil oscillation instead of the step L1 - L2
    passive_drift: false             # true: passive points from the force-length trials' pre-stimulus forces (biased, errata)
    force_bandwidth_hz: 800          # first-order force transducer bandwidth (instrument property; null = none)
    force_bandwidth_rel_sd: 0.05     # its relative uncertainty (enters the intervals)
    ce_degree: 4                     # polynomial degree of the CE length in the recoil window
    errors_in_variables: true        # recoil k3: remove the attenuation by the sqrt F regressor's sensor noise (Fuller 1987)

population:
  # chapter 4 pooled results (issue 4)
  example_animal: A                  # the muscle shown in Figs 3.4-3.16
  # virtual-lab ground truth, read only by the recovery-table rule
  ground_truth_dir: src/insectmodel/virtual_lab/ground_truth


hill_stepping:
  # issue 15: the fitted extensor (chapters 3-5) drives the chapter-2 middle leg (docs/hill-stepping.md)
  conditions: [middle_sideways, middle_forward]
  configurations: [muscle_specific, fmax_averaged, fmax_specific, all_averaged]
  duration_s: 30.0                   # individual models (muscle_specific), also run at dt/2
  configuration_duration_s: 12.0     # the other configurations (opt-in: 30)
  half_dt_configurations: [muscle_specific]
  trajectory_configuration: muscle_specific
  activation_paradigm: IT_phys       # chapter-5 activation dynamics of the isotonic paradigm (the muscle moves)
  geometry: {moment_arm_mm: 0.4, reference_angle_deg: 90.0}  # rest length at 90 deg FT (section 3.2.2)
  rate_cap_hz: null                  # null = 200 Hz, full activation (section 3.3.3)
  max_level: 4.0                     # level grid of the level -> rate table (Table 2.5 units)
  report_levels: [0.1, 0.95]         # middle-leg extensor levels of Table 2.5 (flexion, extension) shown as rates
  robustness:                        # section 2.4.3.1 sweep of the individual models vs the linear muscle
    conditions: [middle_sideways]
    duration_s: 12.0
    seeds: [11]                      # opt-in: more seeds / levels
    levels:
      angle: [0.0, 0.01, 0.02, 0.05]
      activation: [0.0, 0.5, 1.0, 2.0]
  figure_animal: A                   # Fig 2.2-style kinematics and the video (first valid animal if absent)
  figure_window_s: [10.0, 13.0]
  video: {duration_s: 3.0}

population_study:
  # opt-in target `snakemake population_study` (issue 17; docs/population-study.md): NOT in the default run.
  # Synthetic populations from a population model of the fitted animals A-J (log-normal marginals, Gaussian
  # copula of their rank correlations), each animal recorded by the virtual lab and analysed by chapters 3-5.
  scale: default                     # default (this machine, minutes) | full (the cluster: profiles/slurm sets it)
  seed: 17017                        # base seed: replicate r draws with SeedSequence(seed, spawn_key=(r,))
  # copula pairs: `significant` = the pairs the chapter-4 Spearman test finds on the fitted animals (every
  # other pair independent), `all` = all 45 rank correlations
  pairs: significant
  true_min_abs_rho: 0.5              # a pair is "true" when its generating rank correlation |rho| >= this
  null_max_abs_rho: 0.05             # ... "null" when |rho| <= this (a finding is a false positive)
  virtual_lab_settings: config/virtual_lab.yaml   # the thesis's whole session (section 3.2.4), as for A-J
  bootstrap_replicates: 0            # the study scores point estimates; no bootstrap intervals needed
  scales:
    # ~30 CPU-s per synthetic animal (benchmarks/population_study_cost.py; docs/population-study.md);
    # nested design: each replicate draws max(sizes) animals, size N uses the first N
    default: {sizes: [10, 20], replicates: 2, note: "default scale: 2 replicates, a smoke-size power estimate"}
    full: {sizes: [10, 20, 40, 80], replicates: 100, note: "full scale"}
