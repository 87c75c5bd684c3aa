// DualSlotNvStorage: the alternating slots, and a power loss at every byte of a write (a
// fault-injecting area that stops mid-write): the next power-up reads the previous record or
// the new one, byte for byte, never anything else.
#include "hal/nv/dual_slot_nv_storage.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "firmware/estimator/nv_record.hpp"

namespace busrange::hal {
namespace {

constexpr std::size_t kMaxBlob = estimator::kNvStorageSize;
constexpr std::size_t kAreaSize = DualSlotNvStorage::area_size_for(kMaxBlob);
using Area = MemoryNvArea<kAreaSize>;

// Passes erases and writes to `inner` byte by byte until `budget` bytes have gone; the byte at
// the cut is programmed with `garbage` (a half-programmed cell), the rest of the operation and
// every later one fail: the power is off.
class TearingNvArea final : public NvArea {
 public:
  TearingNvArea(NvArea& inner, std::size_t budget, bool garbage_at_cut)
      : inner_(inner), budget_(budget), garbage_(garbage_at_cut) {}
  std::size_t size() const override { return inner_.size(); }
  bool torn() const { return torn_; }
  std::size_t bytes_done() const { return done_; }

 private:
  Status do_read(std::size_t offset, Span<std::uint8_t> out) override { return inner_.read(offset, out); }
  Status do_erase(std::size_t offset, std::size_t count) override {
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint8_t erased = kNvErased;
      if (const Status s = one(offset + i, erased); s != Status::kOk) return s;
    }
    return Status::kOk;
  }
  Status do_write(std::size_t offset, Span<const std::uint8_t> bytes) override {
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      if (const Status s = one(offset + i, bytes[i]); s != Status::kOk) return s;
    }
    return Status::kOk;
  }
  Status one(std::size_t offset, std::uint8_t value) {
    if (torn_) return Status::kIoError;
    if (done_ == budget_) {
      torn_ = true;
      if (garbage_) {
        const std::uint8_t g = static_cast<std::uint8_t>(value ^ 0x5Au);
        static_cast<void>(inner_.write(offset, Span<const std::uint8_t>(&g, 1)));  // RAM: cannot fail
      }
      return Status::kIoError;
    }
    ++done_;
    return inner_.write(offset, Span<const std::uint8_t>(&value, 1));
  }

  NvArea& inner_;
  std::size_t budget_;
  bool garbage_;
  bool torn_ = false;
  std::size_t done_ = 0;
};

// A record of `n` bytes whose every byte depends on `tag`.
std::vector<std::uint8_t> record(std::uint8_t tag, std::size_t n = estimator::kNvRecordSize) {
  std::vector<std::uint8_t> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = static_cast<std::uint8_t>(tag * 31u + i * 7u);
  return r;
}

Status write(NvStorage& nv, const std::vector<std::uint8_t>& r) {
  return nv.write(Span<const std::uint8_t>(r.data(), r.size()));
}

// A power-up: a new store over the area (nothing remembered), its read.
Status power_up_read(NvArea& area, std::vector<std::uint8_t>& out) {
  DualSlotNvStorage nv(area, kMaxBlob);
  std::array<std::uint8_t, kMaxBlob> buf{};
  std::size_t n = 0;
  const Status s = nv.read(buf, n);
  out.assign(buf.begin(), buf.begin() + (s == Status::kOk ? n : 0));
  return s;
}

TEST(DualSlotNvStorage, BlankReadsNotFoundThenAlternates) {
  Area area;
  DualSlotNvStorage nv(area, kMaxBlob);
  std::vector<std::uint8_t> got;
  EXPECT_EQ(power_up_read(area, got), Status::kNotFound);
  for (std::uint8_t i = 1; i <= 5; ++i) {
    ASSERT_EQ(write(nv, record(i)), Status::kOk);
    EXPECT_EQ(nv.newest_slot(), (i - 1) % 2) << "write " << int(i);
    EXPECT_EQ(nv.sequence(), i);
    ASSERT_EQ(power_up_read(area, got), Status::kOk);
    EXPECT_EQ(got, record(i));
  }
  // A new store (a power cycle) goes on from the newest slot: the next write goes to the other.
  DualSlotNvStorage again(area, kMaxBlob);
  ASSERT_EQ(write(again, record(6)), Status::kOk);
  EXPECT_EQ(again.newest_slot(), 1);
  EXPECT_EQ(again.sequence(), 6u);
}

TEST(DualSlotNvStorage, LimitsAndLengths) {
  Area area;
  DualSlotNvStorage nv(area, kMaxBlob);
  EXPECT_EQ(write(nv, record(1, kMaxBlob + 1)), Status::kBufferTooSmall);
  ASSERT_EQ(write(nv, record(1, 3)), Status::kOk);
  ASSERT_EQ(write(nv, record(2, kMaxBlob)), Status::kOk);
  std::vector<std::uint8_t> got;
  ASSERT_EQ(power_up_read(area, got), Status::kOk);
  EXPECT_EQ(got, record(2, kMaxBlob));
  std::array<std::uint8_t, 8> small{};
  std::size_t n = 0;
  EXPECT_EQ(nv.read(small, n), Status::kBufferTooSmall);
  // An area too small for two slots of max_blob refuses both ways.
  MemoryNvArea<kAreaSize - 2> tiny;
  DualSlotNvStorage no_room(tiny, kMaxBlob);
  EXPECT_EQ(write(no_room, record(1)), Status::kBufferTooSmall);
  EXPECT_EQ(no_room.read(small, n), Status::kBufferTooSmall);
}

// A slot written by hand from the layout in the header's comment (the CRC one-shot over
// the header's 12 bytes and the blob, as estimator::crc32 computes it).
void craft(Area& area, int slot, std::uint32_t sequence, const std::vector<std::uint8_t>& blob) {
  std::vector<std::uint8_t> h = {'B', 'R', 'S', 'L'};
  for (int i = 0; i < 4; ++i) h.push_back(static_cast<std::uint8_t>(sequence >> (8 * i)));
  const std::uint16_t n = static_cast<std::uint16_t>(blob.size());
  h.push_back(static_cast<std::uint8_t>(n));
  h.push_back(static_cast<std::uint8_t>(n >> 8));
  h.push_back(static_cast<std::uint8_t>(~n));
  h.push_back(static_cast<std::uint8_t>(~n >> 8));
  std::vector<std::uint8_t> covered = h;
  covered.insert(covered.end(), blob.begin(), blob.end());
  const std::uint32_t crc = estimator::crc32(covered.data(), covered.size());
  for (int i = 0; i < 4; ++i) h.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
  std::uint8_t* base = area.bytes() + (slot == 0 ? 0 : area.size() / 2);
  std::copy(h.begin(), h.end(), base);
  std::copy(blob.begin(), blob.end(), base + kNvSlotHeaderSize);
}

TEST(DualSlotNvStorage, TheLayoutAsDocumentedAndTheNewerSequenceAcrossTheWrap) {
  std::vector<std::uint8_t> got;
  Area area;
  craft(area, 0, 7, record(1));
  craft(area, 1, 8, record(2));
  ASSERT_EQ(power_up_read(area, got), Status::kOk);
  EXPECT_EQ(got, record(2));
  craft(area, 0, 9, record(3));
  ASSERT_EQ(power_up_read(area, got), Status::kOk);
  EXPECT_EQ(got, record(3));
  // 0 follows 0xFFFFFFFF.
  Area wrap;
  craft(wrap, 0, 0xFFFFFFFFu, record(1));
  craft(wrap, 1, 0, record(2));
  ASSERT_EQ(power_up_read(wrap, got), Status::kOk);
  EXPECT_EQ(got, record(2));
  DualSlotNvStorage nv(wrap, kMaxBlob);
  ASSERT_EQ(write(nv, record(3)), Status::kOk);  // into slot A, sequence 1
  EXPECT_EQ(nv.newest_slot(), 0);
  EXPECT_EQ(nv.sequence(), 1u);
  ASSERT_EQ(power_up_read(wrap, got), Status::kOk);
  EXPECT_EQ(got, record(3));
}

TEST(DualSlotNvStorage, ASpoiltSlotGivesTheOtherOneBothSpoiltIsUnreadable) {
  Area area;
  DualSlotNvStorage nv(area, kMaxBlob);
  ASSERT_EQ(write(nv, record(1)), Status::kOk);  // A
  ASSERT_EQ(write(nv, record(2)), Status::kOk);  // B
  area.bytes()[area.size() / 2 + kNvSlotHeaderSize + 5] ^= 0x01;  // one bit of B's blob
  std::vector<std::uint8_t> got;
  ASSERT_EQ(power_up_read(area, got), Status::kOk);
  EXPECT_EQ(got, record(1));
  area.bytes()[9] ^= 0x01;  // A's length
  EXPECT_EQ(power_up_read(area, got), Status::kParseError);  // stored, not readable: not "nothing"
  DualSlotNvStorage again(area, kMaxBlob);
  ASSERT_EQ(write(again, record(3)), Status::kOk);
  ASSERT_EQ(power_up_read(area, got), Status::kOk);
  EXPECT_EQ(got, record(3));
}

// The heart of it: power lost at every byte of a write (erase, blob, header), with the byte at
// the cut left as it was or half-programmed; then a power-up, then more writes.
TEST(DualSlotNvStorage, PowerLossAtEveryByteKeepsThePreviousOrTheNewRecord) {
  for (const bool garbage : {false, true}) {
    for (const int history : {0, 1, 2, 3}) {  // records written before the torn one
      // How many bytes a whole write takes, to cut at each of them (and once past the end).
      std::size_t total = 0;
      {
        Area area;
        TearingNvArea counting(area, static_cast<std::size_t>(-1), false);
        DualSlotNvStorage nv(counting, kMaxBlob);
        ASSERT_EQ(write(nv, record(9)), Status::kOk);
        total = counting.bytes_done();
      }
      ASSERT_EQ(total, kNvSlotHeaderSize + kMaxBlob + estimator::kNvRecordSize + kNvSlotHeaderSize);
      std::size_t restored_old = 0, restored_new = 0;
      for (std::size_t cut = 0; cut <= total; ++cut) {
        SCOPED_TRACE(testing::Message() << "garbage " << garbage << " history " << history << " cut " << cut);
        Area area;
        {
          DualSlotNvStorage nv(area, kMaxBlob);
          for (int i = 1; i <= history; ++i) ASSERT_EQ(write(nv, record(static_cast<std::uint8_t>(i))), Status::kOk);
        }
        const std::vector<std::uint8_t> previous = record(static_cast<std::uint8_t>(history));
        const std::vector<std::uint8_t> next = record(100);
        {
          TearingNvArea tearing(area, cut, garbage);
          DualSlotNvStorage nv(tearing, kMaxBlob);
          const Status s = write(nv, next);
          ASSERT_EQ(s, tearing.torn() ? Status::kIoError : Status::kOk);
        }
        std::vector<std::uint8_t> got;
        const Status s = power_up_read(area, got);
        if (s == Status::kOk && got == next) {
          ++restored_new;
        } else if (history > 0) {
          ASSERT_EQ(s, Status::kOk);
          ASSERT_EQ(got, previous);
          ++restored_old;
        } else {
          // Nothing was stored before: nothing (or "unreadable") is all there can be.
          ASSERT_TRUE(s == Status::kNotFound || s == Status::kParseError) << to_string(s);
          ++restored_old;
        }
        // After the power-up the store goes on: a write and a read, then a torn one again.
        DualSlotNvStorage nv(area, kMaxBlob);
        ASSERT_EQ(write(nv, record(101)), Status::kOk);
        ASSERT_EQ(power_up_read(area, got), Status::kOk);
        ASSERT_EQ(got, record(101));
        {
          TearingNvArea tearing(area, cut / 2, garbage);
          DualSlotNvStorage torn(tearing, kMaxBlob);
          static_cast<void>(write(torn, record(102)));  // torn or not: checked by the read
        }
        ASSERT_EQ(power_up_read(area, got), Status::kOk);
        ASSERT_TRUE(got == record(101) || got == record(102));
      }
      // Cut before the header: the previous record; only a whole header commits the new one.
      EXPECT_GE(restored_old, total - kNvSlotHeaderSize);
      EXPECT_GE(restored_new, 1u);
    }
  }
}

}  // namespace
}  // namespace busrange::hal
