#!/bin/bash
# How fast this machine streams memory on one core and on two: the ceiling on the 2-core speed-up
# of the step's streaming parts (the drift, the walls and the kick read and write every grain's
# columns once per step; at N = 10⁵ the columns are several times the L3). reports/performance.md,
# "Why the 2-core speed-up is lower on a Zen 1".
#
#   bash designs/bench/bandwidth.sh [ROUNDS]
#
# Compiles a small C kernel (needs a C compiler with OpenMP: Debian's gcc) over three arrays of
# 2²⁴ doubles (128 MiB each, far beyond any cache) and prints, for 1 and 2 threads, the best of
# ROUNDS (10) passes of a triad `c = a + 3 b` (24 bytes counted per element) and of a dot product
# (16 bytes read per element), then the 2-thread over 1-thread ratio of each.
set -euo pipefail
rounds=${1:-10}
cc=$(command -v cc || command -v gcc || true)
if [ -z "$cc" ]; then
  echo "bandwidth.sh: needs a C compiler with OpenMP (apt-get install gcc)" >&2
  exit 2
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat >"$dir/bw.c" <<'EOF'
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#define N (16L * 1024 * 1024)
static double best(double a, double b) { return a < b ? a : b; }
int main(int argc, char **argv) {
  int rounds = atoi(argv[1]);
  double *a = malloc(N * 8), *b = malloc(N * 8), *c = malloc(N * 8);
  double triad[3], dot[3], sink = 0;
#pragma omp parallel for
  for (long i = 0; i < N; i++) { a[i] = 1; b[i] = 2; c[i] = 0; }
  for (int t = 1; t <= 2; t++) {
    omp_set_num_threads(t);
    triad[t] = dot[t] = 1e30;
    for (int r = 0; r < rounds; r++) {
      double t0 = omp_get_wtime();
#pragma omp parallel for
      for (long i = 0; i < N; i++) c[i] = a[i] + 3.0 * b[i];
      double t1 = omp_get_wtime(), s = 0;
#pragma omp parallel for reduction(+ : s)
      for (long i = 0; i < N; i++) s += a[i] * c[i];
      double t2 = omp_get_wtime();
      triad[t] = best(triad[t], t1 - t0);
      dot[t] = best(dot[t], t2 - t1);
      sink += s;
    }
    printf("threads %d: triad %5.1f GB/s, dot %5.1f GB/s\n", t, 24.0 * N / triad[t] / 1e9,
           16.0 * N / dot[t] / 1e9);
  }
  printf("2 threads over 1: triad %.2fx, dot %.2fx%s\n", triad[1] / triad[2], dot[1] / dot[2],
         sink < 0 ? " " : "");
  return 0;
}
EOF
"$cc" -O2 -fopenmp "$dir/bw.c" -o "$dir/bw"
"$dir/bw" "$rounds"
