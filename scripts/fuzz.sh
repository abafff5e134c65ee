#!/usr/bin/env bash
# Fuzzes every reader of user files with libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer
# (fuzz/README.md). Usage:
#   scripts/fuzz.sh SECONDS [TARGET...]   run each target (default: all) for SECONDS
#   scripts/fuzz.sh --replay [TARGET...]   run each target once over its seeds and regression
#                                          inputs (fuzz/corpus, fuzz/regressions), no fuzzing
#   scripts/fuzz.sh --counts               print the executions so far per target
# Builds with Debian's clang 14 into build-fuzz/ (ILME_FUZZ_DIR overrides). Each target's corpus
# grows in build-fuzz/corpus/NAME; a crash, leak, timeout or out-of-memory input is saved in
# build-fuzz/artifacts/NAME/ and makes the script exit 1 once every target has run. The
# executions of every run are added to build-fuzz/counts.tsv.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="${ILME_FUZZ_DIR:-$root/build-fuzz}"
counts="$work/counts.tsv"

usage() { sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

print_counts() {
  if [ ! -f "$counts" ]; then
    echo "fuzz: no runs recorded in $counts yet"
    return
  fi
  awk -F'\t' '{ runs[$1] += 1; execs[$1] += $2; secs[$1] += $3; bad[$1] += $4 }
    END {
      printf "%-20s %6s %14s %10s %10s %9s\n", "target", "runs", "executions", "seconds", "exec/s", "findings"
      for (t in execs) printf "%-20s %6d %14d %10d %10d %9d\n", t, runs[t], execs[t], secs[t],
        (secs[t] > 0 ? execs[t] / secs[t] : 0), bad[t]
    }' "$counts" | (read -r header; echo "$header"; sort)
}

mode=fuzz
seconds=0
case "${1:-}" in
  -h | --help | "") usage; [ -n "${1:-}" ]; exit $? ;;
  --counts) print_counts; exit 0 ;;
  --replay) mode=replay; shift ;;
  *)
    if ! [[ "$1" =~ ^[0-9]+$ ]] || [ "$1" -lt 1 ]; then
      echo "fuzz: SECONDS must be a whole number of seconds, got '$1'" >&2
      exit 2
    fi
    seconds="$1"
    shift
    ;;
esac

clang_cxx="$(command -v clang++-14 || command -v clang++ || true)"
clang_c="$(command -v clang-14 || command -v clang || true)"
if [ -z "$clang_cxx" ] || [ -z "$clang_c" ]; then
  echo "fuzz: needs clang 14 and libFuzzer: apt-get install clang-14 libfuzzer-14-dev" \
       "(scripts/install-deps.sh installs them)" >&2
  exit 1
fi
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$work" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$clang_cxx" -DCMAKE_C_COMPILER="$clang_c" "${launcher[@]}" \
  -DILME_FUZZ=ON -DILME_BUILD_TESTS=OFF -DILME_BUILD_BENCH=OFF >/dev/null
cmake --build "$work" --target ilme_fuzz --parallel "$(nproc)"

all_targets=()
for source in "$root"/fuzz/fuzz_*.cpp; do
  name="$(basename "$source" .cpp)"
  all_targets+=("${name#fuzz_}")
done
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=("${all_targets[@]}"); fi
for t in "${targets[@]}"; do
  if [ ! -x "$work/fuzz/fuzz_$t" ]; then
    echo "fuzz: no target '$t'; the targets are: ${all_targets[*]}" >&2
    exit 2
  fi
done

# Leaks are findings; Qt and FFmpeg keep a few process-lifetime allocations that are not.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/fuzz/lsan.supp:print_suppressions=0}"
export QT_QPA_PLATFORM=offscreen

failed=()
for t in "${targets[@]}"; do
  exe="$work/fuzz/fuzz_$t"
  seeds="$root/fuzz/corpus/$t"
  regressions="$root/fuzz/regressions/$t"
  corpus="$work/corpus/$t"
  artifacts="$work/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  inputs=("$corpus")
  [ -d "$seeds" ] && inputs+=("$seeds")
  [ -d "$regressions" ] && inputs+=("$regressions")
  log="$work/logs/$t.log"
  mkdir -p "$(dirname "$log")"
  # Text formats: inputs up to 16 KiB hold every structure a reader walks (many rows, long lines,
  # deep JSON) at 10-30 times the executions per second of 256 KiB ones; containers need more.
  case "$t" in
    gpmf | video_probe | sensor_zip | sensor_folder | character | animation_file | runtime_animation)
      max_len=262144 ;;
    *) max_len=16384 ;;
  esac
  options=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len="$max_len"
           -print_final_stats=1 -artifact_prefix="$artifacts/" -close_fd_mask=1)
  [ -f "$root/fuzz/dictionaries/$t.dict" ] && options+=(-dict="$root/fuzz/dictionaries/$t.dict")
  started=$(date +%s)
  rc=0
  if [ "$mode" = replay ]; then
    files=()
    for d in "${inputs[@]:1}"; do
      while IFS= read -r -d '' f; do files+=("$f"); done < <(find "$d" -type f -print0)
    done
    if [ ${#files[@]} -eq 0 ]; then
      echo "fuzz: $t has no seeds" >&2
      failed+=("$t")
      continue
    fi
    "$exe" "${options[@]}" -runs=1 "${files[@]}" >"$log" 2>&1 || rc=$?
    printf "%-20s %5d inputs  %s\n" "$t" "${#files[@]}" "$([ $rc -eq 0 ] && echo ok || echo FAILED)"
  else
    "$exe" "${options[@]}" -max_total_time="$seconds" "${inputs[@]}" >"$log" 2>&1 || rc=$?
    execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
    execs="${execs:-0}"
    elapsed=$(( $(date +%s) - started ))
    printf "%s\t%s\t%s\t%s\n" "$t" "$execs" "$elapsed" "$([ $rc -eq 0 ] && echo 0 || echo 1)" >>"$counts"
    printf "%-20s %12s executions in %4d s  %s\n" "$t" "$execs" "$elapsed" \
      "$([ $rc -eq 0 ] && echo ok || echo FINDING)"
  fi
  if [ $rc -ne 0 ]; then
    failed+=("$t")
    grep -m1 -E "ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|deadly signal|Timeout|out-of-memory" "$log" >&2 || true
    echo "  log: $log; input: $(ls -t "$artifacts" | head -1 | sed "s|^|$artifacts/|")" >&2
  fi
done

if [ "$mode" = fuzz ]; then
  echo
  echo "executions so far ($counts):"
  print_counts
fi
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no crash, leak or timeout in ${#targets[@]} target(s)"
