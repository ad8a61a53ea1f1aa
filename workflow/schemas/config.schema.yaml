$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  insectmodel workflow configuration (config/README.md documents every setting). Strict: every object
  sets additionalProperties false, so a misspelt key is an error naming it; the only open mappings are
  virtual_lab.seeds (animal -> seed), report.tolerances (registry item -> bound; keys checked in
  workflow/rules/report_helpers.smk) and stepping.model (keys checked in workflow/rules/stepping.smk).
type: object
additionalProperties: false
properties:
  raw_data_dir:
    type: string
    description: folder holding one sub-folder per animal
  results_dir:
    type: string
  reports_dir:
    type: string
  validation:
    type: object
    additionalProperties: false
    properties:
      sample_interval_rtol:
        type: number
        exclusiveMinimum: 0
      limits:
        type: object
        description: resource limits of the readers (insectmodel.rawdata.Limits)
        properties:
          max_file_bytes: {type: integer, minimum: 1}
          max_decompressed_bytes: {type: integer, minimum: 1}
          max_rows_per_trace: {type: integer, minimum: 2}
          max_text_file_bytes: {type: integer, minimum: 1}
          yaml_max_depth: {type: integer, minimum: 2}
          yaml_max_aliases: {type: integer, minimum: 0}
          yaml_max_nodes: {type: integer, minimum: 10}
          max_seconds_per_folder: {type: number, exclusiveMinimum: 0}
        additionalProperties: false
      plausibility:
        type: object
        description: bounds of the semantic checks (insectmodel.validation.Plausibility)
        properties:
          max_abs_force_mN: {type: number, exclusiveMinimum: 0}
          max_abs_length_mm: {type: number, exclusiveMinimum: 0}
          min_sample_rate_hz: {type: number, minimum: 0}
          max_sample_rate_hz: {type: number, exclusiveMinimum: 0}
          max_stim_frequency_hz: {type: number, exclusiveMinimum: 0}
          max_pulse_width_ms: {type: number, exclusiveMinimum: 0}
          stim_onset_tolerance_s: {type: number, minimum: 0}
          length_offset_tolerance_mm: {type: number, minimum: 0}
        additionalProperties: false
    required: [sample_interval_rtol]
  virtual_lab:
    type: object
    additionalProperties: false
    description: virtual lab (synthetic raw recordings, issue 3)
    properties:
      settings:
        type: string
      seeds:
        type: object
        additionalProperties:
          type: integer
          minimum: 0
      review_animal:
        type: string
    required: [settings, seeds, review_animal]
  report:
    type: object
    additionalProperties: false
    description: HTML report settings (insectmodel.report)
    properties:
      wait_for_stages:
        description: registry stages whose outputs the pages wait for ("all", or a list such as [report])
        oneOf:
          - {type: string, enum: [all]}
          - {type: array, items: {type: string}}
      tolerances:
        type: object
        description: per registry item, the bound beyond which a regenerated value is highlighted
        additionalProperties:
          type: object
          properties:
            rel: {type: number, minimum: 0}
            abs: {type: number, minimum: 0}
            why: {type: string}
          additionalProperties: false
  stepping:
    type: object
    additionalProperties: false
    description: Chapter 2 stepping simulations (issue 6)
    properties:
      conditions:
        type: array
        minItems: 1
        items: {enum: [middle_sideways, middle_forward, front_forward, hind_forward]}
      duration_s: {type: number, exclusiveMinimum: 0}
      timestep_s: {type: number, exclusiveMinimum: 0, maximum: 0.005}
      quarter_dt_check:
        type: boolean
        default: false
        description: also run every condition at dt/4 (a convergence check beyond the dt/2 criterion; opt-in, 4x the cost)
      record_interval_s: {type: number, exclusiveMinimum: 0}
      control_interval_s: {type: number, exclusiveMinimum: 0}
      figure_window_s: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2}
      criteria:
        type: object
        additionalProperties: false
        properties:
          min_cycles: {type: integer, minimum: 1}
          max_period_cv: {type: number, exclusiveMinimum: 0}
          min_conformity: {type: number, minimum: 0, maximum: 1}
          max_half_dt_change: {type: number, exclusiveMinimum: 0}
          analysis_start_s: {type: number, minimum: 0}
        required: [min_cycles, max_period_cv, min_conformity, max_half_dt_change, analysis_start_s]
      robustness:
        type: object
        additionalProperties: false
        properties:
          conditions:
            type: array
            minItems: 1
            items: {enum: [middle_sideways, middle_forward, front_forward, hind_forward]}
          duration_s: {type: number, exclusiveMinimum: 0}
          seeds: {type: array, minItems: 1, items: {type: integer, minimum: 0}}
          levels:
            type: object
            properties:
              angle: {type: array, items: {type: number, minimum: 0}}
              activation: {type: array, items: {type: number, minimum: 0}}
            additionalProperties: false
          stable:
            type: object
            additionalProperties: false
            properties:
              min_conformity: {type: number, minimum: 0, maximum: 1}
              max_period_cv: {type: number, exclusiveMinimum: 0}
              min_cycle_fraction: {type: number, minimum: 0}
              max_cycle_fraction: {type: number, minimum: 0}
            required: [min_conformity, max_period_cv, min_cycle_fraction]
        required: [conditions, duration_s, seeds, levels, stable]
      video:
        type: object
        additionalProperties: false
        properties:
          duration_s: {type: number, exclusiveMinimum: 0}
          fps: {type: integer, minimum: 1}
          width: {type: integer, minimum: 16}
          height: {type: integer, minimum: 16}
          camera: {type: string}
        required: [duration_s, fps, width, height, camera]
      working_point:
        type: object
        properties:
          conditions:
            type: array
            minItems: 1
            items: {enum: [middle_sideways, middle_forward, front_forward, hind_forward]}
          duration_s: {type: number, exclusiveMinimum: 0}
          levels: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: -1}}
          map_levels: {type: array, minItems: 2, items: {type: number, exclusiveMinimum: -1}}
        required: [conditions, duration_s, levels, map_levels]
        additionalProperties: false
      model:
        type: object
        description: >-
          overrides of src/insectmodel/data/stepping_model.yaml; its keys are checked at parse time
          (workflow/rules/stepping.smk), an unknown one is an error naming it
    required: [conditions, duration_s, timestep_s, control_interval_s, record_interval_s, figure_window_s, criteria, robustness, video, model]
  simulation:
    type: object
    additionalProperties: false
    description: chapter-5 muscle simulations (docs/simulation.md)
    properties:
      dt_s: {type: number, exclusiveMinimum: 0, description: "integration step of the final simulations (s)"}
      align_pulses: {type: boolean, description: "put every pulse edge on the integration grid"}
      passive_damping_mN_s_per_mm: {type: number, exclusiveMinimum: 0}
      shortening_damping_factor: {type: number, exclusiveMinimum: 0, maximum: 1}
      window_pre_s: {type: number, minimum: 0}
      window_post_s: {type: number, exclusiveMinimum: 0}
      compare_interval_s: {type: number, exclusiveMinimum: 0}
      activation_search:
        type: object
        additionalProperties: false
        properties:
          tau_range_s: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
          scaling_range: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
          levels:
            type: array
            minItems: 1
            items:
              type: object
              additionalProperties: false
              properties:
                points: {type: integer, minimum: 3}
                half_width: {type: number, exclusiveMinimum: 0}
                dt_s: {type: number, exclusiveMinimum: 0}
                align_pulses: {type: boolean}
              required: [points, dt_s, align_pulses]
          gauss_newton:
            type: object
            additionalProperties: false
            properties:
              iterations: {type: integer, minimum: 0}
              dt_s: {type: number, exclusiveMinimum: 0}
              align_pulses: {type: boolean}
            required: [iterations, dt_s, align_pulses]
        required: [tau_range_s, scaling_range, levels]
    required: [dt_s, align_pulses, passive_damping_mN_s_per_mm, shortening_damping_factor, window_pre_s,
               window_post_s, compare_interval_s, activation_search]
  extraction:
    type: object
    additionalProperties: false
    description: curve extraction from traces (issue 4, section 3.2.4)
    properties:
      passive_readout_s: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      passive_readout_window_s: {type: number, exclusiveMinimum: 0}
      passive_hold_tolerance_mm: {type: number, exclusiveMinimum: 0}
      twitch_activation: {type: number, minimum: 0}
      peak_smoothing_s: {type: number, minimum: 0}
      baseline_window_s: {type: number, exclusiveMinimum: 0}
      quick_release:
        type: object
        additionalProperties: false
        properties:
          f1_window_s: {type: number, exclusiveMinimum: 0}
          f1_instant_s: {type: number, minimum: 0}
          slope_window_s: {type: number, exclusiveMinimum: 0}
          settle_search_s: {type: number, exclusiveMinimum: 0}
          settle_search_shortening_s: {type: number, exclusiveMinimum: 0}
          settle_noise_factor: {type: number, exclusiveMinimum: 0}
          min_slope_ratio: {type: number, exclusiveMinimum: 0}
          steady_state_ratio: {type: number, exclusiveMinimum: 0}
          rapid_phase_s: {type: number, exclusiveMinimum: 0}
          reference:
            type: object
            additionalProperties: false
            properties:
              counter_force_rel: {type: number}
              frequency_hz: {type: number}
            required: [counter_force_rel, frequency_hz]
        required: [f1_window_s, slope_window_s, settle_search_s, settle_noise_factor, min_slope_ratio,
                   steady_state_ratio, rapid_phase_s, reference]
      fatigue_min_fraction: {type: number, minimum: 0, maximum: 1}
      exclude_fatigued_trials: {type: boolean}
      default_rest_length_mm: {type: [number, "null"], exclusiveMinimum: 0}
    required: [passive_readout_s, passive_readout_window_s, passive_hold_tolerance_mm, twitch_activation,
               peak_smoothing_s, baseline_window_s, quick_release, fatigue_min_fraction, exclude_fatigued_trials,
               default_rest_length_mm]
  fits:
    type: object
    additionalProperties: false
    description: per-animal Hill-type fits (issue 4, section 3.3)
    properties:
      k3_source: {type: string, enum: [analytic, linear]}
      bootstrap_replicates: {type: integer, minimum: 0}
      bootstrap_seed: {type: integer, minimum: 0}
      ci_level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      c_neg_min: {type: number, exclusiveMaximum: -1}
      lengthening_reference: {type: string, enum: [release_f1, gompertz]}
      passive_fit: {type: string, enum: [log_linear, force]}
      estimator: {type: string, enum: [thesis, corrected]}
      corrected:
        type: object
        additionalProperties: false
        properties:
          fatigue: {type: boolean}
          recoil: {type: boolean}
          passive_drift: {type: boolean}
          force_bandwidth_hz: {type: [number, "null"], exclusiveMinimum: 0}
          force_bandwidth_rel_sd: {type: number, minimum: 0}
          ce_degree: {type: integer, minimum: 1, maximum: 6}
          errors_in_variables: {type: boolean}
    required: [k3_source, bootstrap_replicates, bootstrap_seed, ci_level]
  population:
    type: object
    additionalProperties: false
    description: chapter 4 pooled results (issue 4)
    properties:
      example_animal: {type: string}
      ground_truth_dir: {type: string}
    required: [example_animal, ground_truth_dir]
  hill_stepping:
    type: object
    description: muscle-driven stepping, the fitted extensor in the chapter-2 leg (issue 15)
    properties:
      conditions: {type: array, items: {type: string, enum: [middle_sideways, middle_forward]}, minItems: 1}
      configurations:
        type: array
        items: {type: string, enum: [muscle_specific, fmax_averaged, fmax_specific, all_averaged]}
      duration_s: {type: number, exclusiveMinimum: 0}
      configuration_duration_s: {type: number, exclusiveMinimum: 0}
      activation_paradigm: {type: string, enum: [IT_phys, IM_all]}
      rate_cap_hz: {type: [number, "null"], exclusiveMinimum: 0}
      max_level: {type: number, exclusiveMinimum: 0}
      half_dt_configurations:
        type: array
        items: {type: string, enum: [muscle_specific, fmax_averaged, fmax_specific, all_averaged]}
      trajectory_configuration: {type: string, enum: [muscle_specific, fmax_averaged, fmax_specific, all_averaged]}
      geometry:
        type: object
        properties:
          moment_arm_mm: {type: number, exclusiveMinimum: 0}
          reference_angle_deg: {type: number}
        required: [moment_arm_mm, reference_angle_deg]
        additionalProperties: false
      report_levels: {type: array, items: {type: number, minimum: 0}, minItems: 1}
      robustness:
        type: object
        properties:
          conditions: {type: array, items: {type: string, enum: [middle_sideways, middle_forward]}, minItems: 1}
          duration_s: {type: number, exclusiveMinimum: 0}
          seeds: {type: array, items: {type: integer}, minItems: 1}
          levels:
            type: object
            properties:
              angle: {type: array, items: {type: number, minimum: 0}, minItems: 1}
              activation: {type: array, items: {type: number, minimum: 0}, minItems: 1}
            required: [angle, activation]
            additionalProperties: false
        required: [conditions, duration_s, seeds, levels]
        additionalProperties: false
      figure_animal: {type: string}
      figure_window_s: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2}
      video:
        type: object
        properties:
          duration_s: {type: number, exclusiveMinimum: 0}
        additionalProperties: false
    required: [conditions, configurations, duration_s, configuration_duration_s, half_dt_configurations,
               trajectory_configuration, activation_paradigm, geometry, max_level, report_levels, robustness]
    additionalProperties: false
  population_study:
    type: object
    description: >-
      opt-in target `snakemake population_study` (issue 17, docs/population-study.md): synthetic populations drawn
      from a population model of the fitted animals, through the virtual lab and chapters 3-5
    properties:
      scale: {type: string, enum: [default, full], description: which entry of scales runs}
      seed: {type: integer, minimum: 0, description: "base seed: replicate r uses SeedSequence(seed, spawn_key=(r,))"}
      pairs: {type: string, enum: [significant, all], description: copula pairs (significant on the fitted animals, or all 45)}
      true_min_abs_rho: {type: number, exclusiveMinimum: 0, maximum: 1}
      null_max_abs_rho: {type: number, minimum: 0, exclusiveMaximum: 1}
      virtual_lab_settings: {type: string, description: virtual-lab settings file of the synthetic sessions}
      bootstrap_replicates: {type: integer, minimum: 0}
      scales:
        type: object
        properties:
          default: {$ref: "#/$defs/population_study_scale"}
          full: {$ref: "#/$defs/population_study_scale"}
        required: [default, full]
        additionalProperties: false
    required: [scale, seed, pairs, true_min_abs_rho, null_max_abs_rho, virtual_lab_settings, bootstrap_replicates,
               scales]
    additionalProperties: false
$defs:
  population_study_scale:
    type: object
    properties:
      sizes: {type: array, items: {type: integer, minimum: 3}, minItems: 1, description: subsample sizes N (nested)}
      replicates: {type: integer, minimum: 1}
      note: {type: string, description: what the scale is for (shown in the figure and the protocol table)}
    required: [sizes, replicates, note]
    additionalProperties: false
required: [raw_data_dir, results_dir, reports_dir, validation]
