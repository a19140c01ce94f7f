#!/usr/bin/env bash
# The install tree as a user gets it (ctest install_tree; docs/plugins.md "Installing eilc"):
#   - `cmake --install BUILD --prefix P` into a temporary prefix puts bin/eilc, the public
#     headers, libeilc.a, eilc.pc, the man page, the example plugins (sources and libraries) and
#     configurations, the scripts and the manual where the documents say;
#   - a plugin is built outside the source tree from the installed example with
#     `cc $(pkg-config --cflags eilc) -shared -fPIC`, and P/bin/eilc check-model passes on it;
#   - a short run of the installed binary on the out-of-tree plugin equals, byte for byte, the
#     build tree's eilc on the in-tree configuration and library;
#   - the installed plugin configurations run as they are (their library: the installed one);
#   - the public API (tests/api/public_api.c) links with `pkg-config --libs eilc` and gives the
#     numbers of the installed eilc run;
#   - the man page renders without a warning.
# usage: install.sh CMAKE BUILD_DIR SOURCE_DIR
set -euo pipefail
cmake=$1 build=$(cd "$2" && pwd) src=$(cd "$3" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
P=$tmp/prefix
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }

"$cmake" --install "$build" --prefix "$P" >"$tmp/install.log" || { cat "$tmp/install.log" >&2; fail "cmake --install"; }
for f in bin/eilc include/eilc/plugin.h include/eilc/error.h include/eilc/eilc.h \
         share/man/man1/eilc.1 share/eilc/configs/paper.yaml share/eilc/configs/plugins/pendulum.yaml \
         share/eilc/examples/plugins/pendulum.c share/eilc/tools/plot_rho.py share/eilc/tools/compare.py \
         share/eilc/tools/summary.py share/doc/eilc/README.md \
         share/doc/eilc/docs/usage.md; do
  [ -f "$P/$f" ] || fail "$f is not installed"
done
pc=$(find "$P" -name eilc.pc | head -n 1)
lib=$(find "$P" -name libeilc.a | head -n 1)
plugin=$(find "$P" -path '*/eilc/plugins/libpendulum.so' | head -n 1)
[ -n "$pc" ] && [ -n "$lib" ] && [ -n "$plugin" ] || fail "eilc.pc, libeilc.a or the example plugins missing"
[ -x "$P/bin/eilc" ] || fail "bin/eilc is not executable"
ok "installed: $(cd "$P" && find . -type f | wc -l) files; ${pc#$P/}, ${lib#$P/}, ${plugin#$P/}"

# a plugin of one's own, outside the tree, through pkg-config
export PKG_CONFIG_PATH=$(dirname "$pc")
work=$tmp/work
mkdir -p "$work"
cp "$P/share/eilc/examples/plugins/pendulum.c" "$work/my_plant.c"
cd "$work"
cflags=$(pkg-config --cflags eilc) || fail "pkg-config --cflags eilc"
case $cflags in *"$src"*) fail "the cflags name the source tree: $cflags" ;; esac
cc $cflags -shared -fPIC my_plant.c -o my_plant.so -lm || fail "cc \$(pkg-config --cflags eilc) -shared -fPIC my_plant.c"
cfg=$P/share/eilc/configs/plugins/pendulum.yaml
short=(--set sampling.N=200 --set ilc.iterations=3 --runs 2 --jobs 1 -q)
out=$("$P/bin/eilc" check-model "$cfg" --set "plant.library=$work/my_plant.so" --set sampling.N=200) ||
  fail "check-model on the out-of-tree plugin: $out"
case $out in *"tolerance 1e-06: OK"*) ;; *) fail "check-model: $out" ;; esac
ok "a plugin built out of tree with pkg-config: check-model OK"
"$P/bin/eilc" run "$cfg" "${short[@]}" --set "plant.library=$work/my_plant.so" -o mine.csv ||
  fail "run on the out-of-tree plugin"
"$build/eilc" run "$src/configs/plugins/pendulum.yaml" "${short[@]}" \
  --set "plant.library=$build/examples/plugins/libpendulum.so" -o tree.csv || fail "run in the tree"
cmp -s <(grep -v '^#' mine.csv) <(grep -v '^#' tree.csv) ||
  fail "the installed eilc on the out-of-tree plugin differs from the build tree's"
ok "installed eilc + out-of-tree plugin = build tree, $(grep -vc '^#' mine.csv) lines identical"
for c in "$P"/share/eilc/configs/plugins/*.yaml; do
  "$P/bin/eilc" check-model "$c" --set sampling.N=200 >/dev/null || fail "installed $(basename "$c") does not run as it is"
done
ok "the installed plugin configurations find the installed plugins"

# the public API through pkg-config --libs
cc $cflags "$src/tests/api/public_api.c" $(pkg-config --libs eilc) -o api || fail "linking the public API with pkg-config --libs eilc"
"$P/bin/eilc" run "$P/share/eilc/configs/paper.yaml" -q -j 1 -o run.csv --set sampling.N=200 \
  --set ilc.iterations=3 --set montecarlo.runs=2 \
  --set 'cases=[{name: a, Wu: 0.1, lambda: 1}, {name: b, Wu: 0.01, lambda: 1, solver: riccati}]'
./api "$P/share/eilc/configs/paper.yaml" run.csv >api.log 2>&1 || { cat api.log >&2; fail "the public API"; }
ok "the public API links with pkg-config --libs eilc and equals the installed eilc run"

if command -v groff >/dev/null; then
  w=$(groff -man -Tutf8 -ww -z "$P/share/man/man1/eilc.1" 2>&1)
  [ -z "$w" ] || fail "the installed man page: $w"
  MANPATH=$P/share/man man -w eilc >/dev/null 2>&1 || fail "man does not find eilc under P/share/man"
  ok "man page: renders without a warning, found by man under P/share/man"
fi
