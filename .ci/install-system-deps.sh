#!/usr/bin/env bash
# System packages the tests and the reproduction need beyond Python + pip (Debian):
# offscreen OpenGL for MuJoCo video rendering (MUJOCO_GL=egl on Mesa llvmpipe) and a headless
# browser for the report tests; SLURM (slurm-wlm, munge) for the SLURM executor test. Installs only what
# is missing; needs root (or sudo) and apt.
set -euo pipefail
need=()
command -v chromium >/dev/null 2>&1 || need+=(chromium)
ldconfig -p | grep -q 'libEGL.so.1' || need+=(libegl1)
ldconfig -p | grep -q 'libEGL_mesa.so.0' || need+=(libegl-mesa0)
ldconfig -p | grep -q 'libOpenGL.so.0' || need+=(libopengl0)
ldconfig -p | grep -q 'libGL.so.1' || need+=(libgl1)
[ -e /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so ] || [ -e /usr/lib/aarch64-linux-gnu/dri/swrast_dri.so ] || need+=(libgl1-mesa-dri)
# a private single-node SLURM for tests/test_slurm_executor.py (.ci/slurm-up.sh starts and stops it)
command -v slurmctld >/dev/null 2>&1 || [ -x /usr/sbin/slurmctld ] || need+=(slurm-wlm)
command -v munged >/dev/null 2>&1 || [ -x /usr/sbin/munged ] || need+=(munge)
if [ ${#need[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "installing system packages: ${need[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
