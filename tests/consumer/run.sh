#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds the consumer against it, and runs it; with
# "python", the installed Python package imports and plans from outside the source and build trees.
set -euo pipefail
build_dir="$1"; source_dir="$2"; python="${3:-no-python}"
prefix="$(mktemp -d)"; work="$(mktemp -d)"
trap 'rm -rf "$prefix" "$work"' EXIT
cmake --install "$build_dir" --prefix "$prefix" >/dev/null
cmake -S "$source_dir/tests/consumer" -B "$work" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work" >/dev/null
"$work/consumer"
test -x "$prefix/bin/flatnav" && test -f "$prefix/share/flatnav/robots/cmu_ballbot.yaml"
if [ "$python" = python ]; then
  (cd "$work" && PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c "
import flatnav
assert flatnav.__file__.startswith('$prefix'), flatnav.__file__
report = flatnav.plan('$prefix/share/flatnav/maps/depot.yaml', (2.5, 2.0), (6.0, 2.0))
assert report.status == 'ok', report.reason
")
fi
