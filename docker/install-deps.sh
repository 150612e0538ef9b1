#!/usr/bin/env bash
# The one list of Debian packages milepost needs. Idempotent: installs only what is missing,
# and returns in well under a second when everything is present.
#   docker/install-deps.sh            install what is missing (needs root or sudo)
#   docker/install-deps.sh --check    exit 1 and list what is missing, install nothing
#   docker/install-deps.sh --list     print the package list
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential g++ cmake make ninja-build ccache pkg-config git ca-certificates
  # DDS
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  # math, geometry, point clouds, images, optimization
  libeigen3-dev libpcl-dev libopencv-dev libceres-dev libgeographiclib-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # configuration and recording
  libyaml-cpp-dev libzstd-dev liblz4-dev
  # tooling used by tests and demos
  procps python3
  # offline validation of the compose file
  docker-compose
)

case "${1:-}" in
  --list) printf '%s\n' "${PACKAGES[@]}"; exit 0 ;;
  --help|-h) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
esac

missing=()
while read -r pkg status; do
  [[ "$status" == "installed" ]] || missing+=("$pkg")
done < <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "${PACKAGES[@]}" 2>/dev/null || true)
# dpkg-query prints nothing for packages it has never heard of
for pkg in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null | grep -qx installed || {
    [[ " ${missing[*]-} " == *" $pkg "* ]] || missing+=("$pkg")
  }
done

# node and npm (for the independent MCAP reader test): any install will do; Debian's when absent
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  missing+=(nodejs npm)
fi

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi
if [[ "${1:-}" == "--check" ]]; then
  echo "missing packages: ${missing[*]}" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# docker-compose is only for offline validation: keep its recommends (a Docker engine) out
if ! $SUDO apt-get install -y --no-install-recommends "${missing[@]}"; then
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
