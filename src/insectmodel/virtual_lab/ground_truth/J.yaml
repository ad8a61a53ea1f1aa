animal_id: J
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 110
input:
  animal_id: J
  rest_length_mm: 1.41
  hill:
    k1: 1.1315118195833176
    k2: 5.01125789579038
    k3: 8.2
    Fmax: 54.0
    A: 6.6
    B: 0.23
    curv_hyp: 4.24
    vmax_inf: 7.0
    v0: 0.49
    c_neg: -1.38
    c_pos: 0.5
  activation:
    fast_rise_s: 0.013540954486747608
    fast_decay_s: 0.046445395668361145
    slow_rise_s: 0.05625933655288104
    slow_decay_s: 0.6156187683545595
    slow_fraction: 0.19884677125902459
  passive:
    equilibrium_fraction: 0.15819491536964644
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.09352091688384404
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
