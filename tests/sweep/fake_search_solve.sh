#!/bin/sh
# TEST ONLY stand-in for `rubble solve` with law-shaped outcomes, for the adaptive-search tests:
# M_LR/M_tot = 1 - 0.5 (v / v*)^2 + a deterministic replica offset of at most 0.02, v* = 8 m/s without spin and
# 7 m/s with, floored at 0 (a fully dispersed target). Usage (as the runner calls it): fake_search_solve.sh solve CASE.yaml --threads N --out DIR
yaml=$2
out=$6
v=$(sed -n 's/^v_imp_mps: *//p' "$yaml")
b=$(sed -n 's/^b: *//p' "$yaml")
P=$(sed -n 's/^P_spin_h: *//p' "$yaml")
k=$(sed -n 's/^replica: *//p' "$yaml")
# The resolved scene as JSON, as the real solver echoes it (the runner checks it against the case).
scene=$(awk -F': ' '
  /^#/ || NF < 2 { next }
  { k = $1; v = substr($0, length($1) + 3)
    if (v == ".inf") v = "\"inf\""; else if (v == "-.inf") v = "\"-inf\""
    else if (v == "auto" && (k == "k_n" || k == "dt_s")) v = "null"
    else if (v ~ /^\{.*\}$/) { # a flow mapping of plain scalars (size_dist): {a: x, b: 2} -> {"a": "x", "b": 2}
      nf = split(substr(v, 2, length(v) - 2), f, ", "); v = "{"
      for (i = 1; i <= nf; i++) { split(f[i], kv, ": "); x = kv[2]; if (x !~ /^[-+0-9.eE]+$/) x = "\"" x "\""
        v = v (i > 1 ? ", " : "") "\"" kv[1] "\": " x }
      v = v "}" }
    else if (v !~ /^"/ && v !~ /^(true|false|null|[-+0-9.eE]+)$/) v = "\"" v "\""
    printf "%s\"%s\": %s", (n++ ? ", " : ""), k, v }' "$yaml")
m=$(awk -v v="$v" -v P="$P" -v k="${k:-0}" 'BEGIN {
  vs = (P == "inf" || P == ".inf") ? 8 : 7
  off = 0.02 * (((k * 37 + int(v * 1000)) % 7) - 3) / 3
  f = 1 - 0.5 * (v / vs) * (v / vs) + off
  printf "%.6f", f < 0 ? 0 : f }')
# FAKE_SIMD_TARGET, when set, is written as numerics.simd_target (a result of another machine's target).
target=${FAKE_SIMD_TARGET:+, \"simd_target\": \"$FAKE_SIMD_TARGET\"}
cat > "$out/result.json.tmp" <<JSON
{"rubble_version": "fake", "physics_version": 1, "seed": 1, "replica": ${k:-0},
 "scene": {$scene},
 "bodies": {"N_t": 50, "N_p": 5, "M_t_kg": 8.4e12, "M_p_kg": 8.4e11, "R_t_m": 1000, "R_p_m": 464},
 "numerics": {"steps": 100, "dt_s": 0.01, "stop_reason": "t_end"$target},
 "outcome": {"M_tot_kg": 9.24e12, "M_LR_kg": 9e12, "M_LR_over_M_tot": $m, "n_fragments": 3},
 "diagnostics": {"energy_drift_rel": 0.001, "warnings": []},
 "timing": {"wall_s": 0.1, "threads": 1}}
JSON
mv "$out/result.json.tmp" "$out/result.json"
echo done >> "$out/completions"
exit 0
