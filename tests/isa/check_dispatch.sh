#!/usr/bin/env bash
# The programs that carry their ISA paths (cmake/isa_paths.cmake) as a user starts them: --version names
# both paths and the one this CPU gets; --isa avx2 forces it (and the report says so); --isa without a
# value, or with a name that is not a path, exits 2 naming the problem; both paths' code is in the binary
# and the avx512 path's fused node pass uses 512-bit registers while the avx2 path's does not; the start-up
# moves the code onto anonymous pages unless started with --file-code-pages (the report says which).
# Usage: check_dispatch.sh BIN_DIR WORK_DIR TASK_FILE
set -euo pipefail
bin=$1 work=$2 task=$3
mkdir -p "$work"
problems=()
programs=(iiwa-mpc iiwa-mpc-bringup iiwa-robot-sim iiwa-drive-sim iiwa-sim iiwa-bench iiwa-wcet iiwa-ocp iiwa-isa-check)
best=avx2
grep -qw avx512bw /proc/cpuinfo && grep -qw avx512vl /proc/cpuinfo && grep -qw avx512dq /proc/cpuinfo && best=avx512
for p in "${programs[@]}"; do
  exe=$bin/$p
  v=$("$exe" --version) || problems+=("$p --version exited $?")
  grep -q '^isa paths: avx512 (-march=x86-64-v4) avx2 (-march=x86-64-v3)$' <<<"$v" || problems+=("$p --version: no paths line: $v")
  grep -q "^isa: $best (auto)$" <<<"$v" || problems+=("$p --version: expected 'isa: $best (auto)': $v")
  grep -q '^isa: avx2 (forced)$' <<<"$("$exe" --isa avx2 --version)" || problems+=("$p --isa avx2 --version: not forced to avx2")
  rc=0; err=$("$exe" --isa 2>&1 >/dev/null) || rc=$?
  [[ $rc -eq 2 && $err == *"--isa needs a value"* ]] || problems+=("$p --isa without a value: exit $rc: $err")
  rc=0; err=$("$exe" --isa=sse2 --version 2>&1 >/dev/null) || rc=$?
  [[ $rc -eq 2 && $err == *"'sse2' is not a path"* ]] || problems+=("$p --isa=sse2: exit $rc: $err")
  syms=$(nm "$exe" | grep -cE ' T iiwa_isa_(avx512|avx2)_main$' || true)
  [[ $syms -eq 2 ]] || problems+=("$p: $syms of the two paths' main functions in the binary")
done
# The paths are different code: zmm registers in the avx512 path's node pass only.
exe=$bin/iiwa-isa-check
node=$(nm "$exe" | awk '$3 ~ /^_ZN6iiwa1416node_derivatives.*NodeOutputsE\.isa_/ {print $3}')
for sym in $node; do
  zmm=$(objdump -d --no-show-raw-insn --disassemble="$sym" "$exe" | grep -c zmm || true)
  case $sym in
    *.isa_avx512) [[ $zmm -gt 0 ]] || problems+=("$sym uses no zmm register") ;;
    *.isa_avx2) [[ $zmm -eq 0 ]] || problems+=("$sym uses $zmm zmm instructions") ;;
  esac
done
[[ $(wc -w <<<"$node") -eq 2 ]] || problems+=("node_derivatives: expected one per path, found: $node")
# The report names the path and how it was chosen.
"$bin/iiwa-sim" --config "$task" --duration 0.05 --json "$work/auto.json" >/dev/null
"$bin/iiwa-sim" --isa avx2 --config "$task" --duration 0.05 --json "$work/avx2.json" >/dev/null
report_isa() { /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1]))["isa"]; print(j["path"], j["selection"])' "$1"; }
[[ "$(report_isa "$work/auto.json")" == "$best auto" ]] || problems+=("iiwa-sim report isa: $(report_isa "$work/auto.json")")
[[ "$(report_isa "$work/avx2.json")" == "avx2 forced" ]] || problems+=("iiwa-sim --isa avx2 report isa: $(report_isa "$work/avx2.json")")
# The start-up moved the code onto anonymous pages (every mapping of the executable), unless told not to.
"$bin/iiwa-sim" --file-code-pages --config "$task" --duration 0.05 --json "$work/file.json" >/dev/null
report_pages() { /usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1]))["code_pages"]; print(j["state"], j["mappings"] > 0, j["bytes"] > 1 << 20, repr(j["detail"]))' "$1"; }
[[ "$(report_pages "$work/auto.json")" == "anonymous True True ''" ]] || problems+=("iiwa-sim report code_pages: $(report_pages "$work/auto.json")")
[[ "$(report_pages "$work/file.json")" == "file (--file-code-pages) False False ''" ]] ||
  problems+=("iiwa-sim --file-code-pages report code_pages: $(report_pages "$work/file.json")")
if [[ ${#problems[@]} -gt 0 ]]; then
  printf 'FAILED: %s\n' "${problems[@]}"
  exit 1
fi
echo "ok: ${#programs[@]} programs carry both paths (this CPU: $best); node pass: $node"
