#!/usr/bin/env bash
# compare_cyclictest.sh: measures wake-up latency of cyclictest and of our loop (default:
# the controller itself, iiwa-mpc-bringup --transport sim: MPC ticks in the real loop) on the same machine, same SCHED_FIFO priority, same CPU, 1 ms period, first with
# the other core idle, then with `stress-ng --cpu 1` pinned to the other core; reduces both
# cyclictest-format histograms with the same parser (iiwa-rt-hist) and prints a markdown table
# of p50 / p99 / p99.9 / max and the ratio ours / cyclictest. Everything (histograms, JSON,
# table.md) goes to the results folder.
#
# The loop command is a template (option --loop-cmd or env IIWA_LOOP_CMD) with placeholders
# {cycles} {prio} {cpu} {bins} {json} {hist}; it must write the JSON report (keys as
# iiwa-rt-probe: cycles, deadline_misses, wakeup_us{p50,p99,p999,max,...}, page_faults, ...) to
# {json} and, preferably, the histogram in cyclictest -h format to {hist} (without it the table
# uses the JSON's wakeup_us). E.g. later:
#   IIWA_LOOP_CMD='build/bin/iiwa-mpc-bringup --transport sim --cycles {cycles} --priority {prio} --cpu {cpu}
#                  --json {json} --histogram {hist}' tools/jitter/compare_cyclictest.sh
#
# Two phases, both by default: measuring (bash, cyclictest, the loop, stress-ng; nothing else, so it
# runs in the HIL VM's busybox initramfs: --measure-only) and reducing the raw files of a results
# folder (iiwa-rt-hist and /usr/bin/python3: --reduce-only, e.g. on the host after the VM run).
set -euo pipefail

usage() {
  cat <<USAGE
usage: $0 [options]
  --cycles N      cycles per tool and load (default 20000; 1 ms period, so N/1000 seconds)
  --rounds R      alternate the two tools R times with N/R cycles each (default 4)
  --prio P        SCHED_FIFO priority for both (default 80)
  --interval-us I period of both tools in us (default 1000; cyclictest -i I, placeholder {rate} = 1e6/I Hz)
  --cpu C         CPU both measuring threads are pinned to (default: the last CPU)
  --load-cpu L    CPU for the stress-ng load (default: another CPU than C)
  --bins B        histogram bins, 1 us each (default 10000)
  --out DIR       results folder (default results/jitter)
  --build DIR     build folder with bin/iiwa-rt-probe and bin/iiwa-rt-hist (default build, env IIWA_BUILD_DIR)
  --loop L        mpc (default: iiwa-mpc-bringup --transport sim, the controller's loop with its MPC ticks)
                  or probe (iiwa-rt-probe: the same rt/ loop with no compute)
  --loop-cmd CMD  our loop command template (overrides --loop; env IIWA_LOOP_CMD)
  --loop-name S   its name in the table (default: first word of the command)
  --no-stress     only the idle runs
  --measure-only  run the tools and keep the raw files (histograms, JSON, meta.txt, run.env), no reduction
  --reduce-only   reduce the raw files already in --out (written by --measure-only, e.g. in a VM)
USAGE
}

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cycles=20000
rounds=4
prio=80
ncpu=$(nproc --all)
cpu=$((ncpu - 1))
load_cpu=""
bins=10000
out="results/jitter"
build="${IIWA_BUILD_DIR:-$root/build}"
loop_cmd="${IIWA_LOOP_CMD:-}"
loop_name=""
loop_kind=mpc
stress=1
interval_us=1000
measure=1
reduce=1

die() { echo "compare_cyclictest: $*" >&2; exit 2; }
is_uint() { [[ "$1" =~ ^[0-9]+$ ]]; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --cycles) cycles="${2:-}"; shift 2 ;;
    --prio) prio="${2:-}"; shift 2 ;;
    --cpu) cpu="${2:-}"; shift 2 ;;
    --load-cpu) load_cpu="${2:-}"; shift 2 ;;
    --bins) bins="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --build) build="${2:-}"; shift 2 ;;
    --loop-cmd) loop_cmd="${2:-}"; shift 2 ;;
    --rounds) rounds="${2:-}"; shift 2
              [[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "compare_cyclictest: --rounds must be a positive integer" >&2; exit 2; } ;;
    --loop) loop_kind="${2:-}"; shift 2
            [[ "$loop_kind" == mpc || "$loop_kind" == probe ]] || { echo "compare_cyclictest: --loop must be mpc or probe" >&2; exit 2; } ;;
    --loop-name) loop_name="${2:-}"; shift 2 ;;
    --no-stress) stress=0; shift ;;
    --interval-us) interval_us="${2:-}"; shift 2 ;;
    --measure-only) reduce=0; shift ;;
    --reduce-only) measure=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done

is_uint "$cycles" && (( cycles >= 1 )) || die "--cycles must be a positive integer (got '$cycles')"
is_uint "$prio" && (( prio >= 1 && prio <= 99 )) || die "--prio must be 1..99 (got '$prio')"
is_uint "$cpu" && (( cpu < ncpu )) || die "--cpu must be 0..$((ncpu - 1)) (got '$cpu')"
is_uint "$bins" && (( bins >= 1 )) || die "--bins must be a positive integer (got '$bins')"
is_uint "$interval_us" && (( interval_us >= 100 && interval_us <= 1000000 )) || die "--interval-us must be 100..1000000 (got '$interval_us')"
(( measure || reduce )) || die "--measure-only and --reduce-only exclude each other"
if [[ -z "$load_cpu" ]]; then  # another CPU than the measured one where there is one
  load_cpu=0
  [[ "$cpu" == 0 ]] && (( ncpu > 1 )) && load_cpu=1
fi
is_uint "$load_cpu" && (( load_cpu < ncpu )) || die "--load-cpu must be 0..$((ncpu - 1)) (got '$load_cpu')"

# ---- required tools ----
missing=0
if (( measure )) && ! command -v cyclictest >/dev/null; then
  echo "compare_cyclictest: cyclictest not found (Debian package rt-tests: apt-get install rt-tests)" >&2; missing=1
fi
if (( measure && stress )) && ! command -v stress-ng >/dev/null; then
  echo "compare_cyclictest: stress-ng not found (apt-get install stress-ng, or run with --no-stress)" >&2; missing=1
fi
python=/usr/bin/python3
hist_tool="$build/bin/iiwa-rt-hist"
if (( reduce )); then
  [[ -x "$python" ]] || { echo "compare_cyclictest: $python not found (or run with --measure-only)" >&2; missing=1; }
  [[ -x "$hist_tool" ]] || { echo "compare_cyclictest: $hist_tool not built (cmake --build $build --target iiwa-rt-hist iiwa-rt-probe)" >&2; missing=1; }
fi
if (( !measure )); then
  :  # reducing only: the loop is not run
elif [[ -z "$loop_cmd" && "$loop_kind" == mpc ]]; then
  mpc="$build/bin/iiwa-mpc-bringup"
  [[ -x "$mpc" ]] || { echo "compare_cyclictest: $mpc not built" >&2; missing=1; }
  loop_cmd="$mpc --transport sim --rt enforce --max-deadline-miss-ratio 1 --rate {rate} --cycles {cycles} --priority {prio} --cpu {cpu} --warmup-cycles 1000 --report {json} --histogram {hist}"
fi
if (( measure )) && [[ -z "$loop_cmd" ]]; then
  probe="$build/bin/iiwa-rt-probe"
  [[ -x "$probe" ]] || { echo "compare_cyclictest: $probe not built" >&2; missing=1; }
  loop_cmd="$probe --rt enforce --period-us {period_us} --cycles {cycles} --priority {prio} --cpu {cpu} --hist-bins {bins} --json {json} --histogram {hist}"
fi
(( missing == 0 )) || exit 3
(( cycles >= rounds )) || { echo "compare_cyclictest: --cycles must be >= --rounds" >&2; exit 2; }
round_cycles=$(( cycles / rounds ))
if (( measure )); then
  [[ -n "$loop_name" ]] || loop_name="$(basename "${loop_cmd%% *}")"
  (( ncpu >= 2 )) || echo "compare_cyclictest: note: only one CPU, the load shares the measuring CPU" >&2
  [[ "$(id -u)" == 0 ]] || echo "compare_cyclictest: note: not root; SCHED_FIFO/mlockall may fail" >&2
fi

mkdir -p "$out"
stress_pid=""
stop_stress() {
  if [[ -n "$stress_pid" ]]; then
    kill "$stress_pid" 2>/dev/null || true
    wait "$stress_pid" 2>/dev/null || true
    stress_pid=""
  fi
}
trap stop_stress EXIT INT TERM

run_round() {  # $1 = scenario, $2 = round index: one cyclictest run then one run of our loop
  local s="$1" r="$2"
  local ct_hist="$out/cyclictest_${s}_r$r.hist" our_hist="$out/ours_${s}_r$r.hist" our_json="$out/ours_${s}_r$r.json"
  rm -f "$ct_hist" "$our_hist" "$our_json"
  echo "[$s, round $r/$rounds] cyclictest -m -p $prio -i $interval_us -l $round_cycles -h $bins -q -a $cpu" >&2
  cyclictest -m -p "$prio" -i "$interval_us" -l "$round_cycles" -h "$bins" -q -a "$cpu" >"$ct_hist" 2>"$out/cyclictest_$s.stderr" ||
    die "cyclictest failed (see $out/cyclictest_$s.stderr)"
  local cmd="$loop_cmd"
  cmd="${cmd//\{cycles\}/$round_cycles}"; cmd="${cmd//\{prio\}/$prio}"; cmd="${cmd//\{cpu\}/$cpu}"
  cmd="${cmd//\{bins\}/$bins}"; cmd="${cmd//\{json\}/$our_json}"; cmd="${cmd//\{hist\}/$our_hist}"
  cmd="${cmd//\{period_us\}/$interval_us}"; cmd="${cmd//\{rate\}/$(( 1000000 / interval_us ))}"
  echo "[$s, round $r/$rounds] $cmd" >&2
  bash -c "$cmd" 2>"$out/ours_$s.stderr" || die "loop command failed (exit $?; see $out/ours_$s.stderr)"
  [[ -s "$our_json" ]] || die "loop command wrote no JSON to $our_json"
}

# Both tools alternate in `rounds` rounds of cycles/rounds each, so that both see the same slow drift of
# this machine's noise (a VM's stalls come and go over tens of seconds); the rounds' histograms are
# summed by the same parser (iiwa-rt-hist), and our JSON reports are summed (cycles, misses, faults).
measure_pair() {  # $1 = scenario name
  local r
  for ((r = 1; r <= rounds; r++)); do run_round "$1" "$r"; done
}
reduce_pair() {  # $1 = scenario name: the rounds' raw files -> *_$s.summary.json and ours_$s.json
  local s="$1" r
  local ct=() ours=() jsons=()
  for ((r = 1; r <= rounds; r++)); do
    [[ -s "$out/cyclictest_${s}_r$r.hist" && -s "$out/ours_${s}_r$r.json" ]] ||
      die "$out has no raw files of $s round $r (cyclictest_${s}_r$r.hist, ours_${s}_r$r.json)"
    ct+=("$out/cyclictest_${s}_r$r.hist")
    [[ -s "$out/ours_${s}_r$r.hist" ]] && ours+=("$out/ours_${s}_r$r.hist")
    jsons+=("$out/ours_${s}_r$r.json")
  done
  "$hist_tool" "${ct[@]}" >"$out/cyclictest_$s.summary.json"
  if (( ${#ours[@]} == rounds )); then
    "$hist_tool" "${ours[@]}" >"$out/ours_$s.summary.json"
  else
    echo '{}' >"$out/ours_$s.summary.json"
  fi
  "$python" - "$out/ours_$s.json" "${jsons[@]}" <<'PY'
import json, sys
out, files = sys.argv[1], sys.argv[2:]
docs = [json.load(open(f)) for f in files]
merged = dict(docs[0])
def add(path):
    vals = []
    for d in docs:
        v = d
        for k in path:
            v = v.get(k, {}) if isinstance(v, dict) else {}
        vals.append(v if isinstance(v, (int, float)) else 0)
    node = merged
    for k in path[:-1]:
        node[k] = dict(node.get(k, {}))
        node = node[k]
    node[path[-1]] = sum(vals)
for p in (["cycles"], ["deadline_misses"], ["overruns"], ["page_faults", "minor"], ["page_faults", "major"],
          ["context_switches", "voluntary"], ["context_switches", "involuntary"], ["allocations"]):
    add(p)
merged["rounds"] = len(docs)
json.dump(merged, open(out, "w"), indent=2)
PY
}

if (( measure )); then
  scenarios=(idle)
  measure_pair idle
  if (( stress )); then
    echo "[stress] stress-ng --cpu 1 --taskset $load_cpu" >&2
    stress-ng --cpu 1 --taskset "$load_cpu" --quiet >"$out/stress-ng.log" 2>&1 &
    stress_pid=$!
    sleep 1
    kill -0 "$stress_pid" 2>/dev/null || die "stress-ng did not start (see $out/stress-ng.log)"
    measure_pair stress
    stop_stress
    scenarios+=(stress)
  fi
  {
    echo "machine: $(uname -srm), $(nproc --all) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
    echo "kernel preempt: $(uname -v | grep -o 'PREEMPT[_A-Z]*' | head -1 || true)"
    echo "cycles=$cycles (in $rounds alternating rounds) prio=$prio cpu=$cpu load_cpu=$load_cpu bins=$bins interval_us=$interval_us"
    echo "loop: $loop_cmd"
  } >"$out/meta.txt"
  # What the reduction needs to find the raw files (read back by --reduce-only).
  printf 'rounds=%s\nscenarios=%s\nloop_name=%s\n' "$rounds" "${scenarios[*]}" "$loop_name" >"$out/run.env"
fi
(( reduce )) || { echo "raw results in $out/ (reduce them with --reduce-only --out $out)" >&2; exit 0; }

if (( !measure )); then
  [[ -s "$out/run.env" && -s "$out/meta.txt" ]] || die "$out has no run.env/meta.txt (not written by --measure-only?)"
  rounds="$(sed -n 's/^rounds=//p' "$out/run.env")"
  read -r -a scenarios <<<"$(sed -n 's/^scenarios=//p' "$out/run.env")"
  loop_name="$(sed -n 's/^loop_name=//p' "$out/run.env")"
  [[ "$rounds" =~ ^[1-9][0-9]*$ && ${#scenarios[@]} -gt 0 ]] || die "$out/run.env is malformed"
fi
for s in "${scenarios[@]}"; do reduce_pair "$s"; done

"$python" - "$out" "$loop_name" "${scenarios[@]}" <<'PY'
import json, sys, os
out, name, scenarios = sys.argv[1], sys.argv[2], sys.argv[3:]
def load(p):
    with open(p) as f:
        return json.load(f)
rows, summary = [], {}
metrics = [("p50", "p50"), ("p99", "p99"), ("p99.9", "p999"), ("max", "max")]
lines = [f"| load | metric | cyclictest (us) | {name} (us) | {name} / cyclictest |", "|---|---|---:|---:|---:|"]
notes = []
for s in scenarios:
    ct = load(os.path.join(out, f"cyclictest_{s}.summary.json"))
    ours_hist = load(os.path.join(out, f"ours_{s}.summary.json"))
    ours_json = load(os.path.join(out, f"ours_{s}.json"))
    ours = ours_hist if ours_hist else ours_json.get("wakeup_us", {})
    src = "histogram" if ours_hist else "json wakeup_us"
    summary[s] = {"cyclictest": ct, "ours": ours, "ours_source": src,
                  "deadline_misses": ours_json.get("deadline_misses"),
                  "page_faults": ours_json.get("page_faults"),
                  "context_switches": ours_json.get("context_switches")}
    for label, key in metrics:
        a, b = ct.get(key), ours.get(key)
        ratio = f"{b / a:.2f}" if isinstance(a, (int, float)) and isinstance(b, (int, float)) and a > 0 else "n/a"
        fmt = lambda v: f"{v:g}" if isinstance(v, (int, float)) else "n/a"
        lines.append(f"| {s} | {label} | {fmt(a)} | {fmt(b)} | {ratio} |")
    pf = ours_json.get("page_faults", {})
    cs = ours_json.get("context_switches", {})
    notes.append(f"- {s}: cyclictest {ct.get('count')} samples, {ct.get('overflows')} overflows, min {ct.get('min')} avg {ct.get('avg')} us; "
                 f"{name} {ours_json.get('cycles')} cycles, {ours.get('overflows', 'n/a')} overflows, min {ours.get('min')} avg {ours.get('avg')} us, "
                 f"deadline misses {ours_json.get('deadline_misses')}, page faults minor/major {pf.get('minor')}/{pf.get('major')}, "
                 f"ctx switches vol/invol {cs.get('voluntary')}/{cs.get('involuntary')} (loop thread); our numbers from {src}")
with open(os.path.join(out, "meta.txt")) as f:
    meta = f.read().strip().splitlines()
text = "\n".join(["Wake-up latency, same period for both tools (see interval_us below; both reduced by iiwa-rt-hist from cyclictest -h histograms, nearest-rank, 1 us bins)", ""]
                 + lines + [""] + notes + [""] + ["- " + m for m in meta]) + "\n"
with open(os.path.join(out, "table.md"), "w") as f:
    f.write(text)
with open(os.path.join(out, "summary.json"), "w") as f:
    json.dump(summary, f, indent=2)
print(text, end="")
PY
echo "results in $out/" >&2
