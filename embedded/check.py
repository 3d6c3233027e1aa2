#!/usr/bin/python3
"""Checks one firmware run against the host's double reference and reports its costs.

    check.py compare <name> <reference.txt> <firmware.txt>
    check.py report <build-dir> <results-dir>

compare: every value the reference gives a tolerance for must appear in the firmware's output,
and |firmware - reference| must not exceed that tolerance (host/reference.cpp derives each one).
The firmware prints floats as their IEEE-754 bits, so the comparison sees its exact values.

report: per controller, .text/.data/.bss of its ELF (arm-none-eabi-size), the code reachable
from each measured step (the step's call graph from the disassembly, summed over the symbol
sizes of arm-none-eabi-nm), the worst static stack of that call graph (GCC's
-fcallgraph-info=su, flagged when a function's frame is dynamic or unknown), the stack the step
used at run time (painting), and instructions per step (SysTick under QEMU's -icount shift=0,
calibrated on a loop of known length). Writes results/report.md and checks the budgets: the MPC
step within 16 KiB of flash and 4 KiB of stack, the PID update within 1 KiB of flash.
Exit status 1 on any failed check.
"""

import re
import struct
import subprocess
import sys
from pathlib import Path


def parse_firmware(path):
    values = {}
    for line in Path(path).read_text().splitlines():
        parts = line.split()
        if len(parts) != 3:
            continue
        key, index, text = parts
        if text.startswith("0x"):
            value = struct.unpack(">f", bytes.fromhex(text[2:]))[0]
        else:
            value = int(text)
        values[(key, int(index))] = value
    return values


def compare(name, reference, firmware):
    fw = parse_firmware(firmware)
    failures = 0
    worst = {}
    for line in Path(reference).read_text().splitlines():
        key, index, value, tolerance = line.split()
        index, value, tolerance = int(index), float(value), float(tolerance)
        if tolerance < 0:
            continue
        if (key, index) not in fw:
            print(f"FAIL {name}: {key}[{index}] missing from the firmware's output")
            failures += 1
            continue
        diff = abs(fw[(key, index)] - value)
        ratio = diff / tolerance if tolerance > 0 else float("inf") * (diff > 0)
        if not diff <= tolerance:
            print(f"FAIL {name}: {key}[{index}] firmware {fw[(key, index)]!r} host {value!r} "
                  f"differ by {diff:.3g} > tolerance {tolerance:.3g}")
            failures += 1
        w = worst.get(key)
        if w is None or ratio > w[2]:
            worst[key] = (diff, tolerance, ratio)
    for key, (diff, tolerance, ratio) in sorted(worst.items()):
        print(f"{name}: {key:12s} worst |float - double| {diff:9.3g}  tolerance {tolerance:9.3g}"
              f"  ({ratio:.2g} of it)")
    return 1 if failures else 0


# The measured steps: key -> (program, which lambda of the program's scenario runs the step). The
# function of the meter that calls that lambda is the root of the step's call graph; the step's
# code is everything the root reaches, without the root (the meter) itself.
STEPS = {
    "pid.update": ("pid", 1),
    "lqr.design": ("lqr", 1),
    "lqr.step": ("lqr", 2),
    "mpc.step": ("mpc", 1),
    "ilqr.solve": ("ilqr", 1),
}


def step_pattern(program, lambda_number):
    """The meter's function that runs lambda number n of the program's scenario."""
    return (r"^unsigned long ctrl_fw::stack_used_by<ctrl_fw::Meter::measure<ctrl_embedded::"
            rf"{program}_scenario<[^{{]*\{{lambda\(\)#{lambda_number}\}}>")
BUDGETS = {"mpc.step": {"flash": 16 * 1024, "stack": 4 * 1024}, "pid.update": {"flash": 1024}}


def run(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def demangle(names):
    out = subprocess.run(["c++filt"], input="\n".join(names), check=True, capture_output=True,
                         text=True).stdout.splitlines()
    return dict(zip(names, out))


def symbols(elf):
    """Function symbols of the ELF: name -> size, and address -> name."""
    sizes, at = {}, {}
    for line in run("arm-none-eabi-nm", "-S", elf).splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tTW":
            address, size, _, name = parts
            sizes[name] = int(size, 16)
            at[int(address, 16) & ~1] = name
    return sizes, at


def call_graph(elf):
    """Direct calls and branches between functions in the disassembly, and the functions that
    make an indirect call (blx/bx to a register other than lr)."""
    edges, indirect, current = {}, set(), None
    for line in run("arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf).splitlines():
        m = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if m:
            current = m.group(1)
            edges.setdefault(current, set())
            continue
        if current is None:
            continue
        m = re.search(r"\t(bl|blx|b|b\.w|b[a-z]{2}(?:\.w)?)\s+[0-9a-f]+ <([^+>]+)(\+0x[0-9a-f]+)?>",
                      line)
        if m and m.group(2) != current:
            edges[current].add(m.group(2))
        elif re.search(r"\t(blx|bx)\s+r([0-9]|1[0-2])\b", line):
            indirect.add(current)
    return edges, indirect


def stack_frames(build, program):
    """Static frame sizes from GCC's .ci call graph of the program's objects:
    mangled name -> (bytes, qualifier)."""
    frames, ci_edges = {}, {}
    for ci in Path(build).glob(f"CMakeFiles/{program}.dir/**/*.ci"):
        frames_edges(ci, frames, ci_edges)
    for ci in Path(build).glob("CMakeFiles/ctrl_firmware_runtime.dir/**/*.ci"):
        frames_edges(ci, frames, ci_edges)
    return frames, ci_edges


def frames_edges(ci, frames, ci_edges):
    text = ci.read_text()
    for title, label in re.findall(r'node: \{ title: "([^"]*)" label: "([^"]*)"', text):
        name = title.split(":")[-1]
        m = re.search(r"\\n(\d+) bytes \((\w+(?:,\w+)*)\)", label)
        if m:
            frames[name] = (int(m.group(1)), m.group(2))
    for a, b in re.findall(r'edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"', text):
        ci_edges.setdefault(a.split(":")[-1], set()).add(b.split(":")[-1])


def reachable(root, edges):
    seen, todo = {root}, [root]
    while todo:
        for callee in edges.get(todo.pop(), ()):
            if callee not in seen:
                seen.add(callee)
                todo.append(callee)
    return seen


def worst_stack(root, edges, frames):
    """Deepest sum of static frames along the call graph from root; with the names whose frame
    is dynamic or unknown, and whether a cycle was cut."""
    memo, flags, cycle = {}, set(), [False]

    def depth(f, path):
        if f in memo:
            return memo[f]
        if f in path:
            cycle[0] = True
            return 0
        frame, qualifier = frames.get(f, (0, "unknown"))
        if qualifier != "static":
            flags.add(f)
        below = max((depth(g, path | {f}) for g in edges.get(f, ())), default=0)
        memo[f] = frame + below
        return memo[f]

    return depth(root, frozenset()), flags, cycle[0]


def report(build, results):
    build, results = Path(build), Path(results)
    failures = 0
    lines = ["| program | ELF .text | .data | .bss | step | step code (bytes) | meter and inlined "
             "step (bytes) | static stack (bytes) | stack used (bytes) | instructions per call "
             "(mean / worst) | calls |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, (program, lambda_number) in STEPS.items():
        pattern = step_pattern(program, lambda_number)
        elf = build / f"{program}.elf"
        text, data, bss = map(int, run("arm-none-eabi-size", str(elf)).splitlines()[1].split()[:3])
        sizes, _ = symbols(str(elf))
        edges, indirect = call_graph(str(elf))
        names = demangle(list(sizes))
        roots = [n for n in sizes if re.search(pattern, names[n])]
        if len(roots) != 1:
            print(f"FAIL report: {len(roots)} functions match the step {key} in {elf}")
            failures += 1
            continue
        code = reachable(roots[0], edges)
        code_bytes = sum(sizes.get(n, 0) for n in code - {roots[0]})
        frames, ci_edges = stack_frames(build, program)
        merged = {f: edges.get(f, set()) | ci_edges.get(f, set()) for f in set(edges) | set(ci_edges)}
        static, flagged, cycle = worst_stack(roots[0], merged, frames)
        fw = parse_firmware(results / f"{program}.txt")
        ticks_per_instruction = fw[("calibration.ticks", 0)] / fw[("calibration.instructions", 0)]
        calls = fw[(key + ".calls", 0)]
        mean = fw[(key + ".ticks", 0)] / ticks_per_instruction / calls
        worst = fw[(key + ".worst_ticks", 0)] / ticks_per_instruction
        used = fw[(key + ".stack", 0)]
        dynamic = [names.get(f, f) for f in flagged if f in code and frames.get(f, (0, "unknown"))[1] != "unknown"]
        unknown = [f for f in flagged if f in code and f not in frames]
        note = []
        if dynamic:
            note.append(f"dynamic frames: {len(dynamic)}")
        if unknown:
            note.append(f"library functions without frame data: {len(unknown)}")
        if cycle:
            note.append("recursion cut")
        if code & indirect:
            note.append(f"indirect calls in {len(code & indirect)} functions")
        static_text = f"{static}" + (f" ({'; '.join(note)})" if note else "")
        lines.append(f"| {program} | {text} | {data} | {bss} | {key} | {code_bytes} | "
                     f"{sizes[roots[0]]} | {static_text} | {used} | {mean:.0f} / {worst:.0f} | "
                     f"{calls} |")
        for budget, limit in BUDGETS.get(key, {}).items():
            value = code_bytes if budget == "flash" else used
            verdict = "ok" if value <= limit else "FAIL"
            print(f"budget {key} {budget}: {value} of {limit} bytes: {verdict}")
            if value > limit:
                failures += 1
            if budget == "stack" and static > limit and not dynamic:
                print(f"FAIL budget {key} static stack {static} > {limit}")
                failures += 1
    for program in ("mpc", "ilqr"):
        fw = parse_firmware(results / f"{program}.txt")
        lines.append(f"\n{program}: {fw[('heap.setup_bytes', 0)]} bytes of heap at construction and "
                     "setup, none after")
    lines.append("\nInstructions are counted in SysTick ticks of 40 instructions each (QEMU's "
                 "-icount shift=0, calibrated on a loop of known length): one call's count is "
                 "exact to 40 instructions, a mean over n calls to 40/n.")
    (results / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "compare":
        sys.exit(compare(*sys.argv[2:]))
    if len(sys.argv) == 4 and sys.argv[1] == "report":
        sys.exit(report(*sys.argv[2:]))
    print(__doc__)
    sys.exit(2)
