// The parameter hash: FNV-1a of the canonical serialisation (firmware/vehicle/param_hash.hpp).
#include "firmware/vehicle/param_hash.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace busrange {
namespace {

// Computed independently of this code, from the values in vehicle_params.hpp:
//   python3 -c "import struct as s;d=lambda*v:b''.join(s.pack('<d',x)for x in v);
//   t=lambda a,b:s.pack('<I',len(a))+d(*a)+d(*b);h=2166136261
//   b=d(13086,0,5727,.1,1.225,.65,7.72,.008,9.80665,.4929,.98,.95,.176,.97,1400,160e3,440,.95,8)
//   +t([.85,.9,.95,1],[.776,.8711,.6881,0])+d(.95,841.13,1.5e-3,1.5e-3)+s.pack('<ii',141,168)
//   +t([k/20 for k in range(21)],[2.5,3.1246,3.3139,3.4397,3.4866,3.5304,3.5835,3.6242,
//   3.6632,3.7059,3.7491,3.7932,3.8376,3.8847,3.9393,3.9851,4.0342,4.0717,4.0867,4.1102,
//   4.1867])+d(700,450,2.8,4.2,5000,.1)
//   for c in b:h=(h^c)*16777619%2**32
//   print(hex(h),len(b))"          -> 0x623b3bb2 648
static_assert(param_hash(kXcelsiorCharge40) == 0x623b3bb2u, "the hash is constexpr and matches Python");

TEST(ParamHash, Fnv1aMatchesThePublishedTestVectors) {
  detail::Fnv1a32 empty;
  EXPECT_EQ(empty.value, 0x811c9dc5u);
  detail::Fnv1a32 a;
  a.byte('a');
  EXPECT_EQ(a.value, 0xe40c292cu);  // FNV-1a 32 of "a" (Noll's reference vectors)
}

// Changes field number `target` (in visit order) of the parameters it visits.
struct ChangeOneField {
  std::size_t target;
  std::size_t index = 0;
  void operator()(const char*, const char*, double& v) {
    if (index++ == target) v = std::nextafter(v, 1e9);  // the smallest possible change
  }
  void operator()(const char*, const char*, int& v) {
    if (index++ == target) v += 1;
  }
  template <std::size_t N>
  void operator()(const char*, const char*, numerics::Table1D<double, N>& t, const char*, const char*) {
    if (index++ == target) t.y[t.size - 1] = std::nextafter(t.y[t.size - 1], -1.0);
  }
};

TEST(ParamHash, ChangesWhenAnyFieldChanges) {
  std::set<std::uint32_t> hashes{param_hash(kXcelsiorCharge40)};
  std::size_t fields = 0;
  for (;; ++fields) {
    VehicleParams p = kXcelsiorCharge40;
    ChangeOneField change{fields};
    visit_vehicle_params(p, change);
    if (fields >= change.index) break;  // visited them all
    EXPECT_TRUE(hashes.insert(param_hash(p)).second) << "field " << fields;
  }
  EXPECT_EQ(fields, 33u);
}

TEST(ParamHash, CountsTableSizeButNotUnusedBreakpoints) {
  VehicleParams p = kXcelsiorCharge40;
  p.cell_ocv_vs_soc.x[25] = 7.0;  // beyond size: not a parameter
  EXPECT_EQ(param_hash(p), param_hash(kXcelsiorCharge40));
  p.regen_efficiency_vs_soc.size = 3;
  EXPECT_NE(param_hash(p), param_hash(kXcelsiorCharge40));
}

TEST(ParamHash, SeesTheSignOfZero) {
  VehicleParams p = kXcelsiorCharge40;
  p.payload_kg = -0.0;
  EXPECT_NE(param_hash(p), param_hash(kXcelsiorCharge40));
}

}  // namespace
}  // namespace busrange
