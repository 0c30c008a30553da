#!/usr/bin/env bash
# Prints the folder-level include table: for each layer X (a folder of include/view_graph_nav or src),
# the layers Y such that some file under include/view_graph_nav/X or src/X has
# `#include "view_graph_nav/Y/..."` (Y != X); "-" when it includes no other layer.
# Usage: scripts/layer_table.sh [repo root]   (default: the repository holding this script)
set -eo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
layers=$(find include/view_graph_nav src -mindepth 1 -maxdepth 1 -type d -printf '%f\n' | sort -u)
edges=$({ grep -rHoE '^#include "view_graph_nav/[a-z_]+/' include/view_graph_nav src || true; } |
  sed -E 's#^(include/view_graph_nav|src)/([a-z_]+)/[^:]*:\#include "view_graph_nav/([a-z_]+)/#\2 \3#' |
  awk '$1 != $2' | sort -u)
for layer in $layers; do
  deps=$(awk -v l="$layer" '$1 == l { printf "%s%s", (n++ ? ", " : ""), $2 }' <<< "$edges")
  printf '%-12s -> %s\n' "$layer" "${deps:--}"
done
