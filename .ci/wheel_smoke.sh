#!/usr/bin/env bash
# Wheel smoke test (issue 13): build the wheel, install it into a throwaway venv, and run the
# commands a cluster user runs, from a folder outside the checkout with its own HOME and
# XDG_DATA_HOME: describe, spheres, deck, advise, build-plugin, impact and a short run on one
# rank. Every step must succeed; each prints what it runs and how long it took.
#   bash .ci/wheel_smoke.sh            (KEEP=1 keeps the scratch folder for a look afterwards)
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
PYTHON=${PYTHON:-python3}
PIP_BUILD=${PIP_BUILD:-$REPO/.venv/bin/pip}   # any pip builds the wheel (isolated build env)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/tribodem-wheel.XXXXXX")
if [ "${KEEP:-0}" = 1 ]; then
  trap 'echo "wheel smoke: scratch folder kept: $WORK"' EXIT
else
  trap 'rm -rf "$WORK"' EXIT
fi
START=$SECONDS

step() {  # print the command, run it, print its wall time
  local t0=$SECONDS
  printf '\n+ %s\n' "$*"
  "$@"
  printf '  (%d s)\n' $((SECONDS - t0))
}
fail() { echo "wheel smoke: FAILED: $*" >&2; exit 1; }

step "$PIP_BUILD" wheel -q --no-deps -w "$WORK/dist" "$REPO"
WHEEL=$(ls "$WORK"/dist/tribodem-*.whl)
listing=$("$PYTHON" -m zipfile -l "$WHEEL")
for f in tribodem/templates/drum.j2 tribodem/templates/impact.in.j2 \
  tribodem/data/advise_table.json tribodem/liggghts_plugin/CMakeLists.txt \
  tribodem/liggghts_plugin/src/fix_tribocharge.cpp tribodem/liggghts_plugin/cmake/abi_check.cpp; do
  grep -q "^$f " <<<"$listing" || fail "$f is not in $WHEEL"
done
if grep -q "liggghts_plugin/build/" <<<"$listing"; then fail "$WHEEL holds a plugin build"; fi

step "$PYTHON" -m venv "$WORK/venv"
step "$WORK/venv/bin/pip" install -q "$WHEEL"
SITE=$("$WORK/venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
[ -d "$SITE/tribodem" ] || fail "tribodem is not installed in $SITE"
touch "$WORK/installed.stamp"

# a new user: own HOME and XDG_DATA_HOME, no tribodem variables, outside the checkout
export HOME="$WORK/home" XDG_DATA_HOME="$WORK/home/.local/share" XDG_CACHE_HOME="$WORK/home/.cache"
unset TRIBODEM_DRIVER TRIBODEM_PLUGIN_BUILD TRIBODEM_PLUGIN_SOURCE TRIBODEM_CACHE
unset PYTHONPATH VIRTUAL_ENV
mkdir -p "$HOME" "$WORK/user"
cd "$WORK/user"
cp "$REPO/cases/quick.toml" .
T="$WORK/venv/bin/tribodem"

step "$T" --version
step "$T" shape pei2015-dmax-III -o particle.stl
step "$T" describe particle.stl
step "$T" spheres particle.stl -n 4 -o particle.json --template particle.spheres
step "$T" deck quick.toml -o deck-run
for f in in.tribodem drum.stl run.json job.slurm; do
  [ -f "deck-run/$f" ] || fail "deck wrote no deck-run/$f"
done
step "$T" advise quick.toml
step "$T" build-plugin
DRIVER="$XDG_DATA_HOME/tribodem/plugin-build/liggghts-tribo"
[ -x "$DRIVER" ] || fail "build-plugin did not build $DRIVER"
[ "$("$T" build-plugin --where)" = "$DRIVER" ] || fail "build-plugin --where is not $DRIVER"
step "$T" impact --diameter 1e-3 --velocity 0.5 --impacts 2 --workdir impact
step "$T" run quick.toml -o quick-run --np 1 --set run.duration=0.02 --set run.dump_interval=0.004
for f in log.liggghts run.json job.slurm; do
  [ -f "quick-run/$f" ] || fail "run wrote no quick-run/$f"
done
[ -d quick-run/analysis ] || fail "run wrote no quick-run/analysis/"
grep -q "^RENDERED_DRIVER=$DRIVER " quick-run/job.slurm || fail "job.slurm does not call $DRIVER"

# nothing was written into site-packages (bytecode aside)
new=$(find "$SITE/tribodem" -newer "$WORK/installed.stamp" -type f ! -name '*.pyc' | head -5)
[ -z "$new" ] || fail "files written into site-packages: $new"

echo
echo "wheel smoke: ok ($((SECONDS - START)) s)"
