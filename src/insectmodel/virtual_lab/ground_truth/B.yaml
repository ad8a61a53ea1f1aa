animal_id: B
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 102
input:
  animal_id: B
  rest_length_mm: 1.41
  hill:
    k1: 2.282943242979801
    k2: 4.6637848999647895
    k3: 11.6
    Fmax: 197.0
    A: 6.6
    B: 0.32
    curv_hyp: 3.23
    vmax_inf: 6.02
    v0: 0.6
    c_neg: -1.26
    c_pos: 0.5
  activation:
    fast_rise_s: 0.010571369250662176
    fast_decay_s: 0.040080246083831345
    slow_rise_s: 0.040798925137375076
    slow_decay_s: 0.4143633270068623
    slow_fraction: 0.16103904672269054
  passive:
    equilibrium_fraction: 0.21355115305967234
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.08909483732510173
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
