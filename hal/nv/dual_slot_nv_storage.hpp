// DualSlotNvStorage: the power-fail-safe NvStorage. The NvArea is split in two halves, slot A
// at 0 and slot B at size() / 2 (on flash: one sector each). Each write goes to the slot that
// does not hold the newest valid record, with the next sequence number, so a write cut by a
// power loss at any byte spoils only the slot being written: the previous record, in the other
// slot, is untouched and is what the next power-up reads. read() takes the valid slot with the
// newer sequence number (serial-number order, so the count may wrap).
//
// A slot, little-endian:
//   offset size  field
//   0      4     magic "BRSL"
//   4      4     sequence number (1 for the first write; +1 each write)
//   8      2     blob length
//   10     2     the blob length's complement (~length), a second check before the CRC
//   12     4     CRC-32 (IEEE, as the NV record's) of bytes 0..11 and the blob
//   16     n     the blob (the estimator's NV record with its own magic, version and CRC)
// A write erases the slot, programs the blob, then the header: the header is the commit, and
// a header cut short fails its CRC. Heap-free, no floating point: builds for the ECU.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/nv_area.hpp"
#include "hal/nv_storage.hpp"

namespace busrange::hal {

inline constexpr std::size_t kNvSlotHeaderSize = 16;

class DualSlotNvStorage final : public NvStorage {
 public:
  // `max_blob`: the largest blob write() takes; each half of `area` must hold the header and
  // that blob (checked at each call: kBufferTooSmall).
  DualSlotNvStorage(NvArea& area, std::size_t max_blob) : area_(area), max_blob_(max_blob) {}

  static constexpr std::size_t area_size_for(std::size_t max_blob) { return 2 * (kNvSlotHeaderSize + max_blob); }

  // What the last read()/write() found: the newest valid slot (0: A, 1: B, -1: none) and its
  // sequence number.
  int newest_slot() const { return newest_; }
  std::uint32_t sequence() const { return sequence_; }

 private:
  // read(): kOk; kNotFound (both slots blank: nothing stored yet); kParseError (no valid
  // slot, and one is not blank: what was stored cannot be read); kBufferTooSmall; kIoError.
  Status do_read(Span<std::uint8_t> buffer, std::size_t& length) override;
  // write(): kOk; kBufferTooSmall (blob over max_blob, or the area too small); kIoError (the
  // area failed: the previous record is still the one read()).
  Status do_write(Span<const std::uint8_t> blob) override;

  struct SlotInfo {
    bool valid = false;
    bool blank = false;
    std::uint32_t sequence = 0;
    std::size_t length = 0;
  };
  std::size_t slot_offset(int slot) const { return slot == 0 ? 0 : area_.size() / 2; }
  bool fits() const { return area_.size() / 2 >= kNvSlotHeaderSize + max_blob_; }
  Status inspect(int slot, SlotInfo& info);
  Status scan();

  NvArea& area_;
  std::size_t max_blob_;
  bool scanned_ = false;
  int newest_ = -1;
  std::uint32_t sequence_ = 0;
  std::size_t newest_length_ = 0;
  bool blank_ = false;
};

}  // namespace busrange::hal
