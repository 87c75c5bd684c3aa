// Route table files (sim/config/route_table_toml.hpp): a good file, the bundled ones, and each
// bad input with its file:line message and status.
#include "sim/config/route_table_toml.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace busrange::sim {
namespace {

namespace fs = std::filesystem;

class RouteTableToml : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("busrange_route_table_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    write("a.csv", "distance_m,speed_m_s,grade\n0,8,0\n1000,8,0.01\n2000,6,0\n");
    write("b.csv", "# a comment\n0,5,0\n500,5,0\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  Status parse(const std::string& text, RouteTableFile& f, std::string& error) {
    return parse_route_table_toml(text, "t.toml", dir_.string(), f, error);
  }
  // The status and the message of a bad text.
  std::string bad(const std::string& text, Status want = Status::kParseError) {
    RouteTableFile f;
    f.ids = {99};
    std::string error;
    EXPECT_EQ(parse(text, f, error), want) << text;
    EXPECT_EQ(f.ids.size(), 1u) << "left unchanged";
    return error;
  }
  fs::path dir_;
};

constexpr const char* kRoutes = "[[route]]\nid = 1\nprofile = \"a.csv\"\n[[route]]\nid = 7\nprofile = \"b.csv\"\n";

TEST_F(RouteTableToml, RoutesAndTheirBlock) {
  RouteTableFile f;
  std::string error;
  ASSERT_EQ(parse(std::string("block = [1, 7, 7, 1]\n") + kRoutes, f, error), Status::kOk) << error;
  ASSERT_EQ(f.ids.size(), 2u);
  EXPECT_EQ(f.ids[0], 1);
  EXPECT_EQ(f.ids[1], 7);
  EXPECT_EQ(f.profiles[0].size, 3u);
  EXPECT_DOUBLE_EQ(f.profiles[0].points[1].grade, 0.01);
  EXPECT_EQ(f.profiles[1].size, 2u);
  EXPECT_EQ(f.block, (std::vector<std::uint16_t>{1, 7, 7, 1}));
  // The app's views, in the scalar, from each profile's first point, in block order.
  const RouteTable<float> t(f);
  const app::RouteTableRef<float>& r = *t.ref();
  ASSERT_EQ(r.route_count, 2u);
  ASSERT_EQ(r.block_size, 4u);
  EXPECT_EQ(r.block[1].points, r.routes[1].points);
  EXPECT_EQ(r.block[3].points, r.routes[0].points);
  EXPECT_FLOAT_EQ(r.routes[0].length_m(), 2000.0f);
  EXPECT_FLOAT_EQ(r.routes[1].length_m(), 500.0f);
  // No block: routes by RouteId alone.
  ASSERT_EQ(parse(kRoutes, f, error), Status::kOk) << error;
  EXPECT_TRUE(f.block.empty());
}

TEST_F(RouteTableToml, TheBundledFiles) {
  for (const char* name : {"block_occ_cbd.toml", "plan_occ.toml"}) {
    RouteTableFile f;
    std::string error;
    EXPECT_EQ(load_route_table_file(std::string(BUSRANGE_DATA_DIR) + "/routes/" + name, f, error), Status::kOk) << error;
    EXPECT_EQ(f.ids.size(), 2u) << name;
  }
}

TEST_F(RouteTableToml, BadInputsNameTheFileAndLine) {
  EXPECT_EQ(bad("block = [1]\n"), "t.toml: no [[route]]");
  EXPECT_EQ(bad("route = 3\n"), "t.toml:1:9: route must be an array of tables ([[route]]), got an integer");
  EXPECT_EQ(bad(std::string(kRoutes) + "[[route]]\nid = 1\nprofile = \"b.csv\"\n"), "t.toml:8:6: route id 1 given twice");
  EXPECT_EQ(bad("[[route]]\nid = 0\nprofile = \"a.csv\"\n"), "t.toml:2:6: route id 0: must be 1..64255 (0 is no route)");
  EXPECT_EQ(bad("[[route]]\nid = 64256\nprofile = \"a.csv\"\n"),
            "t.toml:2:6: route id 64256: must be 1..64255 (0 is no route)");
  EXPECT_EQ(bad("[[route]]\nid = 1.5\nprofile = \"a.csv\"\n"), "t.toml:2:6: route id must be an integer, got a float");
  EXPECT_EQ(bad("[[route]]\nid = 1\n"), "t.toml:1:1: a [[route]] needs id and profile");
  EXPECT_EQ(bad("[[route]]\nid = 1\nprofile = 3\n"), "t.toml:3:11: profile must be a file name (a string), got an integer");
  EXPECT_EQ(bad("[[route]]\nid = 1\nprofile = \"a.csv\"\nlaps = 2\n"),
            "t.toml:4:1: unknown key \"laps\" in [[route]] (keys: id, profile)");
  EXPECT_EQ(bad(std::string("blocks = [1]\n") + kRoutes), "t.toml:1:1: unknown key \"blocks\" (keys: block, [[route]])");
  EXPECT_EQ(bad(std::string("block = [1, 2]\n") + kRoutes), "t.toml:1:13: block RouteId 2 is not a [[route]] of the file");
  EXPECT_EQ(bad(std::string("block = 1\n") + kRoutes), "t.toml:1:9: block must be an array of RouteIds, got an integer");
  EXPECT_EQ(bad(std::string("block = [1, \"7\"]\n") + kRoutes), "t.toml:1:13: block RouteId must be an integer, got a string");
  std::string many = "block = [";
  for (std::size_t i = 0; i < estimator::kBlockCapacity + 2; ++i) many += "1, ";
  EXPECT_EQ(bad(many + "]\n" + kRoutes), "t.toml:1:9: " + std::to_string(estimator::kBlockCapacity + 2) +
                                             " trips in the block, at most " +
                                             std::to_string(estimator::kBlockCapacity + 1));
  EXPECT_EQ(bad("[[route\n"), "t.toml:1:8: Error while parsing table header: expected ']', saw '\\n'");
  // The profiles: missing (kNotFound), a bad line (the CSV's own line), one point only.
  const std::string missing = bad("[[route]]\nid = 1\nprofile = \"nope.csv\"\n", Status::kNotFound);
  EXPECT_EQ(missing.rfind("t.toml:3:11: route 1: " + (dir_ / "nope.csv").string() + ": cannot open", 0), 0u) << missing;
  write("c.csv", "0,8,0\n100,8,0\n100,9,0\n");
  EXPECT_EQ(bad("[[route]]\nid = 3\nprofile = \"c.csv\"\n"),
            "t.toml:3:11: route 3: " + (dir_ / "c.csv").string() +
                ":3: invalid argument (distance must increase, speed >= 0; at most 128 points)");
  write("d.csv", "0,8,0\nten,8,0\n");
  EXPECT_EQ(bad("[[route]]\nid = 3\nprofile = \"d.csv\"\n"),
            "t.toml:3:11: route 3: " + (dir_ / "d.csv").string() + ":2: expected distance_m,speed_m_s,grade");
  write("e.csv", "0,8,0\n");
  EXPECT_EQ(bad("[[route]]\nid = 3\nprofile = \"e.csv\"\n"),
            "t.toml:3:11: route 3: " + (dir_ / "e.csv").string() +
                ": fewer than two points (a route needs a start and an end)");
  // The file itself.
  RouteTableFile f;
  std::string error;
  EXPECT_EQ(load_route_table_file((dir_ / "none.toml").string(), f, error), Status::kNotFound);
  EXPECT_EQ(load_route_table_file(dir_.string(), f, error), Status::kIoError);
}

}  // namespace
}  // namespace busrange::sim
