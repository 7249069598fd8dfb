#!/usr/bin/env python3
"""Post-processing for bench/cortex-m/run.sh (standard library only).

  analyze.py core LABEL ELF TRACE QEMU_OUT HOST_OUT JSON
      Per-call instruction counts from a QEMU `-singlestep -d exec,nochain`
      trace, code size (wrapper symbol and everything it calls), f64 use,
      stack depth and the bit comparison against the host, for one core.
  analyze.py report JSON... MD
      Merges the per-core results into the markdown table (printed and
      written to MD).
"""
import bisect
import json
import re
import subprocess
import sys
from collections import defaultdict

PAINT, MARGIN = 4096, 64  # src/cm.rs
TRACE_PC = re.compile(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/")
FUNC_HDR = re.compile(r"^([0-9a-f]+) <(.+)>:$")
INSN = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")
TARGET = re.compile(r"<([^>+]+)>$")
# Software double-precision helpers (compiler-builtins / libgcc names).
SOFT_F64 = re.compile(
    r"^(__aeabi_d|__aeabi_[fil]2d|__aeabi_ui2d|__aeabi_ul2d|__aeabi_d2|"
    r"__(add|sub|mul|div|neg)df3$|__(eq|ne|lt|le|gt|ge|unord|cmp)df2$|"
    r"__extendsfdf2$|__truncdfsf2$|__float(un)?(si|di)df$|__fix(uns)?df(si|di)$)"
)


def sh(*cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def symbols(elf):
    """Function symbols: list of (start, size, mangled, demangled)."""
    raw = sh("arm-none-eabi-nm", "-S", "--defined-only", elf).splitlines()
    dem = sh("arm-none-eabi-nm", "-S", "-C", "--defined-only", elf).splitlines()
    out = {}
    for a, b in zip(raw, dem):
        pa, pb = a.split(None, 3), b.split(None, 3)
        if len(pa) == 4 and pa[2] in "tTwW":
            start = int(pa[0], 16) & ~1
            out[start] = (start, int(pa[1], 16), pa[3], pb[3])
    return sorted(out.values())


def disassembly(elf):
    """{function: [(addr, mnemonic, operands)]} from objdump."""
    funcs, cur = {}, None
    for line in sh("arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf).splitlines():
        m = FUNC_HDR.match(line)
        if m:
            cur = m.group(2)
            funcs.setdefault(cur, [])
            continue
        m = INSN.match(line)
        if m and cur is not None:
            funcs[cur].append((int(m.group(1), 16), m.group(2), m.group(3)))
    return funcs


def closure(root, funcs):
    """Functions reachable from root through direct calls and tail branches."""
    seen, todo, indirect = set(), [root], []
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        for _, mn, ops in funcs.get(f, []):
            base = mn.split(".")[0]
            if base in ("bl", "blx", "b") or (base.startswith("b") and len(base) == 3 and base not in ("bic", "bfi", "bfc")):
                t = TARGET.search(ops)
                if t and t.group(1) in funcs and t.group(1) != f:
                    todo.append(t.group(1))
                elif base == "blx" and not t:
                    indirect.append((f, ops))
    return seen, indirect


def frame_bytes(insns):
    """Stack bytes a function reserves: push/stmdb sp!/vpush lists and sub sp, #imm."""
    total = 0
    for _, mn, ops in insns:
        base = mn.split(".")[0]
        if base in ("push", "vpush") or (base == "stmdb" and ops.startswith("sp!")):
            regs = re.search(r"\{(.*)\}", ops)
            for item in (regs.group(1).split(",") if regs else []):
                item = item.strip()
                width = 8 if item.startswith("d") else 4
                if "-" in item:
                    a, b = item.split("-")
                    total += width * (int(b.lstrip("drs")) - int(a.lstrip("drs")) + 1)
                else:
                    total += width
        elif base in ("sub", "subw") and ops.startswith("sp,"):
            imm = re.findall(r"#(\d+)", ops.split("@")[0])
            if imm:
                total += int(imm[-1])
    return total


def static_stack(f, funcs, memo, active=()):
    """Frame of f plus the deepest callee chain (direct calls and tail branches)."""
    if f in memo:
        return memo[f]
    if f in active:
        return None  # recursion: no static bound
    worst = 0
    for _, mn, ops in funcs.get(f, []):
        base = mn.split(".")[0]
        if base in ("bl", "blx", "b") or (base.startswith("b") and len(base) == 3 and base not in ("bic", "bfi", "bfc")):
            t = TARGET.search(ops)
            if t and t.group(1) in funcs and t.group(1) != f:
                sub = static_stack(t.group(1), funcs, memo, active + (f,))
                if sub is None:
                    memo[f] = None
                    return None
                worst = max(worst, sub)
    memo[f] = frame_bytes(funcs.get(f, [])) + worst
    return memo[f]


def counts(trace, syms, wrappers):
    """Per-call instruction counts of each wrapper and where they were spent."""
    starts = [s[0] for s in syms]
    entry = {syms[starts.index(a)][0]: n for n, a in wrappers.items()}
    res = defaultdict(list)
    where = defaultdict(lambda: defaultdict(int))
    prev, cur, ret, n, by = None, None, None, 0, None
    with open(trace) as fh:
        for line in fh:
            m = TRACE_PC.match(line)
            if not m:
                continue
            pc = int(m.group(1), 16)
            if cur is None:
                if pc in entry and prev is not None:
                    cur, ret, n, by = entry[pc], prev + 4, 0, defaultdict(int)
                else:
                    prev = pc
                    continue
            if pc == ret:
                res[cur].append(n)
                for k, v in by.items():
                    where[cur][k] += v
                cur = None
            else:
                n += 1
                i = bisect.bisect_right(starts, pc) - 1
                by[syms[i][3] if i >= 0 and pc < syms[i][0] + max(syms[i][1], 2) else "?"] += 1
            prev = pc
    return res, where


def category(name, wrapper):
    if name == wrapper:
        return "body"
    if SOFT_F64.match(name.split("::")[-1]):
        return "soft-f64"
    if "trig" in name or "libm" in name:
        return "trig"
    if name in ("memcpy", "memset", "memmove") or "mem" in name.split("::")[-1]:
        return "mem"
    return "other"


def parse_out(path):
    r, s = {}, defaultdict(list)
    with open(path) as fh:
        text = fh.read()
    for line in text.splitlines():
        p = line.split()
        if p and p[0] == "R":
            r[(p[1], p[2], int(p[3]))] = p[4:]
        elif p and p[0] == "S":
            s[(p[1], p[2])].append(int(p[4]))
    return r, s, ("END" in text and "PANIC" not in text)


def core(label, elf, trace, qout, hout, js):
    syms = symbols(elf)
    by_name = {s[2]: s for s in syms}
    wrappers = {n: s[0] for n, s in by_name.items() if n.startswith("run_")}
    funcs = disassembly(elf)
    dem = {s[2]: s[3] for s in syms}
    size = {s[2]: s[1] for s in syms}
    memo = {}
    cnt, where = counts(trace, syms, wrappers)
    r_t, st, ok = parse_out(qout)
    r_h, _, _ = parse_out(hout)
    rows = []
    for w in sorted(wrappers):
        m = re.match(r"run_(puma560|barrett_bh282|chain7)_(.+)_(fast|libm)$", w)
        model, kern, prov = m.groups()
        kernel = f"{model}.{kern}"
        reach, indirect = closure(w, funcs)
        f64_insns = sorted({mn for f in reach for _, mn, _ in funcs.get(f, []) if ".f64" in mn})
        soft = sorted({dem.get(f, f).split("::")[-1] for f in reach if SOFT_F64.match(dem.get(f, f).split("::")[-1])})
        keys = [k for k in r_t if k[0] == kernel and k[1] == prov]
        same = sum(1 for k in keys if r_h.get(k) == r_t[k])
        words = sum(len(r_t[k]) for k in keys)
        diff_words = sum(1 for k in keys for a, b in zip(r_h.get(k, []), r_t[k]) if a != b)
        other = "libm" if prov == "fast" else "fast"
        vs_other = sum(1 for k in keys for a, b in zip(r_t[k], r_t.get((k[0], other, k[2]), [])) if a != b)
        cats = defaultdict(int)
        for name, v in where[w].items():
            cats[category(name, dem.get(w, w))] += v
        calls = cnt.get(w, [])
        stack = st.get((kernel, prov), [])
        rows.append({
            "kernel": kernel, "core": label, "provider": prov,
            "insns": calls,
            "where": {k: v / max(len(calls), 1) for k, v in cats.items()},
            "top": sorted(((v / max(len(calls), 1), dem.get(n, n)) for n, v in where[w].items()), reverse=True)[:6],
            "size_wrapper": size[w],
            "size_total": sum(size.get(f, 0) for f in reach),
            "callees": sorted(dem.get(f, f) for f in reach if f != w),
            "indirect_calls": len(indirect),
            "stack": max(stack) if stack else None,
            "stack_static": static_stack(w, funcs, memo),
            "stack_overflowed_paint": bool(stack) and max(stack) >= PAINT - MARGIN,
            "host_same_states": same, "states": len(keys),
            "host_diff_words": diff_words, "words": words,
            "vs_other_provider_diff_words": vs_other,
            "f64_insns": f64_insns, "soft_f64_calls": soft,
        })
    text_size = sum(int(x) for x in sh("arm-none-eabi-size", elf).splitlines()[1].split()[:1])
    with open(js, "w") as fh:
        json.dump({"core": label, "ran_to_end": ok, "image_text": text_size, "rows": rows}, fh, indent=1)
    if not ok:
        sys.exit(f"{label}: the QEMU run did not reach END")


def fmt_insns(c):
    if not c:
        return "n/a"
    mean = sum(c) / len(c)
    lo, hi = min(c), max(c)
    return f"{mean:,.0f}" + ("" if lo == hi else f" ({lo:,}–{hi:,})")


def report(jss, md):
    cores = [json.load(open(j)) for j in jss]
    order = ["puma560.fk_link6", "puma560.mass_matrix", "puma560.inverse_dynamics",
             "puma560.forward_dynamics", "barrett_bh282.fk_f1_tip",
             "barrett_bh282.inverse_dynamics", "chain7.inverse_dynamics"]
    L = []
    L.append("Summary (mean instructions per call over the 4 input states; code bytes of the kernel's wrapper plus every function it calls; stack painted = deepest word written by the call, static = deepest chain of frames in the disassembly; bits: outputs of this core vs the same harness on x86-64, each provider against itself):")
    L.append("")
    L.append("| kernel | core | instructions fast | instructions libm | libm / fast | code bytes fast / libm | stack bytes fast / libm | bits vs host |")
    L.append("|---|---|---:|---:|---:|---:|---:|---|")
    for k in order:
        for c in cores:
            f = next((r for r in c["rows"] if r["kernel"] == k and r["provider"] == "fast"), None)
            b = next((r for r in c["rows"] if r["kernel"] == k and r["provider"] == "libm"), None)
            if not f or not b:
                continue
            nf = sum(f["insns"]) / max(len(f["insns"]), 1)
            nb = sum(b["insns"]) / max(len(b["insns"]), 1)
            ok = all(r["host_same_states"] == r["states"] for r in (f, b))
            st = lambda r: f"{r['stack']}" + ("" if r["stack_static"] == r["stack"] else f" ({r['stack_static']})")
            L.append(f"| {k} | {c['core']} | {nf:,.0f} | {nb:,.0f} | {nb / nf:.2f}x | "
                     f"{f['size_total']:,} / {b['size_total']:,} | {st(f)} / {st(b)} | "
                     + ("identical, both providers" if ok else "DIFFERS (see below)") + " |")
    L.append("")
    L.append("Stack: one number where painted and static agree, else painted (static).")
    L.append("")
    L.append("Per provider:")
    L.append("")
    L.append("| kernel | core | trig | instructions / call | share in trig / soft-f64 | code bytes (wrapper / with callees) | stack bytes (painted / static) | bits vs host f32 |")
    L.append("|---|---|---|---:|---:|---:|---:|---|")
    for k in order:
        for c in cores:
            for prov in ("fast", "libm"):
                r = next((r for r in c["rows"] if r["kernel"] == k and r["provider"] == prov), None)
                if r is None:
                    continue
                n = sum(r["insns"]) / max(len(r["insns"]), 1)
                w = r["where"]
                share = f"{100 * w.get('trig', 0) / n:.0f}% / {100 * w.get('soft-f64', 0) / n:.0f}%" if n else "n/a"
                st = "n/a" if r["stack"] is None else (f">= {r['stack']}" if r["stack_overflowed_paint"] else str(r["stack"]))
                st += " / " + ("recursive" if r["stack_static"] is None else str(r["stack_static"]))
                if r["host_same_states"] == r["states"]:
                    bits = f"identical ({r['states']}/{r['states']} states)"
                else:
                    bits = f"differs: {r['host_diff_words']} of {r['words']} words"
                L.append(f"| {k} | {c['core']} | {prov} | {fmt_insns(r['insns'])} | {share} | "
                         f"{r['size_wrapper']:,} / {r['size_total']:,} | {st} | {bits} |")
    L.append("")
    L.append("Double precision left in the fast (`modelc_runtime::trig`) variant, per core (f64 instructions / soft-float f64 helpers reachable from the kernel):")
    L.append("")
    for c in cores:
        f = [r for r in c["rows"] if r["provider"] == "fast"]
        ins = sorted({i for r in f for i in r["f64_insns"]})
        soft = sorted({i for r in f for i in r["soft_f64_calls"]})
        L.append(f"- {c['core']}: " + ("none" if not ins and not soft else
                 f"f64 instructions {ins or 'none'}, helpers {soft or 'none'}"))
    L.append("")
    L.append("The libm variant, for comparison:")
    L.append("")
    for c in cores:
        f = [r for r in c["rows"] if r["provider"] == "libm"]
        ins = sorted({i for r in f for i in r["f64_insns"]})
        soft = sorted({i for r in f for i in r["soft_f64_calls"]})
        L.append(f"- {c['core']}: f64 instructions {', '.join(ins) or 'none'}; soft-float helpers {', '.join(soft) or 'none'}")
    L.append("")
    L.append("Fast vs libm outputs on the same core (output words whose bits differ, all states):")
    L.append("")
    for c in cores:
        parts = []
        for k in order:
            r = next((r for r in c["rows"] if r["kernel"] == k and r["provider"] == "fast"), None)
            if r:
                parts.append(f"{k} {r['vs_other_provider_diff_words']}/{r['words']}")
        L.append(f"- {c['core']}: " + ", ".join(parts))
    L.append("")
    for c in cores:
        for prov in ("fast", "libm"):
            L.append(f"Where the instructions go, {c['core']}, {prov} (mean per call, top functions):")
            L.append("")
            for k in order:
                r = next((r for r in c["rows"] if r["kernel"] == k and r["provider"] == prov), None)
                if r:
                    L.append(f"- {k}: " + "; ".join(f"`{name.split('::h')[0]}` {v:,.0f}" for v, name in r["top"][:4]))
            L.append("")
    L.append("Image .text per core (all 14 wrappers, harness, core::fmt): " +
             ", ".join(f"{c['core']} {c['image_text']:,} B" for c in cores))
    out = "\n".join(L) + "\n"
    print(out)
    with open(md, "w") as fh:
        fh.write(out)


if __name__ == "__main__":
    if sys.argv[1] == "core":
        core(*sys.argv[2:9])
    elif sys.argv[1] == "report":
        report(sys.argv[2:-1], sys.argv[-1])
    else:
        sys.exit(__doc__)
