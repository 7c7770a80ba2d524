#!/usr/bin/env bash
# The filter evaluation on every shipped layout: writes docs/filter_eval_layouts.md (or $1)
# with each layout's "steady, horizon 0.35 s" table from `trackgrasp filter-eval --track`.
#     bash scripts/filter_eval_layouts.sh [OUT.md]      # ~30 s on 2 cores
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/filter_eval_layouts.md}
cli=build/apps/trackgrasp/trackgrasp
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
{
  echo "# filter-eval on the shipped layouts"
  echo
  echo "Made by \`bash scripts/filter_eval_layouts.sh\`: \`trackgrasp filter-eval --track"
  echo "scenarios/NAME.yaml\` for each layout (its own plane, no tilt; docs/filter_eval.md,"
  echo "\"Any track\"), the steady case at the 0.35 s horizon. RMS / p95 / max, mm."
  for name in default eased figure8 kidney random conveyor; do
    file=scenarios/$name.yaml
    "$cli" filter-eval --track "$file" --out "$tmp/$name" > /dev/null
    echo
    echo "## $name"
    echo
    sed -n '3p' "$tmp/$name/results.md" | sed -e 's/^Track: //' -e 's/ Noise along.*//'
    echo
    awk '/^## steady, horizon 0.35 s/{on=1; next} on && /^\|/{print; seen=1; next} on && seen{exit}' \
      "$tmp/$name/results.md"
  done
} > "$tmp/out.md"
mv "$tmp/out.md" "$out"
echo "wrote $out"
