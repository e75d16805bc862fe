#!/usr/bin/env bash
# Copies of a Quake portal file side by side, as one file.
#
#   tools/bench/tile-prt.sh IN.prt N > OUT.prt
#
# Writes N copies of IN (PRT1 or PRT2) with leaf and cluster numbers
# offset per copy, so the copies are disjoint parts of one model with N
# times the cells and portals and the same visibility inside each copy.
# Coordinates are kept as written (shifting them would round them), so the
# copies overlap in space; cells and portals meet only through the portal
# graph, which is all a PVS depends on. A stand-in for a map larger than
# the ones shipped (five copies of start.prt: 1,080 clusters, 3,280
# portals, 81 visible on average), for timing only.
set -euo pipefail
if [ $# -ne 2 ]; then
  sed -n 2,12p "$0" >&2
  exit 2
fi
awk -v n="$2" '
  # Tokens of the whole file, with line breaks kept as "\n" tokens.
  { for (i = 1; i <= NF; i++) tok[++t] = $i; tok[++t] = "\n" }
  function next_tok() { while (tok[++p] == "\n") {} ; return tok[p] }
  END {
    p = 0
    magic = next_tok()
    if (magic == "PRT1") { leafs = next_tok(); portals = next_tok(); cells = leafs }
    else if (magic == "PRT2") { leafs = next_tok(); cells = next_tok(); portals = next_tok() }
    else { print "tile-prt: only PRT1 and PRT2 files" > "/dev/stderr"; exit 1 }
    start = p
    print magic
    print leafs * n
    if (magic == "PRT2") print cells * n
    print portals * n
    for (k = 0; k < n; k++) {
      p = start
      # Portal lines: point count, two cells, then the points as written.
      for (i = 0; i < portals; i++) {
        m = next_tok(); a = next_tok(); b = next_tok()
        line = m " " (a + k * cells) " " (b + k * cells)
        while (tok[p + 1] != "\n") line = line " " tok[++p]
        print line
      }
    }
    if (magic == "PRT2") {
      # Per cluster, its leaves up to -1.
      for (k = 0; k < n; k++) {
        p = start
        for (i = 0; i < portals; i++) { next_tok(); while (tok[p + 1] != "\n") p++ }
        for (c = 0; c < cells; c++) {
          line = ""
          while ((x = next_tok()) != -1) line = line (x + k * leafs) " "
          print line "-1"
        }
      }
    }
  }
' "$1"
