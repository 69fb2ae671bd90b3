"""Where the first solve's compile time goes: numba's compile events and LLVM's passes.

    python benchmarks/dev_compile_profile.py [--top 15]

One fresh process solves the paper's tail (straight) with ``NUMBA_CACHE_DIR`` set to a
new empty folder, so that numba compiles every kernel the solve needs, and reports:

- the process's CPU time for the solve, the part of it spent in LLVM (numba's
  optimisation and machine-code generation of each library, timed as process CPU time),
  the kernels called from Python, and the number of compilations (serpentail's kernels
  and numba's own implementations of numpy functions, each signature counted);
- the compile time spent in serpentail's kernels and in numba's implementations, each
  compilation counted without the compilations it triggers (wall time: inflated on a
  loaded machine, unlike the CPU time);
- LLVM's share (``NUMBA_LLVM_PASS_TIMINGS``): function passes, module passes and
  machine-code generation ("Finalize object"), summed over every library;
- every kernel compiled more than once (each specialisation costs a full compilation).
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import subprocess
import sys
import tempfile

#: Runs in the fresh process; prints one JSON line.
PROBE = r"""
import collections, importlib, json, pkgutil, time
from numba.core import codegen, event
rec = event.RecordingListener()
event.register("numba:compile", rec)
llvm_cpu = [0.0]
for meth in ("_optimize_functions", "_optimize_final_module", "_finalize_final_module"):
    def timed(self, *a, _f=getattr(codegen.CPUCodeLibrary, meth), **k):
        t = time.process_time()
        try:
            return _f(self, *a, **k)
        finally:
            llvm_cpu[0] += time.process_time() - t
    setattr(codegen.CPUCodeLibrary, meth, timed)
import serpentail as st
import serpentail.kernels as K
d = st.TailDesign.paper()
lcmd = st.straight_cable_lengths(d)
c0 = time.process_time()
st.solve_statics(d, lcmd)
cpu = time.process_time() - c0
excl, count, stack, top = collections.Counter(), collections.Counter(), [], []
for ts, ev in rec.buffer:
    f = ev.data["dispatcher"].py_func
    name = f.__module__ + ":" + f.__qualname__
    if ev.is_start:
        stack.append([name, ts, 0.0])
        continue
    name, t0, children = stack.pop()
    excl[name] += ts - t0 - children
    count[name] += 1
    if stack:
        stack[-1][2] += ts - t0
    else:
        top.append(name)
multi = {}
for m in pkgutil.iter_modules(K.__path__):
    mod = importlib.import_module("serpentail.kernels." + m.name)
    for key, v in vars(mod).items():
        if not hasattr(v, "overloads") or v.__module__ != mod.__name__:
            continue
        if len(v.signatures) > 1:
            multi[m.name + "." + key] = len(v.signatures)
out = {"cpu_s": cpu, "llvm_cpu_s": llvm_cpu[0], "top": top}
print(json.dumps(dict(out, excl=excl, count=count, multi=multi)))
"""

#: Sums LLVM's pass timings over every compiled library (run with the pass timings on).
PROBE_LLVM = r"""
import collections, gc, json, time
import serpentail as st
from numba.core.dispatcher import Dispatcher
d = st.TailDesign.paper()
lcmd = st.straight_cable_lengths(d)
c0 = time.process_time()
st.solve_statics(d, lcmd)
cpu = time.process_time() - c0
totals = collections.Counter()
for obj in gc.get_objects():
    if isinstance(obj, Dispatcher):
        for cres in obj.overloads.values():
            for rec in (cres.metadata or {}).get("llvm_pass_timings") or ():
                key = "function passes" if rec.name.startswith("Function passes") else rec.name
                totals[key] += rec.timings.get_total_time()
print(json.dumps({"cpu_s": cpu, "llvm": totals}))
"""


def _run(code: str, extra_env: dict[str, str]) -> dict:
    with tempfile.TemporaryDirectory(prefix="serpentail-numba-cache-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, **extra_env)
        proc = subprocess.run(
            [sys.executable, "-W", "ignore", "-c", code],
            capture_output=True,
            text=True,
            env=env,
            check=True,
        )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    """Run both probes and print the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=15, help="compilations listed")
    parser.add_argument("--no-llvm", action="store_true", help="skip the LLVM pass timings")
    args = parser.parse_args()
    out = _run(PROBE, {})
    excl, count = collections.Counter(out["excl"]), collections.Counter(out["count"])
    own = {k: v for k, v in excl.items() if k.startswith("serpentail.")}
    print(f"solve with an empty cache: {out['cpu_s']:.1f} s CPU", end="; ")
    print(f"of which LLVM (optimisation and machine code) {out['llvm_cpu_s']:.1f} s")
    print("kernels called from Python:", ", ".join(out["top"]))
    n_all, n_own = sum(count.values()), sum(count[k] for k in own)
    t_all, t_own = sum(excl.values()), sum(own.values())
    print(f"compilations: {n_all} ({len(count)} functions)", end="; ")
    print(f"serpentail {n_own}, numba's {n_all - n_own}")
    print(
        f"compile time, each without what it triggers (wall): serpentail {t_own:.1f} s, "
        f"numba's implementations {t_all - t_own:.1f} s"
    )
    for name, t in excl.most_common(args.top):
        print(f"  {t:6.2f} s  x{count[name]}  {name}")
    print("kernels with more than one specialisation:", out["multi"] or "none")
    if not args.no_llvm:
        llvm = _run(PROBE_LLVM, {"NUMBA_LLVM_PASS_TIMINGS": "1"})
        print(f"LLVM (second process, {llvm['cpu_s']:.1f} s CPU with the timings on):")
        for name, t in sorted(llvm["llvm"].items(), key=lambda kv: -kv[1]):
            print(f"  {t:6.2f} s  {name}")


if __name__ == "__main__":
    main()
