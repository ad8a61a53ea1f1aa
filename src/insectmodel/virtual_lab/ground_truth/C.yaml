animal_id: C
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 103
input:
  animal_id: C
  rest_length_mm: 1.41
  hill:
    k1: 1.5933394327069068
    k2: 4.957635519891369
    k3: 13.6
    Fmax: 139.0
    A: 6.3
    B: 0.22
    curv_hyp: 4.47
    vmax_inf: 5.6
    v0: 1.14
    c_neg: -1.57
    c_pos: 0.5
  activation:
    fast_rise_s: 0.010416762701292263
    fast_decay_s: 0.03317546250806129
    slow_rise_s: 0.05943867412341383
    slow_decay_s: 0.5574330615006986
    slow_fraction: 0.1824228330498326
  passive:
    equilibrium_fraction: 0.1963775784062996
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.06898871992392144
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
