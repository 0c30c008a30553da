#!/usr/bin/env bash
# Prints the folder-level include table: for each layer X, the layers Y such that some file under
# include/view_graph_nav/X or src/X has `#include "view_graph_nav/Y/..."` (Y != X).
# Usage: scripts/layer_table.sh [repo root]   (default: the repository holding this script)
set -eo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
{ grep -rHoE '^#include "view_graph_nav/[a-z_]+/' include/view_graph_nav src || true; } |
  sed -E 's#^(include/view_graph_nav|src)/([a-z_]+)/[^:]*:\#include "view_graph_nav/([a-z_]+)/#\2 \3#' |
  awk '$1 != $2' | sort -u |
  awk '{ deps[$1] = deps[$1] (deps[$1] ? ", " : "") $2; if (!($1 in seen)) { seen[$1] = 1; order[n++] = $1 } }
       END { for (i = 0; i < n; i++) printf "%-12s -> %s\n", order[i], deps[order[i]] }'
