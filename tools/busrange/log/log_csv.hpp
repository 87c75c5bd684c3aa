// `busrange log to-csv` / `from-csv`: candump log <-> CSV of decoded signals (docs/log-tool.md).
// Columns: time_s, interface, message, then one column "Message.Signal" for every signal
// of the bus DBC. A row is one frame; its own message's cells hold the values (format_value),
// the other cells are empty, or with `wide` hold the last value seen (forward fill).
// Host-only.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

#include "firmware/common/status.hpp"
#include "hal/log/candump_reader.hpp"
#include "hal/log/candump_writer.hpp"

namespace busrange::logtool {

struct ToCsvOptions {
  bool wide = false;
  std::function<void(std::uint64_t frames)> progress;  // called every kProgressFrames frames
};

inline constexpr std::uint64_t kProgressFrames = 1'000'000;

struct ToCsvResult {
  std::uint64_t rows = 0;
  std::uint64_t unknown_id = 0;    // frames skipped: id not in the DBC
  std::uint64_t wrong_length = 0;  // frames skipped: DBC id, other length
  std::uint64_t other = 0;         // frames skipped: error and remote frames
};

// Reads the open reader to its end and writes the CSV to `out`.
// Returns: kOk; kIoError (reading or writing failed; `error` says which).
Status write_csv(hal::CandumpReader& reader, std::FILE* out, const ToCsvOptions& options, ToCsvResult& result,
                 std::string& error);

// Reads the CSV at `csv_path` ("-": standard input) and writes one frame per row.
// Returns: kOk; kParseError (`error` is "file:line: why"); kNotFound/kIoError (`error`).
Status csv_to_log(const std::string& csv_path, hal::CandumpWriter& writer, std::uint64_t& frames,
                  std::string& error);

}  // namespace busrange::logtool
