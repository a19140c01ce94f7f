# Sourced by check_live.sh and check_constrained.sh (bash).
#   key_verdicts REF EILC CONFIG ENTRY...
# Each ENTRY is "EXIT|KEY=VALUE": the numpy reference (the command or function REF, given the
# config and eilc_ref.py's arguments) and the C tool EILC, both run on CONFIG with
# `--set ilc.iterations=0 --set KEY=VALUE` (one trial, no update), must both exit with EXIT
# (2: the configuration is refused, 0: accepted), so that the two check the keys alike.
key_verdicts() {
  local ref=$1 eilc=$2 config=$3 dir entry want set a b
  shift 3
  dir=$(mktemp -d)
  for entry in "$@"; do
    want=${entry%%|*}
    set=${entry#*|}
    a=0
    b=0
    "$ref" "$config" --set ilc.iterations=0 --set "$set" -o "$dir/ref.csv" >/dev/null 2>&1 || a=$?
    "$eilc" run "$config" --set ilc.iterations=0 --set "$set" -q -o "$dir/eilc.csv" \
      >/dev/null 2>&1 || b=$?
    if [ "$a" != "$want" ] || [ "$b" != "$want" ]; then
      echo "key_verdicts: $(basename "$config") --set '$set': eilc_ref.py exit $a, eilc exit $b," \
        "expected $want" >&2
      rm -rf "$dir"
      return 1
    fi
  done
  rm -rf "$dir"
  echo "$(basename "$config"): $# variants of the keys, refused or accepted alike by eilc_ref.py and eilc"
}
