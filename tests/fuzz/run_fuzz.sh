#!/usr/bin/env bash
# Runs recording_fuzz with the sanitizer-built tools in DIR (build/sanitized/bin); refuses to
# run (and fails) when they are not built, rather than fuzzing tools without sanitizers.
set -euo pipefail
dir="$1"; shift
for exe in efctl recording_fuzz; do
  if [[ ! -x "$dir/$exe" ]]; then
    echo "run_fuzz: $dir/$exe is not built; build the sanitizer tools first: cmake --build build --target sanitized_tools (./edgeflight test does)" >&2
    exit 1
  fi
done
exec "$dir/recording_fuzz" --efctl "$dir/efctl" "$@"
