#!/usr/bin/env bash
# Run a Monte Carlo campaign scenario as a Slurm array job on the local cluster
# (tools/slurm/local-up.sh), merge the shards, and check the merge against the one-process run:
#
#   tools/slurm/campaign.sh SCENARIO.ron SHARDS OUTDIR
#
# Each array task k runs `mxer run SCENARIO --shard k/SHARDS --shard-out OUTDIR/shard-k.json`
# (shards are 0-based contiguous index blocks; each sample draws from its own stream keyed by
# its index, so the bits do not depend on the split); a dependent job runs `mxer merge` on the
# shard files. The script then runs the whole campaign in one process and compares the two
# JSON results byte for byte. Exit 0: identical. MXER (default target/release/mxer) picks the
# binary.
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 SCENARIO.ron SHARDS OUTDIR" >&2; exit 2; }
scenario=$(realpath "$1"); shards=$2; out=$(realpath -m "$3")
mxer=$(realpath "${MXER:-target/release/mxer}")
[ -x "$mxer" ] || { echo "no mxer binary at $mxer: build with cargo build --release" >&2; exit 2; }
mkdir -p "$out"
rm -f "$out"/shard-*.json "$out"/merged.json "$out"/single.json

jid=$(sbatch --parsable --array=0-$((shards - 1)) --output="$out/shard-%a.log" \
    --job-name=mxer-shard --chdir="$out" \
    --wrap "\"$mxer\" run \"$scenario\" --format json --shard \$SLURM_ARRAY_TASK_ID/$shards --shard-out \"$out/shard-\$SLURM_ARRAY_TASK_ID.json\" > /dev/null")
mid=$(sbatch --parsable --dependency=afterok:"$jid" --output="$out/merge.log" \
    --job-name=mxer-merge --chdir="$out" --wait \
    --wrap "\"$mxer\" merge $(for k in $(seq 0 $((shards - 1))); do printf '"%s" ' "$out/shard-$k.json"; done) --format json > \"$out/merged.json\"")
echo "slurm: array job $jid ($shards shards), merge job $mid"
"$mxer" run "$scenario" --format json > "$out/single.json"
if cmp -s "$out/merged.json" "$out/single.json"; then
    echo "identical: $shards Slurm shards merged = one process ($(wc -c < "$out/single.json") bytes)"
else
    echo "DIFFERENT: $out/merged.json vs $out/single.json" >&2
    diff <(head -c 2000 "$out/merged.json") <(head -c 2000 "$out/single.json") >&2 || true
    exit 1
fi
