#!/usr/bin/env bash
# pip install --no-build-isolation --no-index . into a fresh venv with the system's packages (as
# Debian 12 asks), reusing this build tree, then the installed package plans the command line's
# plan, bit for bit, from Python and through python -m fibertwin.
#   pip_install.sh SOURCE_DIR BUILD_DIR PYTHON FIBERTWIN_BINARY
set -euo pipefail
src=$1 build=$2 python=$3 binary=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$python" -m venv --system-site-packages "$work/env"
(cd "$src" && FIBERTWIN_BUILD_DIR="$build" "$work/env/bin/pip" install --quiet \
  --no-build-isolation --no-index .)
field=(--model moons --hex 37 --random-targets 7)
"$binary" plan "${field[@]}" --out "$work/cli.csv" --quiet
cd "$work"  # not the source tree: the installed package must be what is imported
"$work/env/bin/python" -m fibertwin plan "${field[@]}" --out "$work/module.csv" --quiet
"$work/env/bin/python" - "$work/api.csv" <<'PY'
import sys
import fibertwin
assert "site-packages" in fibertwin.__file__, fibertwin.__file__
plan = fibertwin.plan(fibertwin.load_scene(model="moons", hex=37, random_targets=7))
plan.write(sys.argv[1])
PY
cmp "$work/cli.csv" "$work/module.csv"
cmp "$work/cli.csv" "$work/api.csv"
echo "pip_install: the installed package plans the command line's plan, bit for bit"
