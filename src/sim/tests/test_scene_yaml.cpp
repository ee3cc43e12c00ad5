// The scene loader's own YAML reader (scene_yaml.hpp): the kinds of its
// scalars, its errors with their line numbers, and, in builds with OpenCV,
// the same tree as FileStorage for every shipped scene and a corpus of the
// syntax scene files use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "runtime/errors.hpp"
#include "sim/scene_tree.hpp"
#include "sim/scene_yaml.hpp"

using namespace arfluid::sim;
using Kind = SceneNode::Kind;

namespace {

std::string line_error(const std::string& text) {
  try {
    parse_scene_yaml(text);
  } catch (const YamlError& e) {
    return e.what();
  }
  return "(accepted)";
}

// Scene-file syntax beyond the shipped scenes: nesting both ways, flow
// collections over several lines, comments, quotes, the forms of numbers.
const std::vector<std::string> kCorpus = {
    "%YAML:1.0\n---\na: 1\n",
    "a: 1\nb: 2.5\nc: sphere\n",
    "%YAML:1.0\n---\n# a comment\n\nrate: 120  # trailing\nname: \"a # not a comment\"\n",
    "fluid:\n  stiffness: 1500\n  springs: true\n  inner:\n    deep: [1, 2, 3]\nafter: 1\n",
    "solids:\n  - type: sphere\n    radius: 0.02\n    path:\n      - { t: 0, position: [1, 2, 3] }\n      - { t: 1.5, position: [4, 5, 6] }\n"
    "  - { type: box, half_extents: [0.1, 0.1, 0.1] }\nnext: 2\n",
    "container: { min: [0, 0, 0],\n  max: [1, 1, 1] }\nblocks:\n  - { min: [0, 0, 0],\n      max: [0.5, 0.5, 0.5] }\n",
    "v: [ 1, -2, 3.5,\n  4e-3 ]\n",
    "numbers: [1, -3, 1., .5, -.5, 1e-6, 1.0E+3, 2.5e10, 0, 007]\n",
    "specials: [.nan, .inf, -.inf]\n",
    "quoted: { a: \"x y\", b: 'tool', c: \"12\" }\n",
    "empty: []\nalso: {}\n",
    "nested: [[1, 2], [3, [4, 5]], { k: [6] }]\n",
    "a:\n  - 1\n  - 2.5\n  - [3, 4]\n  - { x: 1 }\n",
    "a:   spaced   \nb: two words\n",
    "key_twice: 1\nkey_twice: 2\n",
    "m: { k: 1, k: 2 }\n",
    "windows: 1\r\nline: 2\r\n",
};

}  // namespace

TEST(SceneYaml, ScalarsAreIntegersRealsOrStrings) {
  const SceneNode n = parse_scene_yaml("i: 12\nneg: -3\nr: 0.01\ndot: 1.\nlead: .5\nexp: 1e-6\nnan: .nan\ninf: -.inf\n"
                                       "s: sphere\nb: true\nq: \"12\"\n");
  ASSERT_TRUE(n.is_map());
  EXPECT_EQ(n["i"].kind, Kind::integer);
  EXPECT_EQ(n["i"].number, 12);
  EXPECT_EQ(n["neg"].kind, Kind::integer);
  EXPECT_EQ(n["neg"].number, -3);
  for (const char* k : {"r", "dot", "lead", "exp", "nan", "inf"}) EXPECT_EQ(n[k].kind, Kind::real) << k;
  EXPECT_DOUBLE_EQ(n["r"].number, 0.01);
  EXPECT_DOUBLE_EQ(n["dot"].number, 1.0);
  EXPECT_DOUBLE_EQ(n["exp"].number, 1e-6);
  EXPECT_TRUE(std::isnan(n["nan"].number));
  EXPECT_EQ(n["inf"].number, -INFINITY);
  EXPECT_EQ(n["s"].kind, Kind::string);
  EXPECT_EQ(n["s"].text, "sphere");
  EXPECT_EQ(n["b"].text, "true");
  EXPECT_EQ(n["q"].kind, Kind::string);
  EXPECT_EQ(n["q"].text, "12");
  EXPECT_TRUE(n["absent"].empty());
}

TEST(SceneYaml, NestsBlocksAndFlows) {
  const SceneNode n = parse_scene_yaml(kCorpus[4]);
  const SceneNode& solids = n["solids"];
  ASSERT_TRUE(solids.is_seq());
  ASSERT_EQ(solids.size(), 2u);
  EXPECT_EQ(solids[0]["type"].text, "sphere");
  EXPECT_DOUBLE_EQ(solids[0]["radius"].number, 0.02);
  ASSERT_EQ(solids[0]["path"].size(), 2u);
  EXPECT_DOUBLE_EQ(solids[0]["path"][1]["position"][2].number, 6);
  EXPECT_EQ(solids[1]["type"].text, "box");
  EXPECT_EQ(n["next"].number, 2);
  const SceneNode flow = parse_scene_yaml(kCorpus[5]);
  EXPECT_DOUBLE_EQ(flow["container"]["max"][1].number, 1);
  EXPECT_DOUBLE_EQ(flow["blocks"][0]["max"][0].number, 0.5);
}

TEST(SceneYaml, NamesTheLineOfEachFault) {
  EXPECT_EQ(line_error("a: 1\nb: {x: 1\nc: 2\n"), "line 3: expected ',' or '}' in the { } opened on line 2, found 'c'");
  EXPECT_EQ(line_error("a: 1\nb: {x: 1,\n  y: 2\n"), "line 2: a '{' that is never closed");
  EXPECT_EQ(line_error("a: 1\n\nb: [1, 2\n"), "line 3: a '[' that is never closed");
  EXPECT_EQ(line_error("a: 1\n  b: 2\n"), "line 2: unexpected indentation");
  EXPECT_EQ(line_error("a: 1\njust words\n"), "line 2: expected 'key: value'");
  EXPECT_EQ(line_error("a:\n\tb: 1\n"), "line 2: a tab in the indentation (indent with spaces)");
  EXPECT_EQ(line_error("a: {x 1}\n"), "line 1: expected ':' after the key 'x 1'");
  EXPECT_EQ(line_error("a: [1 2] 3\n"), "line 1: unexpected '3' after the value");
  EXPECT_EQ(line_error("a: \"open\n"), "line 1: a \" that is never closed");
  EXPECT_EQ(line_error("a: 1\nb: x\x01y\n"), "line 2: control character 1: not a text file");
  EXPECT_EQ(line_error("a: 1\n---\nb: 2\n"), "line 2: a second document (---): a scene file holds one");
  EXPECT_EQ(line_error("a:\n  - 1\n  b: 2\n"), "line 3: unexpected indentation");
  EXPECT_EQ(line_error("a:\n  b: 1\n  - 2\n"), "line 3: a sequence item '-' among the keys of a map");
}

TEST(SceneYaml, EmptyDocumentIsNoNode) {
  EXPECT_TRUE(parse_scene_yaml("").empty());
  EXPECT_TRUE(parse_scene_yaml("%YAML:1.0\n---\n# nothing here\n").empty());
}

#if ARFLUID_SCENE_BY_OPENCV
namespace {

std::string write_text(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "arfluid_scene_yaml_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

// FileStorage is the format's reference: on every shipped scene and the
// corpus, the own reader gives exactly its tree.
TEST(SceneYaml, SameTreeAsFileStorage) {
  const char* root = std::getenv("ARFLUID_SOURCE_DIR");
  ASSERT_NE(root, nullptr) << "ARFLUID_SOURCE_DIR is not set";
  std::vector<std::string> texts = kCorpus;
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(root) / "calib" / "scenes")) {
    texts.push_back(read_text(entry.path()));
    ++scenes;
  }
  EXPECT_GE(scenes, 7);
  for (size_t k = 0; k < texts.size(); ++k) {
    // FileStorage knows YAML by the directive; the corpus without one gets it.
    const std::string text = texts[k].starts_with("%YAML") ? texts[k] : "%YAML:1.0\n---\n" + texts[k];
    const std::string path = write_text("case" + std::to_string(k) + ".yaml", text);
    const SceneNode reference = read_scene_tree(path);
    const SceneNode own = parse_scene_yaml(text);
    EXPECT_EQ(own, reference) << "case " << k << ":\n" << text << "\nown:\n" << describe(own) << "FileStorage:\n" << describe(reference);
  }
}

// What FileStorage refuses, the own reader refuses too.
TEST(SceneYaml, RefusesWhatFileStorageRefuses) {
  const std::vector<std::string> bad = {"a: 1\nb: {x: 1\nc: 2\n", "a: 1\n  b: 2\n", "a: 1\njust words\n", "a: [1, 2\n"};
  for (size_t k = 0; k < bad.size(); ++k) {
    const std::string text = "%YAML:1.0\n---\n" + bad[k];
    const std::string path = write_text("bad" + std::to_string(k) + ".yaml", text);
    EXPECT_THROW(read_scene_tree(path), arfluid::InputError) << bad[k];
    EXPECT_THROW(parse_scene_yaml(text), YamlError) << bad[k];
  }
}
#endif
