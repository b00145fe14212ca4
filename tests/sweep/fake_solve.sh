#!/bin/sh
# TEST ONLY stand-in for `rubble solve`, run by the sweep tests through `rubble run --solver-cmd`.
# Usage (as the runner calls it): fake_solve.sh solve CASE.yaml --threads N --out DIR
# Behaviour is chosen by the case's v_imp_mps so one campaign can mix outcomes:
#   13: always fails like an unstable run (exit 3, "error: ..." line)
#   14: transient: fails on the first attempt (RUBBLE_SWEEP_ATTEMPT=1), succeeds on a retry
#   15: hangs (for the timeout test)
#   otherwise: sleeps FAKE_SLEEP seconds (default 1) and writes result.json atomically.
#   16: writes a result.json of another scene (the runner must refuse it)
#   17: its output does not fit (exit 1, "error: ... No space left on device (disk full ...)")
#   18: stopped by a signal from outside on the first attempt (exit 143, as the solver on SIGTERM), then succeeds
# Every completed solve appends a line to DIR/completions (the tests count re-runs with it).
# FAKE_SIMD_TARGET, when set, is written as numerics.simd_target (a result of another machine's target).
yaml=$2
out=$6
v=$(sed -n 's/^v_imp_mps: *//p' "$yaml")
b=$(sed -n 's/^b: *//p' "$yaml")
# The resolved scene as JSON, as the real solver echoes it (the runner checks it against the case); null
# (pile_file without a file) stays null.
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
echo "fake solve of $yaml (v_imp_mps=$v, attempt ${RUBBLE_SWEEP_ATTEMPT:-?}): $*"
case "$v" in
  13) echo "error: numerically unstable: overlap 0.6 r between particles 3 and 7 at step 42 (t = 0.1 s)" >&2; exit 3 ;;
  14) if [ "${RUBBLE_SWEEP_ATTEMPT:-1}" = 1 ]; then echo "error: transient I/O failure" >&2; exit 1; fi ;;
  15) sleep 1000 ;;
  16) scene=$(printf '%s' "$scene" | sed 's/"seed": [0-9]*/"seed": 999/') ;;
  17) echo "error: $out/snapshots.h5: cannot write frame snapshot_000050: No space left on device (disk full: free space, then run again)" >&2; exit 1 ;;
  18) if [ "${RUBBLE_SWEEP_ATTEMPT:-1}" = 1 ]; then echo "stopped by signal 15 at step 40: state saved in $out/checkpoint.bin" >&2; exit 143; fi ;;
esac
sleep "${FAKE_SLEEP:-1}"
m=$(awk -v v="$v" 'BEGIN { printf "%.6f", 1 - v / 100 }')
target=${FAKE_SIMD_TARGET:+, \"simd_target\": \"$FAKE_SIMD_TARGET\"}
cat > "$out/result.json.tmp" <<JSON
{"rubble_version": "fake", "physics_version": 1, "seed": 1,
 "scene": {$scene},
 "bodies": {"N_t": 50, "N_p": 5, "M_t_kg": 8.4e12, "M_p_kg": 8.4e11, "R_t_m": 1000, "R_p_m": 464},
 "numerics": {"steps": 100, "dt_s": 0.01, "t_end_s": 1.0, "stop_reason": "t_end"$target},
 "outcome": {"M_tot_kg": 9.24e12, "M_LR_kg": 9e12, "M_LR_over_M_tot": $m, "n_fragments": 3, "LR_spin_period_h": null,
   "provenance": {"lon_bin_edges_deg": [-180,-150,-120,-90,-60,-30,0,30,60,90,120,150,180],
                  "lon_mass_kg": [1,1,1,1,1,1,1,1,1,1,1,1], "lon_mass_in_LR_kg": [1,1,1,1,1,1,0.5,1,1,1,1,1],
                  "lat_bin_edges_deg": [0,10,20,30,45,60,90], "lat_mass_kg": [2,2,2,2,2,2],
                  "lat_mass_in_LR_kg": [2,2,2,2,1,2]}},
 "diagnostics": {"energy_drift_rel": 0.001, "warnings": []},
 "timing": {"wall_s": 1.0, "threads": 1}}
JSON
mv "$out/result.json.tmp" "$out/result.json"
echo done >> "$out/completions"
exit 0
