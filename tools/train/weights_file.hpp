// The weights file: an ExportedNetwork (exported_network.hpp) that a host program loads
// at run time. Binary, little-endian, every value at a fixed place given the sizes
// (docs/nn.md has the table):
//
//   offset  size  field
//   0       8     magic "BRNNWTS\n"
//   8       4     u32 format version (1)
//   12      4     u32 payload length P (bytes from offset 16 to the CRC)
//   16      P     payload:
//                   u32 S, the number of layer sizes (2..16); S x u32 sizes (1..32768)
//                   u64 seed, u64 training set hash, u64 training samples, f64 test RMSE
//                   f64 leaky slope
//                   f64 x in: input offset, input scale; f64 x out: output scale, offset
//                   per dense layer: f64 weights (out x in, row-major), f64 biases (out)
//                   int8:  f32 x in input_inv_scale, f32 x out output_scale, per layer i8
//                          weights (out x in) and i32 biases (out), per hidden unit
//                          u16 m+, u8 k+, u16 m-, u8 k- (6 bytes)
//                   int16: the same with i16 weights and i64 biases
//   16 + P  4     u32 CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF) of
//                 bytes 0 .. 15 + P
//
// A reader checks, in this order, and names the first failure: the length (at least
// the 16-byte header and the CRC), the magic, the version, the payload length against
// the file's length, the CRC, the sizes, the payload length against the sizes, and the
// values (finite doubles and floats, the quantisation rule's ranges).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/common/crc32.hpp"
#include "firmware/common/status.hpp"
#include "tools/train/exported_network.hpp"

namespace busrange::train {

inline constexpr char kWeightsFileMagic[9] = "BRNNWTS\n";
inline constexpr std::uint32_t kWeightsFileVersion = 1;

using busrange::crc32;  // the file's check (firmware/common/crc32.hpp)

std::vector<std::uint8_t> encode_weights(const ExportedNetwork& net);

// Parses bytes in memory; `source_name` stands in for the path in messages. Returns:
// kOk; kParseError with `error` "source: what" (see the file comment). `out` is left
// unchanged on failure.
Status decode_weights(const std::uint8_t* data, std::size_t size, const std::string& source_name,
                      ExportedNetwork& out, std::string& error);

// Returns: kOk; kIoError ("path: cannot write: reason").
Status write_weights_file(const ExportedNetwork& net, const std::string& path, std::string& error);

// Returns: kOk; kNotFound or kIoError (the file cannot be read); kParseError (its
// content). `error` is "path: what".
Status read_weights_file(const std::string& path, ExportedNetwork& out, std::string& error);

}  // namespace busrange::train
