#!/usr/bin/env bash
# Builds bench_pin.cpp against the Pinocchio (headers and shared libraries) of the venv's `pin`
# wheel and Debian's Eigen (libeigen3-dev, installed by scripts/setup.sh).
# Usage: scripts/pinocchio/build_cpp.sh OUT_BINARY
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV="${ASSIST_VENV:-.venv}"
PREFIX=$("$VENV/bin/python" -c "import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__file__), '..', 'cmeel.prefix'))" 2>/dev/null \
    || echo "$VENV/lib/python3*/site-packages/cmeel.prefix")
PREFIX=$(cd $PREFIX && pwd)
g++ -std=c++17 -O3 -DNDEBUG -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
    -I/usr/include/eigen3 -I"$PREFIX/include" -I"$PREFIX/include/urdfdom_headers" -I"$PREFIX/include/urdfdom" scripts/pinocchio/bench_pin.cpp -o "$1" \
    -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lpinocchio_parsers -lpinocchio_default -lboost_filesystem
