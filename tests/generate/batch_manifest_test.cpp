#include "graspmap/generate/batch_manifest.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using generate::BatchManifestContext;
using generate::BatchManifestError;
using generate::parseBatchManifest;

namespace {

/// The messages of a refused manifest (empty when it was accepted).
std::vector<std::string> errorsOf(const std::string& text, const BatchManifestContext& context = {}) {
  try {
    (void)parseBatchManifest(text, "/data", context);
  } catch (const BatchManifestError& e) {
    return e.errors();
  }
  return {};
}

/// The single message of a manifest refused for one entry.
std::string errorOf(const std::string& text) {
  const std::vector<std::string> errors = errorsOf(text);
  EXPECT_EQ(errors.size(), 1u) << text;
  return errors.empty() ? std::string() : errors.front();
}

}  // namespace

TEST(BatchManifest, EntriesCarryTheirPathsNamesLinesAndOptions) {
  BatchManifestContext context;
  context.source = "objs.txt";
  context.out_dir = "/maps";
  const generate::BatchManifest m = parseBatchManifest(
      "# objects\n"
      "box.obj --sigma 0.03 --orientations 24\n"
      "\n"
      "   /abs/cyl.ply --scale 0.001 --mu 0.7 --fingers thumb,index --name c1   # comment\n"
      "sub/mug.off\n",
      "/data", context);
  ASSERT_EQ(m.entries.size(), 3u);
  const auto& a = m.entries[0];
  EXPECT_EQ(a.index, 0u);
  EXPECT_EQ(a.line, 2);
  EXPECT_EQ(a.where, "objs.txt:2");
  EXPECT_EQ(a.object, "box.obj");
  EXPECT_EQ(a.object_path, "/data/box.obj");
  EXPECT_EQ(a.name, "box");
  EXPECT_EQ(a.map_path, "/maps/box.gmap");
  EXPECT_FALSE(a.scale.has_value());
  EXPECT_EQ(a.overrides.sigma, 0.03);
  EXPECT_EQ(a.overrides.orientations, 24);
  EXPECT_FALSE(a.overrides.mu.has_value());
  EXPECT_TRUE(a.overrides.fingers.empty());
  const auto& b = m.entries[1];
  EXPECT_EQ(b.index, 1u);
  EXPECT_EQ(b.line, 4);
  EXPECT_EQ(b.object_path, "/abs/cyl.ply");  // absolute: as written
  EXPECT_EQ(b.name, "c1");
  EXPECT_EQ(b.map_path, "/maps/c1.gmap");
  EXPECT_EQ(b.scale, 0.001);
  EXPECT_EQ(b.overrides.mu, 0.7);
  EXPECT_EQ(b.overrides.fingers, "thumb,index");
  EXPECT_FALSE(b.overrides.sigma.has_value());
  const auto& c = m.entries[2];
  EXPECT_EQ(c.index, 2u);
  EXPECT_EQ(c.line, 5);
  EXPECT_EQ(c.object_path, "/data/sub/mug.off");
  EXPECT_EQ(c.name, "mug");
  // Overrides applied on top of the defaults give the entry's options.
  generate::GenerateOptions o;
  b.overrides.applyTo(o);
  EXPECT_EQ(o.mu, 0.7);
  EXPECT_EQ(o.fingers, (std::vector<std::string>{"thumb", "index"}));
  EXPECT_EQ(o.sigma, generate::GenerateOptions{}.sigma);
}

TEST(BatchManifest, AnEmptyBaseDirectoryKeepsPathsRelativeAndAnEmptyTextHasNoEntries) {
  const auto m = parseBatchManifest("box.obj\n", "");
  ASSERT_EQ(m.entries.size(), 1u);
  EXPECT_EQ(m.entries[0].object_path, "box.obj");
  EXPECT_EQ(m.entries[0].map_path, "box.gmap");
  EXPECT_EQ(m.entries[0].where, "manifest:1");
  EXPECT_TRUE(parseBatchManifest("", "/d").entries.empty());
  EXPECT_TRUE(parseBatchManifest("# nothing\n\n   \t\n", "/d").entries.empty());
}

TEST(BatchManifest, EachBadOptionIsRefusedNamingTheLine) {
  EXPECT_EQ(errorOf("box.obj --sigma\n"), "manifest:1: option --sigma needs a value");
  EXPECT_EQ(errorOf("box.obj --mu 0.5 --mu 0.6\n"), "manifest:1: option --mu given twice");
  EXPECT_EQ(errorOf("\nbox.obj --colour red\n"),
            "manifest:2: unknown per-object option '--colour' (--scale, --sigma, --orientations, --mu, --fingers, "
            "--name)");
  EXPECT_EQ(errorOf("box.obj --sigma 0.3x\n"), "manifest:1: --sigma = '0.3x' is not a finite number");
  EXPECT_EQ(errorOf("box.obj --mu inf\n"), "manifest:1: --mu = 'inf' is not a finite number");
  EXPECT_EQ(errorOf("box.obj --scale nan\n"), "manifest:1: --scale = 'nan' is not a finite number");
  EXPECT_EQ(errorOf("box.obj --scale -2\n"), "manifest:1: --scale = -2: must be > 0");
  EXPECT_EQ(errorOf("box.obj --orientations 1e20\n"),
            "manifest:1: --orientations = '1e20': must be an integer in [1, 100000]");
  EXPECT_EQ(errorOf("box.obj --orientations 0\n"),
            "manifest:1: --orientations = '0': must be an integer in [1, 100000]");
  EXPECT_EQ(errorOf("box.obj --orientations 2.5\n"),
            "manifest:1: --orientations = '2.5': must be an integer in [1, 100000]");
  // Checked with the defaults under them: the options GenerateOptions::validate refuses.
  EXPECT_EQ(errorOf("box.obj --sigma 1e-9\n"), "manifest:1: generate.sigma = 1e-09: must be in [0.002, 0.5] m");
  EXPECT_EQ(errorOf("box.obj --mu -1\n"), "manifest:1: generate.mu = -1: must be > 0");
  EXPECT_EQ(errorOf("box.obj --fingers thumb\n"),
            "manifest:1: generate.fingers: at least two fingers are needed for a precision grasp");
}

TEST(BatchManifest, TheDefaultsUnderTheEntriesAreTheContexts) {
  BatchManifestContext context;
  context.defaults.fingers = {"thumb"};  // one finger: every entry without --fingers is refused
  const auto errors = errorsOf("a.obj\nb.obj --fingers thumb,index\n", context);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "manifest:1: generate.fingers: at least two fingers are needed for a precision grasp");
}

TEST(BatchManifest, BadMapNamesAreRefused) {
  const std::string quote_rule = "must be a file name without '/' or quotes";
  EXPECT_EQ(errorOf("box.obj --name ../x\n"), "manifest:1: --name = '../x': " + quote_rule);
  EXPECT_EQ(errorOf("box.obj --name a/b\n"), "manifest:1: --name = 'a/b': " + quote_rule);
  EXPECT_EQ(errorOf("box.obj --name ..\n"), "manifest:1: --name = '..': " + quote_rule);
  EXPECT_EQ(errorOf("box.obj --name .\n"), "manifest:1: --name = '.': " + quote_rule);
  EXPECT_EQ(errorOf("box.obj --name ''\n"), "manifest:1: --name = '''': " + quote_rule);
  EXPECT_EQ(errorOf("box.obj --name \"x\"\n"), "manifest:1: --name = '\"x\"': " + quote_rule);
  // Control characters (blanks separate words): written as \xNN in the message.
  EXPECT_EQ(errorOf("box.obj --name a\x1b[2Jb\n"),
            "manifest:1: --name = 'a\\x1b[2Jb': must be a file name without control characters");
  EXPECT_EQ(errorOf(std::string("box.obj --name a\0b\n", 19)),
            "manifest:1: --name = 'a\\x00b': must be a file name without control characters");
  EXPECT_EQ(errorOf("box.obj --name a\x7f\n"),
            "manifest:1: --name = 'a\\x7f': must be a file name without control characters");
  EXPECT_EQ(errorOf("box.obj --name a\xc2\x9b\n"),
            "manifest:1: --name = 'a\\xc2\\x9b': must be a file name without control characters");
  EXPECT_EQ(errorOf("box.obj --name " + std::string(201, 'n') + "\n"),
            "manifest:1: --name = '" + std::string(201, 'n') + "': must be at most 200 bytes long");
  EXPECT_TRUE(errorsOf("box.obj --name " + std::string(200, 'n') + "\n").empty());
  EXPECT_TRUE(errorsOf("box.obj --name caf\xc3\xa9\n").empty());  // UTF-8 is a name like any other
  // A name that comes from the file's stem is checked the same way.
  EXPECT_EQ(errorOf("dir/..\n"),
            "manifest:1: dir/.. gives the map name '..', which " + quote_rule + "; give it --name NAME");
  EXPECT_EQ(errorOf("dir/\n"), "manifest:1: dir/ gives the map name '', which must not be empty; give it --name NAME");
  EXPECT_TRUE(errorsOf("dir/ --name d\n").empty());
  EXPECT_EQ(errorOf("a\x01.obj\n"), "manifest:1: object file 'a\\x01.obj' holds a control character");
}

TEST(BatchManifest, TwoEntriesWithOneMapNameAreRefusedNamingBoth) {
  BatchManifestContext context;
  context.source = "m.txt";
  context.out_dir = "/maps";
  const auto errors = errorsOf("a/box.obj\nb/box.obj\nc/box.ply --name box\nb/box.obj --name box_b\n", context);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0],
            "m.txt:2: b/box.obj writes /maps/box.gmap, as does m.txt:1 (a/box.obj); give one of them --name NAME");
  EXPECT_EQ(errors[1],
            "m.txt:3: c/box.ply writes /maps/box.gmap, as does m.txt:1 (a/box.obj); give one of them --name NAME");
}

TEST(BatchManifest, EveryBadEntryIsReportedInLineOrderAndWhatIsTheFirst) {
  const std::string text = "box.obj --orientations 1e20\nok.obj\nbox.obj --name b2 --sigma 0.3x\nb3.obj --sigma 1e-9\n";
  try {
    (void)parseBatchManifest(text, "");
    FAIL() << "accepted";
  } catch (const BatchManifestError& e) {
    ASSERT_EQ(e.errors().size(), 3u);
    EXPECT_EQ(e.errors()[0], "manifest:1: --orientations = '1e20': must be an integer in [1, 100000]");
    EXPECT_EQ(e.errors()[1], "manifest:3: --sigma = '0.3x' is not a finite number");
    EXPECT_EQ(e.errors()[2], "manifest:4: generate.sigma = 1e-09: must be in [0.002, 0.5] m");
    EXPECT_EQ(std::string(e.what()), e.errors()[0] + " (and 2 more bad entries)");
  }
  // An InputError like any other refusal of an input.
  EXPECT_THROW_MSG((void)parseBatchManifest("x.obj --bad 1\n", ""), InputError, "manifest:1: unknown per-object");
}

// generate.icr_spacing in a generate config: 0 (regions on the object's samples) and a spacing in
// [0.0005, 0.05] m are taken; anything else is refused naming the key, the value and the rule.
TEST(GenerateConfig, IcrSpacingIsReadAndRangeChecked) {
  graspmap::generate::GenerateConfig c;
  graspmap::generate::parseGenerateConfig("icr_spacing: 0.0015\n", "g.yaml", c);
  EXPECT_EQ(c.options.icr_spacing, 0.0015);
  graspmap::generate::parseGenerateConfig("icr_spacing: 0\n", "g.yaml", c);
  EXPECT_EQ(c.options.icr_spacing, 0.0);
  for (const char* bad : {"icr_spacing: -0.001\n", "icr_spacing: 0.0001\n", "icr_spacing: 0.2\n"}) {
    graspmap::generate::GenerateConfig d;
    EXPECT_THROW_MSG(graspmap::generate::parseGenerateConfig(bad, "g.yaml", d), graspmap::InputError,
                     "g.yaml: generate.icr_spacing = ");
  }
}
