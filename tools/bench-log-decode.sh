#!/usr/bin/env bash
# Log read + decode, side by side: bench_log_decode (hal::CandumpReader + generated
# dispatcher) and python-can + canmatrix on the same 1 M-frame log; 3 runs each, medians.
#   tools/bench-log-decode.sh [BUILD_DIR]     (default build/host-release; needs
#   cmake --build BUILD_DIR --target bench_log_decode in a Release build)
# FRAMES=N changes the log size, RUNS=N the repetitions.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/host-release}
frames=${FRAMES:-1000000}
runs=${RUNS:-3}
bench=$build/tests/bench/bench_log_decode
log=$build/tests/bench/bench_log_$frames.log
[ -x "$bench" ] || { echo "no $bench: build the bench_log_decode target first" >&2; exit 4; }

echo "load before: $(uptime)"
cpp_json=$("$bench" --frames="$frames" --log="$log" --benchmark_filter=BM_ReadDecodeLog \
           --benchmark_repetitions="$runs" --benchmark_min_time=1 --benchmark_format=json 2>/dev/null)
cpp=$(echo "$cpp_json" | /usr/bin/python3 -c '
import json, statistics, sys
runs = [b for b in json.load(sys.stdin)["benchmarks"] if b.get("run_type") == "iteration"]
print(statistics.median(b["frames_per_s"] for b in runs))')

py_rates=()
for _ in $(seq "$runs"); do
  py_rates+=("$(/usr/bin/python3 "$root/tests/bench/bench_log_decode.py" "$log" "$root/dbc/busrange.dbc" 2>/dev/null |
                /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["frames_per_s"])')")
done
py=$(printf '%s\n' "${py_rates[@]}" | sort -g | sed -n "$(( (runs + 1) / 2 ))p")
echo "load after: $(uptime)"
/usr/bin/python3 - "$cpp" "$py" "$frames" <<'EOF'
import sys
cpp, py, frames = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
print(f"{frames} frames: busrange {cpp / 1e6:.2f} M frames/s, python-can + canmatrix "
      f"{py / 1e3:.1f} k frames/s, ratio {cpp / py:.0f}x (targets: 5 M frames/s, 50x)")
EOF
