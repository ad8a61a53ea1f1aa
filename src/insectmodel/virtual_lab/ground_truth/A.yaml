animal_id: A
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 101
input:
  animal_id: A
  rest_length_mm: 1.41
  hill:
    k1: 1.6381016556716907
    k2: 4.796768392194337
    k3: 12.1
    Fmax: 189.0
    A: 10.8
    B: 0.23
    curv_hyp: 4.23
    vmax_inf: 6.27
    v0: 1.07
    c_neg: -1.42
    c_pos: 0.5
  activation:
    fast_rise_s: 0.00923121172530799
    fast_decay_s: 0.03023161867671542
    slow_rise_s: 0.045665598948810227
    slow_decay_s: 0.6836778949581567
    slow_fraction: 0.15474353659095172
  passive:
    equilibrium_fraction: 0.2139937043529618
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.06729616324488726
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
