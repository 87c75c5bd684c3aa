#include "tools/busrange/log/log_messages.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "dbc/busrange_dbc_bus.hpp"
#include "dbc/busrange_dbc_bus_reflect.hpp"

namespace busrange::logtool {
namespace {
namespace bus = busrange::dbc::bus;
namespace reflect = busrange::dbc::bus::reflect;

template <typename M>
constexpr bool integer_signals_only() {
  for (const auto& s : reflect::Message<M>::kSignals) {
    if (s.value_type != dbc::ValueType::kInteger) return false;
  }
  return reflect::Message<M>::kSignals.size() <= kMaxSignals;
}

template <typename M>
void decode_message(const std::uint8_t* data, Decoded& out) {
  typename M::Raw raw{};
  (void)bus::unpack(Span<const std::uint8_t>(data, M::kLength), raw);  // length checked by the caller
  M msg{};
  typename M::Validity validity{};
  bus::from_raw(raw, msg, &validity);
  for (std::size_t i = 0; i < M::kSignalCount; ++i) {
    out.raw[i] = reflect::Message<M>::get_raw(raw, i);
    out.validity[i] = reflect::Message<M>::get_validity(validity, i);
  }
}

template <typename M>
void encode_message(const std::uint64_t* raw_values, std::uint8_t* out) {
  typename M::Raw raw{};
  for (std::size_t i = 0; i < M::kSignalCount; ++i) reflect::Message<M>::set_raw(raw, i, raw_values[i]);
  (void)bus::pack(raw, Span<std::uint8_t>(out, M::kLength));  // out holds kLength bytes
}

template <typename M>
dbc::Validity validity_of(std::size_t signal, std::uint64_t raw_value) {
  typename M::Raw raw{};
  reflect::Message<M>::set_raw(raw, signal, raw_value);
  M msg{};
  typename M::Validity validity{};
  bus::from_raw(raw, msg, &validity);
  return reflect::Message<M>::get_validity(validity, signal);
}

// J1939-71 puts the reserved ranges at the top: NotAvailable from 0xFF.. (all ones for
// fields under 8 bits), Error just below. Asked of the generated code, not assumed.
void find_reserved_ranges(const MessageDesc& m, std::size_t i, SignalDesc& s) {
  const unsigned bits = s.bit_size;
  if (s.is_signed || bits < 2 || bits > 32) return;
  const std::uint64_t all = (1ull << bits) - 1;
  const std::uint64_t na = bits >= 8 ? (0xFFull << (bits - 8)) : all;
  const std::uint64_t err = bits >= 8 ? (0xFEull << (bits - 8)) : all - 1;
  using V = dbc::Validity;
  if (m.validity_of(i, na) == V::kNotAvailable && m.validity_of(i, na - 1) != V::kNotAvailable) {
    s.has_not_available = true;
    s.not_available = na;
  }
  if (m.validity_of(i, err) == V::kError && m.validity_of(i, err - 1) != V::kError) {
    s.has_error = true;
    s.error = err;
  }
}

std::vector<MessageDesc> build() {
  std::vector<MessageDesc> messages;
  bus::for_each_message([&messages](auto tag) {
    using M = typename decltype(tag)::type;
    static_assert(integer_signals_only<M>(), "log tools handle integer signals, at most kMaxSignals");
    MessageDesc m;
    m.name = M::kName;
    m.id = M::kId;
    m.extended = M::kExtended;
    m.length = M::kLength;
    m.cycle_time_ms = M::kCycleTime_ms;
    m.decode = &decode_message<M>;
    m.encode = &encode_message<M>;
    m.validity_of = &validity_of<M>;
    for (const auto& info : reflect::Message<M>::kSignals) {
      SignalDesc s;
      s.name = info.name;
      s.bit_size = info.bit_size;
      s.is_signed = info.is_signed;
      s.factor = info.factor;
      s.offset = info.offset;
      s.raw_min = info.raw_min_u;
      s.raw_max = info.raw_max_u;
      s.raw_min_s = info.raw_min_s;
      s.raw_max_s = info.raw_max_s;
      m.signals.push_back(s);
    }
    for (std::size_t i = 0; i < m.signals.size(); ++i) find_reserved_ranges(m, i, m.signals[i]);
    messages.push_back(std::move(m));
  });
  return messages;
}

std::int64_t signed_raw(const SignalDesc& s, std::uint64_t raw) {
  return s.is_signed ? reflect::sign_extend(raw, s.bit_size) : static_cast<std::int64_t>(raw);
}

bool integer_scaling(const SignalDesc& s) { return s.factor == 1.0 && s.offset == std::floor(s.offset); }

void append_token(const char* token, bool canonical, std::uint64_t raw, std::string& out) {
  out += token;
  if (!canonical) {
    char buf[24];
    std::snprintf(buf, sizeof buf, ":0x%llX", static_cast<unsigned long long>(raw));
    out += buf;
  }
}

bool parse_hex(std::string_view text, std::uint64_t& value) {
  if (text.size() < 3 || text[0] != '0' || (text[1] != 'x' && text[1] != 'X')) return false;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data() + 2, end, value, 16);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace

std::string time_text(std::int64_t us) {
  const std::uint64_t magnitude = us < 0 ? 0 - static_cast<std::uint64_t>(us) : static_cast<std::uint64_t>(us);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%llu.%06llu", us < 0 ? "-" : "",
                static_cast<unsigned long long>(magnitude / 1000000u),
                static_cast<unsigned long long>(magnitude % 1000000u));
  return buf;
}

const std::vector<MessageDesc>& bus_messages() {
  static const std::vector<MessageDesc> messages = build();
  return messages;
}

const MessageDesc* find_message(std::uint32_t id, bool extended) {
  for (const auto& m : bus_messages()) {
    if (m.id == id && m.extended == extended) return &m;
  }
  return nullptr;
}

const MessageDesc* find_message(std::string_view name) {
  for (const auto& m : bus_messages()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

void format_value(const SignalDesc& s, std::uint64_t raw, dbc::Validity validity, std::string& out) {
  switch (validity) {
    case dbc::Validity::kNotPresent:
      return;  // empty cell
    case dbc::Validity::kNotAvailable:
      append_token("NA", raw == s.not_available, raw, out);
      return;
    case dbc::Validity::kError:
      append_token("ERR", raw == s.error, raw, out);
      return;
    case dbc::Validity::kOutOfRange:
      append_token("OOR", false, raw, out);
      return;
    case dbc::Validity::kValid:
      break;
  }
  char buf[32];
  const std::int64_t r = signed_raw(s, raw);
  if (integer_scaling(s)) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(r + static_cast<std::int64_t>(s.offset)));
  } else {
    // 12 digits hold every raw x factor + offset of the bus exactly; double's error sits
    // at the 16th digit, so %g prints the decimal the DBC means (61.7, not 61.70000005).
    std::snprintf(buf, sizeof buf, "%.12g", static_cast<double>(r) * s.factor + s.offset);
  }
  out += buf;
}

bool parse_value(const MessageDesc& m, std::size_t signal, std::string_view text, std::uint64_t& raw,
                 std::string& why) {
  const SignalDesc& s = m.signals[signal];
  while (!text.empty() && (text.front() == ' ' || text.front() == '"')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '"')) text.remove_suffix(1);
  if (text.empty()) {
    why = "empty value";
    return false;
  }
  struct Token {
    const char* name;
    dbc::Validity validity;
    bool has_first;
    std::uint64_t first;
  };
  const Token tokens[] = {{"NA", dbc::Validity::kNotAvailable, s.has_not_available, s.not_available},
                          {"ERR", dbc::Validity::kError, s.has_error, s.error},
                          {"OOR", dbc::Validity::kOutOfRange, false, 0}};
  for (const Token& t : tokens) {
    const std::string_view name(t.name);
    if (text.substr(0, name.size()) != name) continue;
    const std::string_view rest = text.substr(name.size());
    if (rest.empty()) {
      if (!t.has_first) {
        why = std::string(t.name) + " needs its raw value here (" + t.name + ":0x...)";
        return false;
      }
      raw = t.first;
      return true;
    }
    std::uint64_t value = 0;
    const std::uint64_t mask = s.bit_size == 64 ? ~0ull : (1ull << s.bit_size) - 1;
    if (rest[0] != ':' || !parse_hex(rest.substr(1), value) || value > mask) {
      why = "expected " + std::string(t.name) + ":0x<raw> with a raw that fits " +
            std::to_string(s.bit_size) + " bits";
      return false;
    }
    if (m.validity_of(signal, value) != t.validity) {
      why = "raw " + std::string(rest.substr(1)) + " is not " + dbc::to_string(t.validity);
      return false;
    }
    raw = value;
    return true;
  }

  double value = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, value);
  if (r.ec != std::errc() || r.ptr != end || !std::isfinite(value)) {
    why = "'" + std::string(text) + "' is no number (nor NA, ERR, OOR:0x...)";
    return false;
  }
  const double steps = std::round((value - s.offset) / s.factor);
  const double lo = s.is_signed ? static_cast<double>(s.raw_min_s) : static_cast<double>(s.raw_min);
  const double hi = s.is_signed ? static_cast<double>(s.raw_max_s) : static_cast<double>(s.raw_max);
  if (!(steps >= lo && steps <= hi)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s outside the DBC range %.12g..%.12g", std::string(text).c_str(),
                  lo * s.factor + s.offset, hi * s.factor + s.offset);
    why = buf;
    return false;
  }
  const std::uint64_t mask = s.bit_size == 64 ? ~0ull : (1ull << s.bit_size) - 1;
  raw = static_cast<std::uint64_t>(static_cast<std::int64_t>(steps)) & mask;
  return true;
}

}  // namespace busrange::logtool
