// Raw-level round trips for every signal of the bus DBC and of every fixture DBC.
#include "tests/unit/tools/dbcgen/round_trip.hpp"

#include "dbc/busrange_dbc_bus_reflect.hpp"
#include "dbc/dbcfx_features_reflect.hpp"
#include "dbc/dbcfx_gm_hv_reflect.hpp"
#include "dbc/dbcfx_gm_pt_reflect.hpp"
#include "dbc/dbcfx_model3_reflect.hpp"
#include "dbc/dbcfx_tesla_m3p_reflect.hpp"
#include "dbc/dbcfx_tesla_reflect.hpp"

namespace {

struct BusReflect {
  template <typename M>
  using Message = busrange::dbc::bus::reflect::Message<M>;
};
#define REFLECT(ns)                         \
  struct ns##Reflect {                      \
    template <typename M>                   \
    using Message = fx::ns::reflect::Message<M>; \
  }
REFLECT(features);
REFLECT(gm_hv);
REFLECT(gm_pt);
REFLECT(tesla);
REFLECT(tesla_m3p);
REFLECT(model3);
#undef REFLECT

template <typename F>
void expect_round_trips(F for_each, std::size_t expected_signals) {
  const auto count = dbctest::round_trip_all<typename F::Reflect>(for_each.fn, 20240601u, 50);
  EXPECT_EQ(count.signals, expected_signals);
  EXPECT_GT(count.checked, 0u);
  std::printf("signals %zu, values checked %zu, overlapping (skipped) %zu\n", count.signals,
              count.checked, count.overlapping);
}

template <typename R, typename Fn>
struct Db {
  using Reflect = R;
  Fn fn;
};
template <typename R, typename Fn>
Db<R, Fn> db(Fn fn) {
  return Db<R, Fn>{fn};
}

// Signal counts: grep -c '^ SG_' of each file (Model3CAN.dbc: 3172 less 6 beyond its DLC).
TEST(DbcRoundTrip, Bus) {
  expect_round_trips(db<BusReflect>([](auto f) { busrange::dbc::bus::for_each_message(f); }), 74);
}
TEST(DbcRoundTrip, Features) {
  expect_round_trips(db<featuresReflect>([](auto f) { fx::features::for_each_message(f); }), 19);
}
TEST(DbcRoundTrip, GmHighVoltage) {
  expect_round_trips(db<gm_hvReflect>([](auto f) { fx::gm_hv::for_each_message(f); }), 125);
}
TEST(DbcRoundTrip, GmPowertrain) {
  expect_round_trips(db<gm_ptReflect>([](auto f) { fx::gm_pt::for_each_message(f); }), 122);
}
TEST(DbcRoundTrip, Tesla) {
  expect_round_trips(db<teslaReflect>([](auto f) { fx::tesla::for_each_message(f); }), 572);
}
TEST(DbcRoundTrip, TeslaModel3Party) {
  expect_round_trips(db<tesla_m3pReflect>([](auto f) { fx::tesla_m3p::for_each_message(f); }),
                     240);
}
TEST(DbcRoundTrip, Model3) {
  expect_round_trips(db<model3Reflect>([](auto f) { fx::model3::for_each_message(f); }), 3166);
}

}  // namespace
