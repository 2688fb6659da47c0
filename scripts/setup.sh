#!/usr/bin/env bash
# Installs what building and testing need: Debian packages (only those missing, quietly) and the
# Python venv with Pinocchio used by the cross-checks. Idempotent; safe to run repeatedly.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(build-essential pkg-config clang libclang-dev libopencv-dev libapriltag-dev python3-venv python3-pip fonts-dejavu-core valgrind libeigen3-dev systemd iproute2 util-linux)
missing=()
for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# Python peers for the cross-checks (never a runtime dependency).
VENV="${ASSIST_VENV:-.venv}"
if [ ! -x "$VENV/bin/python" ]; then
    echo "setup: creating $VENV"
    python3 -m venv "$VENV"
fi
# Installed once per version of scripts/requirements.txt (a copy in the venv records what it holds).
if ! cmp -s scripts/requirements.txt "$VENV/.assist-requirements.txt" \
    || ! "$VENV/bin/python" -c "import pinocchio, numpy, casadi, pupil_apriltags, PIL, mcap_protobuf, foxglove_schemas_protobuf, websockets, jsonschema, cyclonedds" 2>/dev/null; then
    echo "setup: installing scripts/requirements.txt (Pinocchio, CasADi, pupil-apriltags, ...) into $VENV"
    "$VENV/bin/pip" install -q --disable-pip-version-check -r scripts/requirements.txt
    cp scripts/requirements.txt "$VENV/.assist-requirements.txt"
fi
