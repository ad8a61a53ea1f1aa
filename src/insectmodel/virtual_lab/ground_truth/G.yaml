animal_id: G
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 107
input:
  animal_id: G
  rest_length_mm: 1.41
  hill:
    k1: 1.6917720725806102
    k2: 4.876129508524873
    k3: 12.7
    Fmax: 196.0
    A: 11.4
    B: 0.12
    curv_hyp: 5.82
    vmax_inf: 6.17
    v0: 0.23
    c_neg: -1.5
    c_pos: 0.5
  activation:
    fast_rise_s: 0.010528488006579196
    fast_decay_s: 0.04249375873840758
    slow_rise_s: 0.047714105190196324
    slow_decay_s: 0.6433487548486018
    slow_fraction: 0.17132837787236044
  passive:
    equilibrium_fraction: 0.24935934748676492
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.060937702455525655
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
