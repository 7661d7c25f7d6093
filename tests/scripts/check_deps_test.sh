#!/usr/bin/env bash
# scripts/check-deps.sh against this build: it passes with install-deps.sh's full list, and with
# libboost-serialization-dev left out it fails, naming libboost_serialization.so and the package.
set -uo pipefail
source_dir=$1; build_dir=$2
fail() { echo "FAIL: $*"; exit 1; }

out=$(bash "$source_dir/scripts/check-deps.sh" --build-dir "$build_dir" 2>&1); rc=$?
[ $rc -eq 0 ] || fail "full package list: exit $rc: $out"

out=$(bash "$source_dir/scripts/check-deps.sh" --build-dir "$build_dir" --without libboost-serialization-dev 2>&1); rc=$?
[ $rc -eq 1 ] || fail "without libboost-serialization-dev: expected exit 1, got $rc: $out"
grep -q 'libboost_serialization\.so .*add libboost-serialization-dev' <<<"$out" \
  || fail "without libboost-serialization-dev: the file and package are not named: $out"
# Only that package's files are blamed: the others still come from the remaining list.
! grep -v 'libboost_serialization\|^check-deps:' <<<"$out" | grep -q . || fail "blames other files: $out"

out=$(bash "$source_dir/scripts/check-deps.sh" --build-dir "$build_dir" --without not-a-package 2>&1); rc=$?
[ $rc -eq 2 ] || fail "an unknown --without package: expected exit 2, got $rc"
echo "check-deps catches a missing Boost package"
