# Helpers every step script sources (bash; the guest has bash-static, busybox and jq).
#
# A step is one script tools/hil/steps/<name>.sh, run by run-plan.sh in its own folder with:
#   HIL_BIN       folder with the static binaries (iiwa-mpc, iiwa-mpc-bringup, iiwa-robot-sim, iiwa-drive-sim)
#   HIL_OUT       this step's output folder (its files come back to the host as they are)
#   HIL_TOOLS     tools/hil (steps/, run-plan.sh); ../jitter is the jitter tools folder
#   HIL_HOST_REF  folder with what the host measured for the guest (may be empty: a real RT host)
#   HIL_PLAN_ENV  KEY=VALUE file shared by the steps (plan_set writes it; run-plan sources it)
# and, for the steps that run an arm and a controller (fri, can and their variants): HIL_PLANT (the
# simulated arm, iiwa-robot-sim / iiwa-drive-sim --plant; default ideal) and HIL_MPC_ARGS (more iiwa-mpc
# options, split at spaces; default none).
# It writes $HIL_OUT/result.json (any JSON object; its "summary" object is merged into the top level
# of summary.json) and exits 0 (ok) or non-zero (failed: `fail REASON` records the reason).
set -euo pipefail

# Stops the step: the reason goes to $HIL_OUT/reason (status.json, summary.json) and stderr.
fail() {
  echo "$*" >"$HIL_OUT/reason"
  echo "FAILED: $*" >&2
  exit 1
}

# jq -e with a clear failure: json_get FILE FILTER.
json_get() {
  jq -er "$2" "$1" 2>/dev/null || fail "$(basename "$1"): no value for $2"
}

# Writes result.json from jq arguments: write_result --arg k v ... 'JQ-EXPRESSION'.
write_result() {
  jq -n "$@" >"$HIL_OUT/result.json" || fail "cannot write result.json"
}

# as_section FROM TO: renames the summary section FROM of result.json to TO (a step that runs another
# step's script under its own name: steps/fri_iiwa.sh).
as_section() {
  [[ -s "$HIL_OUT/result.json" ]] || return 0
  jq --arg f "$1" --arg t "$2" 'if .summary[$f] then .summary |= (.[$t] = .[$f] | del(.[$f])) else . end' \
    "$HIL_OUT/result.json" >"$HIL_OUT/result.json.tmp" && mv "$HIL_OUT/result.json.tmp" "$HIL_OUT/result.json"
}

# The extra iiwa-mpc options of HIL_MPC_ARGS as the array mpc_args.
mpc_args=()
read -r -a mpc_args <<<"${HIL_MPC_ARGS:-}" || true

# Shares a value with later steps (e.g. the loop rate the tcg_slowdown step chose).
plan_set() {
  echo "$1=$2" >>"$HIL_PLAN_ENV"
}

# Runs a command with a time limit (busybox or coreutils timeout), its output to a file.
run_logged() {  # run_logged SECONDS LOGFILE CMD...
  local t="$1" log="$2"
  shift 2
  timeout "$t" "$@" >"$log" 2>&1
}

# True if the ELF file has a PT_INTERP program header (a dynamically linked executable). Reads the
# 64-bit ELF header with od: e_phoff at 32, e_phentsize at 54, e_phnum at 56; p_type is each entry's
# first 4 bytes (PT_INTERP = 3).
elf_has_interp() {
  local f="$1" phoff phentsize phnum i type
  phoff=$(od -A n -t u8 -j 32 -N 8 "$f" | tr -d ' ')
  phentsize=$(od -A n -t u2 -j 54 -N 2 "$f" | tr -d ' ')
  phnum=$(od -A n -t u2 -j 56 -N 2 "$f" | tr -d ' ')
  for ((i = 0; i < phnum; i++)); do
    type=$(od -A n -t u4 -j $((phoff + i * phentsize)) -N 4 "$f" | tr -d ' ')
    [[ "$type" == 3 ]] && return 0
  done
  return 1
}

# The loop's rate and horizon for this step: what the tcg_slowdown step chose (HIL_RATE, HIL_HORIZON),
# else the slowest robot rate and the shortest horizon it considers (40 Hz, N = 10), so the step still
# runs and shows what happens; LOOP_CHOSEN_BY says which.
loop_rate_horizon() {
  LOOP_RATE="${HIL_RATE:-}" LOOP_HORIZON="${HIL_HORIZON:-}" LOOP_CHOSEN_BY=tcg_slowdown
  if [[ -z "$LOOP_RATE" || -z "$LOOP_HORIZON" ]]; then
    LOOP_RATE=40 LOOP_HORIZON=10 LOOP_CHOSEN_BY="fallback: tcg_slowdown chose nothing"
    echo "no rate/horizon chosen by tcg_slowdown: running at $LOOP_RATE Hz, N=$LOOP_HORIZON"
  fi
}

last_cpu() { echo $(( $(nproc --all) - 1 )); }

# start_fri_client LOG ARGS...: iiwa-mpc --transport fri ARGS in the background (its pid in $client_pid),
# back once it listens for the robot (it binds the port and waits for the robot's monitoring messages).
start_fri_client() {
  local log="$1"
  shift
  "$HIL_BIN/iiwa-mpc" --transport fri "$@" >"$log" 2>&1 &
  client_pid=$!
  for _ in $(seq 200); do
    grep -q "waiting for the robot" "$log" && return 0
    kill -0 "$client_pid" 2>/dev/null || break
    sleep 0.1
  done
  fail "iiwa-mpc did not start: $(tail -n 2 "$log")"
}

# judged_arrivals REPORT LOG STATE HALF_S: the indices of the report's arrivals that followed a whole half
# cycle (HALF_S) in which every cycle of the per-cycle LOG (loop/cycle_log.hpp's columns) had
# session_state STATE (commanding); the first arrival (from the start pose) is never judged. One index a
# line on stdout; "reached" or "never" on stderr: whether the log ever shows STATE.
judged_arrivals() {
  jq -r '.arrivals | to_entries[] | "\(.key) \(.value.t)"' "$1" >"$HIL_OUT/arrival_times.txt"
  awk -F, -v h="$4" -v want="$3" '
    FNR == NR { split($0, a, " "); idx[++n] = a[1]; ta[n] = a[2]; next }
    FNR == 1 { for (i = 1; i <= NF; ++i) { if ($i == "t") tc = i; if ($i == "session_state") sc = i }; next }
    { t[++m] = $tc; s[m] = $sc; if ($sc == want) active = 1 }
    END {
      for (k = 1; k <= n; ++k) {
        if (idx[k] == 0) continue
        any = 0; ok = 1
        for (i = 1; i <= m; ++i) if (t[i] >= ta[k] - h + 0.002 && t[i] <= ta[k]) { any = 1; if (s[i] != want) ok = 0 }
        if (any && ok) print idx[k]
      }
      print (active ? "reached" : "never") > "/dev/stderr"
    }' "$HIL_OUT/arrival_times.txt" "$2"
}

# The steps collect what went wrong in the array `problems` and fail once with all of it.
problems=()

# expect_exit NAME RC [NAME RC ...]: a program that did not exit 0 is a problem.
expect_exit() {
  while [[ $# -ge 2 ]]; do
    [[ "$2" == 0 ]] || problems+=("$1 exited $2")
    shift 2
  done
}

# check_arrivals SECTION BOUND_MM: at least two judged arrivals in result.json's .summary.SECTION, each
# within BOUND_MM of its target.
check_arrivals() {
  local n bad
  n="$(jq "[.summary.$1.arrivals[] | select(.judged)] | length" "$HIL_OUT/result.json")"
  (( n >= 2 )) || problems+=("only $n arrivals after a whole half cycle of commanding (need 2)")
  bad="$(jq -r --argjson b "$2" "[.summary.$1.arrivals[] | select(.judged and .ee_error_mm >= \$b) | \"\\(.target)@\\(.t)s \\(.ee_error_mm) mm\"] | join(\", \")" "$HIL_OUT/result.json")"
  [[ -z "$bad" ]] || problems+=("arrivals off target by >= $2 mm: $bad")
}

# fail_on_problems: fails the step with every collected problem, ';'-separated.
fail_on_problems() {
  [[ ${#problems[@]} -eq 0 ]] || fail "$(IFS=';'; echo "${problems[*]}")"
}
