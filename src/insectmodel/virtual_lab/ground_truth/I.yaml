animal_id: I
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 109
input:
  animal_id: I
  rest_length_mm: 1.41
  hill:
    k1: 2.0001166916845485
    k2: 4.659495109892869
    k3: 9.5
    Fmax: 170.0
    A: 8.9
    B: 0.24
    curv_hyp: 4.19
    vmax_inf: 6.06
    v0: 3.99
    c_neg: -1.54
    c_pos: 0.5
  activation:
    fast_rise_s: 0.011433057946280648
    fast_decay_s: 0.03243306160323037
    slow_rise_s: 0.04941933217936291
    slow_decay_s: 0.6158039283881047
    slow_fraction: 0.118567048378106
  passive:
    equilibrium_fraction: 0.25958725526523796
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.05122468725519286
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
