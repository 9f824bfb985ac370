#!/bin/sh
# Writes the style_*_model.h headers that the Debian libliggghts-dev does not
# ship (LIGGGHTS generates them at its own build time): one #include per
# shipped model header that declares a *_MODEL(...) id, plus this plugin's.
# Usage: gen_style_headers.sh LIGGGHTS_INCLUDE_DIR PLUGIN_SRC_DIR OUT_DIR
set -eu
inc=$1; src=$2; out=$3
mkdir -p "$out"
for kind in normal tangential cohesion rolling surface; do
  macro=$(echo "$kind" | tr a-z A-Z)_MODEL
  f="$out/style_${kind}_model.h"
  : > "$f.tmp"
  for h in "$inc"/${kind}_model_*.h "$src"/${kind}_model_*.h; do
    [ -f "$h" ] || continue
    grep -q "^${macro}(" "$h" || continue
    echo "#include \"$(basename "$h")\"" >> "$f.tmp"
  done
  # only rewrite on change, so make does not rebuild needlessly
  if [ -f "$f" ] && cmp -s "$f" "$f.tmp"; then rm "$f.tmp"; else mv "$f.tmp" "$f"; fi
done
# granular_styles.h includes the whitelist of pre-combined models; this
# plugin registers its own combinations, so the list stays empty here.
[ -f "$out/style_contact_model.h" ] || echo "/* empty: see walton_plugin.cpp */" > "$out/style_contact_model.h"
