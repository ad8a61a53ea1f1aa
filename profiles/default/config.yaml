# Default Snakemake profile of this workflow: Snakemake >= 8 reads profiles/default/ on its own
# (see `snakemake --help`, --workflow-profile; `--workflow-profile none` switches it off).
# An interrupted run (Ctrl-C, a killed job) leaves incomplete outputs; the next plain
# `snakemake --cores all` re-creates them instead of stopping with IncompleteFilesException.
rerun-incomplete: true
# one failing job does not stop the independent ones (other animals, other stages)
keep-going: true
printshellcmds: true
show-failed-logs: true
# Snakemake's default ILP scheduler solves an integer programme (PuLP's CBC, a child process) on every pass where
# more jobs are ready than cores are free; greedy picks by the same priorities without it (issue 16).
scheduler: greedy
