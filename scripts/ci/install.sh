#!/usr/bin/env bash
# Installs what the test suite needs beyond the Rust toolchain, each only when missing:
# a local venv (.venv) with scripts/ci/requirements.txt (Debian's python3-venv first, where
# python3 has no venv module), and Debian's slurm-wlm and munge for the local Slurm test.
#   bash scripts/ci/install.sh          # both
#   bash scripts/ci/install.sh python   # the venv only
#   bash scripts/ci/install.sh slurm    # Slurm and munge only
set -euo pipefail
cd "$(dirname "$0")/../.."
what=${1:-all}
export DEBIAN_FRONTEND=noninteractive
apt_updated=0
apt_install() {
    if ((apt_updated == 0)); then
        apt-get update -qq >/dev/null
        apt_updated=1
    fi
    apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}
if [[ $what == all || $what == python ]]; then
    if [[ ! -x .venv/bin/python ]]; then
        python3 -m venv .venv 2>/dev/null || { apt_install python3-venv && python3 -m venv .venv; }
    fi
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r scripts/ci/requirements.txt
fi
if [[ $what == all || $what == slurm ]]; then
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
        echo "installing slurm-wlm and munge"
        apt_install slurm-wlm munge
    fi
fi
