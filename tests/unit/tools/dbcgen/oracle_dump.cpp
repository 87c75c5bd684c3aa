// Writes random payloads of every message of every test database and their decode by the
// generated code, for oracle_canmatrix.py to check against canmatrix. Deterministic seed.
// Line format: "F <id hex> <extended 0/1> <payload hex>" then per signal
// "S <name> <present 0/1> <raw bits hex> <phys %.17g>".
#include <cstdio>
#include <random>
#include <string>

#include "dbc/busrange_dbc_bus_reflect.hpp"
#include "dbc/dbcfx_features_reflect.hpp"
#include "dbc/dbcfx_gm_hv_reflect.hpp"
#include "dbc/dbcfx_gm_pt_reflect.hpp"
#include "dbc/dbcfx_model3_reflect.hpp"
#include "dbc/dbcfx_tesla_m3p_reflect.hpp"
#include "dbc/dbcfx_tesla_reflect.hpp"
#include "tests/unit/tools/dbcgen/round_trip.hpp"

namespace {

constexpr int kRandomBytesFrames = 20;  // any bit pattern, reserved values included
constexpr int kValidRawFrames = 20;     // packed from valid raws: multiplexers in range

template <template <typename> class Reflect, typename ForEach>
bool dump(const std::string& path, ForEach for_each, std::uint64_t seed) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    std::perror(path.c_str());
    return false;
  }
  std::mt19937_64 rng(seed);
  for_each([&](auto tag) {
    using M = typename decltype(tag)::type;
    using R = Reflect<M>;
    for (int n = 0; n < kRandomBytesFrames + kValidRawFrames; ++n) {
      std::uint8_t data[M::kLength > 0 ? M::kLength : 1] = {};
      if (n < kRandomBytesFrames) {
        for (std::size_t i = 0; i < M::kLength; ++i) data[i] = static_cast<std::uint8_t>(rng());
      } else {
        typename M::Raw raw{};
        for (std::size_t i = 0; i < R::kSignals.size(); ++i) {
          R::set_raw(raw, i, dbctest::random_raw(R::kSignals[i], rng));
        }
        // The buffer is the message's length: pack cannot fail.
        static_cast<void>(pack(raw, busrange::Span<std::uint8_t>(data, M::kLength)));
      }
      typename M::Raw raw{};
      static_cast<void>(unpack(busrange::Span<const std::uint8_t>(data, M::kLength), raw));  // same
      M msg{};
      from_raw(raw, msg);
      std::fprintf(f, "F %X %d ", static_cast<unsigned>(M::kId), M::kExtended ? 1 : 0);
      for (std::size_t i = 0; i < M::kLength; ++i) std::fprintf(f, "%02X", data[i]);
      std::fprintf(f, "\n");
      for (std::size_t i = 0; i < R::kSignals.size(); ++i) {
        std::fprintf(f, "S %s %d %llX %.17g\n", R::kSignals[i].name, R::is_present(raw, i) ? 1 : 0,
                     static_cast<unsigned long long>(R::get_raw(raw, i)), R::get_phys(msg, i));
      }
    }
  });
  return std::fclose(f) == 0;
}

template <typename M>
using BusR = busrange::dbc::bus::reflect::Message<M>;
#define ALIAS(ns) \
  template <typename M> \
  using ns##R = fx::ns::reflect::Message<M>
ALIAS(features);
ALIAS(gm_hv);
ALIAS(gm_pt);
ALIAS(tesla);
ALIAS(tesla_m3p);
ALIAS(model3);
#undef ALIAS

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  bool ok = true;
  ok &= dump<BusR>(dir + "/busrange.txt", [](auto f) { busrange::dbc::bus::for_each_message(f); }, 1);
  ok &= dump<featuresR>(dir + "/features.txt", [](auto f) { fx::features::for_each_message(f); }, 2);
  ok &= dump<gm_hvR>(dir + "/gm_global_a_high_voltage_management.txt",
                     [](auto f) { fx::gm_hv::for_each_message(f); }, 3);
  ok &= dump<gm_ptR>(dir + "/gm_global_a_powertrain.txt",
                     [](auto f) { fx::gm_pt::for_each_message(f); }, 4);
  ok &= dump<teslaR>(dir + "/tesla_can.txt", [](auto f) { fx::tesla::for_each_message(f); }, 5);
  ok &= dump<tesla_m3pR>(dir + "/tesla_model3_party.txt",
                         [](auto f) { fx::tesla_m3p::for_each_message(f); }, 6);
  ok &= dump<model3R>(dir + "/Model3CAN.txt", [](auto f) { fx::model3::for_each_message(f); }, 7);
  return ok ? 0 : 1;
}
