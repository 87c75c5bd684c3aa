"""DBC parser: text -> Database model. Standard library only.

Every error is a DbcError carrying file:line, so a malformed DBC is reported as
`file:line: what was expected`. Numbers are kept as exact Fractions (parsed from their
decimal text) so that raw ranges derived from min/max/factor/offset are exact.

Inputs are bounded (LIMITS below, docs/can.md): a hostile or broken file gets a file:line
error in bounded time and memory, never a traceback or a hang.
"""

import re
from dataclasses import dataclass, field
from fractions import Fraction


# Far above what real files use (the largest fixtures: lines of 1,880 characters, strings of
# 199, 155 signals in a message, 2 multiplexer levels); each bounds the time and memory of a
# later step: tokenizing, Fraction arithmetic, the pairwise overlap check, the generated code.
LIMITS = {
    "file_bytes": 8 << 20,  # 8 MiB: 20 times Model3CAN.dbc; the model of each token costs ~100 B
    "line_length": 65536,  # characters in one line
    "string_length": 65536,  # characters in one quoted string (a comment, unit, description)
    "number_length": 64,  # characters in one number
    "exponent": 400,  # |e| of 1.5e<e>: beyond any double; 1e-99999999 would take minutes
    "signals_per_message": 1024,
    # Signals in the file: 5 times Model3CAN's 3,344. Each makes ~3.5 kB of code, so the
    # output limit (dbcgen's MAX_OUTPUT_BYTES, 64 MiB) falls near 19,000; this one is met
    # while parsing, before the model of 100,000 signals takes seconds and hundreds of MB.
    "signals": 16384,
    "mux_ranges": 64,  # ranges of one SG_MUL_VAL_ line
    "mux_depth": 16,  # multiplexer levels above a signal (extended multiplexing)
}


class DbcError(Exception):
    def __init__(self, path, line, message):
        super().__init__(f"{path}:{line}: {message}")


class DbcReadError(DbcError):
    """The file cannot be read (no line to name): "path: cannot read: reason"."""

    def __init__(self, path, message):
        Exception.__init__(self, f"{path}: {message}")


@dataclass
class Token:
    kind: str  # 'ident', 'number', 'string', 'punct'
    text: str
    line: int


@dataclass
class Signal:
    name: str
    line: int
    start_bit: int
    bit_size: int
    big_endian: bool  # Motorola (@0)
    is_signed: bool
    factor: Fraction
    offset: Fraction
    minimum: Fraction
    maximum: Fraction
    unit: str
    receivers: list
    mux_indicator: str = ""  # '', 'M', 'm<N>', 'm<N>M'
    value_type: int = 0  # 0 integer, 1 float32, 2 double (SIG_VALTYPE_)
    value_type_line: int = 0
    comment: str = ""
    values: list = field(default_factory=list)  # [(raw int, description)]
    attributes: dict = field(default_factory=dict)
    # Resolved multiplexing: the switch signal's name and the raw ranges that select this signal.
    mux_switch: str = ""
    mux_ranges: list = field(default_factory=list)

    @property
    def is_multiplexor(self):
        return self.mux_indicator.endswith("M")

    @property
    def has_range(self):
        # [0|0] means "no range given" in the DBC convention.
        return not (self.minimum == 0 and self.maximum == 0)


@dataclass
class Message:
    frame_id: int
    extended: bool
    name: str
    length: int
    transmitter: str
    line: int
    signals: list = field(default_factory=list)
    comment: str = ""
    comment_line: int = 0  # of its CM_ BO_ (errors about the comment point there)
    attributes: dict = field(default_factory=dict)
    by_name: dict = field(default_factory=dict)

    def add_signal(self, signal):
        self.signals.append(signal)
        self.by_name[signal.name] = signal

    def signal(self, name):
        return self.by_name.get(name)


@dataclass
class AttributeDef:
    name: str
    object_type: str  # '', 'BU_', 'BO_', 'SG_', 'EV_'
    value_type: str
    default: object = None


@dataclass
class Database:
    path: str
    version: str = ""
    nodes: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    value_tables: dict = field(default_factory=dict)
    attribute_defs: dict = field(default_factory=dict)
    attributes: dict = field(default_factory=dict)  # database-level BA_
    comment: str = ""
    warnings: list = field(default_factory=list)
    # Lookups by id and name: a linear search per BO_, VAL_ or BA_ is quadratic in the file.
    by_id: dict = field(default_factory=dict)
    by_name: dict = field(default_factory=dict)
    node_index: dict = field(default_factory=dict)  # BU_ position of each node (its first)

    def add_message(self, message):
        self.messages.append(message)
        self.by_id[(message.frame_id, message.extended)] = message
        self.by_name[message.name] = message

    def message_by_id(self, frame_id, extended):
        return self.by_id.get((frame_id, extended))

    def message_by_raw_id(self, raw_id):
        return self.message_by_id(raw_id & 0x1FFFFFFF, bool(raw_id & 0x80000000))

    def attribute(self, obj, name):
        """An object's attribute value, or the BA_DEF_DEF_ default, or None."""
        if name in obj.attributes:
            return obj.attributes[name]
        definition = self.attribute_defs.get(name)
        return definition.default if definition else None


# Every top-level keyword of the DBC grammar (Vector "DBC File Format Documentation").
KEYWORDS = {
    "VERSION", "NS_", "BS_", "BU_", "BO_", "SG_", "EV_", "CM_", "BA_DEF_", "BA_DEF_DEF_", "BA_",
    "VAL_", "VAL_TABLE_", "SIG_VALTYPE_", "SG_MUL_VAL_", "BO_TX_BU_", "ENVVAR_DATA_", "SGTYPE_",
    "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_", "SIG_TYPE_REF_", "SIG_GROUP_",
    "SIGTYPE_VALTYPE_", "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_", "BU_SG_REL_", "BU_EV_REL_",
    "BU_BO_REL_", "CAT_DEF_", "CAT_", "FILTER", "NS_DESC_", "EV_DATA_",
}
# Statements this tool does not need; they are skipped up to their ';'.
SKIPPED = KEYWORDS - {"VERSION", "NS_", "BS_", "BU_", "BO_", "SG_", "CM_", "BA_DEF_",
                      "BA_DEF_DEF_", "BA_", "VAL_", "VAL_TABLE_", "SIG_VALTYPE_", "SG_MUL_VAL_"}

_TOKEN_RE = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+)
  | (?P<nl>\n)
  | (?P<comment>//[^\n]*)
  | (?P<string>"[^"\\]*(?:\\.[^"\\]*)*")
  | (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<punct>[:;|@()\[\],+\-])
""", re.VERBOSE | re.DOTALL)

CAN_FD_LENGTHS = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64}


def shown(token):
    """A token for an error message: on the one error line, quoted, at most 40 characters."""
    text = f'"{token.text}"' if token.kind == "string" else token.text
    text = text if len(text) <= 40 else text[:40] + "..."
    return "'" + re.sub(r"[\x00-\x1f\x7f]", lambda m: f"\\x{ord(m.group()):02x}", text) + "'"


def tokenize(path, text):
    """The tokens of `text`, one at a time: the parser holds one, not a list of the file's."""
    line = 1
    pos = 0
    while pos < len(text):
        m = _TOKEN_RE.match(text, pos)
        if not m:
            if text[pos] == '"':
                raise DbcError(path, line, "unterminated string")
            raise DbcError(path, line, f"unexpected character {text[pos]!r}")
        kind = m.lastgroup
        value = m.group()
        if kind == "string" and len(value) - 2 > LIMITS["string_length"]:
            raise DbcError(path, line, f"a quoted string (comment, unit, description) of "
                           f"{len(value) - 2} characters; the limit is {LIMITS['string_length']}")
        if kind == "number" and len(value) > LIMITS["number_length"]:
            raise DbcError(path, line, f"a number of {len(value)} characters; the limit is "
                           f"{LIMITS['number_length']}")
        if kind == "string":
            yield Token("string", value[1:-1].replace('\\"', '"').replace("\\\\", "\\"), line)
        elif kind in ("number", "ident", "punct"):
            yield Token(kind, value, line)
        line += value.count("\n")
        pos = m.end()


class Parser:
    def __init__(self, path, text, lenient=False):
        self.path = path
        self.lenient = lenient
        self.warnings = []
        self.dropped = set()  # (message name, signal name) left out in lenient mode
        self.tokens = tokenize(path, text)
        self.current = next(self.tokens, None)
        self.last_line = 1  # of the token before current
        self.db = Database(path)
        self.mux_values = []  # (line, message id, signal, switch, ranges)
        self.pending_values = []  # VAL_ lines, applied after all BO_ are known
        self.signal_count = 0

    # -- token helpers ---------------------------------------------------------------------
    def peek(self):
        return self.current

    def advance(self):
        self.last_line = self.current.line
        self.current = next(self.tokens, None)

    def line(self):
        t = self.peek()
        return t.line if t else self.last_line  # at end of file: the last token's line

    def error(self, message, line=None):
        return DbcError(self.path, line if line is not None else self.line(), message)

    def next(self, what):
        t = self.peek()
        if t is None:
            raise self.error(f"expected {what}, found end of file")
        self.advance()
        return t

    def expect_punct(self, ch):
        t = self.next(f"'{ch}'")
        if t.kind != "punct" or t.text != ch:
            raise self.error(f"expected '{ch}', found {shown(t)}", t.line)
        return t

    def accept_punct(self, ch):
        t = self.peek()
        if t and t.kind == "punct" and t.text == ch:
            self.advance()
            return True
        return False

    def expect_ident(self, what):
        t = self.next(what)
        if t.kind != "ident":
            raise self.error(f"expected {what}, found {shown(t)}", t.line)
        return t.text

    def expect_string(self, what):
        t = self.next(what)
        if t.kind != "string":
            raise self.error(f"expected {what} (a quoted string), found {shown(t)}", t.line)
        return t.text

    def expect_number(self, what):
        sign = ""
        t = self.peek()
        if t and t.kind == "punct" and t.text in "+-":
            sign = "-" if t.text == "-" else ""
            self.advance()
        t = self.next(what)
        if t.kind != "number":
            raise self.error(f"expected {what} (a number), found {shown(t)}", t.line)
        mantissa, _, exponent = t.text.lower().partition("e")
        if exponent and abs(int(exponent)) > LIMITS["exponent"]:
            raise self.error(f"{what} {t.text}: the exponent is beyond +-{LIMITS['exponent']}",
                             t.line)
        return Fraction(sign + t.text)

    def expect_int(self, what):
        value = self.expect_number(what)
        if value.denominator != 1:
            raise self.error(f"expected {what} (an integer), found {float(value)}")
        return int(value)

    def at_statement_start(self):
        t = self.peek()
        return t is None or (t.kind == "ident" and t.text in KEYWORDS)

    def skip_statement(self):
        start = self.line()
        while True:
            t = self.peek()
            if t is None:
                raise self.error("expected ';' to end the statement", start)
            self.advance()
            if t.kind == "punct" and t.text == ";":
                return

    # -- grammar ---------------------------------------------------------------------------
    def parse(self):
        while self.peek() is not None:
            t = self.next("a DBC keyword")
            if t.kind != "ident" or t.text not in KEYWORDS:
                raise self.error(f"expected a DBC keyword (BO_, SG_, CM_, ...), found {shown(t)}",
                                 t.line)
            kw = t.text
            if kw == "VERSION":
                self.db.version = self.expect_string("the version string")
            elif kw == "NS_":
                self.expect_punct(":")
                while self.peek() and self.peek().kind == "ident" and \
                        self.peek().text not in ("BS_", "BU_", "BO_"):
                    self.advance()
            elif kw == "BS_":
                self.parse_bit_timing()
            elif kw == "BU_":
                self.expect_punct(":")
                while self.peek() and self.peek().kind == "ident" and not self.at_statement_start():
                    self.db.nodes.append(self.next("a node name").text)
            elif kw == "BO_":
                self.parse_message(t.line)
            elif kw == "SG_":
                raise self.error("SG_ outside a BO_ message", t.line)
            elif kw == "CM_":
                self.parse_comment()
            elif kw == "BA_DEF_":
                self.parse_attribute_definition()
            elif kw == "BA_DEF_DEF_":
                self.parse_attribute_default()
            elif kw == "BA_":
                self.parse_attribute()
            elif kw == "VAL_TABLE_":
                name = self.expect_ident("the value table name")
                self.db.value_tables[name] = self.parse_value_descriptions()
            elif kw == "VAL_":
                self.parse_values(t.line)
            elif kw == "SIG_VALTYPE_":
                self.parse_signal_value_type(t.line)
            elif kw == "SG_MUL_VAL_":
                self.parse_mux_values(t.line)
            else:
                assert kw in SKIPPED
                self.skip_statement()
        self.apply_values()
        self.resolve_multiplexing()
        for i, node in enumerate(self.db.nodes):
            self.db.node_index.setdefault(node, i)
        if not self.db.messages:  # almost surely the wrong file; code with no message is useless
            raise self.error("the database has no message (BO_)", 1)
        return self.db

    def parse_bit_timing(self):
        self.expect_punct(":")
        t = self.peek()
        if t and t.kind == "number":  # baudrate ':' BTR1 ',' BTR2 (obsolete)
            self.expect_int("the baud rate")
            self.expect_punct(":")
            self.expect_int("BTR1")
            self.expect_punct(",")
            self.expect_int("BTR2")

    def parse_message(self, line):
        raw_id = self.expect_int("the message id")
        name = self.expect_ident("the message name")
        self.expect_punct(":")
        length = self.expect_int("the message length (DLC in bytes)")
        transmitter = self.expect_ident("the transmitter node")
        if raw_id < 0 or raw_id > 0xFFFFFFFF:
            raise self.error(f"message id {raw_id} does not fit 32 bits", line)
        extended = bool(raw_id & 0x80000000)
        frame_id = raw_id & 0x7FFFFFFF
        pseudo = name == "VECTOR__INDEPENDENT_SIG_MSG"
        if not pseudo:
            if extended and frame_id > 0x1FFFFFFF:
                raise self.error(f"extended id 0x{frame_id:X} does not fit 29 bits", line)
            if not extended and frame_id > 0x7FF:
                raise self.error(f"standard id 0x{frame_id:X} does not fit 11 bits "
                                 "(extended ids have bit 31 set)", line)
            if length not in CAN_FD_LENGTHS:
                raise self.error(f"expected a CAN or CAN FD length (0-8, 12, 16, 20, 24, 32, 48, "
                                 f"64), found {length}", line)
            if self.db.message_by_id(frame_id, extended):
                raise self.error(f"duplicate message id 0x{frame_id:X}", line)
            if name in self.db.by_name:
                raise self.error(f"duplicate message name '{name}'", line)
        message = Message(frame_id, extended, name, length, transmitter, line)
        while self.peek() and self.peek().kind == "ident" and self.peek().text == "SG_":
            self.advance()
            signal = self.parse_signal(message)
            if signal is None:
                continue
            if len(message.signals) == LIMITS["signals_per_message"]:
                raise self.error(f"message '{name}' has more than "
                                 f"{LIMITS['signals_per_message']} signals", signal.line)
            self.signal_count += 1
            if self.signal_count > LIMITS["signals"]:
                raise self.error(f"more than {LIMITS['signals']} signals in the file, the limit",
                                 signal.line)
            message.add_signal(signal)
        if not pseudo:  # signals not in any frame (Vector's placeholder) are not generated
            self.db.add_message(message)

    def parse_signal(self, message):
        line = self.line()
        name = self.expect_ident("the signal name")
        mux = ""
        t = self.peek()
        if t and t.kind == "ident":
            mux = t.text
            self.advance()
            if not re.fullmatch(r"M|m\d{1,20}M?", mux):
                raise self.error(f"expected a multiplexer indicator (M, m<N> or m<N>M, N up "
                                 f"to 20 digits), found {shown(t)}", line)
        self.expect_punct(":")
        start = self.expect_int("the start bit")
        self.expect_punct("|")
        size = self.expect_int("the bit size")
        self.expect_punct("@")
        order_tok = self.next("the byte order (0 Motorola, 1 Intel)")
        if order_tok.kind != "number" or order_tok.text not in ("0", "1"):
            raise self.error(f"expected the byte order 0 (Motorola) or 1 (Intel), "
                             f"found {shown(order_tok)}", order_tok.line)
        sign_tok = self.next("'+' (unsigned) or '-' (signed)")
        if sign_tok.kind != "punct" or sign_tok.text not in "+-":
            raise self.error(f"expected '+' (unsigned) or '-' (signed), found {shown(sign_tok)}",
                             sign_tok.line)
        self.expect_punct("(")
        factor = self.expect_number("the factor")
        self.expect_punct(",")
        offset = self.expect_number("the offset")
        self.expect_punct(")")
        self.expect_punct("[")
        minimum = self.expect_number("the minimum")
        self.expect_punct("|")
        maximum = self.expect_number("the maximum")
        self.expect_punct("]")
        unit = self.expect_string("the unit")
        receivers = []
        while self.peek() and self.peek().kind == "ident" and not self.at_statement_start():
            receivers.append(self.next("a receiver").text)
            self.accept_punct(",")
        if factor == 0:
            raise self.error("the factor must not be 0", line)
        if size < 1 or size > 64:
            raise self.error(f"expected a bit size 1-64, found {size}", line)
        if message.signal(name):
            raise self.error(f"duplicate signal '{name}' in message '{message.name}'", line)
        signal = Signal(name, line, start, size, order_tok.text == "0", sign_tok.text == "-",
                        factor, offset, minimum, maximum, unit, receivers, mux)
        if message.name != "VECTOR__INDEPENDENT_SIG_MSG":
            try:
                signal_bits(signal, message.length)
            except ValueError as e:
                if not self.lenient:
                    raise self.error(str(e), line) from None
                # Lenient: real files declare a DLC shorter than their signals; such a
                # signal can never be decoded from a frame of the declared length.
                self.warnings.append(f"{self.path}:{line}: warning: {e}; signal left out")
                self.dropped.add((message.name, name))
                return None
        return signal

    def find_message(self, raw_id, line):
        message = self.db.message_by_raw_id(raw_id)
        if message is None:
            self.missing_reference(f"message id {raw_id} is not defined by a BO_", line)
        return message

    def find_signal(self, message, name, line):
        if message is None:
            return None
        signal = message.signal(name)
        if signal is None and (message.name, name) not in self.dropped:
            self.missing_reference(f"signal '{name}' is not in message '{message.name}'", line)
        return signal

    def missing_reference(self, message, line):
        # Real files (opendbc GM) keep VAL_/BA_ lines of signals they deleted.
        if not self.lenient:
            raise self.error(message, line)
        self.warnings.append(f"{self.path}:{line}: warning: {message}; line ignored")

    def parse_comment(self):
        line = self.line()
        t = self.peek()
        if t and t.kind == "string":
            self.db.comment = self.next("the comment").text
        else:
            kind = self.expect_ident("BU_, BO_, SG_, EV_ or a string")
            if kind == "BO_":
                raw_id = self.expect_int("the message id")
                text = self.expect_string("the comment")
                message = self.db.message_by_raw_id(raw_id)
                if message:
                    message.comment = text
                    message.comment_line = line
            elif kind == "SG_":
                raw_id = self.expect_int("the message id")
                name = self.expect_ident("the signal name")
                text = self.expect_string("the comment")
                message = self.db.message_by_raw_id(raw_id)
                if message and message.signal(name):
                    message.signal(name).comment = text
            elif kind in ("BU_", "EV_"):
                self.expect_ident("the node or variable name")
                self.expect_string("the comment")
            else:
                raise self.error(f"expected BU_, BO_, SG_, EV_ or a string after CM_, "
                                 f"found '{kind}'", line)
        self.expect_punct(";")

    def parse_attribute_definition(self):
        object_type = ""
        t = self.peek()
        if t and t.kind == "ident" and t.text in ("BU_", "BO_", "SG_", "EV_"):
            object_type = t.text
            self.advance()
        name = self.expect_string("the attribute name")
        value_type = self.expect_ident("the attribute type (INT, HEX, FLOAT, STRING, ENUM)")
        if value_type in ("INT", "HEX", "FLOAT"):
            self.expect_number("the minimum")
            self.expect_number("the maximum")
        elif value_type == "ENUM":
            enum_values = [self.expect_string("an enum value")]
            while self.accept_punct(","):
                enum_values.append(self.expect_string("an enum value"))
            value_type = ("ENUM", tuple(enum_values))
        elif value_type != "STRING":
            raise self.error(f"expected INT, HEX, FLOAT, STRING or ENUM, found '{value_type}'")
        self.expect_punct(";")
        self.db.attribute_defs[name] = AttributeDef(name, object_type, value_type)

    def parse_attribute_value(self, name):
        definition = self.db.attribute_defs.get(name)
        t = self.peek()
        if t and t.kind == "string":
            value = self.next("the value").text
        else:
            value = self.expect_number("the attribute value")
        if definition and isinstance(definition.value_type, tuple) and not isinstance(value, str):
            # ENUM attributes are given by index; keep the enum text.
            index = int(value)
            if 0 <= index < len(definition.value_type[1]):
                value = definition.value_type[1][index]
        return value

    def parse_attribute_default(self):
        name = self.expect_string("the attribute name")
        value = self.parse_attribute_value(name)
        self.expect_punct(";")
        if name in self.db.attribute_defs:
            self.db.attribute_defs[name].default = value

    def parse_attribute(self):
        line = self.line()
        name = self.expect_string("the attribute name")
        t = self.peek()
        target = self.db
        if t and t.kind == "ident" and t.text in ("BU_", "BO_", "SG_", "EV_"):
            kind = self.next("the object type").text
            if kind == "BO_":
                target = self.find_message(self.expect_int("the message id"), line)
            elif kind == "SG_":
                message = self.find_message(self.expect_int("the message id"), line)
                target = self.find_signal(message, self.expect_ident("the signal name"), line)
            else:
                self.expect_ident("the node or variable name")
                target = None
        value = self.parse_attribute_value(name)
        self.expect_punct(";")
        if target is not None:
            target.attributes[name] = value

    def parse_value_descriptions(self):
        values = []
        while not self.accept_punct(";"):
            if self.peek() is None and self.lenient:  # opendbc's GM file ends without ';'
                self.warnings.append(f"{self.path}:{self.line()}: warning: expected ';' "
                                     "at the end of the file")
                break
            raw = self.expect_int("a raw value or ';'")
            values.append((raw, self.expect_string("the value description")))
        return values

    def parse_values(self, line):
        t = self.peek()
        if t and t.kind == "ident":  # VAL_ of an environment variable
            self.skip_statement()
            return
        raw_id = self.expect_int("the message id")
        name = self.expect_ident("the signal name")
        t = self.peek()
        if t and t.kind == "ident":  # a reference to a VAL_TABLE_
            table = self.next("the value table name").text
            self.expect_punct(";")
            if table not in self.db.value_tables:
                raise self.error(f"value table '{table}' is not defined", line)
            values = self.db.value_tables[table]
        else:
            values = self.parse_value_descriptions()
        self.pending_values.append((line, raw_id, name, values))

    def apply_values(self):
        for line, raw_id, name, values in self.pending_values:
            message = self.find_message(raw_id, line)
            signal = self.find_signal(message, name, line)
            if signal is None:
                continue
            # One description per raw value: the generated switch cannot have a case twice.
            kept = {}
            for raw, desc in values:
                if raw not in kept:
                    kept[raw] = desc
                elif not self.lenient:
                    raise self.error(f"signal '{name}': VAL_ describes raw value {raw} twice",
                                     line)
                else:
                    self.warnings.append(f"{self.path}:{line}: warning: signal '{name}': VAL_ "
                                         f"describes raw value {raw} twice; the first kept")
            signal.values = list(kept.items())

    def parse_signal_value_type(self, line):
        raw_id = self.expect_int("the message id")
        name = self.expect_ident("the signal name")
        self.accept_punct(":")
        value_type = self.expect_int("the value type (0 integer, 1 float, 2 double)")
        self.expect_punct(";")
        signal = self.find_signal(self.find_message(raw_id, line), name, line)
        if signal is None:
            return
        if value_type not in (0, 1, 2):
            raise self.error(f"expected value type 0, 1 or 2, found {value_type}", line)
        need = {1: 32, 2: 64}.get(value_type)
        if need and signal.bit_size != need:
            raise self.error(f"a {'float' if value_type == 1 else 'double'} signal must be "
                             f"{need} bits, '{name}' is {signal.bit_size}", line)
        signal.value_type = value_type
        signal.value_type_line = line

    def parse_mux_values(self, line):
        raw_id = self.expect_int("the message id")
        name = self.expect_ident("the multiplexed signal name")
        switch = self.expect_ident("the multiplexer switch name")
        ranges = []
        while True:
            lo = self.expect_int("a range start")
            self.expect_punct("-")
            hi = self.expect_int("a range end")
            if hi < lo:
                raise self.error(f"range {lo}-{hi} ends before it starts", line)
            ranges.append((lo, hi))
            if not self.accept_punct(","):
                break
            if len(ranges) == LIMITS["mux_ranges"]:
                raise self.error(f"more than {LIMITS['mux_ranges']} ranges in one SG_MUL_VAL_",
                                 line)
        self.expect_punct(";")
        self.mux_values.append((line, raw_id, name, switch, ranges))

    def resolve_multiplexing(self):
        extended = {}
        for line, raw_id, name, switch, ranges in self.mux_values:
            message = self.find_message(raw_id, line)
            signal = self.find_signal(message, name, line)
            switch_signal = self.find_signal(message, switch, line)
            if signal is None or switch_signal is None:
                continue
            if not switch_signal.is_multiplexor:
                raise self.error(f"'{switch}' is not a multiplexer (M) signal", line)
            if (message.name, name) in extended:
                raise self.error(f"'{name}' has more than one SG_MUL_VAL_ switch", line)
            extended[(message.name, name)] = True
            signal.mux_switch, signal.mux_ranges = switch, ranges
        for message in self.db.messages:
            switches = [s for s in message.signals if s.is_multiplexor]
            for s in message.signals:
                if (message.name, s.name) in extended or not s.mux_indicator.startswith("m"):
                    continue
                # Simple multiplexing: one M signal selects every m<N> signal.
                if len(switches) != 1:
                    raise self.error(f"'{s.name}' has {len(switches)} possible multiplexer "
                                     "switches; extended multiplexing needs SG_MUL_VAL_", s.line)
                switch = switches[0]
                value = int(s.mux_indicator[1:].rstrip("M"))
                s.mux_switch, s.mux_ranges = switch.name, [(value, value)]
            for s in message.signals:  # a multiplexer chain must not loop back on itself
                seen, cur = set(), s
                while cur.mux_switch:
                    if cur.name in seen:
                        raise self.error(f"multiplexer loop through '{cur.name}'", s.line)
                    # The generator walks the chain recursively; bound it.
                    if len(seen) == LIMITS["mux_depth"]:
                        raise self.error(f"'{s.name}' is nested in more than "
                                         f"{LIMITS['mux_depth']} multiplexer levels", s.line)
                    seen.add(cur.name)
                    cur = message.signal(cur.mux_switch)


def signal_bits(signal, length):
    """Absolute payload bit positions (byte*8 + bit) from the value's LSB to its MSB."""
    total = length * 8
    if not signal.big_endian:
        bits = [signal.start_bit + k for k in range(signal.bit_size)]
    else:
        # Motorola: the start bit is the MSB; walk down a byte, then to bit 7 of the next byte.
        bits = []
        pos = signal.start_bit
        for _ in range(signal.bit_size):
            bits.append(pos)
            pos = pos + 15 if pos % 8 == 0 else pos - 1
        bits.reverse()
    if signal.start_bit < 0 or any(b < 0 or b >= total for b in bits):
        raise ValueError(f"signal '{signal.name}' ({signal.start_bit}|{signal.bit_size}"
                         f"@{0 if signal.big_endian else 1}) does not fit the {length}-byte payload")
    return bits


def parse_file(path, lenient=False):
    try:
        with open(path, "rb") as f:
            data = f.read(LIMITS["file_bytes"] + 1)  # a FIFO or /dev/zero ends here too
    except OSError as e:
        raise DbcReadError(path, f"cannot read: {e.strerror}") from None
    if len(data) > LIMITS["file_bytes"]:
        line = data.count(b"\n") + 1
        raise DbcError(path, line, f"the file is larger than {LIMITS['file_bytes'] >> 20} MiB, the "
                       "limit (the largest real DBCs are a few hundred kB)")
    if data.startswith(b"\xef\xbb\xbf"):  # a UTF-8 byte order mark: the file is UTF-8
        try:
            text = data[3:].decode("utf-8")
        except UnicodeDecodeError as e:
            line = data[:e.start].count(b"\n") + 1
            raise DbcError(path, line, "invalid UTF-8 in a file that starts with a UTF-8 byte "
                           "order mark") from None
    else:
        # DBC files are officially cp1252; Latin-1 maps every byte, so no file fails to decode.
        text = data.decode("latin-1")
    start, number = 0, 1  # each line's length, without a list of the lines
    while True:
        end = text.find("\n", start)
        length = (len(text) if end < 0 else end) - start
        if length > LIMITS["line_length"]:
            raise DbcError(path, number, f"a line of {length} characters; the limit is "
                           f"{LIMITS['line_length']}")
        if end < 0:
            break
        start, number = end + 1, number + 1
    parser = Parser(path, text, lenient)
    db = parser.parse()
    db.warnings = parser.warnings
    return db
