#!/usr/bin/env bash
# check-deps.sh: does scripts/install-deps.sh (and, for a build with the ROS nodes, install-ros-deps.sh)
# install everything the build used?
#
# Usage: scripts/check-deps.sh [--build-dir DIR] [--without PACKAGE]...
#
# Collects every system header the build compiled against (Ninja's deps log, `ninja -t deps`) and
# every system library it linked (the LINK_LIBRARIES / LINK_FLAGS lines of build.ninja, `-lNAME`
# resolved the way the linker would), maps each file to the Debian package that owns it with one
# `dpkg -S` call, and checks that the package is in the closure of the packages that
# `install-deps.sh --list` names (`apt-cache depends --recurse`, Depends and Pre-Depends only, as
# `--no-install-recommends` installs). A file that only a hand-installed package provides works
# here and breaks on a fresh machine: such files are named with the package to add.
# `--without PACKAGE` drops a package from the list first, to show what would break without it
# (`--without libboost-serialization-dev` names libboost_serialization.so).
#
# Exit 0: covered. 1: something is missing (each file and its package on stdout). 2: cannot check.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build
without=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=${2:?--build-dir needs a directory}; shift 2 ;;
    --without) without+=("${2:?--without needs a package}"); shift 2 ;;
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "check-deps: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -f "$build/build.ninja" ] || { echo "check-deps: $build/build.ninja not found (build with scripts/build.sh first)" >&2; exit 2; }
command -v dpkg >/dev/null && command -v apt-cache >/dev/null || { echo "check-deps: needs dpkg and apt-cache (Debian)" >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# ---- The packages install-deps.sh installs, less --without, and everything they pull in.
bash scripts/install-deps.sh --list | sort -u > "$tmp/listed"
# A build with the ROS nodes (build-ros/, scripts/ros-test.sh) also has install-ros-deps.sh's packages.
scripts=install-deps.sh
if grep -q '^FLATNAV_BUILD_ROS:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  bash scripts/install-ros-deps.sh --list | sort -u | sort -u - "$tmp/listed" -o "$tmp/listed"
  scripts="install-deps.sh and install-ros-deps.sh"
fi
for p in "${without[@]}"; do
  grep -qx "$p" "$tmp/listed" || { echo "check-deps: --without $p: install-deps.sh does not install it" >&2; exit 2; }
  sed -i "/^$(printf '%s' "$p" | sed 's/[.+]/\\&/g')\$/d" "$tmp/listed"
done
# shellcheck disable=SC2046
apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces \
    --no-enhances $(cat "$tmp/listed") 2>/dev/null | grep -v '^ ' | sed 's/:.*$//' | sort -u > "$tmp/closure"
[ -s "$tmp/closure" ] || { echo "check-deps: apt knows none of install-deps.sh's packages (run apt-get update)" >&2; exit 2; }

# ---- The system files the build used: outside the source and build trees.
src=$(pwd -P)
bld=$(cd "$build" && pwd -P)
library_dirs=(/usr/lib/x86_64-linux-gnu /usr/lib /lib/x86_64-linux-gnu /lib)
{
  (cd "$build" && ninja -t deps) | grep '^ ' | sed 's/^ *//'
  grep -E '^ +LINK_(LIBRARIES|FLAGS) = ' "$build/build.ninja" | sed 's/^[^=]*= //' | tr ' ' '\n' | grep -E '^/' || true
  for name in $(grep -E '^ +LINK_(LIBRARIES|FLAGS) = ' "$build/build.ninja" | tr ' ' '\n' | sed -n 's/^-l//p' | sort -u); do
    for dir in "${library_dirs[@]}"; do  # as ld searches: the shared library first, then the archive
      if [ -e "$dir/lib$name.so" ]; then echo "$dir/lib$name.so"; continue 2; fi
      if [ -e "$dir/lib$name.a" ]; then echo "$dir/lib$name.a"; continue 2; fi
    done
    echo "check-deps: the build links -l$name, which no system library directory has" >&2; exit 2
  done
} | grep '^/' | xargs -r realpath -s -m | grep -v -e "^$src/" -e "^$bld/" | sort -u > "$tmp/files"

# ---- One dpkg -S for all of them. dpkg knows a file by the path its package shipped, which on a
# merged-/usr system may be the /lib or the /usr/lib spelling, or the target of a symlink: files it
# does not know by the first name are asked again (once, together) under those names.
owners() { xargs -r dpkg -S 2>/dev/null | grep -v '^diversion' || true; }
owners < "$tmp/files" | sed 's/^\(.*\): \(\/.*\)$/\2\t\1/' > "$tmp/owned"
cut -f1 "$tmp/owned" | sort -u > "$tmp/known"
comm -23 "$tmp/files" "$tmp/known" > "$tmp/unknown"
: > "$tmp/aliases"
while IFS= read -r f; do
  for alias in "${f#/usr}" "/usr$f" "$(readlink -f "$f")"; do
    [ "$alias" != "$f" ] && [ -e "$alias" ] && printf '%s\t%s\n' "$alias" "$f" >> "$tmp/aliases"
  done
done < "$tmp/unknown"
cut -f1 "$tmp/aliases" | sort -u | owners | sed 's/^\(.*\): \(\/.*\)$/\2\t\1/' > "$tmp/alias_owned"
# Map each alias's owner back to the file the build used.
awk -F'\t' 'NR==FNR { original[$1] = $2; next } ($1 in original) { print original[$1] "\t" $2 }' \
  "$tmp/aliases" "$tmp/alias_owned" >> "$tmp/owned"

# ---- Every file needs one owner inside the closure (one awk pass: closure, owners, files).
awk -F'\t' '
  FILENAME == ARGV[1] { in_closure[$1] = 1; next }
  FILENAME == ARGV[2] { owner_of[$1] = $2; next }
  !($1 in owner_of) { print "unowned\t" $1; next }
  {
    n = split(owner_of[$1], candidates, /, */)
    for (i = 1; i <= n; ++i) { sub(/:.*/, "", candidates[i]); if (candidates[i] in in_closure) next }
    print "uncovered\t" $1 "\t" candidates[1]
  }' "$tmp/closure" "$tmp/owned" "$tmp/files" > "$tmp/problems"
suggest() {  # the unversioned -dev package Debian provides for a versioned one, when there is one
  local owner=$1 plain
  plain=$(printf '%s' "$owner" | sed -E 's/^(.*[a-z])-?[0-9][0-9.]*(-dev)$/\1\2/')
  if [ "$plain" != "$owner" ] && apt-cache show "$plain" >/dev/null 2>&1; then echo "$plain"; else echo "$owner"; fi
}
missing=0
while IFS=$'\t' read -r kind f owner; do
  missing=1
  if [ "$kind" = unowned ]; then
    echo "missing: $f belongs to no Debian package (installed by hand?); install-deps.sh cannot provide it"
  else
    echo "missing: $f comes from $owner, which install-deps.sh does not pull in: add $(suggest "$owner")"
  fi
done < "$tmp/problems"
if [ $missing -ne 0 ]; then
  echo "check-deps: scripts/install-deps.sh misses packages the build uses (listed above)"
  exit 1
fi
echo "check-deps: all $(wc -l < "$tmp/files") system headers and libraries of $build come from $scripts's $(wc -l < "$tmp/listed") packages or what they pull in"
