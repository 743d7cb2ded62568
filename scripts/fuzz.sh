#!/usr/bin/env bash
# Run every cargo-fuzz target for SECONDS each (default 180), one after another on one core.
#
#   scripts/fuzz.sh [SECONDS] [TARGET ...]
#
# Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`). The corpus grows in
# fuzz/corpus/TARGET (not in git), seeded from fuzz/seeds/TARGET; a crashing input lands in
# fuzz/artifacts/TARGET/. Copy it to fuzz/regressions/TARGET/<bug-name> so that the stable test
# crates/eells-cli/tests/fuzz_regressions.rs replays it. A summary (executions, seconds, corpus
# size, crashes per target) is printed at the end and written to fuzz/last-run.tsv.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"

seconds=${1:-180}
shift || true
all=(problem_json problem_structured keys_csv ik_csv hints_csv hint_png container_decode
     container_roundtrip result_json mesh_obj mesh_ply markers_csv)
[[ $# -gt 0 ]] && targets=("$@") || targets=("${all[@]}")

# -O: optimised; debug assertions on, so that integer overflow and the like panic.
cargo +nightly fuzz build -O --debug-assertions
bin=target/x86_64-unknown-linux-gnu/release

summary=last-run.tsv
printf 'target\texecutions\tseconds\tcorpus\tcrashes\n' >"$summary"
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t" "seeds/$t"
    log=$(mktemp)
    status=0
    # rss/malloc limit 2 GiB, 10 s per input: an OOM or a hang is a finding like a crash.
    "$bin/$t" "corpus/$t" "seeds/$t" \
        -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=8192 \
        -artifact_prefix="artifacts/$t/" -print_final_stats=1 >"$log" 2>&1 || status=$?
    execs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo 0)
    secs=$(grep -oE 'Done [0-9]+ runs in [0-9]+ second' "$log" | grep -oE 'in [0-9]+' | grep -oE '[0-9]+' || echo "$seconds")
    corpus=$(find "corpus/$t" -type f | wc -l)
    crashes=$(find "artifacts/$t" -type f | wc -l)
    printf '%s\t%s\t%s\t%s\t%s\n' "$t" "$execs" "$secs" "$corpus" "$crashes" | tee -a "$summary"
    if [[ $status -ne 0 ]]; then
        echo "  $t stopped with status $status; last lines of its log:" >&2
        grep -E 'ERROR|panicked|SUMMARY|Test unit written' "$log" | head -5 >&2 || true
    fi
    rm -f "$log"
done
column -t "$summary"
