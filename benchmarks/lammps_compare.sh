#!/usr/bin/env bash
# Side-by-side with LAMMPS: the same packed configuration (jittered FCC ball, benchmarks/bench_pack.hpp), contact
# law (linear spring-dashpot clamped at zero, tangential spring with history and Coulomb cap), coefficients,
# dt and number of steps, contacts only (no gravity), one thread each (OMP_NUM_THREADS=1, LAMMPS serial).
# Our side is build/benchmarks/contacts_only_run (it writes the LAMMPS data and coefficient files);
# LAMMPS runs benchmarks/lammps/in.contacts (pair_style gran/hooke/history ... limit_damping). Both times
# are the step loop alone (LAMMPS "Loop time"); CPU times (ours: process CPU clock over the loop; LAMMPS:
# loop time x its "% CPU use") are printed too, since on a loaded machine wall time also counts other jobs.
# The speedup on the last line is the wall-time ratio, as asked; the CPU ratio is in the table. Each N is repeated REPS times alternating the two codes;
# the table quotes medians. Two modes: static (positions frozen: contact forces and history only, the
# packed state; LAMMPS without its integrator fix) and dynamic (full steps of the same pack held by a shell:
# its outer layer, one diameter thick, made immovable (mass x 1e12, at rest; contacts_only_run --confine),
# so the contacts stay closed through the run in both codes: contacts per particle at start and end are in
# the table; before the shell, the unconfined pack dispersed within ~100 steps and the mode measured free
# flight). The last line is `speedup_vs_lammps N=<n> <LAMMPS wall / ours>`.
#
# Usage: benchmarks/lammps_compare.sh [--quick] [--reps R] [--style hooke|granular]
#   --quick: N = 1100 only, 2000 steps, one repetition (well under a minute).
#   default: N = 1100 (10000 steps) and N = 11000 (2000 steps), 3 repetitions.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
quick=0
reps=3
style=hooke
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --reps) reps="$2"; shift 2 ;;
    --style) style="$2"; shift 2 ;;
    -h|--help) sed -n 2,19p "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
if [[ $quick == 1 ]]; then
  sizes=(1100); steps=(2000); reps=1
else
  sizes=(1100 11000); steps=(10000 2000)
fi

if ! command -v lmp > /dev/null; then
  echo "lmp not found: installing the Debian package lammps" >&2
  sudo_cmd=""
  [[ $(id -u) == 0 ]] || sudo_cmd="sudo"
  $sudo_cmd apt-get install -y lammps >&2
fi
ours="$here/build/benchmarks/contacts_only_run"
if [[ ! -x "$ours" ]]; then
  echo "building contacts_only_run" >&2
  cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$here/build" --target contacts_only_run -j2 > /dev/null
fi

export OMP_NUM_THREADS=1
work="$(mktemp -d /tmp/lammps-compare.XXXXXX)"
trap 'rm -rf "$work"' EXIT

for mode in static dynamic; do
  flag="--confine"
  [[ $mode == static ]] && flag="--static"
  for idx in "${!sizes[@]}"; do
    n=${sizes[$idx]}; s=${steps[$idx]}
    "$ours" --n "$n" --steps 1 $flag --write-lammps "$work/pack${n}_$mode" > /dev/null
    for ((k = 1; k <= reps; ++k)); do
      # Alternate which code runs first, so a slow spell on this shared machine does not favour one side.
      run_ours() { "$ours" --n "$n" --steps "$s" --threads 1 $flag > "$work/ours_${mode}_${n}_$k.txt"; }
      run_lammps() {
        (cd "$work" && lmp -in "$here/benchmarks/lammps/in.contacts" -var prefix "pack${n}_$mode" -var style "$style" \
          -var steps "$s" -var mode "$mode" -log none -screen "lammps_${mode}_${n}_$k.txt" -nocite > /dev/null)
      }
      if ((k % 2)); then run_ours; run_lammps; else run_lammps; run_ours; fi
    done
  done
done

/usr/bin/python3 - "$work" "$reps" "${sizes[*]}" "${steps[*]}" "$style" <<'PY'
import re, statistics, sys
work, reps = sys.argv[1], int(sys.argv[2])
sizes, steps, style = [int(x) for x in sys.argv[3].split()], [int(x) for x in sys.argv[4].split()], sys.argv[5]

def ours(path):
    d = dict(l.split(None, 1) for l in open(path) if l.strip())
    return (float(d["loop_wall_s"]), float(d["kinetic_end_J"]), int(d["neighbour_builds"]), float(d["loop_cpu_s"]),
            (float(d["contacts_per_particle_start"]), float(d["contacts_per_particle_end"])))

def lammps(path):
    txt = open(path).read()
    loop = float(re.search(r"Loop time of ([0-9.eE+-]+) on 1 procs", txt).group(1))
    builds = int(re.search(r"Neighbor list builds = (\d+)", txt).group(1))
    thermo = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$", txt, re.M)
    cpu_use = float(re.search(r"([0-9.]+)% CPU use", txt).group(1)) / 100.0
    return loop, float(thermo[-1][2]), builds, loop * cpu_use, (float(thermo[0][3]), float(thermo[-1][3]))

print(f"LAMMPS ({style}) vs rubble, contacts only, 1 thread each, medians of {reps}")
print("static: frozen packed configuration, contact forces + history only; dynamic: full steps, the pack held by "
      "a shell of immovable particles (its outer layer), so its contacts stay closed")
print("| mode | N | steps | rubble wall s | LAMMPS wall s | rubble CPU s | LAMMPS CPU s | rubble Mpart-steps/s (CPU) "
      "| LAMMPS Mpart-steps/s (CPU) | builds rubble/LAMMPS | contacts/p start->end rubble; LAMMPS "
      "| KE_end rubble/LAMMPS | speedup wall | speedup CPU |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
lines = []
for mode, n, s in [(m, n, s) for m in ("static", "dynamic") for n, s in zip(sizes, steps)]:
    o = [ours(f"{work}/ours_{mode}_{n}_{k}.txt") for k in range(1, reps + 1)]
    l = [lammps(f"{work}/lammps_{mode}_{n}_{k}.txt") for k in range(1, reps + 1)]
    to, tl = statistics.median(x[0] for x in o), statistics.median(x[0] for x in l)
    co, cl = statistics.median(x[3] for x in o), statistics.median(x[3] for x in l)
    ratio = tl / to
    print(f"| {mode} | {n} | {s} | {to:.3f} | {tl:.3f} | {co:.3f} | {cl:.3f} | {n * s / co / 1e6:.2f} | "
          f"{n * s / cl / 1e6:.2f} | {o[0][2]}/{l[0][2]} | {o[0][4][0]:.2f}->{o[0][4][1]:.2f}; "
          f"{l[0][4][0]:.2f}->{l[0][4][1]:.2f} | {o[0][1] / l[0][1]:.4f} | {ratio:.2f} | {cl / co:.2f} |")
    if reps > 1:
        fmt = lambda xs, i: " ".join(f"{x[i]:.3f}" for x in xs)
        print(f"| | | (runs) | {fmt(o, 0)} | {fmt(l, 0)} | {fmt(o, 3)} | {fmt(l, 3)} | | | | | | | |")
    lines.append(f"{'static_' if mode == 'static' else ''}speedup_vs_lammps N={n} {ratio:.3f}")
print("\n".join(lines))
PY
