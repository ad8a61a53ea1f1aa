# Virtual lab (issue 3): settings of the simulated preparation, lever and session.
# Nothing here is a published thesis value (those are read from
# src/insectmodel/data/thesis_reference.yaml, item experiment_protocol and table_4_1);
# these are the virtual experimenter's choices and the assumed properties of the virtual
# muscle and of the simulated Aurora 300B.  Units: mm, mN, s, Hz, kg (lever mass).
# docs/virtual-lab.md explains every entry and where its size comes from.

generator:
  name: insectmodel.virtual_lab
  version: "1.4.0"

# --- per-animal draws (uniform ranges), seeded per animal ------------------------------
draws:
  # activation dynamics: two fibre populations driven by the same nerve pulses (sec 5.4.3:
  # slow fibres the probable cause of the slow force rise). Each pulse adds a unit-area
  # difference-of-exponentials kernel; act = (kernel sum) / 200 Hz, so the mean activation of
  # a train of f Hz is f/200 as the thesis assumes (sec 3.3.3).
  fast_rise_s: [0.008, 0.014]
  fast_decay_s: [0.030, 0.050]
  slow_rise_s: [0.040, 0.080]
  slow_decay_s: [0.40, 0.70]
  slow_fraction: [0.10, 0.20]
  # quasi-linear viscoelastic parallel element (dynamic passive peak, slow relaxation, Fig 3.1)
  passive_equilibrium_fraction: [0.15, 0.28]   # g_inf: static / instantaneous passive stiffness
  # force decline over the whole session (fatigue), fraction of the fresh force (<= 0.2, sec 4.4.1)
  session_fatigue: [0.05, 0.15]

# --- fixed properties of every virtual muscle ------------------------------------------
muscle:
  passive_relaxation_time_s: [0.5, 5.0, 50.0]   # QLV branch time constants
  passive_relaxation_weights: [0.5, 0.35, 0.15] # split of (1 - g_inf) over the branches
  ce_damping_mN_s_per_mm: 0.5                    # passive damping of the contractile element
  # slow fluctuation of the passive trial's tension (sec 3.3.1: "hard to define a steady force state"):
  # relative (rel_sd, x the passive tension) and additive (abs_sd_mN: the baseline tension of the preparation),
  # Ornstein-Uhlenbeck. Generator 1.3 (issue 13): additive 0.12 mN, no relative part (1.2.1: rel_sd 0.13 alone,
  # calibrated to the passive R2 only, gave 218-fold k1); calibrated against all the thesis's passive numbers at
  # once (python -m insectmodel.virtual_lab.passive_calibration), see docs/virtual-lab.md
  passive_fluctuation: {rel_sd: 0.155, abs_sd_mN: 0.0, correlation_time_s: 30.0}
  # the true passive curves (generator 1.4, issue 13): Table 4.1's k1, k2 are four-point estimates, so the lab's
  # muscles are the printed curves with the read-out scatter removed (insectmodel.virtual_lab.passive_population);
  # readout_sd_ln = sd of ln F of one read-out, the value of passive_calibration.choose_readout_sd() (the share of
  # draws meeting the thesis's R2 and k1 fold at once is largest there); model: printed = as printed (<= 1.3)
  passive_population: {model: deconvolved, readout_sd_ln: 0.18}

# --- simulated Aurora 300B lever and data acquisition -----------------------------------
lever:
  mass_kg: 1.0e-3              # effective moving mass at the hook in force-clamp mode
  damping_mN_s_per_mm: 0.6     # viscous damping of the lever in force mode
  motor_time_constant_s: 2.0e-4  # force-command step response of the motor
  stop_stiffness_mN_per_mm: 20000.0  # rest-length limit of the isotonic mode (soft stop)
  stop_damping_mN_s_per_mm: 2.0
  length_servo_hz: 300.0       # bandwidth of the length servo (rounds the ramp corners)
  excursion_limit_mm: 0.4      # the lever never lengthens the muscle beyond this in force mode

sensors:
  force_bandwidth_hz: 800.0
  force_noise_mN: 0.05         # white noise rms at the recording sample rate
  force_drift_mN_per_sqrt_s: 0.006  # random walk from the trial's zeroing; 1.2.1's 0.025 (0.16-0.43 mN at the passive read-outs) spread the sub-mN read-outs beyond the printed 0.4-0.85 mN at 1.2 mm (docs/virtual-lab.md)
  force_offset_mN: 0.05        # rms of the residual baseline offset after zeroing, per trial
  force_adc_range_mN: 500.0    # +-range of the 16-bit converter
  length_noise_mm: 3.0e-4
  length_drift_mm_per_sqrt_s: 2.0e-5
  length_offset_mm: 5.0e-4
  length_adc_range_mm: 2.5
  adc_bits: 16
  stim_amplitude_V: 5.0

# --- the virtual experimenter's session (order: sec 3.2.4) ------------------------------
session:
  integration_substeps: {contraction: 1, quick_release: 2}   # internal steps per sample (BDF2)
  sample_rate_hz: {contraction: 5000, quick_release: 10000, passive: 200}
  rest_between_trials_s: 120
  precondition_hold_s: 30        # hold at a new length before a force-length trial starts
  twitch: {pre_s: 0.2, post_s: 0.8}
  train: {pre_s: 0.3, post_s: 1.2}
  force_length_offsets_mm: [-0.2, -0.1, 0.0, 0.15]   # the passive protocol's lengths
  quick_release:
    shortening_counter_force_rel: [0.25, 0.5, 0.667]  # the thesis names 1/4 and 2/3; 1/2 added
    lengthening_counter_force_rel: [1.2, 1.8]
    pre_s: 0.2
    release_after_onset_s: 0.7
    clamp_s: {shortening: 0.2, lengthening: 0.1}
    post_s: 0.3
    return_speed_mm_s: 0.5
  passive:
    pre_s: 2.0
    ramp_speed_mm_s: [0.5, 0.5, 0.5, 0.75]   # to -0.2, -0.1, 0, +0.15 mm
    slack_delay_s: 1.0           # after reaching -0.2 mm
    slack_reset_s: 4.0           # the slack train removes the slack: PE memory at equilibrium this long after its last pulse (generator 1.3)
    slack_train: {frequency_hz: 100, duration_s: 0.1}
    extra_hold_s: 2.0            # recording continues this long after each read-out time
  physiological: {pre_s: 0.3, post_s: 1.2}

patterns:
  seed: 20060101
  # sideways-stepping extensor bursts (Hooper et al. 2006 as cited in sec 5.2.1): one burst
  # per step, strongest first
  step_period_s: 0.55
  burst_duration_s: [0.30, 0.26, 0.22]
  peak_rate_hz: [150, 120, 100]
  end_rate_hz: [55, 45, 40]
  rise_s: 0.03
  gamma_order: 8
