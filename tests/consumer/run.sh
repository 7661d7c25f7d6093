#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds the consumer against it, and runs it.
set -euo pipefail
build_dir="$1"; source_dir="$2"
prefix="$(mktemp -d)"; work="$(mktemp -d)"
trap 'rm -rf "$prefix" "$work"' EXIT
cmake --install "$build_dir" --prefix "$prefix" >/dev/null
cmake -S "$source_dir/tests/consumer" -B "$work" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work" >/dev/null
"$work/consumer"
test -x "$prefix/bin/flatnav" && test -f "$prefix/share/flatnav/robots/cmu_ballbot.yaml"
