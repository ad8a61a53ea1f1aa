animal_id: F
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 106
input:
  animal_id: F
  rest_length_mm: 1.41
  hill:
    k1: 2.7669931072464453
    k2: 4.717407275863801
    k3: 12.7
    Fmax: 121.0
    A: 11.0
    B: 0.14
    curv_hyp: 5.57
    vmax_inf: 6.66
    v0: 0.69
    c_neg: -1.62
    c_pos: 0.5
  activation:
    fast_rise_s: 0.008466436988398949
    fast_decay_s: 0.030088675682057323
    slow_rise_s: 0.052221805398542626
    slow_decay_s: 0.6624863833625095
    slow_fraction: 0.16412769435516095
  passive:
    equilibrium_fraction: 0.21252159211891
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.14706988588035738
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
