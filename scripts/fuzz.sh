#!/usr/bin/env bash
# Runs each fuzz target (fuzz/) for a bounded time on a scratch copy of its seed corpus
# (fuzz/corpus/TARGET), so that a run never grows the repository's corpus. Fails on any crash,
# sanitizer report, leak or hang (an input that takes over 10 s); the input that did it is kept
# as BUILD/fuzz-artifacts/TARGET-*. The sweep target is Python (scripts/fuzz-sweep.py, on
# python/drape/sweep.py's reader, with $PYTHON, /usr/bin/python3 by default; FUZZ_SEED picks
# its seed, 1 by default). Usage: scripts/fuzz.sh BUILD SECONDS [TARGET...]
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: scripts/fuzz.sh BUILD SECONDS [TARGET...]}
seconds=${2:?usage: scripts/fuzz.sh BUILD SECONDS [TARGET...]}
shift 2
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scene obj run_record checkpoint sweep)

max_len() {
  case "$1" in
    scene) echo 4096 ;;  # the largest scene with its overrides is about 1.2 KB
    checkpoint) echo 65536 ;;  # the seeds (small scenes' checkpoints) are 10-40 KB
    obj) echo 4096 ;;    # small meshes: the checks are linear, big files only slow the run
    *) echo 1024 ;;
  esac
}

failed=0
passed=0
for t in "${targets[@]}"; do
  if [ "$t" = sweep ]; then
    mkdir -p "$build/fuzz-work" "$build/fuzz-artifacts"
    rm -f "$build/fuzz-artifacts/sweep-"*
    if "${PYTHON:-/usr/bin/python3}" scripts/fuzz-sweep.py "$seconds" --seed "${FUZZ_SEED:-1}" \
        --artifacts "$build/fuzz-artifacts" --work "$build/fuzz-work"; then
      passed=$((passed + 1))
    else
      echo "fuzz: sweep: FAILED; inputs: $(ls "$build/fuzz-artifacts" | grep '^sweep-' | tr '\n' ' ')"
      failed=$((failed + 1))
    fi
    continue
  fi
  fuzzer="$build/fuzz/${t}_fuzzer"
  [ -x "$fuzzer" ] || { echo "fuzz: $t: $fuzzer is not built" >&2; exit 1; }
  work="$build/fuzz-work/$t"
  artifacts="$build/fuzz-artifacts"
  rm -rf "$work"
  rm -f "$artifacts/$t-"*
  mkdir -p "$work/corpus" "$artifacts"
  cp fuzz/corpus/"$t"/* "$work/corpus/"
  options=(-max_total_time="$seconds" -timeout=10 -max_len="$(max_len "$t")" -rss_limit_mb=2048
           -detect_leaks=1 -print_final_stats=1 -artifact_prefix="$artifacts/$t-")
  [ -f "fuzz/$t.dict" ] && options+=(-dict="fuzz/$t.dict")
  log="$work/fuzz.log"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$fuzzer" "${options[@]}" "$work/corpus" >"$log" 2>&1
  rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  if [ $rc -ne 0 ]; then
    tail -n 60 "$log"
    echo "fuzz: $t: FAILED (exit $rc) after ${runs:-?} runs; inputs: $(ls "$artifacts" | grep "^$t-" | tr '\n' ' ')"
    failed=$((failed + 1))
  else
    passed=$((passed + 1))
    echo "fuzz: $t: ${seconds} s, ${runs:-?} runs, corpus $(ls "$work/corpus" | wc -l) inputs: no crash, leak or hang"
  fi
done
echo "fuzz: $passed passed, $failed failed"
[ $failed -eq 0 ]
