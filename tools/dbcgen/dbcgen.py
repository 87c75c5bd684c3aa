#!/usr/bin/env python3
"""dbcgen: generate C++17 encode/decode code from a DBC file (see docs/can.md).

Writes <out-dir>/<name>.hpp (message structs, metadata, dispatchers), <name>.cpp (pack,
unpack, encode, decode) and <name>_reflect.hpp (index-based access for host tests). The
code is meant to be read: doc comments on every function, scale/offset/range/unit on every
field; tests/unit/tools/dbcgen/snapshot/ shows it for the feature fixture (snapshot.py).
Standard library only: CMake runs it with whatever python3 it finds.
"""

import argparse
import os
import re
import sys
from fractions import Fraction

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dbc_parser import DbcError, DbcReadError, parse_file, signal_bits  # noqa: E402

CPP_KEYWORDS = set("""alignas alignof and and_eq asm auto bitand bitor bool break case catch char
char16_t char32_t class compl const constexpr const_cast continue decltype default delete do
double dynamic_cast else enum explicit export extern false float for friend goto if inline int
long mutable namespace new noexcept not not_eq nullptr operator or or_eq private protected public
register reinterpret_cast return short signed sizeof static static_assert static_cast struct
switch template this thread_local throw true try typedef typeid typename union unsigned using
virtual void volatile wchar_t while xor xor_eq""".split())
# Names used inside each generated message struct; a signal so named gets a trailing '_'.
RESERVED_MEMBERS = {"Raw", "Validity", "Meta", "kId", "kExtended", "kLength", "kIsFd",
                    "kCycleTime_ms", "kName", "kSignalCount"}
# Names the generated code looks up inside a message struct: a signal so named would hide them.
CLASS_SCOPE_NAMES = {"Phys", "std", "busrange"}
# Members of each Meta::<Signal> struct: a signal so named would be a member named as its class.
META_MEMBERS = {"RawType", "PhysType", "kUnit", "kFactor", "kOffset", "kFactorExact", "kOffsetExact", "kMinimum", "kMaximum",
                "kHasRange", "kStartBit", "kBitSize", "kBigEndian", "kSigned", "kValueType",
                "kRawMin", "kRawMax", "kHasNotAvailable", "kNotAvailable", "kHasError", "kError"}
# Names of the generated namespace (and its reflect and detail parts), template parameters
# and function locals: a message struct so named would hide them (`dispatch`, `msg`) or be
# hidden by them (`Handler`). dispatch_to_<node> and dispatch_raw_to_<node> are added per node.
NAMESPACE_NAMES = {
    "Phys", "Tag", "for_each_message", "detail", "dispatch", "dispatch_key", "decode_and_visit",
    "pack", "unpack", "to_raw", "from_raw", "encode", "decode", "reflect", "Message",
    "SignalInfo", "sign_extend", "kSignals", "get_raw", "set_raw", "get_phys", "set_phys",
    "get_validity", "is_present", "busrange", "std", "F", "Handler", "Context",
    "raw", "msg", "d", "u", "r", "x", "f", "v", "i", "m", "data", "out", "len", "id", "bits",
    "value", "validity", "saturated", "sat", "any_saturated", "present", "status", "payload",
    "handler", "context", "extended", "type"}
# Macros of the headers the generated code includes (<cstddef>, <cstdint>, <cstring>,
# <array>), and identifiers reserved to the compiler (_X..., __...): a name would expand.
MACRO_RE = re.compile(r"NULL|offsetof|errno|assert|U?INT(8|16|32|64|MAX|PTR)_(MAX|MIN|C)|"
                      r"U?INT_(LEAST|FAST)(8|16|32|64)_(MAX|MIN)|(PTRDIFF|SIG_ATOMIC|WCHAR|WINT)_"
                      r"(MAX|MIN)|SIZE_MAX|_[A-Z_].*|.*__.*")

# Mantissa bits of the physical type. A scaled signal round-trips at the raw level when
# |raw| * |factor| + |offset| stays below 2^(mantissa - 3) times |factor|: the four
# rounded operations (raw*F, +O, -O, /F) then err by less than half a raw step in total.
MANTISSA = {"float": 24, "double": 53}
# Magnitudes a literal of the physical type can have: 0 or smallest normal..largest finite
# (beyond, g++ refuses the constant or the value is inf; below, clang warns it is 0).
PHYS_RANGE = {"float": (Fraction(2) ** -126, (2 - Fraction(2) ** -23) * Fraction(2) ** 127),
              "double": (Fraction(2) ** -1022, (2 - Fraction(2) ** -52) * Fraction(2) ** 1023)}
# Generated code above this size is a mistake of the DBC (or an attack), not a bus.
MAX_OUTPUT_BYTES = 64 * 1024 * 1024
# Exit status (the README's table, tools/common/exit_code.hpp): the DBC is malformed or refused;
# a file cannot be read or written. A bad command line is 2 (argparse).
EXIT_MALFORMED = 3
EXIT_IO = 4


class OutputTooLarge(Exception):
    pass


class OutputBudget:
    """The generated files' bytes so far: emitting stops when they pass MAX_OUTPUT_BYTES, so
    a DBC that would make gigabytes of code costs at most the limit in memory."""

    def __init__(self, limit):
        self.left = limit

    def lines(self):
        w = []

        def out(text):
            self.left -= len(text) + 1
            if self.left < 0:
                raise OutputTooLarge()
            w.append(text)
        return w, out


_budget = OutputBudget(MAX_OUTPUT_BYTES)


def int_type(lo, hi):
    for bits in (8, 16, 32, 64):
        if lo >= 0 and hi < 2 ** bits:
            return f"std::uint{bits}_t", bits, False
        if -(2 ** (bits - 1)) <= lo and hi < 2 ** (bits - 1):
            return f"std::int{bits}_t", bits, True
    return None


def type_range(ctype):
    bits = int(ctype.replace("std::", "").replace("uint", "").replace("int", "").replace("_t", ""))
    if ctype.startswith("std::uint"):
        return 0, 2 ** bits - 1
    return -(2 ** (bits - 1)), 2 ** (bits - 1) - 1


def lit(value, ctype):
    """An integer literal of value that compares cleanly with ctype."""
    value = int(value)
    if ctype.startswith("std::uint"):
        return f"{value}u" if ctype != "std::uint64_t" else f"{value}ull"
    if ctype == "std::int64_t":
        return "(-9223372036854775807ll - 1)" if value == -2 ** 63 else f"{value}ll"
    return "(-2147483647 - 1)" if value == -2 ** 31 else str(value)


def flit(value, phys):
    text = repr(float(value))
    if "e" not in text and "." not in text and "inf" not in text:
        text += ".0"
    return f"{text}f" if phys == "float" else text


def ident_words(text):
    words, cur = [], ""
    for ch in text:
        if ch.isalnum():
            cur += ch
        elif cur:
            words.append(cur)
            cur = ""
    if cur:
        words.append(cur)
    return "".join(w[0].upper() + w[1:] for w in words)


def comment_text(text):
    """Text for a // comment: one line, no control characters, no line splice at the end."""
    text = " ".join(text.replace("*/", "* /").split())
    text = re.sub(r"[\x00-\x1f\x7f]", "?", text)
    return text + "." if text.endswith("\\") else text


def cpp_string(text):
    """A C++ string literal's contents: quotes, backslashes and control characters escaped
    (octal: a hex escape would swallow the digits after it)."""
    return re.sub(r'["\\\x00-\x1f\x7f]',
                  lambda m: "\\" + m.group() if m.group() in '"\\' else f"\\{ord(m.group()):03o}",
                  text)


def float_text(value):
    """A Fraction for a message: as a double, or its order of magnitude beyond double."""
    try:
        return repr(float(value))
    except OverflowError:
        return f"~1e{len(str(abs(value.numerator))) - len(str(value.denominator))}"


def num(value):
    """A DBC number as the DBC writes it: 0.0025, -1600, 0.00390625."""
    value = Fraction(value)
    return str(value.numerator) if value.denominator == 1 else repr(float(value))


# "Handler: on_<Message>" in a message's CM_ names the function its receiver implements.
HANDLER_RE = re.compile(r"\bHandler:\s*([A-Za-z_][A-Za-z0-9_]*)")


class SignalGen:
    """What the generator derives from a DBC signal."""

    def __init__(self, db, message, signal, phys, j1939, lenient):
        self.s = signal
        self.message = message
        self.name = signal.name + ("_" if signal.name in CPP_KEYWORDS | RESERVED_MEMBERS else "")
        self.bits = signal_bits(signal, message.length)
        self.segments = segments(self.bits)
        size = signal.bit_size
        if signal.value_type == 1:
            self.raw_type = "std::uint32_t"
        elif signal.value_type == 2:
            self.raw_type = "std::uint64_t"
        else:
            self.raw_type = f"std::{'' if signal.is_signed else 'u'}int{max(8, 1 << (size - 1).bit_length())}_t"
        if signal.is_signed and signal.value_type == 0:
            self.bit_min, self.bit_max = -(2 ** (size - 1)), 2 ** (size - 1) - 1
        else:
            self.bit_min, self.bit_max = 0, 2 ** size - 1
        self.acc = "std::uint32_t" if size <= 32 else "std::uint64_t"
        f, o = signal.factor, signal.offset
        where = lambda line, msg: DbcError(db.path, line, msg)  # noqa: E731
        low, high = PHYS_RANGE[phys]
        for what, v in (("factor", f), ("offset", o), ("minimum", signal.minimum),
                        ("maximum", signal.maximum)):
            if v != 0 and not low <= abs(v) <= high:
                raise where(signal.line, f"signal '{signal.name}': the {what} {float_text(v)} is "
                            f"out of {phys}'s range (0 or {float(low):.3g}..{float(high):.4g} in "
                            "magnitude)")

        # The valid raw range: the DBC [min|max] mapped to raw steps, inside the bit range.
        self.raw_lo, self.raw_hi = self.bit_min, self.bit_max
        if signal.value_type == 0 and signal.has_range:
            a, b = (signal.minimum - o) / f, (signal.maximum - o) / f
            lo, hi = (a, b) if f > 0 else (b, a)
            lo_i = -((-lo.numerator) // lo.denominator)  # ceil
            hi_i = hi.numerator // hi.denominator  # floor
            lo_c, hi_c = max(self.bit_min, lo_i), min(self.bit_max, hi_i)
            if lo_c > hi_c:  # no raw of the scaling, or none the bits can carry
                if not lenient:
                    raise where(signal.line, f"signal '{signal.name}': [min|max] holds no raw "
                                f"value of its scaling in its {size} bits")
            else:
                self.raw_lo, self.raw_hi = lo_c, hi_c

        # J1939 reserved raw values, marked by VAL_ entries (docs/can.md).
        self.na = self.err = None
        if j1939:
            marks = {desc: raw for raw, desc in signal.values if desc in ("NotAvailable", "Error")}
            if marks and (signal.is_signed or signal.value_type != 0):
                raise where(signal.line, f"signal '{signal.name}': J1939 NotAvailable/Error "
                            "values need an unsigned integer signal")
            if "NotAvailable" in marks:
                self.na = (marks["NotAvailable"], self.bit_max)
            if "Error" in marks:
                self.err = (marks["Error"], (self.na[0] - 1) if self.na else self.bit_max)

        # Physical type: integers stay integers; scaled signals use the --phys-type.
        self.phys_int = False
        if signal.value_type == 0 and f == 1 and o.denominator == 1:
            found = int_type(self.bit_min + o, self.bit_max + o)
            if found and (o == 0 or found[1] <= 32):
                self.phys_int = True
                self.phys_type = found[0]
        if not self.phys_int:
            self.phys_type = phys
            # The largest physical value decode can make must be finite in the phys type.
            raw_max = max(abs(self.raw_lo), abs(self.raw_hi)) if signal.value_type == 0 else \
                PHYS_RANGE["float" if signal.value_type == 1 else "double"][1]
            if raw_max * abs(f) + abs(o) > high:
                raise where(signal.line, f"signal '{signal.name}': scaling ({float_text(f)}, "
                            f"{float_text(o)}) overflows {phys} over the raw range")
            if signal.value_type == 0:
                m = max(abs(self.raw_lo), abs(self.raw_hi)) * abs(f) + abs(o)
                if m / abs(f) >= 2 ** (MANTISSA[phys] - 3):
                    raise where(signal.line, f"signal '{signal.name}': scaling ({float(f)}, "
                                f"{float(o)}) over {size} bits cannot round-trip at the raw level "
                                f"in {phys} (needs (|raw| * |factor| + |offset|) / |factor| < "
                                f"2^{MANTISSA[phys] - 3})")
            elif phys == "float" and (signal.value_type == 2 or f != 1 or o != 0):
                raise where(signal.value_type_line, f"signal '{signal.name}': a "
                            f"{'double' if signal.value_type == 2 else 'scaled float'} signal "
                            "cannot round-trip in float")
            elif signal.value_type == 2 and (f != 1 or o != 0):
                raise where(signal.value_type_line, f"signal '{signal.name}': a scaled double "
                            "signal cannot round-trip")

    def range_checks(self, var, lo, hi):
        """C++ conditions that var lies in [lo, hi], leaving out those the type implies."""
        tmin, tmax = type_range(self.raw_type)
        out = []
        if lo > tmin:
            out.append(f"{var} >= {lit(lo, self.raw_type)}")
        if hi < tmax:
            out.append(f"{var} <= {lit(hi, self.raw_type)}")
        return out


def layout(g):
    """Where a signal's bits are: "Name: 0|16 Intel"."""
    return f"{g.s.name}: {g.s.start_bit}|{g.s.bit_size} {'Motorola' if g.s.big_endian else 'Intel'}"


def decode_formula(g):
    """How from_raw makes a signal's physical value: "X: phys = raw * 0.05 - 1600"."""
    s = g.s
    x = "raw" if s.value_type == 0 else f"IEEE float{32 if s.value_type == 1 else 64}(raw)"
    if s.factor != 1:
        x += f" * {num(s.factor)}"
    if s.offset:
        x += f" {'+' if s.offset > 0 else '-'} {num(abs(s.offset))}"
    return f"{s.name}: phys = {x}"


def encode_formula(g):
    """How to_raw makes a signal's raw value: "X: raw = (phys + 1600) / 0.05, in 0..64255"."""
    s = g.s
    x = "phys"
    if s.offset:
        x = f"(phys {'-' if s.offset > 0 else '+'} {num(abs(s.offset))})"
    if s.factor != 1:
        x += f" / {num(s.factor)}"
    if s.value_type != 0:
        return f"{s.name}: raw = IEEE float{32 if s.value_type == 1 else 64}({x})"
    return f"{s.name}: raw = {x}, in {g.raw_lo}..{g.raw_hi}"


def segments(bits):
    """Group value bits by byte: (byte, lsb in byte, count, lsb in value)."""
    out = []
    for k, b in enumerate(bits):
        if out and out[-1][0] == b // 8 and out[-1][1] + out[-1][2] == b % 8 and \
                out[-1][3] + out[-1][2] == k:
            byte, lo, n, vlo = out[-1]
            out[-1] = (byte, lo, n + 1, vlo)
        else:
            out.append((b // 8, b % 8, 1, k))
    return out


class MessageGen:
    def __init__(self, db, message, phys, j1939, lenient):
        self.m = message
        self.name = message.name + ("_" if message.name in CPP_KEYWORDS else "")
        self.signals = [SignalGen(db, message, s, phys, j1939, lenient) for s in message.signals]
        self.by_name = {g.s.name: g for g in self.signals}
        cycle = db.attribute(message, "GenMsgCycleTime")
        self.cycle_ms = int(cycle) if isinstance(cycle, Fraction) and cycle > 0 else 0
        fmt = db.attribute(message, "VFrameFormat")
        self.is_fd = message.length > 8 or (isinstance(fmt, str) and "FD" in fmt)

        def depth(g):
            return 0 if not g.s.mux_switch else 1 + depth(self.by_name[g.s.mux_switch])
        self.ordered = sorted(self.signals, key=depth)  # multiplexers before what they select
        # The nodes of BU_ that receive it, in BU_ order: their dispatch_to_<node> calls handler.
        received_by = {n for s in message.signals for n in s.receivers}
        self.receivers = sorted((n for n in received_by if n in db.node_index),
                                key=db.node_index.get)
        self.handler = "on_" + message.name
        named = HANDLER_RE.search(message.comment)
        if named and named.group(1) != self.handler:
            raise DbcError(db.path, message.comment_line, f"message '{message.name}': the comment "
                           f"names handler '{named.group(1)}', but its handler is '{self.handler}'")
        if named and not self.receivers:
            raise DbcError(db.path, message.comment_line, f"message '{message.name}': the comment "
                           f"names handler '{self.handler}', but no node of BU_ receives it")
        # Signals that can be in the same frame must not share bits: pack would overwrite one
        # with the other. Strict: an error; lenient: a warning, both kept (reflect's overlaps).
        self.overlapping = set()
        masks = [sum(1 << b for b in g.bits) for g in self.signals]
        selectors = [self.selectors(g) for g in self.signals]
        for i, a in enumerate(self.signals):
            for j in range(i + 1, len(self.signals)):
                shared = masks[i] & masks[j]
                if not shared or self.exclusive(selectors[i], selectors[j]):
                    continue
                b = self.signals[j]
                bits = [k for k in range(shared.bit_length()) if shared >> k & 1]
                what = (f"signals '{a.s.name}' (line {a.s.line}) and '{b.s.name}' share payload "
                        f"bit{'s' if len(bits) > 1 else ''} {bit_list(bits)} and can be in the "
                        "same frame")
                if not lenient:
                    raise DbcError(db.path, b.s.line, f"message '{message.name}': {what}")
                db.warnings.append(f"{db.path}:{b.s.line}: warning: message '{message.name}': "
                                   f"{what}; both kept")
                self.overlapping.update((a.s.name, b.s.name))

    def selectors(self, g):
        """{switch: raw ranges} every multiplexer above g must be in for g to be present."""
        out = {}
        while g.s.mux_switch:
            out[g.s.mux_switch] = g.s.mux_ranges
            g = self.by_name[g.s.mux_switch]
        return out

    @staticmethod
    def exclusive(a, b):
        """Whether one switch must be in disjoint ranges for the two to be present."""
        return any(not any(lo1 <= hi2 and lo2 <= hi1 for lo1, hi1 in a[k] for lo2, hi2 in b[k])
                   for k in a.keys() & b.keys())

    def presence(self, g, raw="raw"):
        """C++ condition under which g is in the frame, or None when it always is."""
        if not g.s.mux_switch:
            return None
        switch = self.by_name[g.s.mux_switch]
        alternatives = []
        for lo, hi in g.s.mux_ranges:
            lo, hi = max(lo, switch.bit_min), min(hi, switch.bit_max)
            if lo > hi:
                continue
            var = f"{raw}.{switch.name}"
            if lo == hi:
                alternatives.append(f"{var} == {lit(lo, switch.raw_type)}")
            else:
                checks = switch.range_checks(var, lo, hi)
                alternatives.append("(" + " && ".join(checks) + ")" if checks else "true")
        own = " || ".join(alternatives) if alternatives else "false"
        parent = self.presence(switch, raw)
        # Unwrapped when alone: clang warns on `if ((a == b))` (-Wparentheses-equality).
        return f"({parent}) && ({own})" if parent else own


def bit_list(bits):
    """[4, 5, 6, 7, 9] -> "4-7, 9"."""
    runs = []
    for b in bits:
        if runs and runs[-1][1] == b - 1:
            runs[-1][1] = b
        else:
            runs.append([b, b])
    return ", ".join(str(lo) if lo == hi else f"{lo}-{hi}" for lo, hi in runs)


def message_summary(mg):
    """One line on a message: id, length, cycle, who sends and who receives it."""
    m = mg.m
    kind = ("extended" if m.extended else "standard") + (", CAN FD" if mg.is_fd else "")
    cycle = f"every {mg.cycle_ms} ms" if mg.cycle_ms else "not cyclic"
    receivers = ", ".join(mg.receivers) or "no node of BU_"
    digits = 8 if m.extended else 3
    return (f"id 0x{m.frame_id:0{digits}X} ({kind}), {m.length} bytes, {cycle}; "
            f"from {m.transmitter} to {receivers}")


def raw_span(lo, hi):
    return str(lo) if lo == hi else f"{lo}..{hi}"


def signal_doc(g):
    """Comment lines on a signal's physical member: scale, offset, range, unit, raw layout."""
    s = g.s
    span = f"{num(s.minimum)}..{num(s.maximum)}" if s.has_range else "none given ([0|0])"
    lines = [f"{s.name}: scale {num(s.factor)}, offset {num(s.offset)}, range {span}, "
             f'unit "{comment_text(s.unit)}".']
    order = "Motorola" if s.big_endian else "Intel"
    if s.value_type == 0:
        raw = (f"Raw {g.raw_lo}..{g.raw_hi} in bits {s.start_bit}|{s.bit_size} {order}, "
               f"{'signed' if s.is_signed else 'unsigned'}")
    else:
        raw = (f"IEEE {'float32' if s.value_type == 1 else 'float64'} in bits "
               f"{s.start_bit}|{s.bit_size} {order}")
    reserved = []
    if g.err:
        reserved.append(f"{raw_span(*g.err)} Error")
    if g.na:
        reserved.append(f"{raw_span(*g.na)} NotAvailable")
    if reserved:
        raw += "; J1939 raw " + ", ".join(reserved)
    if s.mux_switch:
        raw += f"; present when {s.mux_switch} is " + " or ".join(
            raw_span(lo, hi) for lo, hi in s.mux_ranges)
    lines.append(raw + ".")
    if s.values:
        lines.append(f"Values: {g.name}Values, {g.name}Description(raw).")
    if s.comment:
        lines.append(comment_text(s.comment))
    return lines


def emit_header(db, gens, ns, header_name, source_name, phys, fill):
    w, out = _budget.lines()
    out(f"// Generated by tools/dbcgen from {comment_text(os.path.basename(source_name))}. "
        "Do not edit.")
    out("// API: docs/can.md (\"Generated C++\").")
    if gens:
        out("//\n// Messages:")
        for mg in gens:
            out(f"//   {mg.name}: {message_summary(mg)}")
    out("#pragma once\n")
    out("#include <cstddef>\n#include <cstdint>\n")
    out('#include "dbc/runtime.hpp"')
    out('#include "firmware/common/span.hpp"')
    out('#include "firmware/common/status.hpp"\n')
    out(f"namespace {ns} {{\n")
    out(f"using Phys = {phys};  // physical type of scaled signals (--phys-type)\n")
    for mg in gens:
        m = mg.m
        out(f"// {m.name}: {message_summary(mg)}.")
        if m.comment:
            out(f"// {comment_text(m.comment)}")
        out(f"struct {mg.name} {{")
        out(f"  static constexpr std::uint32_t kId = 0x{m.frame_id:X}u;")
        out(f"  static constexpr bool kExtended = {str(m.extended).lower()};")
        out(f"  static constexpr std::size_t kLength = {m.length};")
        out(f"  static constexpr bool kIsFd = {str(mg.is_fd).lower()};")
        out(f"  static constexpr std::uint32_t kCycleTime_ms = {mg.cycle_ms}u;  // 0: not cyclic")
        out(f'  static constexpr const char* kName = "{m.name}";')
        out(f"  static constexpr std::size_t kSignalCount = {len(mg.signals)};\n")
        if mg.signals:
            out("  // Physical values: phys = raw * scale + offset.")
        for g in mg.signals:
            doc = signal_doc(g)
            out(f"  // {doc[0]}")
            for line in doc[1:]:
                out(f"  //   {line}")
            out(f"  {g.phys_type} {g.name}{{}};")
        if mg.signals:
            out("")
        out("  // Per-signal metadata: scaling, [min|max] (kHasRange false for [0|0]), layout, the")
        out("  // valid raw range and the J1939 reserved raw values.")
        out("  struct Meta {")
        for g in mg.signals:
            s = g.s
            rt = g.raw_type
            out(f"    struct {g.name} {{")
            out(f"      using RawType = {rt};")
            out(f"      using PhysType = {g.phys_type};")
            out(f'      static constexpr const char* kUnit = "{cpp_string(s.unit)}";')
            out(f"      static constexpr Phys kFactor = {flit(s.factor, phys)};")
            out(f"      static constexpr Phys kOffset = {flit(s.offset, phys)};")
            # The DBC's factor and offset in double whatever Phys is: for a decoder that does not
            # go through Phys (the integer one into fixed point, dbc/fixed_decode.hpp).
            out(f"      static constexpr double kFactorExact = {flit(s.factor, 'double')};")
            out(f"      static constexpr double kOffsetExact = {flit(s.offset, 'double')};")
            out(f"      static constexpr Phys kMinimum = {flit(s.minimum, phys)};")
            out(f"      static constexpr Phys kMaximum = {flit(s.maximum, phys)};")
            out(f"      static constexpr bool kHasRange = {str(s.has_range).lower()};")
            out(f"      static constexpr std::uint16_t kStartBit = {s.start_bit};")
            out(f"      static constexpr std::uint8_t kBitSize = {s.bit_size};")
            out(f"      static constexpr bool kBigEndian = {str(s.big_endian).lower()};")
            out(f"      static constexpr bool kSigned = {str(s.is_signed).lower()};")
            vt = ["kInteger", "kFloat32", "kFloat64"][s.value_type]
            out(f"      static constexpr busrange::dbc::ValueType kValueType = "
                f"busrange::dbc::ValueType::{vt};")
            out(f"      static constexpr RawType kRawMin = {lit(g.raw_lo, rt)};")
            out(f"      static constexpr RawType kRawMax = {lit(g.raw_hi, rt)};")
            out(f"      static constexpr bool kHasNotAvailable = {str(g.na is not None).lower()};")
            out(f"      static constexpr RawType kNotAvailable = {lit(g.na[0] if g.na else 0, rt)};")
            out(f"      static constexpr bool kHasError = {str(g.err is not None).lower()};")
            out(f"      static constexpr RawType kError = {lit(g.err[0] if g.err else 0, rt)};")
            out("    };")
        out("  };\n")
        for g in mg.signals:
            emit_values(out, g)
        out("  // Raw values as in the frame (float signals hold their bit pattern).")
        out("  struct Raw {")
        for g in mg.signals:
            out(f"    {g.raw_type} {g.name}{{}};")
        out("  };")
        out("  // Per signal: kValid, kOutOfRange, kNotAvailable / kError (J1939) or kNotPresent")
        out("  // (multiplexed out).")
        out("  struct Validity {")
        for g in mg.signals:
            out(f"    busrange::dbc::Validity {g.name}{{}};")
        out("  };\n")
        out("};\n")
        t = mg.name
        n = m.length
        out(f"// Raw values -> payload bytes 0..{n - 1} (bits no signal covers: 0x{fill:02X}).")
        out(f"// Returns kOk, or kBufferTooSmall if out.size() < {n}.")
        out(f"busrange::Status pack(const {t}::Raw& raw, busrange::Span<std::uint8_t> out);")
        out(f"// Payload -> raw values. Returns kOk, or kWrongLength if data.size() != {n}.")
        out(f"busrange::Status unpack(busrange::Span<const std::uint8_t> data, {t}::Raw& raw);")
        out("// Physical -> raw: rounded to nearest (halves away from zero), saturated to the valid")
        out("// raw range (NaN: the minimum). Returns kOk, or kOutOfRange if a signal needed more")
        out("// than rounding (that signal is kOutOfRange in *saturated).")
        out(f"busrange::Status to_raw(const {t}& msg, {t}::Raw& raw, "
            f"{t}::Validity* saturated = nullptr);")
        out("// Raw -> physical; *validity says per signal whether the raw value is usable.")
        out(f"void from_raw(const {t}::Raw& raw, {t}& msg, {t}::Validity* validity = nullptr);")
        out("// to_raw then pack. Returns kOk; kOutOfRange (saturated, the frame is still written);")
        out(f"// kBufferTooSmall if out.size() < {n}.")
        out(f"busrange::Status encode(const {t}& msg, busrange::Span<std::uint8_t> out, "
            f"{t}::Validity* saturated = nullptr);")
        out(f"// unpack then from_raw. Returns kOk, or kWrongLength if data.size() != {n}.")
        out(f"busrange::Status decode(busrange::Span<const std::uint8_t> data, {t}& msg, "
            f"{t}::Validity* validity = nullptr);\n")

    out("// A message type as a value, for for_each_message.")
    out("template <typename M>\nstruct Tag {\n  using type = M;\n};\n")
    out("// Calls f(Tag<M>{}) for every message M of the database.")
    out("template <typename F>\nconstexpr void for_each_message(F&& f) {")
    for mg in gens:
        out(f"  f(Tag<{mg.name}>{{}});")
    if not gens:
        out("  static_cast<void>(f);")
    out("}\n")
    out("namespace detail {")
    out("constexpr std::uint32_t dispatch_key(std::uint32_t id, bool extended) {")
    out("  return extended ? (id | 0x80000000u) : id;\n}")
    out("template <typename M, typename Handler>")
    out("busrange::Status decode_and_visit(const std::uint8_t* data, std::size_t len, "
        "Handler& handler) {")
    out("  M msg{};\n  typename M::Validity validity{};")
    out("  const busrange::Status status = decode(busrange::Span<const std::uint8_t>(data, len), "
        "msg, &validity);")
    out("  if (status == busrange::Status::kOk) {\n    handler(msg, validity);\n  }")
    out("  return status;\n}\n}  // namespace detail\n")
    out("// Decodes a received frame of any message of the database and calls")
    out("// handler(const M& msg, const M::Validity& validity): for tools and tests that treat every")
    out("// message alike. A node's code uses dispatch_to_<node> (below). Returns kOk, kUnknownId (id")
    out("// not in the database, or in it with the other frame format) or kWrongLength (len differs")
    out("// from the message's DBC length); the handler is called only on kOk.")
    out("template <typename Handler>")
    out("busrange::Status dispatch(std::uint32_t id, bool extended, const std::uint8_t* data,")
    out("                          std::size_t len, Handler&& handler) {")
    out("  if (id > (extended ? 0x1FFFFFFFu : 0x7FFu)) {\n    return busrange::Status::kUnknownId;\n  }")
    if gens:
        out("  switch (detail::dispatch_key(id, extended)) {")
        for mg in gens:
            out(f"    case detail::dispatch_key({mg.name}::kId, {mg.name}::kExtended):")
            out(f"      return detail::decode_and_visit<{mg.name}>(data, len, handler);")
        out("    default:\n      return busrange::Status::kUnknownId;\n  }")
    else:
        out("  static_cast<void>(data);\n  static_cast<void>(len);\n  static_cast<void>(handler);")
        out("  return busrange::Status::kUnknownId;")
    out("}\n")
    received = {}
    for mg in gens:
        for node in mg.receivers:
            received.setdefault(node, []).append(mg)
    for node in sorted(received, key=db.node_index.get):
        emit_node_dispatch(out, node, received[node])
    out(f"}}  // namespace {ns}")
    return "\n".join(w) + "\n"


def emit_node_dispatch(out, node, received):
    """dispatch_to_<node>: one message, one named handler (handler.on_<Message>); and
    dispatch_raw_to_<node>: the same handlers with the raw values (a node without floating point)."""
    out(f"// Receive dispatcher of node {node}: decodes a frame of a message {node} receives (a")
    out("// receiver of one of its signals) and calls that message's handler:")
    for mg in received:
        out(f"//   {mg.m.name} -> handler.{mg.handler}(msg, validity, context...)")
    out("// with msg and validity as decode gives them and the caller's context passed through (e.g.")
    out("// the frame's time). A handler without one of these members does not compile. Returns kOk,")
    out(f"// kWrongLength (len differs from the DBC length) or kUnknownId (an id {node} does not")
    out("// receive, in the database or not); the handler is called only on kOk.")
    emit_dispatcher(out, f"dispatch_to_{node}", received, raw=False)
    out("// The same for a node without floating point: unpacks the frame and calls the same named")
    out("// handler with the raw values, handler.<name>(const M::Raw& raw, context...): no physical value")
    out("// is computed (a fixed-point node scales the raw value itself; its validity is the raw value's).")
    out("// Returns as dispatch_to_" + node + ".")
    emit_dispatcher(out, f"dispatch_raw_to_{node}", received, raw=True)


def emit_dispatcher(out, name, received, raw):
    out("template <typename Handler, typename... Context>")
    head = f"busrange::Status {name}("
    out(f"{head}std::uint32_t id, bool extended, const std::uint8_t* data,")
    out(f"{' ' * len(head)}std::size_t len, Handler& handler, const Context&... context) {{")
    out("  if (id > (extended ? 0x1FFFFFFFu : 0x7FFu)) {\n    return busrange::Status::kUnknownId;\n  }")
    out("  const busrange::Span<const std::uint8_t> payload(data, len);")
    out("  switch (detail::dispatch_key(id, extended)) {")
    for mg in received:
        t = mg.name
        out(f"    case detail::dispatch_key({t}::kId, {t}::kExtended): {{")
        if raw:
            out(f"      {t}::Raw raw{{}};")
            out("      const busrange::Status status = unpack(payload, raw);")
        else:
            out(f"      {t} msg{{}};")
            out(f"      {t}::Validity validity{{}};")
            out("      const busrange::Status status = decode(payload, msg, &validity);")
        out("      if (status == busrange::Status::kOk) {")
        out(f"        handler.{mg.handler}({'raw' if raw else 'msg, validity'}, context...);")
        out("      }")
        out("      return status;")
        out("    }")
    out("    default:\n      return busrange::Status::kUnknownId;\n  }")
    out("}\n")


def emit_values(out, g):
    if not g.s.values:
        return
    lo, hi = type_range(g.raw_type)
    used, entries = set(), []
    for raw, desc in g.s.values:
        if not (g.bit_min <= raw <= g.bit_max) or not (lo <= raw <= hi):
            continue  # a VAL_ entry the signal cannot carry
        name = "k" + (ident_words(desc) or f"Value{raw}")
        if name in used:
            name += f"_{raw if raw >= 0 else 'm' + str(-raw)}"
        if name in used:
            continue
        used.add(name)
        entries.append((name, raw, desc))
    out(f"  // VAL_ of {g.s.name} (raw values)")
    out(f"  enum class {g.name}Values : {g.raw_type} {{")
    for name, raw, _ in entries:
        out(f"    {name} = {lit(raw, g.raw_type)},")
    out("  };")
    out(f"  static constexpr const char* {g.name}Description({g.raw_type} raw) {{")
    if entries:
        out("    switch (raw) {")
        for name, raw, desc in entries:
            out(f"      case {lit(raw, g.raw_type)}: return \"{cpp_string(desc)}\";")
        out("      default: return nullptr;\n    }")
    else:
        out("    static_cast<void>(raw);\n    return nullptr;")
    out("  }")


def emit_source(db, gens, ns, header_name, source_name, phys, fill):
    w, out = _budget.lines()
    out(f"// Generated by tools/dbcgen from {comment_text(os.path.basename(source_name))}. "
        "Do not edit.")
    out(f'#include "{header_name}"\n')
    out("#include <cstring>\n")
    out(f"namespace {ns} {{\n")
    for mg in gens:
        t = mg.name
        n = mg.m.length
        any_sig = bool(mg.signals)
        out(f"// {t}: {message_summary(mg)}.\n")
        # pack
        out(f"busrange::Status pack(const {t}::Raw& raw, busrange::Span<std::uint8_t> out) {{")
        out(f"  if (out.size() < {t}::kLength) {{\n    return busrange::Status::kBufferTooSmall;\n  }}")
        if n:
            out("  std::uint8_t* const d = out.data();")
            out(f"  std::memset(d, 0x{fill:02X}, {t}::kLength);  // unused bits")
        if not any_sig:
            out("  static_cast<void>(raw);")
        for g in mg.signals:
            cond = mg.presence(g)
            ind = "  "
            if cond:
                out(f"  if ({cond}) {{")
                ind = "    "
            out(f"{ind}{{  // {layout(g)}")
            out(f"{ind}  const {g.acc} u = static_cast<{g.acc}>(raw.{g.name});")
            for byte, lo, cnt, vlo in g.segments:
                shifted = f"(u >> {vlo}u)" if vlo else "u"
                if cnt == 8:
                    out(f"{ind}  d[{byte}] = static_cast<std::uint8_t>({shifted});")
                else:
                    keep = 0xFF & ~(((1 << cnt) - 1) << lo)
                    part = f"({shifted} & 0x{(1 << cnt) - 1:X}u)"
                    if lo:
                        part = f"({part} << {lo}u)"
                    out(f"{ind}  d[{byte}] = static_cast<std::uint8_t>((d[{byte}] & 0x{keep:02X}u) | "
                        f"{part});")
            out(f"{ind}}}")
            if cond:
                out("  }")
        out("  return busrange::Status::kOk;\n}\n")
        # unpack
        out(f"busrange::Status unpack(busrange::Span<const std::uint8_t> data, {t}::Raw& raw) {{")
        out(f"  if (data.size() != {t}::kLength) {{\n    return busrange::Status::kWrongLength;\n  }}")
        if any_sig:
            out("  const std::uint8_t* const d = data.data();")
        out(f"  raw = {t}::Raw{{}};")
        for g in mg.ordered:
            cond = mg.presence(g)
            parts = []
            for byte, lo, cnt, vlo in g.segments:
                e = f"static_cast<{g.acc}>(d[{byte}])"
                if lo:
                    e = f"({e} >> {lo}u)"
                if cnt < 8:
                    e = f"({e} & 0x{(1 << cnt) - 1:X}u)"
                if vlo:
                    e = f"({e} << {vlo}u)"
                parts.append(e)
            expr = " | ".join(parts)
            ind = "  "
            if cond:
                out(f"  if ({cond}) {{")
                ind = "    "
            out(f"{ind}{{  // {layout(g)}")
            out(f"{ind}  const {g.acc} u = {expr};")
            size = g.s.bit_size
            accbits = 32 if g.acc == "std::uint32_t" else 64
            if g.s.is_signed and g.s.value_type == 0:
                sacc = "std::int32_t" if accbits == 32 else "std::int64_t"
                if size == accbits:
                    value = f"static_cast<{sacc}>(u)"
                else:
                    mask = lit(1 << (size - 1), g.acc)
                    value = (f"static_cast<{sacc}>(u ^ {mask}) - static_cast<{sacc}>({mask})")
                out(f"{ind}  raw.{g.name} = static_cast<{g.raw_type}>({value});  // sign-extend")
            else:
                out(f"{ind}  raw.{g.name} = static_cast<{g.raw_type}>(u);")
            out(f"{ind}}}")
            if cond:
                out("  }")
        out("  return busrange::Status::kOk;\n}\n")
        emit_to_raw(out, mg, phys)
        emit_from_raw(out, mg, phys)
        out(f"busrange::Status encode(const {t}& msg, busrange::Span<std::uint8_t> out, "
            f"{t}::Validity* saturated) {{")
        out(f"  if (out.size() < {t}::kLength) {{\n    return busrange::Status::kBufferTooSmall;\n  }}")
        out(f"  {t}::Raw raw{{}};")
        out("  const busrange::Status status = to_raw(msg, raw, saturated);")
        out("  static_cast<void>(pack(raw, out));  // cannot fail: the size was checked")
        out("  return status;\n}\n")
        out(f"busrange::Status decode(busrange::Span<const std::uint8_t> data, {t}& msg, "
            f"{t}::Validity* validity) {{")
        out(f"  {t}::Raw raw{{}};")
        out("  const busrange::Status status = unpack(data, raw);")
        out("  if (status != busrange::Status::kOk) {\n    return status;\n  }")
        out("  from_raw(raw, msg, validity);")
        out("  return busrange::Status::kOk;\n}\n")
    out(f"}}  // namespace {ns}")
    return "\n".join(w) + "\n"


def emit_to_raw(out, mg, phys):
    t = mg.name
    out(f"busrange::Status to_raw(const {t}& msg, {t}::Raw& raw, {t}::Validity* saturated) {{")
    out("  bool any_saturated = false;")
    for g in mg.signals:
        s = g.s
        rt = g.raw_type
        out(f"  {{  // {encode_formula(g)}")
        out("    bool sat = false;")
        if g.phys_int and s.offset == 0:
            out(f"    {rt} r = static_cast<{rt}>(msg.{g.name});")
            tmin, tmax = type_range(rt)
            if g.raw_lo > tmin:
                out(f"    if (r < {lit(g.raw_lo, rt)}) {{\n      r = {lit(g.raw_lo, rt)};\n"
                    "      sat = true;\n    }")
            if g.raw_hi < tmax:
                out(f"    if (r > {lit(g.raw_hi, rt)}) {{\n      r = {lit(g.raw_hi, rt)};\n"
                    "      sat = true;\n    }")
            out(f"    raw.{g.name} = r;")
        elif g.phys_int:
            i64 = "std::int64_t"
            out(f"    {i64} r = static_cast<{i64}>(msg.{g.name}) - {lit(s.offset, i64)};")
            out(f"    if (r < {lit(g.raw_lo, i64)}) {{\n      r = {lit(g.raw_lo, i64)};\n"
                "      sat = true;\n    }")
            out(f"    if (r > {lit(g.raw_hi, i64)}) {{\n      r = {lit(g.raw_hi, i64)};\n"
                "      sat = true;\n    }")
            out(f"    raw.{g.name} = static_cast<{rt}>(r);")
        elif s.value_type == 0:
            x = f"msg.{g.name}"
            if s.offset != 0:
                x = f"({x} - {flit(s.offset, phys)})"
            if s.factor != 1:
                x = f"{x} / {flit(s.factor, phys)}"
            lo, hi = flit(g.raw_lo, phys), flit(g.raw_hi, phys)
            out(f"    Phys x = {x};")
            # Saturated means more than rounding was needed; NaN fails both tests.
            out(f"    if (!(x >= {flit(g.raw_lo - Fraction(1, 2), phys)}) || "
                f"!(x <= {flit(g.raw_hi + Fraction(1, 2), phys)})) {{\n      sat = true;\n    }}")
            out(f"    if (!(x >= {lo})) {{\n      x = {lo};\n    }}")
            out(f"    if (!(x <= {hi})) {{\n      x = {hi};\n    }}")
            out(f"    raw.{g.name} = busrange::dbc::round_to_nearest<{rt}, Phys>(x);")
        else:
            ftype = "float" if s.value_type == 1 else "double"
            x = f"msg.{g.name}"
            if s.offset != 0:
                x = f"({x} - {flit(s.offset, phys)})"
            if s.factor != 1:
                x = f"{x} / {flit(s.factor, phys)}"
            out(f"    Phys x = {x};")
            if s.has_range:
                mn, mx = flit((s.minimum - s.offset) / s.factor, phys), \
                    flit((s.maximum - s.offset) / s.factor, phys)
                if s.factor < 0:
                    mn, mx = mx, mn
                out(f"    if (!(x >= {mn})) {{\n      x = {mn};\n      sat = true;\n    }}")
                out(f"    if (!(x <= {mx})) {{\n      x = {mx};\n      sat = true;\n    }}")
            if ftype == "float" and phys == "double":
                # Beyond float's range the conversion would be undefined.
                out("    if (x > 3.4028234663852886e38) {\n      x = 3.4028234663852886e38;\n"
                    "      sat = true;\n    }")
                out("    if (x < -3.4028234663852886e38) {\n      x = -3.4028234663852886e38;\n"
                    "      sat = true;\n    }")
            out(f"    const {ftype} f = static_cast<{ftype}>(x);")
            out(f"    std::memcpy(&raw.{g.name}, &f, sizeof f);")
        out(f"    if (saturated != nullptr) {{\n      saturated->{g.name} = sat ? "
            "busrange::dbc::Validity::kOutOfRange : busrange::dbc::Validity::kValid;\n    }")
        out("    any_saturated = any_saturated || sat;")
        out("  }")
    if not mg.signals:
        out("  static_cast<void>(msg);\n  static_cast<void>(raw);\n  static_cast<void>(saturated);")
    out("  return any_saturated ? busrange::Status::kOutOfRange : busrange::Status::kOk;\n}\n")


def emit_from_raw(out, mg, phys):
    t = mg.name
    out(f"void from_raw(const {t}::Raw& raw, {t}& msg, {t}::Validity* validity) {{")
    out(f"  msg = {t}{{}};")
    for g in mg.signals:
        s = g.s
        cond = mg.presence(g)
        out(f"  {{  // {decode_formula(g)}")
        out(f"    const bool present = {cond if cond else 'true'};")
        out("    if (present) {")
        if g.phys_int and s.offset == 0:
            out(f"      msg.{g.name} = static_cast<{g.phys_type}>(raw.{g.name});")
        elif g.phys_int:
            out(f"      msg.{g.name} = static_cast<{g.phys_type}>(static_cast<std::int64_t>"
                f"(raw.{g.name}) + {lit(s.offset, 'std::int64_t')});")
        else:
            if s.value_type == 0:
                v = f"static_cast<Phys>(raw.{g.name})"
            else:
                ftype = "float" if s.value_type == 1 else "double"
                out(f"      {ftype} f;")
                out(f"      std::memcpy(&f, &raw.{g.name}, sizeof f);")
                v = "f" if ftype == phys else "static_cast<Phys>(f)"
            if s.factor != 1:
                v = f"{v} * {flit(s.factor, phys)}"
            if s.offset != 0:
                v = f"{v} + {flit(s.offset, phys)}"
            out(f"      msg.{g.name} = {v};")
        out("    }")
        out("    if (validity != nullptr) {")
        out("      busrange::dbc::Validity v = busrange::dbc::Validity::kValid;")
        var = f"raw.{g.name}"
        out("      if (!present) {\n        v = busrange::dbc::Validity::kNotPresent;")
        if g.na:
            out(f"      }} else if ({var} >= {lit(g.na[0], g.raw_type)}) {{")
            out("        v = busrange::dbc::Validity::kNotAvailable;")
        if g.err:
            checks = " && ".join(g.range_checks(var, g.err[0], g.err[1])) or "true"
            out(f"      }} else if ({checks}) {{")
            out("        v = busrange::dbc::Validity::kError;")
        if s.value_type == 0:
            inside = g.range_checks(var, g.raw_lo, g.raw_hi)
            # Checks the bit range already implies would be always-true comparisons.
            lo_needed = g.raw_lo > g.bit_min
            hi_needed = g.raw_hi < g.bit_max
            inside = [c for c in inside if (">=" in c and lo_needed) or ("<=" in c and hi_needed)]
            if inside:
                out(f"      }} else if (!({' && '.join(inside)})) {{")
                out("        v = busrange::dbc::Validity::kOutOfRange;")
        elif s.has_range:
            out(f"      }} else if (!(msg.{g.name} >= {flit(s.minimum, phys)} && "
                f"msg.{g.name} <= {flit(s.maximum, phys)})) {{")
            out("        v = busrange::dbc::Validity::kOutOfRange;")
        out("      }")
        out(f"      validity->{g.name} = v;")
        out("    }")
        out("  }")
    if not mg.signals:
        out("  static_cast<void>(raw);\n  static_cast<void>(validity);")
    out("}\n")


def emit_reflect(db, gens, ns, header_name, source_name):
    w, out = _budget.lines()
    out(f"// Generated by tools/dbcgen from {comment_text(os.path.basename(source_name))}. "
        "Do not edit.")
    out("// Index-based access to every signal, for host tests (oracle, round trips). Not for the")
    out("// ECU: it converts to double.")
    out("#pragma once\n")
    out("#include <array>\n#include <cstddef>\n#include <cstdint>\n")
    out(f'#include "{header_name}"\n')
    out(f"namespace {ns}::reflect {{\n")
    out("struct SignalInfo {")
    out("  const char* name;\n  std::uint16_t start_bit;\n  std::uint8_t bit_size;")
    out("  bool big_endian;\n  bool is_signed;\n  busrange::dbc::ValueType value_type;")
    out("  double factor;\n  double offset;")
    out("  std::int64_t raw_min_s;  // valid raw range of signed signals")
    out("  std::int64_t raw_max_s;")
    out("  std::uint64_t raw_min_u;  // valid raw range of unsigned signals")
    out("  std::uint64_t raw_max_u;")
    out("  bool overlaps;  // shares bits with a signal that can be in the same frame")
    out("};\n")
    out("inline std::int64_t sign_extend(std::uint64_t u, unsigned bits) {")
    out("  if (bits == 64) {\n    return static_cast<std::int64_t>(u);\n  }")
    out("  const std::uint64_t m = 1ull << (bits - 1);")
    out("  u &= (m << 1) - 1;")
    out("  return static_cast<std::int64_t>(u ^ m) - static_cast<std::int64_t>(m);\n}\n")
    out("template <typename M>\nstruct Message;\n")
    for mg in gens:
        t = mg.name
        n = len(mg.signals)
        out(f"template <>\nstruct Message<{t}> {{")
        out(f"  static constexpr std::array<SignalInfo, {n}> kSignals{{{{")
        for g in mg.signals:
            s = g.s
            vt = ["kInteger", "kFloat32", "kFloat64"][s.value_type]
            if g.s.is_signed and s.value_type == 0:
                rs = f"{lit(g.raw_lo, 'std::int64_t')}, {lit(g.raw_hi, 'std::int64_t')}, 0, 0"
            else:
                rs = f"0, 0, {lit(g.raw_lo, 'std::uint64_t')}, {lit(g.raw_hi, 'std::uint64_t')}"
            out(f'      {{"{s.name}", {s.start_bit}, {s.bit_size}, {str(s.big_endian).lower()}, '
                f"{str(s.is_signed).lower()}, busrange::dbc::ValueType::{vt}, "
                f"{flit(s.factor, 'double')}, {flit(s.offset, 'double')}, {rs}, "
                f"{str(s.name in mg.overlapping).lower()}}},")
        out("  }};")
        mask = lambda g: lit((1 << g.s.bit_size) - 1, "std::uint64_t")  # noqa: E731
        # get_raw: the raw value as its bit pattern (low bit_size bits).
        out(f"  static std::uint64_t get_raw([[maybe_unused]] const {t}::Raw& raw, std::size_t i) {{")
        out("    switch (i) {")
        for i, g in enumerate(mg.signals):
            v = f"static_cast<std::uint64_t>(static_cast<std::int64_t>(raw.{g.name}))" \
                if g.raw_type.startswith("std::int") else f"static_cast<std::uint64_t>(raw.{g.name})"
            out(f"      case {i}: return {v} & {mask(g)};")
        out("      default: return 0;\n    }\n  }")
        out(f"  static void set_raw([[maybe_unused]] {t}::Raw& raw, std::size_t i, [[maybe_unused]] std::uint64_t bits) {{")
        out("    switch (i) {")
        for i, g in enumerate(mg.signals):
            if g.raw_type.startswith("std::int"):
                v = f"static_cast<{g.raw_type}>(sign_extend(bits, {g.s.bit_size}))"
            else:
                v = f"static_cast<{g.raw_type}>(bits & {mask(g)})"
            out(f"      case {i}: raw.{g.name} = {v}; break;")
        out("      default: break;\n    }\n  }")
        out(f"  static double get_phys([[maybe_unused]] const {t}& msg, std::size_t i) {{")
        out("    switch (i) {")
        for i, g in enumerate(mg.signals):
            out(f"      case {i}: return static_cast<double>(msg.{g.name});")
        out("      default: return 0;\n    }\n  }")
        out(f"  static void set_phys([[maybe_unused]] {t}& msg, std::size_t i, [[maybe_unused]] double value) {{")
        out("    switch (i) {")
        for i, g in enumerate(mg.signals):
            out(f"      case {i}: msg.{g.name} = static_cast<{g.phys_type}>(value); break;")
        out("      default: break;\n    }\n  }")
        out(f"  static busrange::dbc::Validity get_validity([[maybe_unused]] const {t}::Validity& v, std::size_t i) {{")
        out("    switch (i) {")
        for i, g in enumerate(mg.signals):
            out(f"      case {i}: return v.{g.name};")
        out("      default: return busrange::dbc::Validity::kNotPresent;\n    }\n  }")
        out(f"  static bool is_present([[maybe_unused]] const {t}::Raw& raw, std::size_t i) {{")
        out("    switch (i) {")
        for i, g in enumerate(mg.signals):
            cond = mg.presence(g)
            out(f"      case {i}: return {cond if cond else 'true'};")
        out("      default: return false;\n    }\n  }")
        out("};\n")
    out(f"}}  // namespace {ns}::reflect")
    return "\n".join(w) + "\n"


def check_names(db, gens):
    """Refuses names whose generated code would not compile (or would mean something else)."""
    def fail(line, what):
        raise DbcError(db.path, line, what)
    taken = {n: "a name of the generated code" for n in NAMESPACE_NAMES}
    # A struct must not have a member named as itself.
    taken.update({n: "a member of every message struct" for n in RESERVED_MEMBERS})
    for mg in gens:
        for node in mg.receivers:
            taken["dispatch_to_" + node] = f"the dispatcher of node '{node}'"
            taken["dispatch_raw_to_" + node] = f"the raw dispatcher of node '{node}'"
    for mg in gens:
        m = mg.m
        if MACRO_RE.fullmatch(m.name):
            fail(m.line, f"message '{m.name}': the name is a C++ macro or reserved identifier")
        if mg.name in taken:
            fail(m.line, f"message '{m.name}': its struct '{mg.name}' clashes with {taken[mg.name]}")
        taken[mg.name] = f"message '{m.name}'"
        members = {n: "a member of every message struct" for n in RESERVED_MEMBERS}
        members.update({n: "a name the struct uses" for n in CLASS_SCOPE_NAMES})
        for g in mg.signals:
            s = g.s
            if MACRO_RE.fullmatch(s.name):
                fail(s.line, f"signal '{s.name}': the name is a C++ macro or reserved identifier")
            if g.name in META_MEMBERS:
                fail(s.line, f"signal '{s.name}': the name is a member of its Meta::{g.name}")
            # A data member may be named as its class (real files do); a member type or
            # function may not.
            names = [g.name] + ([g.name + "Values", g.name + "Description"] if s.values else [])
            for name in names:
                if name in members or (name != g.name and name == mg.name):
                    members.setdefault(name, "the message's struct")
                    fail(s.line, f"signal '{s.name}': '{name}' in struct '{mg.name}' clashes "
                         f"with {members[name]}")
                members[name] = f"signal '{s.name}'"


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="dbcgen", description="Generate C++17 encode/decode code from a DBC file. "
        "Errors are reported as file:line: message, with exit status 3 (a malformed or refused "
        "DBC) or 4 (a file that cannot be read or written); 2 is a bad command line.")
    ap.add_argument("dbc", help="input .dbc file")
    ap.add_argument("--out-dir", required=True, help="folder for the generated files")
    ap.add_argument("--name", required=True, help="base name of the generated files")
    ap.add_argument("--namespace", required=True, help="C++ namespace, e.g. busrange::dbc::bus")
    ap.add_argument("--include-prefix", default="",
                    help="prefix of the header in the generated #include, e.g. dbc/")
    ap.add_argument("--phys-type", choices=("float", "double"), default="float",
                    help="type of scaled physical values; signals that cannot round-trip at "
                    "the raw level in it are refused")
    ap.add_argument("--fill-byte", type=lambda v: int(v, 0), default=0,
                    help="value of payload bits no signal covers (J1939: 0xFF)")
    ap.add_argument("--lenient", action="store_true",
                    help="accept known defects of real files with a warning: signals beyond "
                    "the DLC (left out), references to missing signals, a last ';' missing")
    args = ap.parse_args(argv)
    header = args.include_prefix + args.name + ".hpp"
    global _budget
    _budget = OutputBudget(MAX_OUTPUT_BYTES)
    db = None
    try:
        db = parse_file(args.dbc, args.lenient)
        j1939 = db.attributes.get("ProtocolType") == "J1939" or \
            db.attribute(db, "ProtocolType") == "J1939"
        gens = [MessageGen(db, m, args.phys_type, j1939, args.lenient) for m in db.messages]
        check_names(db, gens)
        for warning in db.warnings:
            print(warning, file=sys.stderr)
        try:
            files = {
                ".hpp": emit_header(db, gens, args.namespace, header, args.dbc, args.phys_type,
                                    args.fill_byte),
                ".cpp": emit_source(db, gens, args.namespace, header, args.dbc, args.phys_type,
                                    args.fill_byte),
                "_reflect.hpp": emit_reflect(db, gens, args.namespace, header, args.dbc),
            }
        except OutputTooLarge:
            biggest = max(gens, key=lambda mg: len(mg.signals))
            raise DbcError(db.path, biggest.m.line, f"the generated code would be more than the "
                           f"limit of {MAX_OUTPUT_BYTES >> 20} MiB ({len(gens)} messages, "
                           f"{sum(len(mg.signals) for mg in gens)} signals; the largest "
                           f"message, '{biggest.m.name}', has {len(biggest.signals)})") from None
    except DbcReadError as e:
        print(e, file=sys.stderr)
        return EXIT_IO
    except DbcError as e:
        for warning in db.warnings if db else []:
            print(warning, file=sys.stderr)
        print(e, file=sys.stderr)
        return EXIT_MALFORMED
    try:
        os.makedirs(args.out_dir, exist_ok=True)
        for suffix, text in files.items():
            write(os.path.join(args.out_dir, args.name + suffix), text)
    except OSError as e:
        print(f"dbcgen: cannot write {e.filename}: {e.strerror}", file=sys.stderr)
        return EXIT_IO
    return 0


if __name__ == "__main__":
    sys.exit(main())
