#!/usr/bin/env bash
# Fuzzes every reader of user files with libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer
# (fuzz/README.md). Usage:
#   scripts/fuzz.sh SECONDS [TARGET...]   run each target (default: all) for SECONDS
#   scripts/fuzz.sh --replay [TARGET...]   run each target once over its seeds and regression
#                                          inputs (fuzz/corpus, fuzz/regressions), no fuzzing
#   scripts/fuzz.sh --counts               print the executions so far per target (fuzz/ledger.tsv)
# Builds with Debian's clang 14 into build-fuzz/ (ILME_FUZZ_DIR overrides). Each target's corpus
# grows in build-fuzz/corpus/NAME; a crash, leak, timeout or out-of-memory input is saved in
# build-fuzz/artifacts/NAME/ and makes the script exit 1 once every target has run. Every run's
# executions, seconds and findings are added to fuzz/ledger.tsv under the commit fuzzed and the
# day (UTC): commit the ledger with your work, so counts add up across machines.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="${ILME_FUZZ_DIR:-$root/build-fuzz}"
ledger="$root/fuzz/ledger.tsv"
goal=10000000  # executions per target with no finding (issue 16)

usage() { sed -n '2,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

# The commit whose readers are fuzzed; "+" when the readers or targets differ from it.
fuzzed_commit() {
  local commit
  commit="$(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
  if ! git -C "$root" diff --quiet HEAD -- src include fuzz ':(exclude)fuzz/ledger.tsv' \
      2>/dev/null; then
    commit="$commit+"
  fi
  echo "$commit"
}

# Adds one run to the ledger: runs of the same target, commit and day share a row. The ledger is
# rewritten through a temporary file and renamed, so an interrupted write leaves the old one.
add_to_ledger() {
  local target="$1" execs="$2" secs="$3" findings="$4" commit="$5" day tmp
  day="$(date -u +%F)"
  tmp="$ledger.tmp-$$"
  {
    if [ -f "$ledger" ]; then cat "$ledger"; else
      printf "# Fuzzing ledger (scripts/fuzz.sh): one row per target, commit fuzzed and day (UTC).\n"
      printf "# commit: git HEAD when fuzzed, + when its readers had uncommitted changes.\n"
      printf "target\texecutions\tseconds\tfindings\tcommit\tdate\n"
    fi
  } | awk -F'\t' -v OFS='\t' -v t="$target" -v e="$execs" -v s="$secs" -v f="$findings" \
        -v c="$commit" -v d="$day" '
      /^#/ || $1 == "target" { print; next }
      $1 == t && $5 == c && $6 == d {
        $2 = sprintf("%.0f", $2 + e); $3 = sprintf("%.0f", $3 + s); $4 += f; done = 1 }
      { print }
      END { if (!done) print t, e, s, f, c, d }' >"$tmp"
  mv "$tmp" "$ledger"
}

print_counts() {
  if [ ! -f "$ledger" ]; then
    echo "fuzz: no runs recorded in $ledger yet"
    return
  fi
  awk -F'\t' -v goal="$goal" '
    /^#/ || $1 == "target" { next }
    { execs[$1] += $2; secs[$1] += $3; bad[$1] += $4; rows[$1] += 1
      if ($6 >= last[$1]) { last[$1] = $6; commit[$1] = $5 } }
    END {
      printf "%-18s %13s %9s %8s %8s  %-10s %s\n", "target", "executions", "seconds", "exec/s",
        "findings", "last day", "last commit"
      for (t in execs) {
        # %.0f, not %d: the %d of mawk stops at 2^31 - 1.
        printf "%-18s %13.0f %9.0f %8.0f %8d  %-10s %s\n", t, execs[t], secs[t],
          (secs[t] > 0 ? execs[t] / secs[t] : 0), bad[t], last[t], commit[t] | "sort"
        if (execs[t] >= goal) reached += 1
        total += execs[t]; n += 1
      }
      close("sort")
      printf "%.0f executions in all; %d of %d targets at %.0f or more\n", total, reached, n, goal
    }' "$ledger"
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
  commit="$(fuzzed_commit)"  # before the run: what the binary was built from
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
    # 72: stopped by SIGINT or SIGTERM (libFuzzer's -interrupted_exitcode), not a finding.
    outcome=ok
    if [ $rc -eq 72 ]; then outcome=interrupted; rc=0; elif [ $rc -ne 0 ]; then outcome=FINDING; fi
    add_to_ledger "$t" "$execs" "$elapsed" "$([ $rc -eq 0 ] && echo 0 || echo 1)" "$commit"
    printf "%-20s %12s executions in %4d s  %s\n" "$t" "$execs" "$elapsed" "$outcome"
  fi
  if [ $rc -ne 0 ]; then
    failed+=("$t")
    grep -m1 -E "ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|deadly signal|Timeout|out-of-memory" "$log" >&2 || true
    echo "  log: $log; input: $(ls -t "$artifacts" | head -1 | sed "s|^|$artifacts/|")" >&2
  fi
done

if [ "$mode" = fuzz ]; then
  echo
  echo "executions so far ($ledger):"
  print_counts
fi
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no crash, leak or timeout in ${#targets[@]} target(s)"
