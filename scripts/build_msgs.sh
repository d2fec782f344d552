#!/usr/bin/env bash
# Build the bench_msgs interface package with rosidl and install it into the venv prefix, so that
# .venv/bin/python imports it and rclpy publishes it with no environment set-up.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=$PWD/.venv
cmake_bin=$(command -v cmake || true)
if [ -z "$cmake_bin" ]; then
  "$venv/bin/pip" install -q cmake
  cmake_bin=$venv/bin/cmake
fi
build=$PWD/build/bench_msgs
rm -rf "$build"
mkdir -p "$build"
cd "$build"
"$cmake_bin" "$OLDPWD/msgs/bench_msgs" \
  -DCMAKE_PREFIX_PATH="$venv" -DCMAKE_INSTALL_PREFIX="$venv" \
  -DPython3_EXECUTABLE="$venv/bin/python" -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release >cmake.log 2>&1 \
  || { cat cmake.log; echo "bench_msgs: CMake configure failed (log above)" >&2; exit 1; }
"$cmake_bin" --build . -j"$(nproc)" >build.log 2>&1 || { tail -50 build.log; echo "bench_msgs: build failed" >&2; exit 1; }
"$cmake_bin" --install . >install.log 2>&1 || { tail -20 install.log; exit 1; }
echo "bench_msgs built and installed into .venv"
