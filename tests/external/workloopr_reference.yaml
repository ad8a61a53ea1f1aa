# Published values of the R package workloopR 1.1.4 (ropensci/workloopR, GPL-3, commit
# 2ed0f7f1081e4decdd108218a2f9c5f566965353 checked), for the on-demand check check_workloopr.py.
# Its DMC v5.3 example files (inst/extdata/*.ddf) are GPL-3 data and are NOT in this repository.
# Times are workloopR's: sample i at (i + 1) / 10000 s. Sources:
#   sums:    tests/testthat/test-read-ddf.R ("read_ddf reads data in correctly"), tolerance 1e-3
#   timing:  tests/testthat/test-isometric-timing.R (tolerance 1e-4) and
#            vignettes/Calculating-twitch-kinetics.Rmd output (docs/articles/Calculating-twitch-kinetics.html)
column_sums:
  twitch.ddf: {Position: -24008.8626, Force: 950311.5720, Stim: 2}
  tetanus.ddf: {Position: 4448.732, Force: 2210595.621, Stim: 44}
  workloop.ddf: {Position: 1622.828, Force: 3267965.800, Stim: 48}
isometric_timing:
  - file: tetanus.ddf
    rising: [10, 90]
    relaxing: []
    expect: {time_stim: 0.1002, force_stim: 141.0045, time_peak: 0.1364, force_peak: 2626.289,
             time_rising_10: 0.1097, force_rising_10: 395.9985, time_rising_90: 0.1282, force_rising_90: 2383.387}
  - file: twitch.ddf
    rising: [43]
    relaxing: [34]
    expect: {time_stim: 0.1002, force_stim: 224.067, time_peak: 0.1141, force_peak: 412.4495,
             time_rising_43: 0.1066, force_rising_43: 307.1295, time_relaxing_34: 0.1375, force_relaxing_34: 288.4205}
  - file: twitch.ddf
    rising: [10, 90]
    relaxing: [90, 50]
    expect: {time_stim: 0.1002, force_stim: 224.067, time_peak: 0.1141, force_peak: 412.4495,
             time_rising_10: 0.1048, force_rising_10: 244.389, time_rising_90: 0.1107, force_rising_90: 393.9015,
             time_relaxing_90: 0.1198, force_relaxing_90: 394.063, time_relaxing_50: 0.1311, force_relaxing_50: 318.2585}
  - file: twitch.ddf
    rising: [5, 10, 25, 50, 75, 95]
    relaxing: [90, 50]
    expect: {time_rising_5: 0.1044, force_rising_5: 234.712, time_rising_25: 0.1057, force_rising_25: 273.743,
             time_rising_50: 0.107, force_rising_50: 321, time_rising_75: 0.1087, force_rising_75: 366.1605,
             time_rising_95: 0.1118, force_rising_95: 403.579}
  - file: tetanus.ddf
    rising: [25, 50, 75]
    relaxing: []
    expect: {time_rising_25: 0.1135, force_rising_25: 763.4095, time_rising_50: 0.1184, force_rising_50: 1391.462,
             time_rising_75: 0.1236, force_rising_75: 2013.873}
# protocol timing the files imply (this project's reading, not a workloopR value): the first sample at or
# after the Stop step is the terminal all-zero sample = the number of recorded samples (work loop: Stop at
# 0.01 + 6/28 + 0.1 = 0.3242857 s, only if the Sine Wave's 0.2143 s is counted; 0.11 s without)
stop_sample:
  twitch.ddf: 4000
  tetanus.ddf: 7500
  workloop.ddf: 3243
