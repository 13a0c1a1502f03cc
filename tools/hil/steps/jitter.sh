#!/usr/bin/env bash
# Step jitter: cyclictest -m -p 80 and our loop (iiwa-mpc-bringup --transport sim, the controller's loop with
# its in-process arm, at the rate and horizon the
# tcg_slowdown step chose, else at 40 Hz and N=10), side by side on the same CPU and period, by tools/jitter/compare_cyclictest.sh
# (idle; HIL_JITTER_STRESS=1 adds its stress-ng scenario where stress-ng exists). Where /usr/bin/python3
# and iiwa-rt-hist are missing (the VM's initramfs) it measures only (--measure-only) and the host
# reduces the raw files afterwards (--reduce-only); on a real RT host it does both here.
source "$HIL_TOOLS/steps/lib.sh"

loop_rate_horizon
rate="$LOOP_RATE" horizon="$LOOP_HORIZON" chosen="$LOOP_CHOSEN_BY"
seconds="${HIL_JITTER_SECONDS:-6}"   # per tool, over all rounds
rounds=2
interval_us=$(( 1000000 / rate ))
cycles=$(( seconds * rate ))
warmup=$(( cycles / rounds / 5 ))
script="$HIL_TOOLS/../jitter/compare_cyclictest.sh"
[[ -f "$script" ]] || fail "$script missing"
build="$(dirname "$HIL_BIN")"
mode=(--measure-only)
[[ -x /usr/bin/python3 && -x "$build/bin/iiwa-rt-hist" ]] && mode=()
stress=(--no-stress)
[[ "${HIL_JITTER_STRESS:-0}" == 1 ]] && command -v stress-ng >/dev/null && stress=()
loop="$HIL_BIN/iiwa-mpc-bringup --transport sim --rt enforce --max-deadline-miss-ratio 1 --rate {rate} --horizon $horizon --cycles {cycles} --priority {prio}"
loop+=" --cpu {cpu} --warmup-cycles $warmup --report {json} --histogram {hist}"
rc=0
bash "$script" "${mode[@]}" "${stress[@]}" --cycles "$cycles" --rounds "$rounds" --interval-us "$interval_us" \
  --prio 80 --out "$HIL_OUT/jitter" --build "$build" --loop-cmd "$loop" --loop-name iiwa-mpc >"$HIL_OUT/compare.log" 2>&1 || rc=$?
cat "$HIL_OUT/compare.log"
[[ "$rc" == 0 ]] || fail "compare_cyclictest.sh exited $rc: $(tail -n 1 "$HIL_OUT/compare.log")"
if [[ ${#mode[@]} -eq 0 ]]; then
  jq -f "$HIL_TOOLS/jitter-summary.jq" "$HIL_OUT/jitter/summary.json" |
    jq --argjson rate "$rate" --argjson h "$horizon" --arg by "$chosen" \
      '.summary.jitter += {rate_hz: $rate, horizon: $h, chosen_by: $by}' >"$HIL_OUT/result.json" ||
    fail "cannot read the jitter summary"
else
  write_result --argjson rate "$rate" --argjson h "$horizon" --arg by "$chosen" \
    '{needs_host_reduction: "jitter", summary: {jitter: {rate_hz: $rate, horizon: $h, chosen_by: $by, reduced: false}}}'
fi
