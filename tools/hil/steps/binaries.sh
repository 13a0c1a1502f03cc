#!/usr/bin/env bash
# Step binaries: the static binaries here (iiwa-mpc, iiwa-robot-sim, ...) are the host's files (SHA-256 against the
# host's list in $HIL_HOST_REF/sha256.txt, where there is one), statically linked (no PT_INTERP),
# and they run unmodified (--help exits 0). Each carries two ISA paths (cmake/isa_paths.cmake): the path
# this (emulated) CPU gets is recorded (--version's "isa:" line), and forcing a path the CPU lacks
# (--isa avx512 on a CPU without AVX-512 flags in /proc/cpuinfo) must be refused with exit 2, naming the
# missing feature.
source "$HIL_TOOLS/steps/lib.sh"

# The binaries the host put into the initramfs (its sha256.txt), else the two this plan runs.
names=(iiwa-mpc iiwa-mpc-bringup iiwa-robot-sim iiwa-drive-sim iiwa-wcet)
[[ -s "${HIL_HOST_REF:-}/sha256.txt" ]] && read -r -a names <<<"$(awk '{printf "%s ", $2}' "$HIL_HOST_REF/sha256.txt")"
# --isa avx512 where /proc/cpuinfo has no avx512f: exit 2 and a message naming an avx512 feature.
check_forced_avx512() {  # check_forced_avx512 NAME FILE
  grep -qw avx512f /proc/cpuinfo && return 0
  local rc=0
  "$2" --isa avx512 --version >"$HIL_OUT/$1.isa-avx512" 2>&1 || rc=$?
  [[ $rc -eq 2 ]] || problems+=("$1 --isa avx512 on a CPU without AVX-512 exited $rc (expected 2)")
  grep -q "lacks avx512" "$HIL_OUT/$1.isa-avx512" || problems+=("$1 --isa avx512: the refusal names no avx512 feature")
}

entries=()
identical=true
for n in "${names[@]}"; do
  f="$HIL_BIN/$n"
  [[ -x "$f" ]] || fail "$f missing or not executable"
  sum="$(sha256sum "$f" | cut -d' ' -f1)"
  host_sum=""
  [[ -s "${HIL_HOST_REF:-}/sha256.txt" ]] && host_sum="$(awk -v n="$n" '$2 == n {print $1}' "$HIL_HOST_REF/sha256.txt")"
  same=null
  if [[ -n "$host_sum" ]]; then
    if [[ "$sum" == "$host_sum" ]]; then same=true; else same=false; identical=false; problems+=("$n differs from the host's file"); fi
  else
    identical=false; problems+=("no host checksum for $n")
  fi
  static=true
  if elf_has_interp "$f"; then static=false; problems+=("$n is dynamically linked (has an ELF interpreter)"); fi
  "$f" --help >"$HIL_OUT/$n.help" 2>&1 || problems+=("$n --help failed (exit $?)")
  isa="$("$f" --version 2>&1 | sed -n 's/^isa: //p')" || true
  [[ -n "$isa" ]] || problems+=("$n --version names no ISA path")
  check_forced_avx512 "$n" "$f"
  entries+=("$(jq -n --arg n "$n" --arg s "$sum" --arg h "$host_sum" --argjson same "$same" --argjson st "$static" \
    --arg size "$(wc -c <"$f")" --arg isa "$isa" \
    '{name: $n, sha256: $s, host_sha256: $h, identical: $same, static: $st, bytes: ($size | tonumber), isa: $isa}')")
  echo "$n: sha256 $sum (host ${host_sum:-none}), static $static, isa $isa"
done
cpu_avx512=false
grep -qw avx512f /proc/cpuinfo && cpu_avx512=true
printf '%s\n' "${entries[@]}" | jq -s --argjson id "$identical" --argjson a "$cpu_avx512" \
  '{summary: {binaries_identical: $id, isa_path: (.[0].isa), cpu_avx512: $a}, binaries: .}' >"$HIL_OUT/result.json"
fail_on_problems
