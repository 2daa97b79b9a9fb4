#!/bin/bash
# Runs trace_bench's configurations alternately (short runs, N rounds) so that the load
# of other jobs on the shared machine hits all of them alike, then prints the README
# table: medians (and best) of rays/s, rays per CPU-second, the 2-vs-1 thread speedups
# and the tracer / Embree-limit ratio.
# Usage: tests/bench/run_trace_bench.sh [build dir] [rounds]
set -euo pipefail
build=${1:-build}
rounds=${2:-8}
bench="$build/tests/trace_bench"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for i in $(seq 1 "$rounds"); do
  for f in BM_PathTracer/1/ BM_PathTracer/2/ BM_EmbreeIncoherentRays/1/ BM_EmbreeIncoherentRays/2/ \
           BM_ParallelControl/1/ BM_ParallelControl/2/; do
    "$bench" --benchmark_filter="^$f" --benchmark_min_time=0.3 --benchmark_format=json 2>/dev/null \
      > "$out/$i-${f//\//_}.json"
  done
done
python3 - "$out" <<'PY'
import json, glob, statistics as st, sys
runs={}
for f in glob.glob(sys.argv[1] + '/*.json'):
    try: d=json.load(open(f))
    except Exception: continue
    for b in d['benchmarks']:
        runs.setdefault(b['run_name'].replace('/real_time',''),[]).append(b)
def col(k,f): return [x[f] for x in runs[k]]
n=len(runs['BM_PathTracer/1'])
print(f"| measurement ({n} alternating runs each) | 1 thread median (best) | 2 threads median (best) | 2-vs-1 speedup, medians (best) |")
print("|---|---|---|---|")
for name,key in [("full path tracer, rays/s","BM_PathTracer"),("pure Embree incoherent rays, rays/s","BM_EmbreeIncoherentRays")]:
    a=col(key+'/1','rays_per_second'); b=col(key+'/2','rays_per_second')
    print(f"| {name} | {st.median(a)/1e6:.2f} M ({max(a)/1e6:.2f} M) | {st.median(b)/1e6:.2f} M ({max(b)/1e6:.2f} M) | {st.median(b)/st.median(a):.2f}× ({max(b)/max(a):.2f}×) |")
for name,key in [("full path tracer, rays per CPU-second","BM_PathTracer"),("pure Embree, rays per CPU-second","BM_EmbreeIncoherentRays")]:
    a=col(key+'/1','rays_per_cpu_second'); b=col(key+'/2','rays_per_cpu_second')
    print(f"| {name} | {st.median(a)/1e6:.2f} M | {st.median(b)/1e6:.2f} M | — |")
a=col('BM_ParallelControl/1','real_time'); b=col('BM_ParallelControl/2','real_time')
print(f"| parallel control (integer loop), wall ms | {st.median(a):.1f} ({min(a):.1f}) | {st.median(b):.1f} ({min(b):.1f}) | {st.median(a)/st.median(b):.2f}× ({min(a)/min(b):.2f}×) |")
t1=st.median(col('BM_PathTracer/1','rays_per_second')); e1=st.median(col('BM_EmbreeIncoherentRays/1','rays_per_second'))
t2=st.median(col('BM_PathTracer/2','rays_per_second')); e2=st.median(col('BM_EmbreeIncoherentRays/2','rays_per_second'))
tc=st.median(col('BM_PathTracer/1','rays_per_cpu_second')); ec=st.median(col('BM_EmbreeIncoherentRays/1','rays_per_cpu_second'))
print(f"\nratio tracer/Embree: {t1/e1:.2f} (1 thread), {t2/e2:.2f} (2 threads), {tc/ec:.2f} (per CPU-second); rays per frame {int(runs['BM_PathTracer/1'][0]['rays_per_frame'])}")
PY
