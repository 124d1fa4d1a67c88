#include "graspmap/generate/config.hpp"

#include <gtest/gtest.h>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

TEST(GenerateConfig, KeysPresentOverrideTheGivenConfigurationAndTheOthersStay) {
  generate::GenerateConfig c;
  c.options.mu = 0.7;  // not in the text: kept
  generate::parseGenerateConfig(
      "sigma: 0.03\norientations: 200\nfingers: [thumb, index]\nsample_spacing: 0.005\nsearch: exhaustive\n"
      "seed: 42\nprototype_tries: 3\n",
      "g.yaml", c);
  EXPECT_EQ(c.options.sigma, 0.03);
  EXPECT_EQ(c.options.orientations, 200);
  EXPECT_EQ(c.options.fingers, (std::vector<std::string>{"thumb", "index"}));
  EXPECT_EQ(c.sample_spacing, 0.005);
  EXPECT_EQ(c.options.search, generate::SearchMode::Exhaustive);
  EXPECT_EQ(c.options.seed, 42u);
  EXPECT_EQ(c.options.prototype_tries, 3);
  EXPECT_EQ(c.options.mu, 0.7);
  EXPECT_EQ(c.options.edges, generate::GenerateOptions{}.edges);
}

TEST(GenerateConfig, AnEmptyOrCommentOnlyTextKeepsTheDefaults) {
  generate::GenerateConfig c;
  generate::parseGenerateConfig("", "empty.yaml", c);
  generate::parseGenerateConfig("# only a comment\n", "comment.yaml", c);
  EXPECT_EQ(c.options.sigma, generate::GenerateOptions{}.sigma);
  EXPECT_EQ(c.sample_spacing, generate::GenerateConfig{}.sample_spacing);
}

TEST(GenerateConfig, TheBundledConfigurationIsValid) {
  generate::GenerateConfig c;
  generate::parseGenerateConfig(readFile(test::sourceDir() + "/config/generate.yaml"), "config/generate.yaml", c);
  EXPECT_NO_THROW(c.options.validate());
}

TEST(GenerateConfig, RefusalsNameTheFileTheLineAndTheKey) {
  auto refuse = [](const std::string& text) {
    generate::GenerateConfig c;
    generate::parseGenerateConfig(text, "g.yaml", c);
  };
  EXPECT_THROW_MSG(refuse("sigma: 0.02\ncolour: red\n"), InputError, "g.yaml:2: generate.colour: unknown key");
  EXPECT_THROW_MSG(refuse("sigma: 0.02\nsigma: 0.03\n"), InputError, "g.yaml:2: generate.sigma: duplicate key");
  EXPECT_THROW_MSG(refuse("orientations: many\n"), InputError, "'many' is not a valid value");
  EXPECT_THROW_MSG(refuse("sigma: [1\n"), InputError, "g.yaml:2: malformed YAML");
  EXPECT_THROW_MSG(refuse("[a]: 1\n"), InputError, "a key must be a plain name");
  EXPECT_THROW_MSG(refuse("- sigma\n"), InputError, "g.yaml: the configuration must be a YAML mapping");
  EXPECT_THROW_MSG(refuse("fingers: []\n"), InputError, "g.yaml:1: generate.fingers: must be a non-empty list");
  EXPECT_THROW_MSG(refuse("search: slow\n"), InputError, "generate.search");
}

// `mu: 5` or `edges: -3` after '---' or '...' were dropped (exit 0 with the first document's values).
TEST(GenerateConfig, ASecondDocumentIsRefused) {
  auto refuse = [](const std::string& text) {
    generate::GenerateConfig c;
    generate::parseGenerateConfig(text, "g.yaml", c);
  };
  EXPECT_THROW_MSG(refuse("sigma: 0.02\n---\nmu: 5\n"), InputError,
                   "g.yaml:3: a second YAML document (after '---' or '...'): the file must hold one");
  EXPECT_THROW_MSG(refuse("sigma: 0.02\n...\nedges: -3\n"), InputError, "g.yaml:3: a second YAML document");
  generate::GenerateConfig c;
  generate::parseGenerateConfig("---\nsigma: 0.02\n...\n", "g.yaml", c);  // one document with its markers
  EXPECT_EQ(c.options.sigma, 0.02);
}
