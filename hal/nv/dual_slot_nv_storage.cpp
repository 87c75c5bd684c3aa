#include "hal/nv/dual_slot_nv_storage.hpp"

namespace busrange::hal {
namespace {

constexpr std::uint8_t kMagic[4] = {'B', 'R', 'S', 'L'};

// CRC-32 (IEEE 802.3, reflected), fed in pieces: start with 0xFFFFFFFF, end with ~.
std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* data, std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) != 0 ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return crc;
}

std::uint32_t get_le(const std::uint8_t* p, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

void put_le(std::uint8_t* p, std::uint32_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

bool all_equal(const std::uint8_t* p, std::size_t n, std::uint8_t value) {
  for (std::size_t i = 0; i < n; ++i) {
    if (p[i] != value) return false;
  }
  return true;
}

// a after b in serial-number order (RFC 1982): the count may wrap.
bool newer(std::uint32_t a, std::uint32_t b) { return static_cast<std::int32_t>(a - b) > 0; }

}  // namespace

Status DualSlotNvStorage::inspect(int slot, SlotInfo& info) {
  info = SlotInfo{};
  const std::size_t base = slot_offset(slot);
  std::uint8_t header[kNvSlotHeaderSize];
  if (const Status s = area_.read(base, Span<std::uint8_t>(header, sizeof header)); s != Status::kOk) return s;
  // A blank header: erased flash, or the zeros of a file's hole.
  if (all_equal(header, sizeof header, kNvErased) || all_equal(header, sizeof header, 0)) {
    info.blank = true;
    return Status::kOk;
  }
  const std::size_t length = get_le(header + 8, 2);
  if (header[0] != kMagic[0] || header[1] != kMagic[1] || header[2] != kMagic[2] || header[3] != kMagic[3] ||
      get_le(header + 10, 2) != (~length & 0xFFFFu) || length > max_blob_) {
    return Status::kOk;
  }
  // The CRC over the header's first 12 bytes and the blob, read in small pieces (no buffer
  // of the blob's size on the stack).
  std::uint32_t crc = crc32_update(0xFFFFFFFFu, header, 12);
  std::uint8_t chunk[32];
  for (std::size_t done = 0; done < length;) {
    const std::size_t n = length - done < sizeof chunk ? length - done : sizeof chunk;
    const Status s = area_.read(base + kNvSlotHeaderSize + done, Span<std::uint8_t>(chunk, n));
    if (s != Status::kOk) return s;
    crc = crc32_update(crc, chunk, n);
    done += n;
  }
  if (~crc != get_le(header + 12, 4)) return Status::kOk;
  info.valid = true;
  info.sequence = get_le(header + 4, 4);
  info.length = length;
  return Status::kOk;
}

Status DualSlotNvStorage::scan() {
  scanned_ = false;
  newest_ = -1;
  SlotInfo a, b;
  if (const Status s = inspect(0, a); s != Status::kOk) return s;
  if (const Status s = inspect(1, b); s != Status::kOk) return s;
  if (a.valid && (!b.valid || !newer(b.sequence, a.sequence))) {
    newest_ = 0;
    sequence_ = a.sequence;
  } else if (b.valid) {
    newest_ = 1;
    sequence_ = b.sequence;
  }
  blank_ = a.blank && b.blank;
  newest_length_ = newest_ == 0 ? a.length : newest_ == 1 ? b.length : 0;
  scanned_ = true;
  return Status::kOk;
}

Status DualSlotNvStorage::do_read(Span<std::uint8_t> buffer, std::size_t& length) {
  if (!fits()) return Status::kBufferTooSmall;
  if (const Status s = scan(); s != Status::kOk) return s;
  if (newest_ < 0) return blank_ ? Status::kNotFound : Status::kParseError;
  if (buffer.size() < newest_length_) return Status::kBufferTooSmall;
  const Status s = area_.read(slot_offset(newest_) + kNvSlotHeaderSize, Span<std::uint8_t>(buffer.data(), newest_length_));
  if (s != Status::kOk) return s;
  length = newest_length_;
  return Status::kOk;
}

Status DualSlotNvStorage::do_write(Span<const std::uint8_t> blob) {
  if (!fits() || blob.size() > max_blob_ || blob.size() > 0xFFFFu) return Status::kBufferTooSmall;
  if (!scanned_) {
    if (const Status s = scan(); s != Status::kOk) return s;
  }
  const int target = newest_ == 0 ? 1 : 0;
  const std::uint32_t sequence = newest_ < 0 ? 1u : sequence_ + 1u;
  const std::size_t base = slot_offset(target);
  std::uint8_t header[kNvSlotHeaderSize];
  header[0] = kMagic[0];
  header[1] = kMagic[1];
  header[2] = kMagic[2];
  header[3] = kMagic[3];
  put_le(header + 4, sequence, 4);
  put_le(header + 8, static_cast<std::uint32_t>(blob.size()), 2);
  put_le(header + 10, ~static_cast<std::uint32_t>(blob.size()) & 0xFFFFu, 2);
  put_le(header + 12, ~crc32_update(crc32_update(0xFFFFFFFFu, header, 12), blob.data(), blob.size()), 4);
  // Until the header is programmed the slot is not valid; the other slot is never touched.
  scanned_ = false;  // if a step fails, the next write looks again
  Status s = area_.erase(base, kNvSlotHeaderSize + max_blob_);
  if (s == Status::kOk) s = area_.write(base + kNvSlotHeaderSize, blob);
  if (s == Status::kOk) s = area_.write(base, Span<const std::uint8_t>(header, sizeof header));
  if (s != Status::kOk) return s;
  newest_ = target;
  sequence_ = sequence;
  newest_length_ = blob.size();
  blank_ = false;
  scanned_ = true;
  return Status::kOk;
}

}  // namespace busrange::hal
