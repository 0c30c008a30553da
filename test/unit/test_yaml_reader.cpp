// The core YAML reader: one wording "SOURCE: KEY: expected WHAT, got VALUE (line N)", lines of the
// offending node (or of the map missing a key), duplicate keys, the "every key read" check of finish(),
// key prefixes of child maps and list elements, and no line for maps built in memory (ROS parameters).
#include "view_graph_nav/core/yaml_params.h"

#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

// The message of the ConfigError `f` throws; a test failure (and "") when it throws none.
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    return message;
  }
  ADD_FAILURE() << "no ConfigError";
  return "";
}

const char* kText =
    "name: demo\n"                                        // line 1
    "rate_hz: 10\n"                                       // line 2
    "wall:\n"                                             // line 3
    "  height_m: 0.3\n"                                   // line 4
    "  colour: 0.5\n"                                     // line 5
    "points: [[1, 2], [3, four]]\n"                       // line 6
    "items:\n"                                            // line 7
    "  - {id: 1, size_m: 0.1}\n"                          // line 8
    "  - {id: 2, size_m: -0.2, extra: true}\n"            // line 9
    "quoted: \"1.5\"\n";                                  // line 10

YamlReader reader(const char* text = kText) { return YamlReader(YAML::Load(text), "f.yaml"); }

TEST(YamlReader, ReadsTypedValues) {
  const YamlReader r = reader();
  EXPECT_EQ(r.requiredString("name"), "demo");
  EXPECT_DOUBLE_EQ(r.positiveDouble("rate_hz", 1.0), 10.0);
  EXPECT_EQ(r.positiveInt("rate_hz", 1), 10);
  EXPECT_DOUBLE_EQ(r.optionalDouble("absent", 2.5), 2.5);
  EXPECT_FALSE(r.has("absent"));
  EXPECT_DOUBLE_EQ(r.child("wall").number("height_m", YamlRange::kPositive), 0.3);
  const YamlList points = r.list("points", "a list of points");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points.list(0, "a point", 2, 2).number(1, YamlRange::kFinite), 2.0);
  EXPECT_EQ(r.list("items", "a list").map(1).integer("id", 0, 10), 2);
}

TEST(YamlReader, TypeErrorsNameTheKeyAndTheLineOfTheValue) {
  const YamlReader r = reader();
  EXPECT_EQ(errorOf([&] { r.number("name", YamlRange::kFinite); }),
            "f.yaml: name: expected a finite number, got 'demo' (line 1)");
  EXPECT_EQ(errorOf([&] { r.number("quoted", YamlRange::kFinite); }),
            "f.yaml: quoted: expected a finite number, got the string \"1.5\" (line 10)");
  EXPECT_EQ(errorOf([&] { r.optionalInt("name", 0); }), "f.yaml: name: expected an integer, got 'demo' (line 1)");
  EXPECT_EQ(errorOf([&] { r.integer("rate_hz", 0, 5); }),
            "f.yaml: rate_hz: expected an integer in [0, 5], got '10' (line 2)");
  EXPECT_EQ(errorOf([&] { r.optionalBool("rate_hz", false); }),
            "f.yaml: rate_hz: expected true or false, got '10' (line 2)");
  EXPECT_EQ(errorOf([&] { r.requiredString("points"); }),
            "f.yaml: points: expected a string, got a list of 2 items (line 6)");
  EXPECT_EQ(errorOf([&] { r.doubleList("points", 3); }),
            "f.yaml: points: expected a list of 3 numbers, got a list of 2 items (line 6)");
  EXPECT_EQ(errorOf([&] { r.unitDouble("rate_hz", 0.5); }),
            "f.yaml: rate_hz: expected a number in [0, 1], got '10' (line 2)");
  EXPECT_EQ(errorOf([&] { r.child("name"); }), "f.yaml: name: expected a map, got 'demo' (line 1)");
}

TEST(YamlReader, ChildAndElementKeysCarryTheirPrefix) {
  const YamlReader r = reader();
  const YamlReader wall = r.child("wall");
  EXPECT_EQ(errorOf([&] { wall.fail("colour", "at most 0.4", "0.5"); }),
            "f.yaml: wall.colour: expected at most 0.4, got 0.5 (line 5)");
  const YamlList points = r.list("points", "a list of points");
  EXPECT_EQ(errorOf([&] { points.list(1, "a point", 2, 2).numbers(YamlRange::kFinite); }),
            "f.yaml: points[1][1]: expected a finite number, got 'four' (line 6)");
  EXPECT_EQ(errorOf([&] { points.map(0); }), "f.yaml: points[0]: expected a map, got a list of 2 items (line 6)");
  const YamlReader second = r.list("items", "a list").map(1);
  EXPECT_EQ(errorOf([&] { second.positiveDouble("size_m", 1.0); }),
            "f.yaml: items[1].size_m: expected a positive number, got '-0.2' (line 9)");
  EXPECT_EQ(errorOf([&] { second.fail("", "a smaller item", "this one"); }),
            "f.yaml: items[1]: expected a smaller item, got this one (line 9)");
}

TEST(YamlReader, AMissingKeyTakesTheLineOfItsMapAndNamesAnUnreadKeyCloseToIt) {
  const YamlReader wall = reader().child("wall");
  wall.number("height_m", YamlRange::kPositive);
  EXPECT_EQ(errorOf([&] { wall.number("width_m", YamlRange::kPositive); }),
            "f.yaml: wall.width_m: expected a positive number, got nothing (missing key) (line 4)");
  EXPECT_EQ(errorOf([&] { wall.number("color", YamlRange::kUnit); }),
            "f.yaml: wall.color: expected a number in [0, 1], got nothing (missing key; misspelt as 'colour' "
            "(line 5)?) (line 4)");
  wall.markRead("colour");  // a key that was read is no misspelling
  EXPECT_EQ(errorOf([&] { wall.requiredString("color"); }),
            "f.yaml: wall.color: expected a string, got nothing (missing key) (line 4)");
}

TEST(YamlReader, FinishRefusesTheFirstKeyNeverRead) {
  const YamlReader r = reader();
  r.requiredString("name");
  EXPECT_EQ(errorOf([&] { r.finish(); }),
            "f.yaml: rate_hz: expected a known key (name), got an unknown key (line 2)");
  // Asking for a key makes it known, present or not.
  r.has("rate_hz");
  r.has("absent");
  EXPECT_EQ(errorOf([&] { r.finish(); }),
            "f.yaml: wall: expected a known key (absent, name, rate_hz), got an unknown key (line 3)");
}

TEST(YamlReader, FinishReachesChildMapsAndListElementsThroughTheSharedRecord) {
  const YamlReader r = reader();
  for (const char* key : {"name", "rate_hz", "points", "items", "quoted"}) r.markRead(key);
  const YamlReader wall = r.child("wall");
  wall.number("height_m", YamlRange::kPositive);
  // The root's finish() sees what the child reader read and refuses what it did not.
  EXPECT_EQ(errorOf([&] { r.finish(); }),
            "f.yaml: wall.colour: expected a known key (height_m), got an unknown key (line 5)");
  wall.markRead("colour");
  const YamlList items = r.list("items", "a list");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const YamlReader item = items.map(i);
    item.integer("id");
    item.number("size_m", YamlRange::kFinite);
  }
  EXPECT_EQ(errorOf([&] { r.finish(); }),
            "f.yaml: items[1].extra: expected a known key (id, size_m), got an unknown key (line 9)");
  // A copy of an element reader shares its record; a map opened again is the same record.
  const YamlReader again = items.map(1);
  again.markRead("extra");
  EXPECT_NO_THROW(r.finish());
}

TEST(YamlReader, MarkAllReadAcceptsTheRestOfAMap) {
  const YamlReader r = reader("motion_model: {alpha1: 0.1, robot_file: r.yaml}\n");
  const YamlReader section = r.child("motion_model");
  section.nonNegativeDouble("alpha1", 0.0);
  EXPECT_NE(errorOf([&] { r.finish(); }).find("motion_model.robot_file: expected a known key (alpha1)"),
            std::string::npos);
  section.markAllRead();
  EXPECT_NO_THROW(r.finish());
}

TEST(YamlReader, RefusesDuplicateAndNonTextKeysWhenAMapIsOpened) {
  EXPECT_EQ(errorOf([] { reader("a: 1\nb: 2\na: 3\n"); }),
            "f.yaml: a: expected each key once, got a duplicate key (line 3)");
  EXPECT_EQ(errorOf([] { reader("outer:\n  x: 1\n  x: 2\n").child("outer"); }),
            "f.yaml: outer.x: expected each key once, got a duplicate key (line 3)");
  EXPECT_EQ(errorOf([] { reader("[1, 2]: x\n"); }),
            "f.yaml: (top level): expected text keys, got a list of 2 items (line 1)");
  EXPECT_EQ(errorOf([] { reader("- 1\n"); }), "f.yaml: (top level): expected a map, got a list of 1 item (line 1)");
}

TEST(YamlReader, MapsBuiltInMemoryGiveNoLine) {
  // As ros/param_loader converts a node's private parameters.
  YAML::Node params(YAML::NodeType::Map);
  params["rate_hz"] = YAML::Node(std::string("fast"));
  params["gain"] = YAML::Node(-1.0);
  params["typo_key"] = YAML::Node(1);
  const YamlReader r(params, "parameters of /sim");
  EXPECT_EQ(errorOf([&] { r.positiveDouble("rate_hz", 1.0); }),
            "parameters of /sim: rate_hz: expected a positive number, got 'fast'");
  EXPECT_EQ(errorOf([&] { r.requiredString("robot_file"); }),
            "parameters of /sim: robot_file: expected a string, got nothing (missing key)");
  EXPECT_EQ(errorOf([&] { r.number("gian", YamlRange::kFinite); }),
            "parameters of /sim: gian: expected a finite number, got nothing (missing key; misspelt as 'gain'?)");
  r.markRead("gain");
  EXPECT_EQ(errorOf([&] { r.finish(); }),
            "parameters of /sim: typo_key: expected a known key (gain, gian, rate_hz, robot_file), got an unknown key");
  // A string parameter holding a number is a number (it has no quotes to tell otherwise).
  params["rate_hz"] = YAML::Node(std::string("5"));
  EXPECT_DOUBLE_EQ(YamlReader(params, "p").positiveDouble("rate_hz", 1.0), 5.0);
}

TEST(YamlFiles, SyntaxErrorsAndUnreadableFilesInTheSameWording) {
  const std::string message = errorOf([] { parseYaml("a: 1\nb: [1, 2\n", "s.yaml"); });
  EXPECT_EQ(message.rfind("s.yaml: (document): expected valid YAML, got a syntax error at column ", 0), 0u) << message;
  EXPECT_NE(message.find(" (line 3)"), std::string::npos) << message;
  EXPECT_EQ(errorOf([] { loadYamlFile("/nonexistent/x.yaml"); })
                .rfind("/nonexistent/x.yaml: (file): expected a readable file, got cannot open for reading", 0),
            0u);
}

}  // namespace
}  // namespace vgn
