#!/usr/bin/env bash
# The paper's ablation rows under one reduced budget: each run end to end from the shipped recon.pt,
# 300 steps of batch 32, one thread; then the one-shot table on 30 val fonts.
set -u
cd "$(dirname "$0")/.."  # the repository root
for name in full no-classifier no-disentangle lines-only; do
  flag=""; [ "$name" != full ] && flag="--$name"
  [ -f runs/abl-$name/last.pt ] || glyph2vec train transfer --data data/train62.npz --val data/val62.npz \
      --out runs/abl-$name --recon glyph2vec/weights/recon.pt $flag --steps 300 --val-every 300 --batch 32 \
      --lr 3e-4 --lr-final 3e-4 --threads 1 > runs/abl-$name.log 2>&1
  glyph2vec -q evaluate transfer --data data/val62.npz --checkpoint runs/abl-$name/last.pt --fonts 30 --refine 0 \
      --vector-fonts 0 --json runs/abl-$name.json > /dev/null 2>&1
done
