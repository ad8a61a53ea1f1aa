# Published values of Bluemel (2010), transcribed once, with where each comes from.
# This is the ONLY place thesis numbers are typed in. Pipeline outputs are computed and compared
# against these values; model inputs that the thesis prescribes (e.g. Table 2.1 body dimensions)
# are read from here by the code that needs them, never re-typed.
# Section keys are thesis items; each has `source` (page/section) and the values.

table_4_1:
  source: "Table 4.1, section 4.3 (p. 66: the thesis cites it as 'table 4.1 on page 66', Fig 3.6 caption)"
  description: Individual Hill-type model parameters of the ten extensor tibiae muscles A-J
  units:
    k1: uN
    k2: 1/mm
    k3: N/mm^2
    Fmax: mN
    A: "1"
    B: "1"
    curv_hyp: "1"
    vmax_inf: mm/s
    v0: mm/s
    c_neg: "1"
  columns: [k1, k2, k3, Fmax, A, B, curv_hyp, vmax_inf, v0, c_neg]
  rows:
    A: [1.76, 4.73, 12.1, 189, 10.8, 0.23, 4.23, 6.27, 1.07, -1.42]
    B: [4.87, 4.11, 11.6, 197, 6.6, 0.32, 3.23, 6.02, 0.6, -1.26]
    C: [0.78, 5.48, 13.6, 139, 6.3, 0.22, 4.47, 5.6, 1.14, -1.57]
    D: [5.29, 4.18, 14.2, 116, 10.3, 0.12, 6.22, 7.05, 0.26, -1.68]
    E: [3.13, 4.38, 12.1, 189, 8.1, 0.2, 4.51, 6.58, 1.04, -1.63]
    F: [4.65, 4.36, 12.7, 121, 11, 0.14, 5.57, 6.66, 0.69, -1.62]
    G: [1.24, 5.1, 12.7, 196, 11.4, 0.12, 5.82, 6.17, 0.23, -1.5]
    H: [0.53, 5.99, 31.2, 132, 8.1, 0.17, 5.13, 5.66, 1.06, -1.68]
    I: [4.29, 4.09, 9.5, 170, 8.9, 0.24, 4.19, 6.06, 3.99, -1.54]
    J: [0.41, 5.73, 8.2, 54, 6.6, 0.23, 4.24, 7, 0.49, -1.38]
  fold_variation: [12.9, 1.5, 3.8, 3.7, 1.8, 2.7, 1.9, 1.3, 17.4, 1.3]
  fixed:
    c_pos: {value: 0.5, source: "section 3.3.5 (Guschlbauer et al. 2007)"}

r2_summary_chapter_3:
  source: "sections 3.3.1-3.3.5"
  passive: {mean: 0.94, sd: 0.04}
  force_activation: {mean: 0.9991, sd: 0.001}
  # section 3.3.4: eq 3.29 fitted to each activation level's four points by its own curv_hyp ("good fits to
  # the data in Figs. 3.12a (R^2 = 0.83) and 3.12b (R^2 = 0.91) ... mean R^2 = 0.96 +- 0.03"): per-level fits
  force_length_per_level: {mean: 0.96, sd: 0.03}
  force_velocity_40Hz: {mean: 0.994, sd: 0.007}
  force_velocity_60Hz: {mean: 0.997, sd: 0.007}
  force_velocity_80Hz: {mean: 0.998, sd: 0.003}

fig_3_12_r2:
  source: "section 3.3.4 (example muscle: 'good fits to the data in Figs. 3.12a (R^2 = 0.83) and 3.12b (R^2 = 0.91)'; per activation level)"
  a: 0.83
  b: 0.91

spearman_chapter_4:
  source: "section 4.2.2 and 4.3.6"
  alpha: 0.00114
  nominal_alpha: 0.05
  significant_pairs: [[k1, k2], [B, curv_hyp]]

hill_model_constants:
  source: "chapter 3 (sections 3.2.2, 3.3.3-3.3.5) and chapter 4 (sections 4.3.1, 4.3.6.2)"
  description: Fixed constants of the Hill-type characteristic curves (same for all muscles)
  rest_length_mm: {value: 1.41, source: "section 4.3.6.2 (rest length 1.41 mm, Fig 4.8b); rest length = 90 deg FT angle, section 3.2.2"}
  working_range_mm: {value: [1.2, 1.6], source: "section 3.3.4 and 4.3.1 (physiological working range ~1.2-1.6 mm)"}
  full_activation_frequency_hz: {value: 200, source: "section 3.3.3 (full activation corresponds to 200 Hz stimulation); Fig 3.11 caption"}
  force_length:
    source: "eqs 3.26-3.29, section 3.3.4"
    zero_force_length_mm: 2.7      # common zero-force length of all activation levels (eq 3.26/3.29)
    amplitude_intercept: 2.7       # eq 3.27: A_act = 2.7 - 0.7 * freq_act
    amplitude_slope: 0.7           # eq 3.27
    freq_offset: 2.5               # eq 3.28: freq_act = 2.5 + 1 / (curv_hyp * (act + 0.005))^2
    activation_offset: 0.005       # eq 3.28
  force_velocity:
    source: "eqs 3.30-3.35, section 3.3.5"
    vmax_activation_constant: 0.3  # eq 3.35 'activation constant' (Guschlbauer et al. 2007)

hill_curve_checks_chapter_4:
  source: "sections 4.3.1, 4.3.3, 4.3.4, 4.3.5 (values the text derives from Table 4.1)"
  passive_force_mN_at_1_2_mm: {range: [0.4, 0.85], source: "section 4.3.1"}
  passive_force_mN_at_1_6_mm: {range: [3.0, 7.6], source: "section 4.3.1"}
  passive_fold_at_1_2_mm: {value: 2.1, source: "section 4.3.1"}
  passive_fold_at_1_6_mm: {value: 2.6, source: "section 4.3.1"}
  series_elastic_length_at_200_mN_mm: {value: 0.14, source: "section 4.3.2 (working range 0 to ~0.14 mm)"}
  half_max_activation: {range: [0.15, 0.38], muscles: [G, B], source: "section 4.3.3"}
  vmax_at_activation_1_mm_s: {range: [5.4, 6.8], source: "section 4.3.5"}
  force_length_fig_4_4a1: {max_normalised_force: [0.25, 0.7], peak_length_mm: [1.8, 1.6], source: "section 4.3.4 (Fig 4.4a1)"}
  # issue 13: the further ranges the text of 4.3.2-4.3.5 states (compared in the report, tables/chapter_4_ranges.tsv)
  k3_N_mm2: {range: [8, 31], fold: 3.8, source: "section 4.3.2 (absolute range 8 to 31 N/mm^2, 3.8-fold)"}
  A: {range: [6.3, 11.4], fold: 1.8, source: "section 4.3.3"}
  B: {range: [0.12, 0.32], fold: 2.7, source: "section 4.3.3"}
  Fmax_mN: {range: [54, 197], fold: 3.7, source: "section 4.3.3 and 4.3.5 (Fig 4.6d2: force range at zero velocity 54 to 197 mN)"}
  force_at_activation_0_2_mN: {range: [20, 130], source: "section 4.3.3 (Fig 4.3b: 'from 20 mN up to approximately 130 mN')"}
  curv_hyp: {range: [3.23, 6.22], fold: 1.9, source: "section 4.3.4"}
  vmax_inf_mm_s: {range: [5.6, 7.05], source: "section 4.3.5"}

# ---- Chapter 2: stepping simulations (stepping area) ----
table_2_1:
  source: "Table 2.1, section 2.2.2"
  description: Size and mass of the body elements of the mechanical stick-insect model
  units: {length: mm, mass: mg}
  columns: [length, mass]
  legs:
    front: {coxa: [1.61, 0.43], femur: [17.85, 10.30], tibia: [17.10, 3.30]}
    middle: {coxa: [1.57, 1.00], femur: [13.47, 8.05], tibia: [13.20, 1.70]}
    hind: {coxa: [1.39, 1.00], femur: [15.51, 8.60], tibia: [16.51, 2.70]}
  trunk: [73.20, 760.40]

table_2_4:
  source: "Table 2.4 a-d, section 2.4.1 (as printed; see docs/errata.md for the sideways cells)"
  description: >
    State transition tables of the stepping controller: for each signal (row) and current state
    (column) the state the controller enters. F/E flexion/extension, L/D levation/depression,
    R/P retraction/protraction.
  middle_sideways:
    states: [FL, FD, EL, ED]
    rows:
      ft_pos_flex: [FD, FL, EL, ED]
      ft_pos_ext: [FL, FD, ED, EL]
      gc_not_ar: [EL, EL, EL, EL]
      gc_ar: [FD, FD, FL, FD]
      not_gc: [EL, ED, EL, ED]
      pep: [FL, FL, EL, EL]
  middle_forward:
    states: [RDF, RLF, RLE, RDE, PDF, PDE, PLF, PLE]
    rows:
      ft_pos_flex: [RLF, RLF, RLE, RLE, PLF, PLE, PLF, PLE]
      ft_pos_ext: [RDF, RDF, RDE, RDE, PDF, PDE, PDF, PDE]
      gc_not_ar: [RDE, RLE, RLE, RDE, RDE, RDE, RLE, RLE]
      gc_ar: [RDF, RLF, RLF, RDF, RDF, RDF, RLF, RLF]
      not_gc: [PDE, PLE, PLE, PDE, PDE, PDE, PLE, PLE]
      pep: [RLF, RLF, RLE, RLE, PLF, PLE, PLF, PLE]
  front_forward:
    states: [RDF, RLF, RLE, RDE, PDF, PDE, PLF, PLE]
    rows:
      ft_pos_flex: [RLF, RLF, RLE, RLE, PLF, PLE, PLF, PLE]
      ft_pos_ext: [RDF, RDF, RDE, RDE, PDF, PDE, PDF, PDE]
      gc_not_ar: [RDE, RLE, RLE, RDE, RDE, RDE, RLE, RLE]
      gc_ar: [RDF, RLF, RLF, RDF, RDF, RDF, RLF, RLF]
      not_gc: [PDE, PLE, PLE, PDE, PDE, PDE, PLE, PLE]
      pep: [RLF, RLF, RLE, RLE, PLF, PLE, PLF, PLE]
  hind_forward:
    states: [RDF, RLF, RLE, RDE, PDF, PDE, PLF, PLE]
    rows:
      ft_pos_flex: [RDF, RDF, RDE, RDE, PDF, PDE, PDF, PDE]
      ft_pos_ext: [RLF, RLF, RLE, RLE, PLF, PLE, PLF, PLE]
      gc: [RDE, RLE, RLE, RDE, RDE, RDE, RLE, RLE]
      not_gc: [PDF, PLF, PLF, PDE, PDF, PDF, PLF, PLF]
      pep: [RLF, RLF, RLE, RLE, PLF, PLE, PLF, PLE]
      aep: [RDF, RDF, RDE, RDE, PDF, PDE, PDF, PDE]

normal_sequences_chapter_2:
  source: "Tables 2.6, 2.8, 2.10, 2.12 (numbered states of the normal control loop)"
  middle_sideways: [EL, ED, FD]
  middle_forward: [PLE, PDE, RDF, RDE, RLE]
  front_forward: [PLE, PDE, RDF, RDE, RLE]
  hind_forward: [PLF, PDF, RDE, RLE]

table_2_5:
  source: "Table 2.5, section 2.4.2 (p. 16, as cited in section 2.4.4)"
  description: >
    Muscle activation levels per controller state (arbitrary units). Each entry is an affine
    combination of the magnitude functions: {const: c, l: a, d: b, h: e} means
    c + a*l(gamma) + b*d(gamma) + e*h(beta). Column "middle (restricted)" is the sideways leg.
  legs:
    front:
      flexion: {flexor: {const: 3.4}, extensor: {const: 0.01}}
      extension: {flexor: {const: 0.09}, extensor: {const: 1.9}}
      depression: {depressor: {const: 1.1, d: 1.0, h: 1.0}, levator: {l: 0.2}}
      levation: {depressor: {d: 0.1}, levator: {l: 1.6}}
      protraction: {protractor: {const: 0.4}, retractor: {const: 0.0}}
      retraction: {protractor: {const: 0.1}, retractor: {const: 0.4}}
    middle_sideways:
      flexion: {flexor: {const: 0.8}, extensor: {const: 0.1}}
      extension: {flexor: {const: 0.21}, extensor: {const: 0.95}}
      depression: {depressor: {const: 0.2, d: 1.0, h: 1.0}, levator: {const: 0.0}}
      levation: {depressor: {const: 0.0}, levator: {l: 1.0}}
      protraction: {protractor: {const: 0.4}, retractor: {const: 0.4}}
      retraction: {protractor: {const: 0.4}, retractor: {const: 0.4}}
    middle:
      flexion: {flexor: {const: 0.8}, extensor: {const: 0.1}}
      extension: {flexor: {const: 0.21}, extensor: {const: 0.95}}
      depression: {depressor: {const: 0.2, d: 1.0, h: 1.0}, levator: {const: 0.0}}
      levation: {depressor: {const: 0.0}, levator: {l: 1.0}}
      protraction: {protractor: {const: 0.05}, retractor: {const: 0.0}}
      retraction: {protractor: {const: 0.0}, retractor: {const: 0.35}}
    hind:
      flexion: {flexor: {const: 0.02}, extensor: {const: 0.01}}
      extension: {flexor: {const: 0.09}, extensor: {const: 0.96}}
      depression: {depressor: {l: 1.0, h: 0.1}, levator: {d: 1.1}}
      levation: {depressor: {l: 0.51}, levator: {const: 0.1, d: 4.0}}
      protraction: {protractor: {const: 0.1}, retractor: {const: 0.0}}
      retraction: {protractor: {const: 0.0}, retractor: {const: 0.9}}
  magnitude_functions:
    # l(x) = max(0, l_p*p + l_q*q); d(x) = max(0, d_c + d_p*p + d_q*q); h(x) = max(0, q)
    # p(x) = (x - w_min)/(w_max - w_min), q = 1 - p
    l: {p: 0.28, q: 0.001}
    d: {const: 0.08, p: -0.105, q: 0.08}
    window_l_d: {w_min: 61, w_max: 100}
    window_h: {w_min: -40, w_max: 80}

table_2_7:
  source: "Table 2.7, section 2.4.3 (middle leg); angles in degrees as printed"
  middle_sideways: {ar: 105, pep: -25, pos_ext_below: 70, pos_flex_above: 120}
  middle_forward: {ar: 105, pep: -25, pos_ext_below: 70, pos_flex_above: 120}

table_2_9:
  source: "Table 2.9, section 2.4.4 (front leg); angles in degrees as printed"
  front_forward: {ar: 95, pep: 10, aep: 50, pos_ext_below: 70, pos_flex_above: 94.5}

table_2_11:
  source: "Table 2.11, section 2.4.4 (hind leg); angles in degrees as printed (inverted FT sense)"
  hind_forward: {pep: -45, aep: 5, pos_ext_above: 90, pos_flex_below: 55}

noise_tolerance_chapter_2:
  source: "section 2.4.3.1 (p. 18, as cited in section 2.4.3.2)"
  description: Relative noise levels tolerated without losing stable stepping
  joint_angle_rel: 0.05
  muscle_activation_rel: 0.5

# ---- Chapter 3/5 experimental protocols (virtual lab, issue 3) ----
experiment_protocol:
  source: "sections 3.2.3, 3.2.4, 3.3.1-3.3.5, 4.4.1, 5.2.1, 5.3.1"
  pulse_width_ms: {value: 0.5, source: "section 3.2.3 (square-wave current pulses of 0.5 ms)"}
  train_frequencies_hz: {value: [40, 60, 80, 100], source: "section 3.2.3 (tonic stimulations of 40, 60, 80 and 100 Hz)"}
  train_duration_s: {value: 1.0, source: "section 3.2.3 (of one second duration)"}
  passive_lengths_mm: {value: [-0.2, -0.1, 0.0, 0.15], source: "section 3.2.4 (ramps from -0.2 to -0.1 to 0 to 0.15 mm relative to rest length)"}
  passive_ramp_speed_mm_s: {range: [0.5, 0.75], source: "section 3.2.4 (ramps 0.5 - 0.75 mm/s)"}
  passive_readout_s: {value: [40, 60, 80, 100], source: "section 3.2.4 (read 40 s after the slack-removing stimulation at -0.2 mm, 60, 80, 100 s after the stretches)"}
  force_length_frequencies_hz: {value: [40, 80], source: "section 3.3.4 (four lengths at each of two activation levels, 40 and 80 Hz; Fig 3.10)"}
  force_length_n_lengths: {value: 4, source: "section 3.3.4"}
  quick_release_frequencies_hz: {value: [40, 60, 80], source: "section 3.3.5 (three force steps at three activation levels; Fig 3.14 40/60/80 Hz)"}
  quick_release_shortening_steps_per_frequency: {value: 3, source: "section 3.3.5 (three force step changes at three activation levels)"}
  quick_release_counter_force_rel: {value: [0.25, 0.667, 1.2, 1.8], source: "section 3.2.4 (1/4, 2/3, 1.2 or 1.8 times maximal isometric force)"}
  quick_release_lengthening_activation: {value: 0.4, source: "section 3.3.5 (only two lengthening contractions, at an activation level of 0.4)"}
  force_velocity_slope_window_ms: {value: 25, source: "section 3.2.4 (slope of the initial 25 ms of the third portion); Fig 3.13 caption says 20 ms"}
  fatigue_min_force_fraction: {value: 0.8, source: "section 3.2.4 (each force measure reached at least 80 % of its maximal value); section 4.4.1 (force decline <= 20 %)"}
  isotonic_counter_force_mN: {value: 40, source: "section 5.3.1 (counter force 40 mN for measurements and simulations)"}
  physiological_pattern_steps: {value: [1, 2, 3], source: "section 5.2.1 (pattern 1: one step, 2: two sequential steps, 3: three sequential steps; sideways stepping, Hooper et al. 2006)"}
  physiological_animals: {value: [A, B, C, D, E, F, G, H, I], source: "section 5.3.1 (nine muscles A-I)"}
  simulation_pulse_ms: {value: 1.0, source: "section 5.3.1 (unity amplitude square pulses of 1 ms duration)"}
  muscle_mass_mg: {value: 0.2, source: "section 5.2.1.3 (mass approximated with 0.2 mg)"}
  twitch_full_relaxation_factor: {value: 5, source: "section 5.3.4 (force decline not finished half a second after the last spike, about 5 times longer than a single twitch needs for full relaxation)"}
  relaxation_check_delay_s: {value: 0.5, source: "section 5.3.4"}

# ---- Chapter 5: muscle simulations (simulation area) ----
table_5_1:
  source: "Table 5.1, section 5.3.3"
  description: NRMSD (percent) of the muscle-specific models; overall = IM and IT simulations together
  units: percent
  columns: [overall, IM, IT]
  rows:
    A: [10.3, 10.8, 9.1]
    B: [15.3, 16.2, 13.3]
    C: [11.9, 8.7, 19.2]
    D: [15.9, 9.7, 30.4]
    E: [9.4, 8.8, 10.8]
    F: [8.7, 7.7, 11.2]
    G: [10.8, 10.1, 12.5]
    H: [11.4, 11.2, 11.6]
    I: [8.6, 8.5, 8.9]
    Avg: [11.4, 10.2, 14.1]

fig_5_6:
  source: "Fig 5.6 and section 5.3.5 (overall NRMSD of the four configurations)"
  description: overall NRMSD (percent, all isometric and isotonic simulations) per model configuration
  units: percent
  columns: [overall]
  rows:
    muscle_specific: [11.4]
    fmax_averaged: [15.8]
    fmax_specific: [18.7]
    all_averaged: [18.6]

simulation_chapter_5:
  source: "sections 5.3.2-5.4.4"
  # muscle mass, the 1 ms simulation pulse and the 40 mN counter-force are in experiment_protocol
  fixed_frequencies_hz: {value: [40, 60, 80, 100], source: "section 5.3.2.1"}
  mean_performance_pattern: {value: 2, source: "section 5.3.4 (Fig 5.5b/c show pattern 2)"}
  best_mean_worst_pattern: {value: 1, source: "section 5.3.6 (Fig 5.7: isometric, pattern 1)"}
  reference_muscle: {value: H, source: "section 5.4.4 (SE compensation of the reference muscle H)"}

weak_correlations_4_4_1:
  source: "section 4.4.1 (weak correlations found by searching all pairs) and section 4.3.6.2 (Fig 4.11a)"
  pairs:
    - {a: A, b: B, r2: 0.68}
    - {a: B, b: c_neg, r2: 0.75}
    - {a: curv_hyp, b: c_neg, r2: 0.73}
    - {a: A, b: curv_hyp, note: "Fig 4.11a: weak, not significant, wrong direction to keep the force difference"}

# ---- issue 13: numbers printed in the text of chapters 4-5 that no table holds (compared in the report) ----
activation_ttests_5_3_2_2:
  source: "section 5.3.2.2 (paired Student's t-tests of the optimised activation-dynamics parameters, isotonic vs isometric, per muscle A-I)"
  filter:
    # "A paired Students test resulted in p values between 0.001-0.085 for all muscles except muscle C (0.22), with an overall mean p value of 0.07"
    p_min: 0.001
    p_max_others: 0.085
    p_max: 0.22
    p_max_muscle: C
    p_mean: 0.07
  scaling:
    # "Statistics result in p values ranging from 0.0005-0.1 (mean 0.036). All muscles except for B and H, had a p value <= 0.005"
    # (the four statements are not jointly possible for nine muscles: docs/errata.md "Section 5.3.2.2 p values")
    p_min: 0.0005
    p_max: 0.1
    p_mean: 0.036
    n_p_le_0_005: 7
    p_above_0_005: "B, H"

errors_fig_5_5:
  source: "section 5.3.4 (Fig 5.5: muscle H shown because its mean error is about the mean of all muscles; physiological pattern 2: isometric 10.1 %, isotonic 9.6 %, muscle-specific model)"
  muscle: H
  IM_phys_pattern_2: 10.1
  IT_phys_pattern_2: 9.6

groups_fig_5_6:
  source: "section 5.3.5 (Fig 5.6: F_max-averaged 'NRMS error is in all three groups about 4% higher, than the error of the muscle specific configuration'; F_max-specific and all-averaged: 'in all three groups their error is about 18%')"
  units: percent
  fmax_averaged_minus_muscle_specific: {overall: 4, IM: 4, IT: 4}
  fmax_specific: {IM: 18, IT: 18}
  all_averaged: {IM: 18, IT: 18}

configuration_improvement:
  source: "section 5.4.5 ('about 40% improvement can be achieved by using muscle specific parameters instead of averaged ones') and 5.3.5 ('almost 30%' for F_max-averaged, '40%' for the two averaged-Hill configurations); fractions, read as (E_conf - E_ms) / E_conf (docs/errata.md 'The 30 % and 40 % of 5.3.5 / 5.4.5')"
  averaged_to_specific: 0.40
  fmax_averaged_to_specific: 0.30

deltas_fig_5_10:
  source: "section 5.4.4 (Fig 5.10, muscle H: 'the 40 Hz isometric stimulations differ most (by little less than 10% in error). For all other conditions the difference in error is about 1-2%'); percentage points"
  largest_condition: "IM 40 Hz"
  delta_40Hz: 9      # 'little less than 10'
  others_max: 2      # upper end of 'about 1-2%'

power_law_fig_4_7:
  source: "section 4.3.6.1 and Fig 4.7a ('k1 and k2 are well correlated by a negative power function (equation and R value noted on top)'): the text gives no equation or R, only that the exponent is negative"
  exponent_sign: -1
