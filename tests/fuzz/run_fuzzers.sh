#!/usr/bin/env bash
# Builds and runs Stork's libFuzzer targets (docs/robustness.md):
#
#   tests/fuzz/run_fuzzers.sh DURATION_S [fuzz_config|fuzz_urdf|fuzz_mcap ...]
#
# Configures a clang build of tests/fuzz in build-fuzz/ (STORK_FUZZ_BUILD_DIR), builds the targets,
# and runs each for DURATION_S seconds on a copy of its seed corpus (tests/fuzz/corpus/<name>/).
# The targets run at the same time (STORK_FUZZ_PARALLEL=0: one after the other). Exit 0 only if no
# target crashed, leaked, timed out, ran out of memory or printed a sanitizer report; otherwise
# the reproducer's path and the report are printed and the exit code is 1 (2: bad usage/build).
set -uo pipefail

usage() { echo "usage: $0 DURATION_S [fuzz_config|fuzz_urdf|fuzz_mcap ...]" >&2; exit 2; }
[[ $# -ge 1 && "$1" =~ ^[1-9][0-9]*$ ]] || usage
duration="$1"; shift
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(fuzz_config fuzz_urdf fuzz_mcap)

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${STORK_FUZZ_BUILD_DIR:-$root/build-fuzz}"
cxx="${STORK_FUZZ_CXX:-clang++-14}"
jobs="${STORK_JOBS:-2}"
parallel="${STORK_FUZZ_PARALLEL:-1}"

say() { echo "run_fuzzers: $*"; }

declare -A corpus_of=([fuzz_config]=config [fuzz_urdf]=urdf [fuzz_mcap]=mcap)
declare -A max_len_of=([fuzz_config]=8192 [fuzz_urdf]=16384 [fuzz_mcap]=16384)
for t in "${targets[@]}"; do
  [[ -n "${corpus_of[$t]:-}" ]] || { echo "run_fuzzers: unknown target '$t'" >&2; usage; }
done

command -v "$cxx" >/dev/null || {
  echo "run_fuzzers: $cxx not found (Debian: apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 2; }

say "configuring $build with $cxx"
if ! cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" >"$build.configure.log" 2>&1; then
  cat "$build.configure.log" >&2; echo "run_fuzzers: configure failed" >&2; exit 2
fi
rm -f "$build.configure.log"
say "building ${targets[*]} (-j$jobs)"
if ! cmake --build "$build" --target "${targets[@]}" -j "$jobs" >"$build/build.log" 2>&1; then
  tail -50 "$build/build.log" >&2; echo "run_fuzzers: build failed (log: $build/build.log)" >&2; exit 2
fi

# Sanitizer settings: every report is fatal; a smaller ASan quarantine keeps RSS well under the
# -rss_limit_mb (yaml-cpp allocates a lot); symbolised stacks.
export ASAN_OPTIONS="detect_leaks=1:quarantine_size_mb=64:malloc_context_size=20:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
symbolizer="$(command -v llvm-symbolizer-14 || command -v llvm-symbolizer || true)"
[[ -n "$symbolizer" ]] && export ASAN_SYMBOLIZER_PATH="$symbolizer"

run_one() {  # run_one TARGET: fuzz on a fresh copy of the corpus; log in $build/run/TARGET/log
  local t="$1" dir="$build/run/$1"
  rm -rf "$dir"; mkdir -p "$dir/corpus" "$dir/artifacts"
  cp "$here/corpus/${corpus_of[$t]}/"* "$dir/corpus/"
  "$build/$t" -max_total_time="$duration" -rss_limit_mb=2048 -timeout=10 \
    -max_len="${max_len_of[$t]}" -dict="$here/dict/${corpus_of[$t]}.dict" \
    -artifact_prefix="$dir/artifacts/" -print_final_stats=1 "$dir/corpus" >"$dir/log" 2>&1
}

say "fuzzing ${targets[*]} for ${duration} s each$([[ "$parallel" == 1 ]] && echo ", in parallel")"
declare -A rc_of=()
if [[ "$parallel" == 1 ]]; then
  declare -A pid_of=()
  for t in "${targets[@]}"; do run_one "$t" & pid_of[$t]=$!; done
  for t in "${targets[@]}"; do wait "${pid_of[$t]}"; rc_of[$t]=$?; done
else
  for t in "${targets[@]}"; do run_one "$t"; rc_of[$t]=$?; done
fi

failed=0
for t in "${targets[@]}"; do
  dir="$build/run/$t"
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)"
  cov="$(grep -oE 'cov: [0-9]+' "$dir/log" | tail -1)"
  mapfile -t repro < <(find "$dir/artifacts" -type f \( -name 'crash-*' -o -name 'leak-*' \
                         -o -name 'timeout-*' -o -name 'oom-*' \) | sort)
  if [[ "${rc_of[$t]}" -ne 0 || ${#repro[@]} -gt 0 ]] ||
     grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$dir/log"; then
    failed=1
    echo "run_fuzzers: FAIL $t (exit ${rc_of[$t]}, ${runs:-?} runs, ${cov:-cov: ?})"
    grep -E 'ERROR:|SUMMARY:|runtime error:|fuzz_(config|urdf|mcap):' "$dir/log" | head -20 | sed 's/^/    /'
    grep -E '^ +#[0-9]+ ' "$dir/log" | head -25 | sed 's/^/    /'
    for r in "${repro[@]}"; do
      echo "    reproducer: $r"
      echo "    reproduce:  $build/$t $r"
    done
    echo "    full log:   $dir/log"
  else
    echo "run_fuzzers: ok   $t (${runs:-?} runs, ${cov:-cov: ?}, no crash, leak or sanitizer report)"
  fi
done
exit "$failed"
