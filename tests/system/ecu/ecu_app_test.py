#!/usr/bin/env python3
"""The whole firmware on the emulated Cortex-M4F (issue 12): ecu_app_m4f.elf under
qemu-system-arm -M mps2-an386 against busrange-ecu on the host. With --m3 first (issue 13):
ecu_app_m3.elf, the fixed-point build, on the Cortex-M3 (mps2-an385) against busrange-ecu
--arithmetic fixed, with the M3's budgets (mean <= 10,000, max <= 40,000 instructions a tick).

  replay   HOST_ECU BUSRANGE IMAGE ROUTE LOG...
                                        both demo logs (gunzipped to a temp folder), outputs bit for bit:
                                        busrange-ecu --route ROUTE (the CSV), the ECU the route image
                                        `busrange route --from ROUTE --image` writes
  budgets  BUSRANGE IMAGE ROUTE LOG...  flash <= 64 KiB, RAM (static + stack high-water) <= 16 KiB;
                                        instructions per tick (qemu -icount: exact counts) over both
                                        logs: mean <= 5,000, max <= 20,000
  doubles  IMAGE                        no __aeabi_d* helper reachable from the tick, from the NV
                                        store's slots (DualSlotNvStorage), nor from power-up and the
                                        record (power_up, save, restore, nv_fields, the record's codec);
                                        nm: no __aeabi_d* helper anywhere in the image
  badroute BUSRANGE IMAGE ROUTE LOG     damaged route images (magic, CRC, truncated, a point out of
                                        range, trailing bytes) refused with exit 3 and the byte; a
                                        missing one exit 4
  heaptrap ARM_BUILD_DIR                the deliberate heap / exception uses fail to link, the image links
  unit     IMAGE FAIL_IMAGE COUNT       the core's unit tests on the ECU (the GoogleTest subset): `COUNT passed,
                                        0 failed` less the long simulations left out (LONG_UNIT_TESTS), and
                                        the subset's own failing tests make FAIL_IMAGE exit 1
  realtime IMAGE LOG                    the SysTick-driven 10 ms loop under qemu -icount: 300 ticks in 3 s of
                                        SysTick time, no overrun, the FPGA's 100 Hz clock agrees; with 12 ms
                                        of load a tick, every tick is an overrun and the app counts them
  arith    HOST_ECU BUSRANGE ROUTE LOG... the fixed-point app against the double one (the same network's int16
                                        weights, de-quantised) on the host, frame by frame
                                        through the DBC (busrange log to-csv): SoC within 0.05 pp, predicted
                                        current within 1 A RMS, range within 0.5 % of the run's total range
                                        from 10 % of the distance; no saturation (Est_Diag NonFiniteCount 0)

Exit 0 passed, 1 failed, 2 usage, 77 (ctest: skipped) without qemu-system-arm, the arm-none-eabi tools or the image.
"""
import csv
import gzip
import io
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

FLASH_BUDGET = 64 * 1024
RAM_BUDGET = 16 * 1024
TARGET_MEAN, TARGET_MAX = 5000, 20000  # the instructions per tick with PIML and a route
MACHINE, PROGRAM, HOST_ARGS = "mps2-an386", "ecu_app_m4f", []


def use_m3():
    """The fixed-point app on the Cortex-M3: 2x the M4F's instruction budget (issue 13)."""
    global MACHINE, PROGRAM, HOST_ARGS, TARGET_MEAN, TARGET_MAX
    MACHINE, PROGRAM, HOST_ARGS = "mps2-an385", "ecu_app_m3", ["--arithmetic", "fixed"]
    TARGET_MEAN, TARGET_MAX = 10000, 40000


def skip(why):
    print(f"skip: {why}")
    sys.exit(77)


def need(*tools):
    for t in tools:
        if shutil.which(t) is None:
            skip(f"no {t}")


def need_image(image):
    if not os.path.isfile(image):
        preset = "arm-m3" if PROGRAM == "ecu_app_m3" else "arm-m4f"
        skip(f"no ECU image at {image} (build the {preset} preset first: cmake --build --preset {preset})")


def qemu(image, args, icount=False, timeout=600):
    """icount: False, True (shift=10: instruction counts) or the -icount option itself."""
    sh = "enable=on,target=native,chardev=sh0," + ",".join("arg=" + a for a in [PROGRAM] + args)
    icount_opts = "shift=10" if icount is True else icount
    cmd = ["qemu-system-arm", "-M", MACHINE] + (["-icount", icount_opts] if icount_opts else []) + [
        "-display", "none", "-monitor", "none", "-serial", "none", "-chardev", "stdio,id=sh0",
        "-semihosting-config", sh, "-kernel", image]
    r = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout)
    return r.returncode, r.stdout + r.stderr


def unpack(logs, tmp):
    out = []
    for log in logs:
        name = os.path.basename(log).removesuffix(".gz")
        path = os.path.join(tmp, name)
        with (gzip.open(log, "rb") if log.endswith(".gz") else open(log, "rb")) as src, open(path, "wb") as dst:
            shutil.copyfileobj(src, dst)
        out.append(path)
    return out


def route_image(busrange, route, tmp):
    """The ECU's route image of the route CSV, as the depot tool writes it (None: it failed)."""
    out = os.path.join(tmp, "route.brrt")
    r = subprocess.run([busrange, "route", "--from", route, "--image", "-o", out], capture_output=True, text=True)
    if r.returncode != 0:
        print(f"busrange route --image failed ({r.returncode}): {r.stderr}")
        return None
    return out


def cmd_replay(host_ecu, busrange, image, route, logs):
    need("qemu-system-arm")
    need_image(image)
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        ecu_route = route_image(busrange, route, tmp)
        if ecu_route is None:
            return 1
        for log in unpack(logs, tmp):
            name = os.path.basename(log)
            host_out, ecu_out = os.path.join(tmp, name + ".host"), os.path.join(tmp, name + ".ecu")
            h = subprocess.run([host_ecu, "--replay", log, "--out", host_out, "--route", route, "--regen", "piml"] + HOST_ARGS,
                               capture_output=True, text=True)
            if h.returncode != 0:
                print(f"{name}: busrange-ecu failed ({h.returncode}): {h.stderr}")
                return 1
            rc, text = qemu(image, ["--replay", log, "--out", ecu_out, "--route", ecu_route])
            print(f"{name}: ecu: {text.strip()}")
            if rc != 0:
                print(f"{name}: the ECU image failed (exit {rc})")
                return 1
            a, b = open(host_out, "rb").read(), open(ecu_out, "rb").read()
            lines = a.count(b"\n")
            if a == b:
                print(f"{name}: {lines} output frames, bit for bit the same")
            else:
                failed = True
                for i, (x, y) in enumerate(zip(a.splitlines(), b.splitlines())):
                    if x != y:
                        print(f"{name}: first difference at output line {i + 1}:\n host {x.decode()}\n ecu  {y.decode()}")
                        break
                else:
                    ecu_lines = b.count(b"\n")
                    print(f"{name}: host {lines} lines, ecu {ecu_lines} lines")
    return 1 if failed else 0


def sizes(image):
    """Flash (everything loaded: vectors, text, rodata, exidx, init_array, data) and static RAM."""
    out = subprocess.run(["arm-none-eabi-readelf", "-SW", image], capture_output=True, text=True, check=True).stdout
    flash = ram = 0
    for m in re.finditer(r"\]\s+(\S+)\s+(\w+)\s+([0-9a-f]+)\s+[0-9a-f]+\s+([0-9a-f]+)\s+\S+\s+(\w*)", out):
        name, kind, addr, size, flags = m.group(1), m.group(2), int(m.group(3), 16), int(m.group(4), 16), m.group(5)
        if "A" not in flags:
            continue
        if addr < 0x20000000:
            flash += size
        else:
            ram += size
            if kind != "NOBITS":
                flash += size  # .data's initial values
    return flash, ram


def percentile(sorted_values, p):
    return sorted_values[min(len(sorted_values) - 1, int(len(sorted_values) * p))]


def cmd_budgets(busrange, image, route, logs):
    need("qemu-system-arm", "arm-none-eabi-readelf")
    need_image(image)
    flash, static_ram = sizes(image)
    ok = True
    print(f"flash {flash} B of {FLASH_BUDGET} ({'ok' if flash <= FLASH_BUDGET else 'OVER'}); static RAM {static_ram} B")
    ok &= flash <= FLASH_BUDGET
    all_counts = []
    with tempfile.TemporaryDirectory() as tmp:
        route = route_image(busrange, route, tmp)
        if route is None:
            return 1
        for log in unpack(logs, tmp):
            name = os.path.basename(log)
            ticks = os.path.join(tmp, name + ".ticks")
            rc, text = qemu(image, ["--replay", log, "--route", route, "--count", "--ticks", ticks], icount=True)
            print(f"{name}: {text.strip()}")
            if rc != 0:
                print(f"{name}: the ECU image failed (exit {rc})")
                return 1
            m = re.search(r"stack high-water (\d+) of (\d+) B \(start-up (\d+), ticks (\d+)\); static RAM (\d+) B(.*)", text)
            if not m:
                print(f"{name}: no stack report")
                return 1
            stack, ram_static = int(m.group(1)), int(m.group(5))
            total = stack + ram_static
            over = "OVERFLOW" in m.group(6) or total > RAM_BUDGET
            print(f"{name}: RAM {ram_static} B static + {stack} B stack high-water = {total} B of {RAM_BUDGET} "
                  f"({'OVER' if over else 'ok'})")
            ok &= not over
            data = open(ticks, "rb").read()
            counts = sorted(struct.unpack(f"<{len(data) // 4}I", data))
            all_counts += counts
            print(f"{name}: {len(counts)} ticks, instructions per tick p50 {percentile(counts, 0.5)} "
                  f"p99 {percentile(counts, 0.99)} max {counts[-1]} mean {sum(counts) / len(counts):.0f}")
    all_counts.sort()
    mean = sum(all_counts) / len(all_counts)
    print(f"both logs: {len(all_counts)} ticks, p50 {percentile(all_counts, 0.5)} p99 {percentile(all_counts, 0.99)} "
          f"max {all_counts[-1]} mean {mean:.0f}")
    # Instruction counts under -icount are exact and repeatable (not a timing): asserted.
    within = mean <= TARGET_MEAN and all_counts[-1] <= TARGET_MAX
    print(f"instructions per tick: mean {mean:.0f} of {TARGET_MEAN}, max {all_counts[-1]} of {TARGET_MAX} "
          f"({'ok' if within else 'OVER'})")
    ok &= within
    return 0 if ok else 1


def call_graph(image):
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", image], capture_output=True, text=True,
                         check=True).stdout
    demangled = {}
    graph, fn = {}, None
    for line in dis.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if m:
            fn = m.group(1)
            graph.setdefault(fn, set())
            continue
        m = re.search(r"\t(?:bl|b|b\.w|b\w\w|b\w\w\.w)\s+[0-9a-f]+ <([^+>]+)>", line)
        if m and fn is not None and m.group(1) != fn:
            graph[fn].add(m.group(1))
    names = list(graph)
    out = subprocess.run(["arm-none-eabi-c++filt"], input="\n".join(names), capture_output=True, text=True).stdout
    for raw, nice in zip(names, out.splitlines()):
        demangled[raw] = nice
    return graph, demangled


def cmd_doubles(image):
    need("arm-none-eabi-objdump", "arm-none-eabi-c++filt")
    need_image(image)
    graph, nice = call_graph(image)
    helper = re.compile(r"^__aeabi_(d\w+|f2d|i2d|ui2d|l2d|ul2d)$")
    helpers = sorted(f for f in graph if helper.match(f))
    # The tick: EcuApp::tick and what the bus and the regen network call through pointers.
    roots = [f for f in graph if re.search(r"EcuAppT<[^>]*>::tick|SemihostReplayBus::do_(receive|send)|regen_network_ref",
                                           nice.get(f, f))]
    if not any(re.search(r"EcuAppT<[^>]*>::tick", nice.get(f, f)) for f in roots):
        print("FAIL: EcuAppT<...>::tick is not in the image")
        return 1
    # The key-off save (an event, not the 10 ms path) is followed apart.
    stop = {f for f in graph if re.search(r"EcuAppT<[^>]*>::save\(", nice.get(f, f))}
    seen, todo, parent = set(roots), list(roots), {}
    while todo:
        f = todo.pop()
        for g in graph.get(f, ()):
            if g not in seen and g not in stop and not helper.match(f):
                seen.add(g)
                parent[g] = f
                todo.append(g)
    reached = [h for h in helpers if h in seen]
    print(f"roots of the tick: {len(roots)}; functions reachable: {len(seen)}")
    for h in reached:
        chain, f = [h], h
        while f in parent:
            f = parent[f]
            chain.append(nice.get(f, f)[:90])
        print("TICK REACHES " + " <- ".join(chain))
    # The NV store's slots (hal/nv, issue 15) must be integer-only wherever they are called from.
    nv_roots = [f for f in graph if re.search(r"DualSlotNvStorage::", nice.get(f, f))]
    nv_seen, todo = set(nv_roots), list(nv_roots)
    while todo:
        f = todo.pop()
        for g in graph.get(f, ()):
            if g not in nv_seen:
                nv_seen.add(g)
                todo.append(g)
    nv_reached = [h for h in helpers if h in nv_seen]
    print(f"DualSlotNvStorage functions: {len(nv_roots)}; reachable from them: {len(nv_seen)}; "
          f"__aeabi_d* among them: {len(nv_reached)}")
    if not nv_roots:
        print("FAIL: DualSlotNvStorage is not in the image")
    for h in nv_reached:
        print("NV STORE REACHES " + h)
    # Power-up and the record (issue 12): restored and saved in the record's integers, so these
    # and all they call must be free of double too, wherever in the image they are.
    pu_roots = [f for f in graph if re.search(r"EcuAppT<[^>]*>::(power_up|save)\(|Estimator<.*>::(restore|nv_fields)\(|"
                                              r"encode_nv_record|decode_nv_fields", nice.get(f, f))]
    pu_seen, todo, pu_parent = set(pu_roots), list(pu_roots), {}
    while todo:
        f = todo.pop()
        for g in graph.get(f, ()):
            if g not in pu_seen:
                pu_seen.add(g)
                pu_parent[g] = f
                todo.append(g)
    pu_reached = [h for h in helpers if h in pu_seen]
    print(f"power-up and NV record functions: {len(pu_roots)}; reachable from them: {len(pu_seen)}; "
          f"__aeabi_d* among them: {len(pu_reached)}")
    if len(pu_roots) < 4:
        print("FAIL: power_up, save, restore, nv_fields, encode_nv_record or decode_nv_fields not found in the image")
    for h in pu_reached:
        chain, f = [h], h
        while f in pu_parent:
            f = pu_parent[f]
            chain.append(nice.get(f, f)[:90])
        print("POWER-UP REACHES " + " <- ".join(chain))
    # The whole image (nm): no __aeabi_d* helper at all (the route comes as an image of floats,
    # so not even a start-up path converts a double).
    nm = subprocess.run(["arm-none-eabi-nm", image], capture_output=True, text=True, check=True).stdout
    in_image = sorted({line.split()[-1] for line in nm.splitlines() if helper.match(line.split()[-1])})
    print(f"nm: {len(in_image)} __aeabi_d* symbols in the image")
    callers = {}
    for f, calls in graph.items():
        for h in calls:
            if helper.match(h) and not helper.match(f):
                callers.setdefault(h, set()).add(re.sub(r"\(.*", "", nice.get(f, f).replace("(anonymous namespace)::", "")))
    for h in in_image:
        print(f"DOUBLE IN THE IMAGE: {h} <- " + "; ".join(sorted(callers.get(h, {"?"}))))
    return 1 if reached or nv_reached or not nv_roots or pu_reached or len(pu_roots) < 4 or in_image else 0


def cmd_badroute(busrange, image, route, log):
    """Damaged route images: refused with exit 3 naming the byte, no frame replayed with them."""
    need("qemu-system-arm")
    need_image(image)
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        good_path = route_image(busrange, route, tmp)
        if good_path is None:
            return 1
        good = open(good_path, "rb").read()
        n = good[6] | good[7] << 8
        point2 = 8 + 12 * 2
        bad_speed = bytearray(good)
        bad_speed[point2 + 4:point2 + 8] = struct.pack("<f", 150.0)
        bad_speed[-4:] = struct.pack("<I", zlib.crc32(bytes(bad_speed[:-4])))  # resealed: the point is what fails
        cases = [
            ("magic", b"BRRX" + good[4:], 3, r"byte 3: not a route image"),
            ("crc", good[:-1] + bytes([good[-1] ^ 1]), 3, rf"byte {len(good) - 4}: CRC mismatch"),
            ("truncated", good[:8 + 12 * 5 + 3], 3, rf"byte {8 + 12 * 5 + 3}: truncated"),
            ("speed", bytes(bad_speed), 3, rf"byte {point2}: point out of range.*\(point 2\)"),
            ("trailing", good + b"\n", 3, rf"byte {len(good)}: bytes after the CRC"),
            ("csv", open(route, "rb").read(), 3, r"byte 0: not a route image"),
        ]
        unpacked = unpack([log], tmp)[0]
        print(f"the good image: {n} points, {len(good)} B")
        for name, data, want_rc, want in cases:
            path = os.path.join(tmp, name + ".brrt")
            with open(path, "wb") as f:
                f.write(data)
            out = os.path.join(tmp, name + ".out")
            rc, text = qemu(image, ["--replay", unpacked, "--out", out, "--route", path])
            said = text.strip().splitlines()[0] if text.strip() else ""
            good_case = rc == want_rc and re.search(want, text) is not None
            wrote = os.path.exists(out) and os.path.getsize(out) > 0
            print(f"{name}: exit {rc}, said: {said} ({'ok' if good_case and not wrote else 'FAIL'})")
            if wrote:
                print(f"{name}: output frames were written with a bad route")
            ok &= good_case and not wrote
        rc, text = qemu(image, ["--replay", unpacked, "--route", os.path.join(tmp, "absent.brrt")])
        print(f"absent: exit {rc}, said: {text.strip()}")
        ok &= rc == 4 and "cannot open" in text
    return 0 if ok else 1


def decoded(busrange, log):
    """Per Est_* message, its frames' (time, {signal: value or None for NA}) in order."""
    r = subprocess.run([busrange, "log", "to-csv", log], capture_output=True, text=True, check=True)
    rows = csv.reader(io.StringIO(r.stdout))
    header = next(rows)
    out = {}
    for row in rows:
        msg = row[2]
        values = {}
        for name, cell in zip(header[3:], row[3:]):
            if cell != "" and name.startswith(msg + "."):
                values[name[len(msg) + 1:]] = None if cell == "NA" else float(cell)
        out.setdefault(msg, []).append((row[0], values))
    return out


def cmd_arith(host_ecu, busrange, route, logs):
    """The fixed-point app's outputs against the float app's, through the bus."""
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        for log in logs:
            name = os.path.basename(log).removesuffix(".log.gz")
            frames = {}
            # The reference: the double build with the fixed one's weights, de-quantised (int16).
            for arith, extra in (("double", ["--kernel", "int16"]), ("fixed", [])):
                out = os.path.join(tmp, f"{name}.{arith}.log")
                r = subprocess.run([host_ecu, "--replay", log, "--out", out, "--route", route, "--regen", "piml",
                                    "--arithmetic", arith] + extra, capture_output=True, text=True)
                if r.returncode != 0:
                    print(f"{name}: busrange-ecu --arithmetic {arith} failed ({r.returncode}): {r.stderr}")
                    return 1
                frames[arith] = decoded(busrange, out)
            ref, fix = frames["double"], frames["fixed"]
            if {m: len(v) for m, v in ref.items()} != {m: len(v) for m, v in fix.items()} or \
                    any(a[0] != b[0] for m in ref for a, b in zip(ref[m], fix[m])):
                print(f"{name}: the two apps sent different frames or at different times")
                ok = False
                continue
            soc_err, sq, n, na_mismatch = 0.0, 0.0, 0, 0
            for (_, a), (_, b) in zip(ref["Est_Soc"], fix["Est_Soc"]):
                if (a["SocMeasured_pct"] is None) != (b["SocMeasured_pct"] is None):
                    na_mismatch += 1
                elif a["SocMeasured_pct"] is not None:
                    soc_err = max(soc_err, abs(a["SocMeasured_pct"] - b["SocMeasured_pct"]))
                sq += (a["PredictedBattCurrent_A"] - b["PredictedBattCurrent_A"]) ** 2
                n += 1
            rms = (sq / n) ** 0.5
            dist = [v["TripDistance_km"] for _, v in ref["Est_Energy"]]
            last_range = next(v["RangeRemaining_km"] for _, v in reversed(ref["Est_Range"]) if v["RangeRemaining_km"] is not None)
            total = dist[-1] + last_range
            # Est_Energy and Est_Range share their cycle (1 s): the i-th of each are one tick's.
            range_err, worst = 0.0, None
            for d, (t, a), (_, b) in zip(dist, ref["Est_Range"], fix["Est_Range"]):
                if (a["RangeRemaining_km"] is None) != (b["RangeRemaining_km"] is None):
                    na_mismatch += 1
                elif a["RangeRemaining_km"] is not None and d >= 0.1 * dist[-1]:
                    e = abs(a["RangeRemaining_km"] - b["RangeRemaining_km"])
                    if e > range_err:
                        range_err, worst = e, (t, d, a["RangeRemaining_km"], b["RangeRemaining_km"])
            sat = max((v["NonFiniteCount"] for _, v in fix["Est_Diag"]), default=0)
            range_pct = 100.0 * range_err / total
            good = soc_err <= 0.05 and rms <= 1.0 and range_pct <= 0.5 and na_mismatch == 0 and sat == 0
            print(f"{name}: {n} Est_Soc frames: SoC max {soc_err:.4f} pp (<= 0.05), predicted current RMS {rms:.3f} A "
                  f"(<= 1), range max {range_err:.3f} km = {range_pct:.4f} % of {total:.1f} km (<= 0.5); "
                  f"NotAvailable mismatches {na_mismatch}; NonFiniteCount max {sat:.0f} ({'ok' if good else 'FAIL'})")
            if worst:
                print(f"{name}: the largest range difference at t {worst[0]} s, {worst[1]:.2f} km: "
                      f"{worst[2]} km (double) against {worst[3]} km (fixed)")
            ok &= good
    return 0 if ok else 1


def cmd_heaptrap(arm_build):
    need("arm-none-eabi-g++", "cmake")
    if not os.path.isfile(os.path.join(arm_build, "build.ninja")):
        skip(f"no ECU build at {arm_build}")
    ok = True
    for target in [PROGRAM + ".elf"]:
        r = subprocess.run(["cmake", "--build", arm_build, "--target", target], capture_output=True, text=True)
        print(f"{target}: {'links' if r.returncode == 0 else 'FAILED TO LINK'}")
        ok &= r.returncode == 0
    # The newlib-nano multilib's libstdc++ throws through abort() (its signal table is malloc'd):
    # the exception variant is refused at _malloc_r, or at __cxa_* with a libstdc++ that throws.
    for target, symbols in [("heap_violation_new.elf", ["__wrap__Znwj"]), ("heap_violation_malloc.elf", ["__wrap_malloc"]),
                            ("heap_violation_exception.elf", ["__wrap___cxa_allocate_exception", "__wrap___cxa_throw",
                                                              "__wrap__malloc_r"])]:
        r = subprocess.run(["cmake", "--build", arm_build, "--target", target], capture_output=True, text=True)
        found = [s for s in symbols if f"undefined reference to `{s}'" in r.stdout + r.stderr]
        trapped = r.returncode != 0 and bool(found)
        print(f"{target}: {'link refused (' + found[0] + ')' if trapped else 'NOT REFUSED'}")
        if not trapped:
            print(r.stdout[-2000:] + r.stderr[-2000:])
        ok &= trapped
    return 0 if ok else 1


# The unit tests that simulate hours of driving in double: soft double on the M4F takes 2-66 s of
# emulation each (180 s of the 190 s of the whole set). They run on the host; on the ECU when the
# image is run without a filter (docs/firmware.md).
LONG_UNIT_TESTS = [
    "EstimatorRange.CyclingHeaterMeanPowerFromItsSlopes", "EstimatorRange.ClippedRegenComesBackBelowTheFreeSoc",
    "EstimatorRange.HeaterEnergyIsSpentFirstThenTheBaseRate", "EstimatorCapacity.RecoversAKnownCapacity",
    "EstimatorRange.ColdPackThatDoesNotWarmHasNoHeater", "EstimatorSoc.RestCorrectionConvergesWithoutAJump",
    "EstimatorSoc.RestCorrectionInhibitedOutsideTheTableTemperature",
    "EstimatorRange.BandContainsThePointEstimateThroughAVaryingDrive",
    "PowerCycle.RestoresTheStoredSocAndCorrectsItByOcvAfterARest", "EstimatorCapacity.SmallSocSwingsDoNotUpdateIt",
    "EstimatorRange.BlendOfMeasuredAndModelRate", "EstimatorSoc.CoulombCountingByHand",
]


def cmd_unit(image, fail_image, count):
    need("qemu-system-arm")
    need_image(image)
    need_image(fail_image)
    ok = True
    rc, text = qemu(image, ["--gtest_filter=-" + ":".join(LONG_UNIT_TESTS)], timeout=300)
    print("\n".join(l for l in text.splitlines() if not l.startswith("[ RUN")))
    expected = int(count) - len(LONG_UNIT_TESTS)
    if rc != 0 or f"\n{expected} passed, 0 failed\n" not in "\n" + text:
        print(f"FAIL: expected exit 0 and `{expected} passed, 0 failed` ({count} tests less "
              f"{len(LONG_UNIT_TESTS)} left out), got exit {rc}")
        ok = False
    if f"{len(LONG_UNIT_TESTS)} filtered out" not in text:
        print("FAIL: the filter did not leave the long tests out")
        ok = False
    rc, text = qemu(fail_image, [], timeout=60)
    print(text.strip())
    if rc != 1 or "2 passed, 2 failed" not in text or "deliberate 42 1.500000" not in text:
        print(f"FAIL: the failing tests must give exit 1 and `2 passed, 2 failed`, got exit {rc}")
        ok = False
    return 0 if ok else 1


def realtime_figures(text):
    m = re.search(r"realtime: ticks (\d+) periods (\d+) overruns (\d+) missed (\d+) estimator_overruns (\d+) "
                  r"clk100hz (\d+)", text)
    return None if m is None else dict(zip(["ticks", "periods", "overruns", "missed", "est_overruns", "clk"],
                                           map(int, m.groups())))


def cmd_realtime(image, log):
    need("qemu-system-arm")
    need_image(image)
    # shift=6: 64 ns an instruction, about a 25 MHz M4F's pace; sleep=off: idle time is skipped, so
    # the emulated time, and every count, are the same from run to run whatever the host's load.
    icount = "shift=6,sleep=off"
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        plain = unpack([log], tmp)[0]
        out = os.path.join(tmp, "out.log")
        rc, text = qemu(image, ["--replay", plain, "--out", out, "--seconds", "3"], icount=icount, timeout=120)
        print(text.strip())
        f = realtime_figures(text)
        if rc != 0 or f is None:
            print(f"FAIL: exit {rc}")
            return 1
        if not (f["ticks"] == f["periods"] == 300 and f["overruns"] == f["missed"] == f["est_overruns"] == 0):
            print("FAIL: expected 300 ticks in 300 SysTick periods (3 s), no overrun, none missed")
            ok = False
        if abs(f["clk"] - 300) > 1:
            print(f"FAIL: the FPGA's 100 Hz counter gave {f['clk']}, not 300 +- 1: SysTick is not at 10 ms")
            ok = False
        with open(out) as sent:
            if sum(1 for _ in sent) == 0:
                print("FAIL: no frame sent")
                ok = False
        # 12 ms of work a tick: each tick finds the next SysTick come, the app is told.
        rc, text = qemu(image, ["--replay", plain, "--seconds", "1", "--load-us", "12000"], icount=icount, timeout=120)
        print("with 12 ms of load: " + text.strip())
        f = realtime_figures(text)
        if rc != 0 or f is None or f["overruns"] != f["ticks"] or f["est_overruns"] != f["overruns"] or f["missed"] == 0:
            print("FAIL: with 12 ms of load every tick must be an overrun, counted by the estimator, periods missed")
            ok = False
    return 0 if ok else 1


def main(argv):
    if len(argv) >= 2 and argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0
    if len(argv) < 2:
        print(__doc__)
        return 2
    if argv[1] == "--m3":
        use_m3()
        argv = argv[:1] + argv[2:]
        if len(argv) < 2:
            print(__doc__)
            return 2
    cmd, args = argv[1], argv[2:]
    if cmd == "replay":
        return cmd_replay(args[0], args[1], args[2], args[3], args[4:])
    if cmd == "budgets":
        return cmd_budgets(args[0], args[1], args[2], args[3:])
    if cmd == "badroute" and len(args) == 4:
        return cmd_badroute(args[0], args[1], args[2], args[3])
    if cmd == "doubles":
        return cmd_doubles(args[0])
    if cmd == "heaptrap":
        return cmd_heaptrap(args[0])
    if cmd == "unit" and len(args) == 3:
        return cmd_unit(args[0], args[1], args[2])
    if cmd == "realtime" and len(args) == 2:
        return cmd_realtime(args[0], args[1])
    if cmd == "arith" and len(args) >= 4:
        return cmd_arith(args[0], args[1], args[2], args[3:])
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
