#include "hal/log/candump_format.hpp"

#include <array>
#include <cstdint>

#include "firmware/numerics/fixed.hpp"

namespace busrange::hal::candump {
namespace {

constexpr std::uint32_t kErrFlag = 0x20000000u;  // CAN_ERR_FLAG
constexpr std::uint8_t kBad = 0xFF;

// Hex digit values; kBad for every other byte. One table lookup per digit.
constexpr std::array<std::uint8_t, 256> MakeHexTable() {
  std::array<std::uint8_t, 256> t{};
  for (auto& v : t) v = kBad;
  for (int c = '0'; c <= '9'; ++c) t[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(c - '0');
  for (int c = 'A'; c <= 'F'; ++c) t[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(c - 'A' + 10);
  for (int c = 'a'; c <= 'f'; ++c) t[static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(c - 'a' + 10);
  return t;
}
constexpr std::array<std::uint8_t, 256> kHex = MakeHexTable();

inline std::uint8_t Hex(char c) { return kHex[static_cast<unsigned char>(c)]; }
inline bool IsBlank(char c) { return c == ' ' || c == '\t'; }

constexpr char kHexUpper[] = "0123456789ABCDEF";

Status fail(const char*& reason, const char* why) {
  reason = why;
  return Status::kParseError;
}

}  // namespace

Status parse_line(std::string_view line, CanFrame& frame, std::string_view& interface,
                 const char*& reason) {
  const char* p = line.data();
  const char* end = p + line.size();
  while (end > p && (end[-1] == '\r' || IsBlank(end[-1]))) --end;

  // (seconds.microseconds): canplayer reads both with %lu; we insist on the 6 digits
  // candump writes, so a fraction is never misread.
  if (p == end || *p != '(') return fail(reason, "expected '(' and a timestamp");
  ++p;
  std::int64_t seconds = 0;
  const char* digits = p;
  while (p < end && *p >= '0' && *p <= '9') {
    // At most 12 digits: checked before accumulating, so a long run cannot overflow.
    if (p - digits == 12) return fail(reason, "bad timestamp seconds");
    seconds = seconds * 10 + (*p - '0');
    ++p;
  }
  if (p == digits) return fail(reason, "bad timestamp seconds");
  if (p == end || *p != '.') return fail(reason, "expected '.' in the timestamp");
  ++p;
  if (end - p < 7) return fail(reason, "timestamp needs 6 fraction digits");
  std::int64_t micros = 0;
  for (int i = 0; i < 6; ++i, ++p) {
    if (*p < '0' || *p > '9') return fail(reason, "timestamp needs 6 fraction digits");
    micros = micros * 10 + (*p - '0');
  }
  if (*p != ')') return fail(reason, "expected ')' after the timestamp");
  ++p;

  if (p == end || !IsBlank(*p)) return fail(reason, "expected a blank after the timestamp");
  while (p < end && IsBlank(*p)) ++p;
  const char* name = p;
  while (p < end && !IsBlank(*p)) ++p;
  if (p == name) return fail(reason, "missing interface name");
  if (static_cast<std::size_t>(p - name) > kMaxInterfaceLength) return fail(reason, "interface name too long");
  const std::string_view name_view(name, static_cast<std::size_t>(p - name));
  while (p < end && IsBlank(*p)) ++p;

  // <id>#: 3 digits standard, 8 digits extended or error frame.
  const char* id_start = p;
  std::uint32_t id = 0;
  while (p < end && *p != '#') {
    const std::uint8_t v = Hex(*p);
    if (v == kBad) return fail(reason, "bad hex digit in the id");
    id = (id << 4) | v;
    ++p;
    if (p - id_start > 8) return fail(reason, "id longer than 8 hex digits");
  }
  if (p == end) return fail(reason, "missing '#' after the id");
  const std::size_t id_digits = static_cast<std::size_t>(p - id_start);
  ++p;  // '#'

  CanFrame f;
  f.timestamp_us = seconds * 1'000'000 + micros;
  if (id_digits == 3) {
    if (id > kStandardIdMask) return fail(reason, "standard id above 0x7FF");
  } else if (id_digits == 8) {
    if (id & kErrFlag) {
      if (id & ~(kErrFlag | kExtendedIdMask)) return fail(reason, "flag bits above the error flag");
      f.error = true;
      id &= kExtendedIdMask;
    } else if (id > kExtendedIdMask) {
      return fail(reason, "extended id above 0x1FFFFFFF");
    } else {
      f.extended = true;
    }
  } else {
    return fail(reason, "id must have 3 or 8 hex digits");
  }
  f.id = id;

  std::size_t max_length = kMaxClassicLength;
  if (p < end && (*p == 'R' || *p == 'r')) {
    if (f.error) return fail(reason, "error frames cannot be remote frames");
    f.remote = true;
    ++p;
    if (p < end) {
      const std::uint8_t dlc = Hex(*p);
      if (dlc > kMaxClassicLength || p + 1 != end) return fail(reason, "bad remote frame length");
      f.length = dlc;
      ++p;
    }
  } else {
    if (p < end && *p == '#') {
      if (f.error) return fail(reason, "error frames cannot be CAN FD");
      ++p;
      const std::uint8_t flags = p < end ? Hex(*p) : kBad;
      if (flags == kBad || (flags & 0x8)) return fail(reason, "bad CAN FD flags nibble");
      f.fd = true;
      f.bit_rate_switch = (flags & 0x1) != 0;
      f.error_passive = (flags & 0x2) != 0;
      max_length = kMaxFdLength;
      ++p;
    }
    std::size_t n = 0;
    while (p < end) {
      if (*p == '.') ++p;  // optional byte separator, as in canplayer
      if (p == end) break;
      if (end - p < 2) return fail(reason, "odd number of hex digits in the data");
      const std::uint8_t hi = Hex(p[0]);
      const std::uint8_t lo = Hex(p[1]);
      if ((hi | lo) > 0xF) return fail(reason, "bad hex digit in the data");
      if (n == max_length) return fail(reason, "too many data bytes");
      f.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
      p += 2;
    }
    if (f.fd && !is_valid_fd_length(n)) return fail(reason, "CAN FD length not one of 0..8,12,16,20,24,32,48,64");
    f.length = static_cast<std::uint8_t>(n);
  }
  if (p != end) return fail(reason, "unexpected text after the frame");

  frame = f;
  interface = name_view;
  return Status::kOk;
}

std::size_t format_line(const CanFrame& frame, std::string_view interface, char* out,
                       std::size_t capacity) {
  if (capacity < kMaxLineLength || frame.timestamp_us < 0 || interface.empty() ||
      interface.size() > kMaxInterfaceLength) {
    return 0;
  }
  if (frame.error) {
    if (frame.id > kExtendedIdMask || frame.fd || frame.remote || frame.length > kMaxClassicLength) return 0;
  } else if (validate_for_send(frame) != Status::kOk) {
    return 0;
  }

  char* p = out;
  // Timestamp: seconds zero-padded to 10 digits (candump's %010ld), then 6 digits.
  // In 32-bit divisions (udiv64_by_32): an ECU without a 64-bit divide writes it too.
  char digits[20];
  std::size_t nd = 0;
  std::uint32_t us = 0;
  std::uint64_t s = numerics::fixed_detail::udiv64_by_32(static_cast<std::uint64_t>(frame.timestamp_us), 1'000'000u, us);
  for (std::uint32_t digit = 0; s > 0 || nd == 0;) {
    s = numerics::fixed_detail::udiv64_by_32(s, 10u, digit);
    digits[nd++] = static_cast<char>('0' + digit);
  }
  *p++ = '(';
  for (std::size_t i = nd; i < 10; ++i) *p++ = '0';
  while (nd > 0) *p++ = digits[--nd];
  *p++ = '.';
  for (int i = 5; i >= 0; --i) {
    p[i] = static_cast<char>('0' + us % 10);
    us /= 10;
  }
  p += 6;
  *p++ = ')';
  *p++ = ' ';
  for (char c : interface) *p++ = c;
  *p++ = ' ';

  auto put_hex = [&p](std::uint32_t value, int digits_count) {
    for (int i = digits_count - 1; i >= 0; --i) p[i] = kHexUpper[(value >> (4 * (digits_count - 1 - i))) & 0xF];
    p += digits_count;
  };
  if (frame.error) {
    put_hex(frame.id | kErrFlag, 8);
  } else {
    put_hex(frame.id, frame.extended ? 8 : 3);
  }
  *p++ = '#';
  if (frame.remote) {
    *p++ = 'R';
    if (frame.length > 0) *p++ = static_cast<char>('0' + frame.length);
  } else {
    if (frame.fd) {
      *p++ = '#';
      *p++ = kHexUpper[(frame.bit_rate_switch ? 1 : 0) | (frame.error_passive ? 2 : 0)];
    }
    for (std::size_t i = 0; i < frame.length; ++i) {
      *p++ = kHexUpper[frame.data[i] >> 4];
      *p++ = kHexUpper[frame.data[i] & 0xF];
    }
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - out);
}

}  // namespace busrange::hal::candump
